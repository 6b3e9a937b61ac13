"""Acceptance on synthetic problems with known truth and controlled faults.

- injected outliers: dcs, mm, bce and bce-ad each reduce the error of l2 (paper and standard);
- faults that C/N0 separates and the residuals do not: bce-ad selects the signal strength and
  beats bce;
- faults that the residuals already separate: bce and bce-ad agree (same measurements
  down-weighted, similar errors);
- pseudorange-only GPS + GLONASS urban-like data at 5 Hz (standard mode, no nominal point): all
  five run, and bce-ad is the most accurate with the default settings.
"""

from __future__ import annotations

import numpy as np
import pytest

from bcead.estimators import ESTIMATORS, make
from bcead.problems import (
    outlier_problem,
    position_error,
    residual_separable_problem,
    snr_separable_problem,
    urban_problem,
)
from bcead.settings import Settings


def _errors(prob, names, settings: Settings) -> dict:
    out = {}
    for name in names:
        est = make(name, settings).fit(prob.table)
        out[name] = (float(np.mean(position_error(est.trajectory_, prob.truth))), est)
    return out


@pytest.mark.parametrize("mode", ["standard", "paper"])
def test_every_robust_estimator_reduces_the_l2_error(mode: str) -> None:
    prob = outlier_problem()
    runs = _errors(prob, ESTIMATORS, Settings.from_mapping({"model": {"mode": mode}}))
    l2 = runs["l2"][0]
    for name in ("dcs", "mm", "bce", "bce-ad"):
        assert runs[name][0] < 0.8 * l2, (name, runs[name][0], l2)


def test_authors_preset_clustering_still_reduces_the_l2_error() -> None:
    """Every quirk of the authors' code on (mean sign, stopping rule, libcluster search): bce and
    bce-ad still beat l2 on outliers; their max-mixture, whose null hypothesis never wins
    ([BCE] examples/test_gnss_maxmix.cpp), does not."""
    prob = outlier_problem()
    settings = Settings.from_mapping({"model": {"mode": "paper"}, "preset": "authors"})
    runs = _errors(prob, ["l2", "mm", "bce", "bce-ad"], settings)
    l2 = runs["l2"][0]
    assert runs["bce"][0] < 0.5 * l2 and runs["bce-ad"][0] < 0.5 * l2, runs
    assert runs["mm"][0] > 0.9 * l2, runs


def test_bce_ad_uses_signal_strength_where_residuals_do_not_separate() -> None:
    prob = snr_separable_problem()
    runs = _errors(prob, ["l2", "bce", "bce-ad"], Settings())
    err_bce, err_ad, ad = runs["bce"][0], runs["bce-ad"][0], runs["bce-ad"][1]
    assert any("snr" in (h["selected"] or []) for h in ad.history_[1:])
    assert err_ad < 0.75 * err_bce, (err_ad, err_bce)
    faulty = prob.faulty[ad.problem_.layout.rows]
    flagged = ad.measurements_["downweighted"].to_numpy()
    assert flagged[faulty].mean() > 0.8 and flagged[~faulty].mean() < 0.1


def test_bce_and_bce_ad_agree_where_residuals_separate() -> None:
    prob = residual_separable_problem()
    runs = _errors(prob, ["l2", "bce", "bce-ad"], Settings())
    (err_bce, bce), (err_ad, ad) = runs["bce"], runs["bce-ad"]
    assert max(err_bce, err_ad) < 0.1 * runs["l2"][0]
    assert max(err_bce, err_ad) < 1.5 * min(err_bce, err_ad), (err_bce, err_ad)
    a = bce.measurements_["downweighted"].to_numpy()
    b = ad.measurements_["downweighted"].to_numpy()
    assert (a & b).sum() / (a | b).sum() > 0.9
    faulty = prob.faulty[bce.problem_.layout.rows]
    assert a[faulty].all()


def test_urban_pseudorange_only_multi_constellation() -> None:
    prob = urban_problem()
    assert set(prob.table["system"]) == {"G", "R"} and prob.table["phase"].isna().all()
    assert "nominal" not in prob.table.attrs
    runs = _errors(prob, ESTIMATORS, Settings())
    errors = {name: e for name, (e, _) in runs.items()}
    assert min(errors, key=errors.get) == "bce-ad", errors
    est = runs["bce-ad"][1]
    assert est.problem_.layout.state_names[-1] == "isb_R"
    assert "phi" not in est.history_[1]["features"]
