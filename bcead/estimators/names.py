"""Estimator names, families, spellings and settings sections: the light half of the registry.

Nothing here imports numpy or an estimator, so the CLI's choices, the config checks, the
dataset specs and the workflow's wildcards get every name without loading the machinery.
:data:`CATALOGUE` lists the built-in estimators in table order (the paper's five first, in the
paper's order), each with its class as ``"module:Class"`` (imported on first use by
:data:`bcead.estimators.ESTIMATORS`, which checks the class against its entry) and the settings
section it reads beyond the core's. :func:`register` adds one more, with its class and section:
adding an estimator is one :class:`Entry` (or one call) plus its module and its test.

Spellings: a name is matched case- and separator-insensitively (``bce_ad``, ``BCE-AD`` and
``bce-ad`` are one estimator, :func:`canonical`), the same way in the CLI, the configuration and
the workflow; files and tables always use the canonical spelling.

Examples
--------
>>> estimator_names()[:5]
('l2', 'dcs', 'mm', 'bce', 'bce-ad')
>>> expand_estimators(["paper", "BCE_AD", "huber"])
['l2', 'dcs', 'mm', 'bce', 'bce-ad', 'huber']
>>> resolve("raim_fde"), entry("gnc-tls").section
('raim-fde', 'gnc')
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from bcead.errors import InputError

__all__ = [
    "CATALOGUE",
    "FAMILIES",
    "Entry",
    "canonical",
    "entry",
    "estimator_names",
    "expand_estimators",
    "groups",
    "register",
    "resolve",
    "section_keys",
    "table_order",
]

FAMILIES = ("paper", "extended")
"""Estimator families, in table order; each is also a group name in ``estimators:`` lists."""


@dataclass(frozen=True)
class Entry:
    """One estimator of the registry.

    ``name``: the canonical spelling (lower case, ``-``); ``family``: one of :data:`FAMILIES`;
    ``target``: its class as ``"module:Class"``; ``section``: the settings key of its own
    section (None: the core's only).
    """

    name: str
    family: str
    target: str
    section: str | None = None


CATALOGUE: list[Entry] = [
    Entry("l2", "paper", "bcead.estimators.l2:L2"),
    Entry("dcs", "paper", "bcead.estimators.dcs:DCS", "dcs"),
    Entry("mm", "paper", "bcead.estimators.max_mixture:MaxMixture", "mm"),
    Entry("bce", "paper", "bcead.estimators.bce:BCE", "bce"),
    Entry("bce-ad", "paper", "bcead.estimators.bce_ad:BCEAD", "bce_ad"),
    Entry("huber", "extended", "bcead.estimators.m_estimators:Huber", "huber"),
    Entry("cauchy", "extended", "bcead.estimators.m_estimators:Cauchy", "cauchy"),
    Entry("geman-mcclure", "extended", "bcead.estimators.m_estimators:GemanMcClure",
          "geman_mcclure"),
    Entry("tukey", "extended", "bcead.estimators.m_estimators:Tukey", "tukey"),
    Entry("welsch", "extended", "bcead.estimators.m_estimators:Welsch", "welsch"),
    Entry("gnc-gm", "extended", "bcead.estimators.gnc:GNCGM", "gnc"),
    Entry("gnc-tls", "extended", "bcead.estimators.gnc:GNCTLS", "gnc"),
    Entry("stmm", "extended", "bcead.estimators.self_tuning:STMM", "self_tuning"),
    Entry("stsm", "extended", "bcead.estimators.self_tuning:STSM", "self_tuning"),
    Entry("wls", "extended", "bcead.estimators.epochwise:WLS", "wls"),
    Entry("raim-fde", "extended", "bcead.estimators.epochwise:RAIMFDE", "raim_fde"),
]
"""Every estimator, in the order given within its family (built-ins, then registered ones)."""

REGISTERED_CLASSES: dict[str, type] = {}
"""Classes given to :func:`register` directly (by estimator name)."""
REGISTERED_SECTIONS: dict[str, type] = {}
"""Settings sections given to :func:`register` (by settings key)."""


def canonical(name: str) -> str:
    """The registry spelling of a name (case and ``_`` / ``-`` insensitive)."""
    return str(name).lower().replace("_", "-")


def estimator_names() -> tuple[str, ...]:
    """Every estimator name in table order (family by family)."""
    return tuple(e.name for family in FAMILIES for e in CATALOGUE if e.family == family)


def groups() -> dict[str, tuple[str, ...]]:
    """Group name -> estimator names (``paper``, ``extended``), in table order."""
    return {family: tuple(e.name for e in CATALOGUE if e.family == family)
            for family in FAMILIES}


def entry(name: str) -> Entry:
    """The :class:`Entry` of an estimator (any spelling); InputError when unknown."""
    key = canonical(name)
    for item in CATALOGUE:
        if item.name == key:
            return item
    raise InputError(None, f"unknown estimator '{name}', expected one of {list(estimator_names())}")


def resolve(name: str, source: str | None = None) -> str:
    """The canonical name of one estimator (not a group); InputError when unknown."""
    key = canonical(name)
    if key not in estimator_names():
        raise InputError(source, f"unknown estimator '{name}', expected one of "
                                 f"{list(estimator_names())}")
    return key


def expand_estimators(items: Iterable[str], source: str | None = None) -> list[str]:
    """Estimator names with the groups expanded, duplicates dropped, in the order given (a
    group's members in table order); an unknown name raises :class:`InputError`."""
    known, grouped = estimator_names(), groups()
    out: list[str] = []
    for item in items:
        key = canonical(item)
        if key in grouped:
            members = list(grouped[key])
        elif key in known:
            members = [key]
        else:
            raise InputError(source, f"unknown estimator '{item}', expected one of "
                                     f"{[*known, *grouped]}")
        out += [m for m in members if m not in out]
    return out


def table_order(items: Iterable[str]) -> list[str]:
    """``items`` sorted in registry (table) order; unknown names last, as given."""
    order = {n: i for i, n in enumerate(estimator_names())}
    return sorted(items, key=lambda n: order.get(n, len(order)))


def section_keys() -> tuple[str, ...]:
    """The estimators' settings keys in table order (each once)."""
    keys: list[str] = []
    for name in estimator_names():
        key = entry(name).section
        if key is not None and key not in keys:
            keys.append(key)
    return tuple(keys)


def register(name: str, family: str, cls: type | str, *, section: str | None = None,
             settings: type | None = None) -> Entry:
    """Add an estimator: its name, family, class (or ``"module:Class"``), and optionally the
    settings key and documented section class it reads (``bcead.fields``).

    Call it before :mod:`bcead.estimators.settings` is imported when it brings a section (the
    composed :class:`bcead.settings.Settings` is built once, on that import).
    """
    import sys

    key = canonical(name)
    if key in estimator_names() or key in FAMILIES:
        raise ValueError(f"estimator '{key}' is already registered")
    if family not in FAMILIES:
        raise ValueError(f"family must be one of {FAMILIES}, got {family!r}")
    if settings is not None:
        if section is None:
            raise ValueError("a settings class needs its section key")
        if "bcead.estimators.settings" in sys.modules:
            raise RuntimeError("register estimators with a settings section before "
                               "bcead.estimators.settings (bcead.settings) is imported")
        REGISTERED_SECTIONS[section] = settings
    target = cls if isinstance(cls, str) else f"{cls.__module__}:{cls.__qualname__}"
    if not isinstance(cls, str):
        REGISTERED_CLASSES[key] = cls
    item = Entry(key, family, target, section)
    CATALOGUE.append(item)
    return item
