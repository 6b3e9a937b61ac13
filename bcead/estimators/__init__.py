"""The estimators as small strategies over :mod:`bcead.core`, and their one registry.

:data:`ESTIMATORS` (name -> class, in table order: the paper's five first, in the paper's order)
is the single list the CLI choices, the config schema, the workflow's estimator lists and the
tables' column order derive from. Each class carries its ``name``, ``family`` (``paper`` or
``extended``), a one-line ``description`` and its literature ``source``. Adding an estimator is
one module plus one entry of :data:`_CLASSES`.

Examples
--------
>>> from bcead.estimators import ESTIMATORS, expand_estimators, make
>>> list(ESTIMATORS)[:5]
['l2', 'dcs', 'mm', 'bce', 'bce-ad']
>>> expand_estimators(["paper"])
['l2', 'dcs', 'mm', 'bce', 'bce-ad']
>>> make("dcs").name
'dcs'
"""

from __future__ import annotations

from collections.abc import Iterable

from bcead.core.base import RobustEstimator
from bcead.errors import InputError
from bcead.estimators.bce import BCE
from bcead.estimators.bce_ad import BCEAD
from bcead.estimators.dcs import DCS
from bcead.estimators.epochwise import RAIMFDE, WLS
from bcead.estimators.gnc import GNCGM, GNCTLS
from bcead.estimators.l2 import L2
from bcead.estimators.m_estimators import Cauchy, GemanMcClure, Huber, Tukey, Welsch
from bcead.estimators.max_mixture import MaxMixture
from bcead.estimators.self_tuning import STMM, STSM
from bcead.settings import Settings

FAMILIES = ("paper", "extended")
"""Estimator families, in table order; each is also a group name in ``estimators:`` lists."""

_CLASSES: tuple[type[RobustEstimator], ...] = (
    L2, DCS, MaxMixture, BCE, BCEAD,
    Huber, Cauchy, GemanMcClure, Tukey, Welsch, GNCGM, GNCTLS, STMM, STSM, WLS, RAIMFDE)



def build_registry(classes: Iterable[type[RobustEstimator]]
                   ) -> tuple[dict[str, type[RobustEstimator]], dict[str, tuple[str, ...]]]:
    """``(ESTIMATORS, GROUPS)`` of ``classes``: by name in table order (family, then as given),
    and the names of each family."""
    classes = tuple(classes)
    estimators = {cls.name: cls for family in FAMILIES for cls in classes
                  if cls.family == family}
    groups = {family: tuple(n for n, cls in estimators.items() if cls.family == family)
              for family in FAMILIES}
    return estimators, groups


ESTIMATORS: dict[str, type[RobustEstimator]]
"""Estimator classes by command-line name, in table order (paper family first)."""
GROUPS: dict[str, tuple[str, ...]]
"""Group name -> estimator names (``paper``, ``extended``)."""
ESTIMATORS, GROUPS = build_registry(_CLASSES)


def canonical(name: str) -> str:
    """The registry spelling of an estimator name (case and ``_`` / ``-`` insensitive)."""
    return name.lower().replace("_", "-")


def expand_estimators(names: Iterable[str], source: str | None = None) -> list[str]:
    """Estimator names with the groups expanded, duplicates dropped, in the order given (a
    group's members in table order); an unknown name raises :class:`InputError`."""
    out: list[str] = []
    for name in names:
        key = canonical(str(name))
        if key in GROUPS:
            members = list(GROUPS[key])
        elif key in ESTIMATORS:
            members = [key]
        else:
            raise InputError(source, f"unknown estimator '{name}', expected one of "
                                     f"{[*ESTIMATORS, *GROUPS]}")
        out += [m for m in members if m not in out]
    return out


def table_order(names: Iterable[str]) -> list[str]:
    """``names`` sorted in registry (table) order; unknown names last, as given."""
    order = {n: i for i, n in enumerate(ESTIMATORS)}
    return sorted(names, key=lambda n: order.get(n, len(order)))


def registry_table(estimators: dict[str, type[RobustEstimator]] | None = None) -> str:
    """Markdown table of the registry (name, family, description, source), in table order:
    what ``bcead estimate --list-estimators`` prints and the README embeds."""
    lines = ["| estimator | family | what it does | source |", "|---|---|---|---|"]
    for name, cls in (ESTIMATORS if estimators is None else estimators).items():
        lines.append(f"| `{name}` | {cls.family} | {cls.description} | {cls.source} |")
    return "\n".join(lines) + "\n"


def make(name: str, settings: Settings | None = None) -> RobustEstimator:
    """The estimator called ``name`` (a key of :data:`ESTIMATORS`; ``bce_ad`` also accepted)."""
    key = canonical(name)
    if key not in ESTIMATORS:
        raise InputError(None, f"unknown estimator '{name}', expected one of "
                               f"{list(ESTIMATORS)}")
    return ESTIMATORS[key](settings)
