"""The composed configuration of estimation: the core's sections, every estimator's, the presets.

:class:`Settings` has one field per section, in this order: the core's
(:mod:`bcead.core.settings`: model, noise, prior, random_walk, motion, solver), each
estimator's in table order (:mod:`bcead.estimators.sections`, and those given to
:func:`bcead.estimators.names.register`), ``diagnostics``, ``seed`` and ``start``. Every field
carries its unit, meaning and source, so :func:`settings_table` renders the reference
documentation and
:meth:`Settings.from_mapping` checks a YAML/JSON mapping against it (unknown key or bad value ->
:class:`InputError` naming the key path). The ``authors`` preset (:data:`PRESETS`) switches
every quirk of the authors' code to the authors' behaviour for the paper reproduction.
:mod:`bcead.settings` is the public name of this module.

Examples
--------
>>> s = Settings.from_mapping({"preset": "authors", "bce": {"max_iterations": 5}})
>>> s.model.mode, s.bce.mean_sign, s.bce.max_iterations
('paper', 'authors', 5)
>>> Settings.from_mapping(s.to_dict()) == s
True
"""

from __future__ import annotations

import dataclasses
from dataclasses import field
from os import PathLike
from typing import Any

from bcead.core.settings import (
    DiagnosticsSettings,
    ModelSettings,
    MotionSettings,
    NoiseSettings,
    PriorSettings,
    RandomWalkSettings,
    SolverSettings,
)
from bcead.errors import InputError
from bcead.estimators import names
from bcead.estimators.sections import SECTIONS
from bcead.fields import Validated, build, fields_table, merge, to_plain
from bcead.fields import field_ as _f

__all__ = ["PRESETS", "Settings", "load_settings", "settings_mapping", "settings_table"]

CORE_SECTIONS: tuple[tuple[str, type], ...] = (
    ("model", ModelSettings), ("noise", NoiseSettings), ("prior", PriorSettings),
    ("random_walk", RandomWalkSettings), ("motion", MotionSettings),
    ("solver", SolverSettings))
"""The core's sections, first in :class:`Settings` (``diagnostics``, ``seed`` and ``start`` come
last)."""


class _Composed(Validated):
    """The methods of :class:`Settings` (its fields are composed from the sections)."""

    @classmethod
    def from_mapping(cls, mapping: dict, source: str | PathLike | None = None) -> Any:
        """Build from a nested mapping; an optional top-level ``preset`` is applied first."""
        if not isinstance(mapping, dict):
            raise InputError(source, "settings must be a mapping of sections")
        mapping = dict(mapping)
        preset = mapping.pop("preset", None)
        if preset is not None:
            if preset not in PRESETS:
                raise InputError(source, f"preset: unknown '{preset}', expected one of "
                                         f"{sorted(PRESETS)}")
            mapping = merge(PRESETS[preset], mapping)
        return build(cls, mapping, "", source)

    def to_dict(self) -> dict:
        """Nested plain mapping (tuples as lists) that :meth:`from_mapping` reads back."""
        return to_plain(dataclasses.asdict(self))

    @classmethod
    def from_config(cls, value: dict, key: str, source: str | PathLike | None) -> Any:
        """The settings of a configuration key ``key`` (a field of a dataset spec)."""
        return cls.from_mapping(value, key if source is None else f"{source}: {key}")

    def to_config(self) -> dict:
        """:meth:`to_dict` (the form a dataset spec writes)."""
        return self.to_dict()

    @classmethod
    def json_schema(cls) -> dict:
        """A mapping of sections (checked by :meth:`from_mapping`, not by the schema); in a
        configuration it is merged over other settings, so its default is the empty mapping."""
        return {"type": "object", "default": {}}

    def replace(self, **sections: dict) -> Any:
        """Copy with some fields changed, e.g. ``s.replace(dcs={"c": 1e9})``."""
        return type(self).from_mapping(merge(self.to_dict(), sections))


def _section(key: str) -> type:
    return names.REGISTERED_SECTIONS.get(key) or SECTIONS[key]


