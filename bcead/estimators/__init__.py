"""The estimators as small strategies over :mod:`bcead.core`, and their one registry.

:data:`ESTIMATORS` (name -> class, in table order: the paper's five first, in the paper's order)
is the single list the CLI choices, the config schema, the workflow's estimator lists and the
tables' column order derive from. Its names, families and sections come from
:mod:`bcead.estimators.names` (no heavy import); a class is imported on first access and checked
against its entry. Each class carries its ``name``, ``family`` (``paper`` or ``extended``), a
one-line ``description`` and its literature ``source``. Adding an estimator is one module plus
one entry of :data:`bcead.estimators.names.CATALOGUE` (or one
:func:`~bcead.estimators.names.register` call) and its settings section.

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

import importlib
from collections.abc import Iterator, Mapping
from typing import Any

from bcead.errors import InputError
from bcead.estimators.names import (
    FAMILIES,
    canonical,
    entry,
    estimator_names,
    expand_estimators,
    groups,
    table_order,
)

__all__ = ["ESTIMATORS", "FAMILIES", "GROUPS", "canonical", "expand_estimators", "load_class",
           "make", "registry_table", "table_order"]


def load_class(name: str) -> type:
    """The class of estimator ``name`` (imported now), checked against its registry entry."""
    from bcead.estimators.names import REGISTERED_CLASSES

    item = entry(name)
    cls = REGISTERED_CLASSES.get(item.name)
    if cls is None:
        module, _, attr = item.target.partition(":")
        cls = getattr(importlib.import_module(module), attr)
    if (cls.name, cls.family) != (item.name, item.family):
        raise TypeError(f"{item.target}: class says ({cls.name!r}, {cls.family!r}), its "
                        f"registry entry ({item.name!r}, {item.family!r})")
    return cls


class _Registry(Mapping):
    """Estimator classes by name in table order, each imported on first access."""

    def __getitem__(self, name: str) -> type:
        if name not in estimator_names():
            raise KeyError(name)
        return load_class(name)

    def __iter__(self) -> Iterator[str]:
        return iter(estimator_names())

    def __len__(self) -> int:
        return len(estimator_names())


class _Groups(Mapping):
    """Group name -> estimator names (``paper``, ``extended``), in table order."""

    def __getitem__(self, key: str) -> tuple[str, ...]:
        return groups()[key]

    def __iter__(self) -> Iterator[str]:
        return iter(FAMILIES)

    def __len__(self) -> int:
        return len(FAMILIES)


ESTIMATORS: Mapping[str, type] = _Registry()
"""Estimator classes by command-line name, in table order (paper family first)."""
GROUPS: Mapping[str, tuple[str, ...]] = _Groups()
"""Group name -> estimator names (``paper``, ``extended``)."""


def registry_table(estimators: Mapping[str, type] | None = None) -> str:
    """Markdown table of the registry (name, family, description, source), in table order:
    what ``bcead estimate --list-estimators`` prints and the README embeds."""
    lines = ["| estimator | family | what it does | source |", "|---|---|---|---|"]
    for name, cls in (ESTIMATORS if estimators is None else estimators).items():
        lines.append(f"| `{name}` | {cls.family} | {cls.description} | {cls.source} |")
    return "\n".join(lines) + "\n"


def make(name: str, settings: Any = None) -> Any:
    """The estimator called ``name`` (any spelling of :func:`canonical`, e.g. ``bce_ad``) with
    ``settings`` (default: :class:`bcead.settings.Settings` ``()``)."""
    key = canonical(name)
    if key not in estimator_names():
        raise InputError(None, f"unknown estimator '{name}', expected one of "
                               f"{list(estimator_names())}")
    if settings is None:
        from bcead.estimators.settings import Settings

        settings = Settings()
    return load_class(key)(settings)
