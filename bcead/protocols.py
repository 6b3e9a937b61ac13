"""Dev/test protocols: choose a run on one dataset, report it on another.

A protocol declares candidates (runs: estimators and ``ESTIMATOR@VARIANT`` variants), a criterion
(``median`` or ``rmse`` of the horizontal error) and splits, each a ``dev`` and a ``test``
dataset. For each split the workflow chooses the candidate with the lowest criterion on dev and
reports it on test, beside the hindsight best (the best on test) and the test's best set (paired
bootstrap intervals, :mod:`bcead.evaluate.bootstrap`): the choice *transferred* when the chosen
candidate is in the test's best set. Configuration only::

    protocols:
      protocol:                          # a target of this name; table results/protocol.*
        criterion: median
        candidates: [paper, extended, tukey@elevation]
        splits:
          - {dev: part1_first, test: part1_second}
          - {dev: part1_second, test: part1_first}

Each protocol is a target of its name: its outputs are the protocol table
``results/<name>.{csv,md,tex}`` and the summary of its datasets (with its bootstrap tables).
Every dataset of a split must run every candidate.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from bcead.errors import InputError
from bcead.fields import MISSING, Validated, build
from bcead.fields import field_ as _f

__all__ = ["CRITERIA", "Protocol", "Split", "protocols_from_config"]

CRITERIA = ("median", "rmse")
NAME_PATTERN = r"[a-z][a-z0-9_]*"


@dataclass(frozen=True)
class Split:
    """One ``{dev: DATASET, test: DATASET}`` pair."""

    dev: str
    test: str

    @classmethod
    def from_config(cls, value: Any, key: str, source: Any) -> Split:
        if not isinstance(value, Mapping) or set(value) != {"dev", "test"} or \
                not all(isinstance(v, str) and v for v in value.values()):
            raise InputError(source, f"{key} must be {{dev: DATASET, test: DATASET}}, got "
                                     f"{value!r}")
        if value["dev"] == value["test"]:
            raise InputError(source, f"{key}: dev and test must be different datasets")
        return cls(value["dev"], value["test"])

    def to_config(self) -> dict:
        return {"dev": self.dev, "test": self.test}

    @classmethod
    def json_schema(cls) -> dict:
        name = {"type": "string", "minLength": 1}
        return {"type": "object", "additionalProperties": False, "required": ["dev", "test"],
                "properties": {"dev": {**name, "description": "dataset the choice is made on"},
                               "test": {**name, "description": "dataset it is reported on"}}}


@dataclass(frozen=True)
class Protocol(Validated):
    """One dev/test protocol (see the module doc)."""

    candidates: tuple[str, ...] = _f(MISSING, "runs to choose from: estimator names, groups and "
                                     "ESTIMATOR@VARIANT runs, as in a dataset's estimators; "
                                     "every dataset of the splits must run each")
    splits: tuple[Split, ...] = _f(MISSING, "the (dev, test) dataset pairs: a list of "
                                   "{dev: DATASET, test: DATASET}")
    criterion: str = _f("median", "statistic of the horizontal error the choice minimises",
                        "m", choices=CRITERIA)
    description: str = _f("", "what the protocol measures")
    name: str = field(default="")

    @property
    def datasets(self) -> list[str]:
        """Every dataset of the splits, in first-seen order."""
        return list(dict.fromkeys(d for s in self.splits for d in (s.dev, s.test)))


def protocols_from_config(section: Mapping | None, datasets: Mapping, source: Any = None
                          ) -> dict[str, Protocol]:
    """The ``protocols`` section, checked against the resolved ``datasets`` (name ->
    :class:`~bcead.datasets.Dataset`): known datasets that run every candidate."""
    from bcead.datasets import _runs
    from bcead.variants import Variants

    out = {}
    for name, entry in (section or {}).items():
        where = f"protocols.{name}"
        if not re.fullmatch(NAME_PATTERN, str(name)) or str(name).startswith("summary_"):
            raise InputError(source, f"{where}: protocol names must match {NAME_PATTERN} and "
                                     "not start with 'summary_'")
        protocol = build(Protocol, dict(entry or {}), where + ".", source, name=str(name))
        if not protocol.splits:
            raise InputError(source, f"{where}.splits: at least one split is needed")
        unknown = [d for d in protocol.datasets if d not in datasets]
        if unknown:
            raise InputError(source, f"{where}.splits: unknown datasets {unknown}")
        variants = Variants()
        for d in protocol.datasets:
            variants = datasets[d].variants.over(variants)
        candidates = tuple(_runs(protocol.candidates, variants, f"{where}.candidates", source))
        for d in protocol.datasets:
            missing = [c for c in candidates if c not in datasets[d].estimators]
            if missing:
                raise InputError(source, f"{where}: dataset '{d}' does not run the candidates "
                                         f"{missing}; add them to its estimators")
        out[str(name)] = Protocol(candidates, protocol.splits, protocol.criterion,
                                  protocol.description, str(name))
    return out