def compose() -> type:
    """The :class:`Settings` class of the registered sections (see the module doc)."""
    sections = [*CORE_SECTIONS, *((k, _section(k)) for k in names.section_keys()),
                ("diagnostics", DiagnosticsSettings)]
    fields = [(key, cls, field(default_factory=cls)) for key, cls in sections]
    fields.append(("seed", int, _f(0, "seed of every random choice (MCFS subsample, sklearn "
                                      "init)", low=0)))
    fields.append(("start", str, _f("l2", "where the robust iterations of every batch "
                                    "estimator start (after its l2 solve): 'l2' the l2 "
                                    "solution; 'wls' the per-epoch single point positions "
                                    "(bcead.model.spp.solve_spp, RTKLIB's weighted least "
                                    "squares; clocks from the code residuals there). "
                                    "Non-convex kernels reach different minima from the two; "
                                    "the diagnostics give the start and its cost",
                                    choices=("l2", "wls"))))
    cls = dataclasses.make_dataclass("Settings", fields, bases=(_Composed,), frozen=True,
                                     namespace={"__module__": __name__})
    cls.__doc__ = "Every setting of estimation; see :func:`settings_table` for the reference."
    return cls


Settings = compose()
"""Every setting of estimation (the composed class; see the module doc)."""


PRESETS: dict[str, dict] = {
    # Every quirk of the authors' code ([BCE] examples/test_gnss_bce.cpp, test_gnss_dcs.cpp,
    # test_gnss_maxmix.cpp): paper reproduction.
    "authors": {
        "model": {"mode": "paper", "systems": ["G"], "tropo_state": True,
                  "paper_elevation": "authors", "paper_windup_m_per_rad": 0.017},
        "noise": {"weighting": "inverse_sin"},
        "mm": {"null_hypothesis": "authors", "inlier": "unweighted", "warm_start": False},
        "bce": {"stopping": "authors", "mean_sign": "authors", "clustering": "vdp",
                "cost": "error", "offsets": "mean",
                "vdp": {"cell_size": None, "tol_mode": "relative"}},
        # BCE-AD has no public code: its paper's own stopping rule on the NLL (the default
        # bce_ad.cost; bce.cost 'error' is BCE's code quirk), M* (the default), no
        # redundancy correction (the default)
        "bce_ad": {"stopping": "consecutive", "cost": "nll", "redundancy": "none"},
        "dcs": {"block": True},
        # their gtsam LM stops on the cost decrease alone, 100 linearisations (RI 3.5)
        "solver": {"step_tol_m": None, "outer_step_tol_m": None, "max_iterations": 100},
    },
    # gtsam 4.3's own default constants of noiseModel.mEstimator (Create(k) defaults) where
    # bcead's differ: Cauchy k = 0.1 (bcead: 2.3849, the 95 % efficiency constant, as gtsam's
    # Huber / Tukey / Welsch defaults are; with 0.1 every whitened error above 0.1 is
    # down-weighted, see docs/estimators.md)
    "gtsam": {"cauchy": {"c": 0.1}},
}
"""Named presets: partial mappings merged under the user's own settings."""


def load_settings(path: str | PathLike, **over: Any) -> Any:
    """Read a YAML settings file (empty file = defaults) with the top-level keys ``over`` (e.g.
    ``preset``, ``seed``) laid over it; raise :class:`InputError` when bad."""
    return Settings.from_mapping({**settings_mapping(path), **over}, path)


def settings_mapping(path: str | PathLike) -> dict:
    """The mapping of a YAML settings file (empty file = ``{}``), not yet checked."""
    import yaml

    try:
        with open(path, encoding="utf-8") as handle:
            data = yaml.safe_load(handle)
    except yaml.YAMLError as exc:
        line = getattr(getattr(exc, "problem_mark", None), "line", None)
        raise InputError(path, f"not valid YAML ({exc.__class__.__name__})",
                         None if line is None else line + 1) from None
    if data is not None and not isinstance(data, dict):
        raise InputError(path, "settings must be a mapping of sections")
    return data or {}


def settings_table() -> str:
    """Markdown reference of every field: key, default, unit, meaning, source."""
    return fields_table(Settings)
