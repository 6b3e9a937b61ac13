"""Run variants: an estimator under a named settings overlay, run beside the plain estimators.

A *run* of a dataset is an estimator of the registry (``tukey``) or an estimator under a
*variant* (``tukey@elevation``): a named overlay of estimation settings (``bcead.settings`` keys)
merged over the dataset's own settings for that run only. A variant run has its own run files
(``resources/estimates/<dataset>/tukey@elevation.csv``, ...), its own column in every table and
figure (printed ``Tukey (elevation)``) and is compared with its plain estimator in the bootstrap
tables. Variants are configuration only::

    variants:                                   # top level: any dataset may run them
      elevation:
        settings: {noise: {weighting: inverse_sin}}
        description: the authors' 1/sin(e) elevation weighting instead of C/N0
    datasets:
      x:
        estimators: [paper, extended, dcs@elevation, extended@elevation]
        variants: {...}                         # the dataset's own, over the top-level ones

``GROUP@VARIANT`` (``extended@elevation``) names every member of an estimator group under the
variant. This module is declarative (no estimator is imported); :mod:`bcead.datasets` resolves
and checks the runs of a dataset.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from bcead.errors import InputError

__all__ = ["SEPARATOR", "VARIANT_PATTERN", "Variant", "Variants", "split_run"]

SEPARATOR = "@"
"""Between an estimator and a variant in a run name."""
VARIANT_PATTERN = r"[a-z][a-z0-9_]*"
"""Variant names (they become part of file names and table columns)."""


def split_run(run: str) -> tuple[str, str | None]:
    """``"tukey@elevation"`` -> ``("tukey", "elevation")``; ``"tukey"`` -> ``("tukey", None)``."""
    estimator, sep, variant = str(run).partition(SEPARATOR)
    return (estimator, variant) if sep else (estimator, None)


@dataclass(frozen=True, eq=True)
class Variant:
    """One named settings overlay (``settings``: ``bcead.settings`` keys, as in a dataset's
    ``settings``); ``description`` says what it changes and why."""

    name: str
    settings: tuple[tuple[str, Any], ...]
    description: str = ""

    @property
    def overlay(self) -> dict:
        """The settings overlay as a nested mapping."""
        return _thaw(self.settings)

    @classmethod
    def from_config(cls, name: str, value: Any, key: str, source: Any) -> Variant:
        """Parse ``{settings: {...}, description: ...}``; InputError names ``key``."""
        if not re.fullmatch(VARIANT_PATTERN, str(name)):
            raise InputError(source, f"{key}: variant names must match {VARIANT_PATTERN}, got "
                                     f"{name!r}")
        if not isinstance(value, Mapping) or set(value) - {"settings", "description"} or \
                not isinstance(value.get("settings"), Mapping) or not value["settings"]:
            raise InputError(source, f"{key} must be a mapping {{settings: {{...}}, "
                                     f"description: ...}} with a non-empty settings overlay, "
                                     f"got {value!r}")
        text = value.get("description") or ""
        if not isinstance(text, str):
            raise InputError(source, f"{key}.description must be text")
        return cls(str(name), _freeze(dict(value["settings"])), text)

    def to_config(self) -> dict:
        return {"settings": self.overlay, **({"description": self.description}
                                              if self.description else {})}


@dataclass(frozen=True)
class Variants:
    """Named variants, in the order given (a configuration hook of :mod:`bcead.fields`)."""

    items: tuple[Variant, ...] = ()

    def __getitem__(self, name: str) -> Variant:
        for variant in self.items:
            if variant.name == name:
                return variant
        raise KeyError(name)

    def __contains__(self, name: object) -> bool:
        return any(v.name == name for v in self.items)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.items)

    def over(self, base: Variants) -> Variants:
        """``base``'s variants with these replacing or added to them."""
        mine = {v.name: v for v in self.items}
        kept = [mine.pop(v.name, v) for v in base.items]
        return Variants(tuple(kept + list(mine.values())))

    def only(self, names) -> Variants:
        """The variants named in ``names``, in this order."""
        wanted = set(names)
        return Variants(tuple(v for v in self.items if v.name in wanted))

    @classmethod
    def from_config(cls, value: Any, key: str, source: Any) -> Variants:
        if value is None:
            return cls()
        if not isinstance(value, Mapping):
            raise InputError(source, f"{key} must be a mapping of variant name -> {{settings: "
                                     f"..., description: ...}}, got {value!r}")
        return cls(tuple(Variant.from_config(n, v, f"{key}.{n}", source)
                         for n, v in value.items()))

    def to_config(self) -> dict:
        return {v.name: v.to_config() for v in self.items}

    @classmethod
    def json_schema(cls) -> dict:
        entry = {"type": "object", "additionalProperties": False, "required": ["settings"],
                 "properties": {
                     "settings": {"type": "object", "description": "estimation settings "
                                  "(bcead.settings keys) merged over the dataset's for this "
                                  "run; checked by the library"},
                     "description": {"type": "string", "default": "",
                                     "description": "what the variant changes and why"}}}
        return {"type": "object", "default": {},
                "propertyNames": {"pattern": f"^{VARIANT_PATTERN}$"},
                "additionalProperties": entry}


def _freeze(value: Any) -> Any:
    if isinstance(value, Mapping):
        return tuple((str(k), _freeze(v)) for k, v in value.items())
    if isinstance(value, list):
        return ("__list__", tuple(_freeze(v) for v in value))
    return value


def _thaw(value: Any) -> Any:
    if isinstance(value, tuple) and len(value) == 2 and value[0] == "__list__":
        return [_thaw(v) for v in value[1]]
    if isinstance(value, tuple):
        return {k: _thaw(v) for k, v in value}
    return value
