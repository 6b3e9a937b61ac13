"""The estimator contract: every estimator returns the same outputs; same inputs -> same outputs."""

from __future__ import annotations

import numpy as np
import pytest

from bcead.core.base import STAGES
from bcead.core.problem import Problem
from bcead.errors import InputError
from bcead.estimators import ESTIMATORS, make
from bcead.problems import outlier_problem
from bcead.settings import Settings

SETTINGS = Settings.from_mapping({"model": {"init": "table"}, "bce": {"max_iterations": 4}})
MEASUREMENT_COLUMNS = [
    "epoch", "week", "tow", "sat", "code_residual_first", "phase_residual_first",
    "code_residual_final", "phase_residual_final", "elevation", "azimuth", "snr",
    "label_first", "label_final", "code_sigma_apriori", "phase_sigma_apriori",
    "code_sigma_final", "phase_sigma_final", "code_offset_final", "phase_offset_final",
    "weight", "downweighted"]


@pytest.fixture(scope="module")
def problem():
    return outlier_problem(n_epochs=30, sats_per_system=7)


@pytest.fixture(scope="module")
def fitted(problem):
    return {name: make(name, SETTINGS).fit(problem.table) for name in ESTIMATORS}


def test_make_and_names() -> None:
    assert list(ESTIMATORS)[:5] == ["l2", "dcs", "mm", "bce", "bce-ad"]
    assert make("bce_ad").name == "bce-ad" and make("BCE").name == "bce"
    assert make("RAIM_FDE").name == "raim-fde" and make("geman_mcclure").name == "geman-mcclure"
    est = make("dcs", SETTINGS)
    assert est.settings is SETTINGS and not hasattr(est, "trajectory_")
    with pytest.raises(InputError, match="unknown estimator 'hubber'"):
        make("hubber")
    for name, cls in ESTIMATORS.items():
        assert cls.name == name and cls.family in ("paper", "extended")
        assert cls.description and cls.source, name


@pytest.mark.parametrize("name", sorted(ESTIMATORS))
def test_outputs(fitted, problem, name) -> None:
    est = fitted[name]
    traj = est.trajectory_
    assert list(traj.columns) == ["week", "tow", "x", "y", "z", "clock"]
    assert len(traj) == problem.truth.shape[0] and traj["tow"].is_monotonic_increasing
    assert np.isfinite(traj[["x", "y", "z", "clock"]].to_numpy()).all()
    hist = est.history_
    assert hist[0]["iteration"] == 0 and hist[0]["n_clusters"] is None
    for i, entry in enumerate(hist):
        assert entry["iteration"] == i
        assert {"cost", "nll", "linearizations", "n_clusters", "weights", "means",
                "covariances", "counts", "selected", "n_downweighted"} <= set(entry)
        assert set(STAGES) <= set(entry["time_s"])
    meas = est.measurements_
    assert list(meas.columns) == MEASUREMENT_COLUMNS
    assert len(meas) == est.problem_.layout.n_meas
    assert meas["weight"].gt(0).all() and meas["downweighted"].dtype == bool
    np.testing.assert_allclose(meas["code_residual_first"], est.l2_solution_.r[:, 0])
    if name in ("bce", "bce-ad"):
        assert len(hist) > 1 and hist[1]["n_clusters"] >= 1
        assert sum(hist[1]["counts"]) == pytest.approx(len(meas))
        assert (meas["label_final"] >= 0).all()
        assert hist[1]["time_s"]["clustering"] > 0
    if name == "bce-ad":
        assert hist[1]["selected"] and hist[1]["time_s"]["features"] > 0
        assert set(hist[1]["selected"]) <= {"rho", "phi", "elevation", "azimuth", "snr"}
    if name in ("l2", "wls"):
        assert len(hist) == 1 and not meas["downweighted"].any()
    if name in ("wls", "raim-fde"):   # per epoch: code only, every measurement, no dynamics
        assert est.problem_.layout.dim == 1 and meas["phase_sigma_final"].isna().all()
    if est.family == "extended" and name != "wls":
        assert len(hist) > 1 and (meas["label_final"] >= 0).all()
        assert hist[1]["n_clusters"] >= 1 and sum(hist[1]["counts"]) == len(meas)


@pytest.mark.parametrize("name", sorted(ESTIMATORS))
def test_deterministic(fitted, problem, name) -> None:
    again = make(name, SETTINGS).fit(problem.table)
    first = fitted[name]
    assert again.trajectory_.equals(first.trajectory_)
    assert again.measurements_.equals(first.measurements_)
    clocks = ("time_s", "profile_s")   # wall and CPU times
    strip = [{k: v for k, v in h.items() if k not in clocks} for h in first.history_]
    assert [{k: v for k, v in h.items() if k not in clocks} for h in again.history_] == strip


def _history(*costs: float, nll: tuple[float, ...] | None = None) -> list[dict]:
    return [{"cost": c, "nll": c if nll is None else n}
            for c, n in zip(costs, nll or costs, strict=True)]


def _stopper(name: str, settings: Settings, problem):
    est = make(name, settings)
    est.settings_, est.problem_ = settings, Problem(problem.table, settings)
    return est


def test_stopping_rules_of_bce_and_bce_ad(problem) -> None:
    """authors preset: BCE compares its 'error' with the stale l2 cost (its code), BCE-AD its
    NLL with the previous iteration (its paper); without the preset BCE-AD follows bce.stopping
    and always its own cost, bce_ad.cost."""
    authors = Settings.from_mapping({"preset": "authors"})
    bce, ad = _stopper("bce", authors, problem), _stopper("bce-ad", authors, problem)
    stalled = _history(100.0, 50.0, 50.0)  # below l2, no longer decreasing
    assert not bce._stop(stalled) and ad._stop(stalled)
    assert not bce._stop(_history(100.0, 50.0, 40.0)) and not ad._stop(_history(100.0, 50.0, 40.0))
    assert bce._stop(_history(100.0, 120.0)) and ad._stop(_history(100.0, 120.0))
    # the error rises with the new noise model while the NLL falls: BCE-AD goes on
    rising_error = _history(100.0, 150.0, nll=(100.0, -50.0))
    assert bce._stop(rising_error) and not ad._stop(rising_error)
    never = Settings.from_mapping({"bce": {"stopping": "never"}})
    assert not _stopper("bce-ad", never, problem)._stop(stalled)
    own = Settings.from_mapping({"bce": {"stopping": "never", "cost": "error"},
                                 "bce_ad": {"stopping": "consecutive"}})
    assert _stopper("bce-ad", own, problem)._stop(stalled)
    error = Settings.from_mapping({"bce_ad": {"stopping": "consecutive", "cost": "error"}})
    assert _stopper("bce-ad", error, problem)._stop(rising_error)


def test_bce_ad_stops_on_the_consecutive_nll_decrease_under_the_authors_preset(problem) -> None:
    s = Settings.from_mapping({"preset": "authors", "bce": {"max_iterations": 6}})
    est = make("bce-ad", s).fit(problem.table)
    nll = [h["nll"] for h in est.history_]
    tol = s.bce.nll_tol * est.problem_.layout.n_meas

    def decreased(i: int) -> bool:
        return nll[i - 1] - nll[i] > tol

    assert all(decreased(i) for i in range(1, len(nll) - 1))
    assert len(nll) - 1 == 6 or not decreased(len(nll) - 1)
