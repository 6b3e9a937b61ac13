"""One dev/test split of a protocol (:mod:`bcead.protocols`): choose on dev, report on test.

The choice is the candidate with the lowest criterion (median or RMSE of the horizontal error)
on the dev dataset, ties to the first candidate. On the test dataset every candidate is
bootstrapped together (:func:`bcead.evaluate.bootstrap.bootstrap_runs`, paired epochs): the
chosen candidate's value and interval, the hindsight best (the lowest on test) with its own,
the regret (chosen minus hindsight best, paired interval) and the test's best set. The choice
*transferred* when the chosen candidate is in the test's best set: on test it cannot be told
apart from the best at the interval's level.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from bcead.errors import InputError
from bcead.evaluate.bootstrap import BootstrapSettings, best_sets, bootstrap_runs, paired_epochs
from bcead.evaluate.stats import summarize

__all__ = ["SplitOutcome", "choose", "run_split"]


@dataclass(frozen=True)
class SplitOutcome:
    """What one split says (values in m)."""

    dev: str
    test: str
    criterion: str
    chosen: str
    chosen_dev: float
    chosen_test: float
    chosen_low: float
    chosen_high: float
    hindsight: str
    hindsight_test: float
    hindsight_low: float
    hindsight_high: float
    regret: float
    regret_low: float
    regret_high: float
    test_best_set: tuple[str, ...]
    n_candidates: int

    @property
    def transferred(self) -> bool:
        """The chosen candidate is in the test's best set."""
        return self.chosen in self.test_best_set


def choose(errors: Mapping[str, np.ndarray], criterion: str) -> tuple[str, float]:
    """The candidate with the lowest ``criterion`` and its value (first on a tie)."""
    if not errors:
        raise InputError(None, "no candidates to choose from")
    values = {run: summarize(e)[criterion] for run, e in errors.items()}
    best = min(values, key=lambda r: (values[r], list(values).index(r)))
    return best, float(values[best])


def run_split(dev: tuple[str, Mapping[str, pd.DataFrame]],
              test: tuple[str, Mapping[str, pd.DataFrame]], criterion: str,
              settings: BootstrapSettings | None = None,
              candidates: Sequence[str] | None = None) -> SplitOutcome:
    """Choose on ``dev`` (name, run -> per-epoch errors), report on ``test`` (the same)."""
    (dev_name, dev_frames), (test_name, test_frames) = dev, test
    runs = list(candidates or dev_frames)
    missing = [r for r in runs if r not in dev_frames or r not in test_frames]
    if missing:
        raise InputError(None, f"candidates {missing} have no errors on both {dev_name} and "
                               f"{test_name}")
    chosen, chosen_dev = choose({r: dev_frames[r]["horizontal"].to_numpy(float) for r in runs},
                                criterion)
    frames = {r: test_frames[r] for r in runs}
    result = bootstrap_runs(paired_epochs(frames, source=test_name),
                            own={r: f["horizontal"].to_numpy(float) for r, f in frames.items()},
                            settings=settings or BootstrapSettings())
    hindsight = result.best(criterion)
    regret = result.difference(chosen, hindsight, criterion)
    members = best_sets(result)[criterion]
    return SplitOutcome(
        dev_name, test_name, criterion, chosen, chosen_dev,
        float(result.values.at[chosen, criterion]), float(result.low.at[chosen, criterion]),
        float(result.high.at[chosen, criterion]), hindsight,
        float(result.values.at[hindsight, criterion]),
        float(result.low.at[hindsight, criterion]), float(result.high.at[hindsight, criterion]),
        *regret, tuple(r for r in runs if r in members), len(runs))
