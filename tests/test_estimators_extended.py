"""The extended estimators on synthetic problems with known truth and faults; the registry.

- injected outliers: every extended batch estimator beats l2 (paper and standard model);
- raim-fde beats wls, and what it excludes is mostly faulty;
- EM recovers a known two-component mixture; stmm / stsm recover the skewed (NLOS-like)
  component of one-sided code faults;
- (tests/test_estimators_registration.py: an estimator added to the registry reaches the CLI,
  the groups, the settings, the table order and the estimator table without any other edit.)
"""

from __future__ import annotations

import numpy as np
import pytest

import bcead.estimators as registry
from bcead.core.base import RobustEstimator
from bcead.learn.em import select_em
from bcead.problems import (
    Faults,
    make_problem,
    outlier_problem,
    position_error,
    urban_problem,
)
from bcead.settings import Settings

BATCH = ["huber", "cauchy", "geman-mcclure", "tukey", "welsch", "gnc-gm", "gnc-tls", "stmm",
         "stsm"]


def _error(name: str, prob, settings: Settings) -> tuple[float, RobustEstimator]:
    est = registry.make(name, settings).fit(prob.table)
    return float(np.mean(position_error(est.trajectory_, prob.truth))), est


def test_the_extended_family_is_registered_after_the_paper_family() -> None:
    assert list(registry.GROUPS["extended"]) == [*BATCH, "wls", "raim-fde"]
    assert registry.expand_estimators(["paper", "extended"]) == list(registry.ESTIMATORS)


@pytest.mark.parametrize("mode", ["standard", "paper"])
def test_every_extended_batch_estimator_beats_l2_on_outliers(mode: str) -> None:
    prob = outlier_problem()
    settings = Settings.from_mapping({"model": {"mode": mode}})
    l2, _ = _error("l2", prob, settings)
    for name in BATCH:
        err, est = _error(name, prob, settings)
        assert err < 0.8 * l2, (name, err, l2)
        faulty = prob.faulty[est.problem_.layout.rows]
        assert est.measurements_["downweighted"].to_numpy()[faulty].mean() > 0.8, name


@pytest.mark.parametrize("make_prob", [outlier_problem, urban_problem])
def test_raim_fde_beats_wls_and_excludes_faulty_measurements(make_prob) -> None:
    prob = make_prob()
    wls = registry.make("wls", Settings()).fit(prob.table)
    raim = registry.make("raim-fde", Settings()).fit(prob.table)
    wls_err = position_error(wls.trajectory_, prob.truth)
    raim_err = position_error(raim.trajectory_, prob.truth)
    assert raim_err.mean() < wls_err.mean(), (raim_err.mean(), wls_err.mean())
    assert np.median(raim_err) < 0.8 * np.median(wls_err)
    assert not wls.measurements_["downweighted"].any()
    excluded = raim.measurements_["downweighted"].to_numpy()
    faulty = prob.faulty[raim.problem_.layout.rows]
    assert excluded.any() and faulty[excluded].mean() > 0.6          # precision
    per_epoch = raim.measurements_.assign(x=excluded).groupby("epoch")["x"].sum()
    assert per_epoch.max() <= raim.settings_.raim_fde.max_exclusions
    assert raim.history_[1]["epochs_failed_after"] < raim.history_[1]["epochs_failed_before"]


def test_raim_fde_without_exclusions_is_wls() -> None:
    prob = outlier_problem(n_epochs=20)
    none = Settings.from_mapping({"raim_fde": {"max_exclusions": 0}})
    a = registry.make("raim-fde", none).fit(prob.table)
    b = registry.make("wls", none).fit(prob.table)
    assert a.trajectory_.equals(b.trajectory_) and not a.measurements_["downweighted"].any()


@pytest.mark.parametrize("dim", [1, 2])
def test_em_recovers_a_known_two_component_mixture(dim: int) -> None:
    rng = np.random.default_rng(3)
    n = 20_000
    outlier = rng.random(n) < 0.25
    mean, sd = np.array([-12.0, 3.0])[:dim], np.array([4.0, 2.0])[:dim]
    X = np.where(outlier[:, None], rng.normal(mean, sd, (n, dim)), rng.normal(0, 1, (n, dim)))
    fit = select_em(X, max_components=4)
    assert fit.n_components == 2
    k = int(np.argmin(fit.weights))
    assert fit.weights[k] == pytest.approx(0.25, abs=0.01)
    np.testing.assert_allclose(fit.means[k], mean, atol=0.15)
    np.testing.assert_allclose(np.sqrt(np.diag(fit.covariances[k])), sd, rtol=0.05)
    np.testing.assert_allclose(np.sqrt(np.diag(fit.covariances[1 - k])), 1.0, rtol=0.05)


