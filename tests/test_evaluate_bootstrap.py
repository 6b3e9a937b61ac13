"""The moving-block bootstrap: block-length rule, coverage, paired differences, best sets."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy.signal import lfilter
from scipy.stats import norm

from bcead.errors import InputError
from bcead.evaluate.bootstrap import (
    BootstrapSettings,
    best_sets,
    block_indices,
    block_length,
    bootstrap_runs,
    optimal_block_length,
    paired_epochs,
)
from bcead.evaluate.stats import summarize


def ar1(n: int, phi: float, rng: np.random.Generator) -> np.ndarray:
    """A stationary Gaussian AR(1) series with unit innovations (500 samples of burn-in)."""
    return lfilter([1.0], [1.0, -phi], rng.standard_normal(n + 500))[500:]


def theoretical_block(phi: float, n: int) -> float:
    """The optimal moving-block length of an AR(1) for the mean: (2 G^2 / D)^(1/3) n^(1/3) with
    G = sum |k| R(k), D = 4/3 g(0)^2, which for R(k) ~ phi^|k| is (6 phi^2 / (1 - phi^2)^2)^(1/3)
    n^(1/3) (Politis and White 2004; Patton, Politis and White 2009)."""
    return (6.0 * phi ** 2 / (1.0 - phi ** 2) ** 2) ** (1.0 / 3.0) * n ** (1.0 / 3.0)


@pytest.mark.parametrize("phi", [0.5, 0.8])
def test_the_block_length_rule_finds_the_ar1_optimum(phi):
    rng = np.random.default_rng(1)
    n = 20_000
    found = np.mean([optimal_block_length(ar1(n, phi, rng)) for _ in range(8)])
    assert found == pytest.approx(theoretical_block(phi, n), rel=0.15)


def test_white_noise_gets_short_blocks_and_a_constant_one():
    rng = np.random.default_rng(2)
    assert np.mean([optimal_block_length(rng.standard_normal(5000)) for _ in range(8)]) < 4
    assert optimal_block_length(np.full(100, 3.0)) == 1.0
    assert optimal_block_length(np.cumsum(rng.standard_normal(400))) <= 60  # capped at 3 sqrt(n)


def test_one_block_length_for_several_runs_is_the_largest_rounded_up():
    rng = np.random.default_rng(3)
    short, long = rng.standard_normal(2000), ar1(2000, 0.9, rng)
    assert block_length([short, long]) == int(np.ceil(optimal_block_length(long)))
    with pytest.raises(InputError):
        block_length([np.ones(2)])


def test_block_indices_are_runs_of_consecutive_epochs():
    index = block_indices(103, 10, 50, np.random.default_rng(0))
    assert index.shape == (50, 103)
    steps = np.diff(index, axis=1)
    assert np.all(steps.reshape(50, -1)[:, [k for k in range(102) if (k + 1) % 10]] == 1)
    assert index.min() >= 0 and index.max() <= 102
    with pytest.raises(InputError):
        block_indices(5, 6, 1, np.random.default_rng(0))


def _coverage(phi: float, block: int | None, reps: int = 120, n: int = 400) -> dict[str, float]:
    """Share of intervals that contain the true statistic of the stationary distribution
    N(5, 1 / (1 - phi^2)) of an AR(1) around 5."""
    rng = np.random.default_rng(11)
    sd = 1.0 / np.sqrt(1.0 - phi ** 2)
    truth = {"median": 5.0, "rmse": np.sqrt(25.0 + sd ** 2), "p95": 5.0 + norm.ppf(0.95) * sd,
             "variance": sd ** 2}
    hits = dict.fromkeys(truth, 0)
    for r in range(reps):
        result = bootstrap_runs({"a": 5.0 + ar1(n, phi, rng)},
                                settings=BootstrapSettings(resamples=400, seed=r, block=block))
        for s, true in truth.items():
            hits[s] += result.low.at["a", s] <= true <= result.high.at["a", s]
    return {s: h / reps for s, h in hits.items()}


def test_intervals_cover_the_true_value_at_about_the_nominal_rate_on_ar1_series():
    coverage = _coverage(0.7, None)
    assert all(0.85 <= c <= 0.99 for c in coverage.values()), coverage


def test_without_blocks_the_intervals_undercover_on_ar1_series():
    coverage = _coverage(0.7, 1)
    assert coverage["median"] < 0.75 and coverage["rmse"] < 0.75, coverage


def test_values_are_the_run_statistics_and_the_maximum_has_no_interval():
    rng = np.random.default_rng(4)
    e = np.abs(ar1(300, 0.5, rng)) + 1.0
    result = bootstrap_runs({"l2": e}, settings=BootstrapSettings(resamples=200))
    stats = summarize(e)
    for s in ("median", "variance", "rmse", "p95", "max"):
        assert result.values.at["l2", s] == stats[s]
    assert np.isnan(result.low.at["l2", "max"]) and np.isnan(result.high.at["l2", "max"])
    assert result.low.at["l2", "median"] <= stats["median"] <= result.high.at["l2", "median"]


def test_paired_differences_resolve_what_overlapping_intervals_do_not():
    rng = np.random.default_rng(5)
    x = 10.0 + 3.0 * ar1(600, 0.8, rng)
    runs = {"l2": x + 0.5, "tukey": x, "welsch": x + 0.02 * rng.standard_normal(600)}
    result = bootstrap_runs(runs, settings=BootstrapSettings(resamples=500, seed=1))
    # the marginal intervals of l2 and tukey overlap ...
    assert result.low.at["l2", "median"] < result.high.at["tukey", "median"]
    # ... but on the same resamples the difference is exactly the shift
    value, low, high = result.difference("l2", "tukey", "median")
    assert value == pytest.approx(0.5) and low == pytest.approx(0.5) and high == pytest.approx(0.5)
    sets = best_sets(result)
    assert result.best("median") in {"tukey", "welsch"}
    assert sets["median"] == {"tukey", "welsch"}
    assert "l2" not in sets["rmse"]


def test_ties_choose_the_first_run_and_restriction_keeps_the_resamples():
    e = np.linspace(1.0, 5.0, 50)
    result = bootstrap_runs({"a": e, "b": e.copy(), "c": e + 10},
                            settings=BootstrapSettings(resamples=100, block=5))
    assert result.best("median") == "a"
    assert best_sets(result)["median"] == {"a", "b"}
    sub = result.restricted(["b", "c"])
    assert sub.best("median") == "b"
    assert np.array_equal(sub.replicates["b"], result.replicates["b"])
    assert best_sets(result, ["c"])["rmse"] == {"c"}


def test_the_same_seed_gives_identical_intervals_and_another_seed_others():
    rng = np.random.default_rng(6)
    runs = {"a": np.abs(ar1(500, 0.6, rng)), "b": np.abs(ar1(500, 0.6, rng))}
    first = bootstrap_runs(runs, settings=BootstrapSettings(resamples=300, seed=3))
    again = bootstrap_runs(runs, settings=BootstrapSettings(resamples=300, seed=3))
    other = bootstrap_runs(runs, settings=BootstrapSettings(resamples=300, seed=4))
    pd.testing.assert_frame_equal(first.low, again.low)
    assert not first.low.equals(other.low)


def _errors(tows, values) -> pd.DataFrame:
    return pd.DataFrame({"week": 2000, "tow": np.asarray(tows, float),
                         "ref_tow": np.asarray(tows, float), "horizontal": values})


def test_paired_epochs_keeps_the_shared_epochs_in_time_order():
    paired = paired_epochs({"a": _errors([3.0, 1.0, 2.0], [30.0, 10.0, 20.0]),
                            "b": _errors([1.0, 2.0, 4.0], [1.0, 2.0, 4.0])})
    assert paired["a"].tolist() == [10.0, 20.0] and paired["b"].tolist() == [1.0, 2.0]
    with pytest.raises(InputError, match="twice"):
        paired_epochs({"a": _errors([1.0, 1.0], [1.0, 2.0])})
    with pytest.raises(InputError, match="share no epoch"):
        paired_epochs({"a": _errors([1.0], [1.0]), "b": _errors([2.0], [1.0])})


def test_settings_are_checked():
    with pytest.raises(InputError, match="resamples"):
        BootstrapSettings(resamples=10)
    with pytest.raises(InputError, match="level"):
        BootstrapSettings(level=1.5)


@pytest.mark.parametrize("n, block", [(687, 9), (688, 50), (40, 40)])
def test_statistics_from_epoch_counts_equal_those_of_the_explicit_resamples(n, block):
    from bcead.evaluate.bootstrap import _statistics, block_starts, epoch_counts

    rng = np.random.default_rng(n)
    e = np.abs(rng.standard_normal(n)) * 10.0
    e[::7] = e[0]  # ties
    starts = block_starts(n, block, 200, np.random.default_rng(1))
    counts = epoch_counts(starts, n, block)
    sample = e[block_indices(n, block, 200, np.random.default_rng(1))]
    assert np.all(counts.sum(axis=1) == n)
    expected = np.column_stack([np.median(sample, 1), np.percentile(sample, 95, axis=1),
                                np.sqrt(np.mean(sample ** 2, 1)), np.var(sample, 1, ddof=1)])
    got = _statistics(e, counts, ["median", "p95", "rmse", "variance"])
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9)