@pytest.mark.parametrize("name", ["stmm", "stsm"])
def test_self_tuning_mixtures_model_one_sided_nlos_errors(name: str) -> None:
    """Code faults of +15..25 m on 20 % of the satellite-epochs: the mixture keeps two
    components, the second with a negative mean in h(x) - z (the measured range is too long)
    and about the faulty share as weight; the fit beats l2."""
    faults = Faults(fraction=0.2, code_bias_m=(15.0, 25.0), code_sigma_m=2.0, positive=True,
                    phase_sigma_m=0.0, dwell_s=15.0)
    prob = make_problem(faults=faults, seed=5, phase=False, sats_per_system=9, n_epochs=200)
    l2, _ = _error("l2", prob, Settings())
    err, est = _error(name, prob, Settings())
    final = est.history_[-1]
    assert err < 0.7 * l2 and final["n_clusters"] == 2
    assert final["means"][0] == [0.0]                  # the line-of-sight component is centred
    assert final["means"][1][0] < -3.0                 # whitened: 15-25 m over sigmas of 2.5-6 m
    assert 0.1 < final["weights"][1] < 0.3
    labels = est.measurements_["label_final"].to_numpy()
    assert (labels[~prob.faulty[est.problem_.layout.rows]] == 0).mean() > 0.95


def test_librsf_line_of_sight_is_the_least_delayed_component_of_enough_weight() -> None:
    """libRSF's removeOffsetLegacy: among the components weighing at least min(largest, 0.2),
    the largest mean h(x) - z (libRSF's lowest stored mean, minus the error's), not the largest
    weight; a component under the weight bound never is."""
    from bcead.estimators.self_tuning import centred, librsf_line_of_sight, librsf_start
    from bcead.learn.em import EMFit

    def fit(weights, means) -> EMFit:
        k = len(weights)
        return EMFit(np.array(weights), np.array(means, float)[:, None], np.ones((k, 1, 1)),
                     0.0, 1, 0.0)

    assert librsf_line_of_sight(fit([0.6, 0.3, 0.1], [-30.0, 2.0, 5.0])) == 1
    assert librsf_line_of_sight(fit([0.15, 0.85], [4.0, -1.0])) == 1
    assert librsf_line_of_sight(fit([0.1, 0.1, 0.8], [9.0, 8.0, 0.0])) == 2
    los = centred(fit([0.6, 0.3, 0.1], [-30.0, 2.0, 5.0]), 1)
    np.testing.assert_allclose(los.means[:, 0], [0.0, -32.0, 3.0])   # LOS first, then by weight
    weights, means, covs = librsf_start(1, 3)
    np.testing.assert_allclose(np.sqrt(covs[:, 0, 0]), [10.0, 100.0, 1000.0])
    assert np.allclose(weights, 1 / 3) and not means.any()


def test_the_librsf_variant_models_one_sided_nlos_errors_in_metres() -> None:
    """``self_tuning.variant: librsf`` (K = 2 re-initialised each tuning, metres, the
    max-mixture at every linearisation): the second component sits at the faults' delay in
    metres, the clean measurements are line of sight, the fit beats l2 and the tunings settle.
    (The sum-mixture's EM re-weighting of the same model drifts by ~1 cm per linearisation
    for hundreds of them here: stsm under this variant is not converged in 300.)"""
    name = "stmm"
    faults = Faults(fraction=0.2, code_bias_m=(15.0, 25.0), code_sigma_m=2.0, positive=True,
                    phase_sigma_m=0.0, dwell_s=15.0)
    prob = make_problem(faults=faults, seed=5, phase=False, sats_per_system=9, n_epochs=200)
    settings = Settings.from_mapping({"self_tuning": {"variant": "librsf"}})
    l2, _ = _error("l2", prob, Settings())
    err, est = _error(name, prob, settings)
    final = est.history_[-1]
    assert err < 0.7 * l2 and final["n_clusters"] == 2 and est.converged_
    assert final["means"][0] == [0.0] and -25.0 < final["means"][1][0] < -12.0
    labels = est.measurements_["label_final"].to_numpy()
    assert (labels[~prob.faulty[est.problem_.layout.rows]] == 0).mean() > 0.95
