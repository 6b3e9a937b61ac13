"""BCE-AD's feature selection as it reaches the diagnostics: circular azimuth, the three feature
states, the graph, empty clusters, and the optional redundancy correction."""

from __future__ import annotations

import numpy as np
import pytest

from bcead.core.problem import Problem
from bcead.estimators import make
from bcead.estimators._redundancy import cluster_redundancy, leverages
from bcead.estimators.bce_ad import (
    augmented_features,
    control_columns,
    drop_empty,
    residual_statistics,
    standardize,
)
from bcead.problems import outlier_problem, position_error
from bcead.settings import Settings

SETTINGS = Settings.from_mapping({"model": {"init": "table"}, "bce": {"max_iterations": 3}})


@pytest.fixture(scope="module")
def problem():
    return outlier_problem(n_epochs=40, sats_per_system=8)


@pytest.fixture(scope="module")
def l2(problem):
    prob = Problem(problem.table, SETTINGS)
    return prob, prob.solve(prob.initial_state(), prob.apriori)


@pytest.fixture(scope="module")
def by_satellite(problem, l2) -> np.ndarray:
    """Satellite index of every measurement of the l2 problem."""
    sats = problem.table["sat"].to_numpy()[l2[0].layout.rows]
    return np.unique(sats, return_inverse=True)[1]


def test_azimuth_enters_as_one_circular_feature(l2) -> None:
    prob, sol = l2
    feats = augmented_features(prob, sol.r, SETTINGS.bce_ad.features)
    assert feats.names == ["rho", "phi", "elevation", "azimuth", "snr"]
    assert feats.groups.tolist() == [0, 1, 2, 3, 3, 4] and feats.data.shape[1] == 6
    az = np.radians(prob.model.azimuth)
    np.testing.assert_allclose(feats.data[:, 3:5], np.column_stack([np.sin(az), np.cos(az)]))
    # 359 deg and 1 deg are neighbours, 180 deg is not
    ring = np.array([[np.sin(np.radians(a)), np.cos(np.radians(a))] for a in (359.0, 1.0, 180.0)])
    assert np.linalg.norm(ring[0] - ring[1]) < 0.04 < 1.9 < np.linalg.norm(ring[0] - ring[2])
    z = standardize(feats.data, "zscore", feats.groups)
    assert z[:, 3].std() / z[:, 4].std() == pytest.approx(feats.data[:, 3].std()
                                                          / feats.data[:, 4].std())


@pytest.mark.parametrize("keep", [True, False])
def test_feature_states_and_graph_in_every_iteration(problem, keep: bool) -> None:
    settings = SETTINGS.replace(bce_ad={"keep_residuals": keep})
    est = make("bce-ad", settings).fit(problem.table)
    k = settings.bce_ad.mcfs.n_clusters
    for h in est.history_[1:]:
        states = h["feature_states"]
        assert list(states) == h["features"] and set(states.values()) <= {
            "mcfs", "forced", "unused"}
        used = [f for f, st in states.items() if st != "unused"]
        assert h["selected"] == used and len(h["scores"]) == len(h["features"])
        forced = {f for f, st in states.items() if st == "forced"}
        assert forced <= ({"rho", "phi"} if keep else set())
        if keep:
            assert {"rho", "phi"} <= set(used)
        chosen = [f for f, st in states.items() if st == "mcfs"]
        best = max(h["scores"])
        assert all(h["scores"][h["features"].index(f)] >= 0.1 * best for f in chosen)
        assert h["graph_components"] == 1 and h["graph_knn_components"] >= 1
        lam = np.array(h["graph_eigenvalues"])
        assert len(lam) == k and (lam > 0).all() and (np.diff(lam) >= -1e-12).all()
        assert min(h["counts"]) >= 1 and h["n_clusters"] == len(h["counts"])
        assert all(np.linalg.eigvalsh(np.array(c)).min() > 0 for c in h["covariances"])


def test_clusters_without_members_are_dropped() -> None:
    labels, keep = drop_empty(np.array([0, 3, 3, 5, 0]), 7)
    assert labels.tolist() == [0, 1, 1, 2, 0] and keep.tolist() == [0, 3, 5]
    rng = np.random.default_rng(0)
    resid = rng.normal(size=(5, 2))
    prior = np.repeat(np.eye(2)[None], 5, axis=0)
    _, cov, counts = residual_statistics(resid, labels, 3, prior, SETTINGS.bce_ad)
    assert counts.tolist() == [2.0, 2.0, 1.0]
    assert (np.linalg.eigvalsh(cov).min(axis=1) > 0).all()
    with pytest.raises(ValueError, match="member in every cluster"):
        residual_statistics(resid, np.array([0, 3, 3, 5, 0]), 7, prior, SETTINGS.bce_ad)


def test_hutchinson_leverages_match_the_exact_hat_matrix(l2, by_satellite) -> None:
    prob, sol = l2
    info = sol.weighting.info
    n_vars = prob.layout.n_vars
    # exact: h_ii = diag(W^1/2 A N^-1 A' W^1/2), from the dense posterior covariance of
    # every variable (the a-priori weights are diagonal: diag(A N^-1 A' W) is the same)
    cov = prob.covariance(sol.x, prob.apriori, np.arange(n_vars))
    design = prob.normal.design(sol.H)
    cols = np.concatenate([prob.layout.epoch_cols(), prob.layout.amb_cols()[:, None]], axis=1)
    a_cov_a = np.einsum("nkl,nlm,njm->nkj", design, cov[cols[:, :, None], cols[:, None, :]],
                        design)
    exact = np.einsum("nkj,njk->nk", a_cov_a, info)
    assert ((exact > 0) & (exact < 1)).all()
    estimate = leverages(prob, sol, 400, seed=1)
    by_sat = by_satellite
    for k in range(2):
        exact_mean = np.bincount(by_sat, exact[:, k]) / np.bincount(by_sat)
        est_mean = np.bincount(by_sat, estimate[:, k]) / np.bincount(by_sat)
        np.testing.assert_allclose(est_mean, exact_mean, atol=0.03)
    red = cluster_redundancy(prob, sol, by_sat, by_sat.max() + 1, 400, 1)
    assert red.shape == (by_sat.max() + 1, 2) and ((red > 0) & (red <= 1)).all()


def test_redundancy_correction_widens_the_cluster_models(problem) -> None:
    plain = make("bce-ad", SETTINGS).fit(problem.table)
    corrected = make("bce-ad", SETTINGS.replace(bce_ad={"redundancy": "cluster"})
                     ).fit(problem.table)
    entry = corrected.history_[1]
    red = np.array(entry["redundancy"])
    assert red.shape == (entry["n_clusters"], 2) and ((red > 0.05) & (red < 1)).all()
    assert "redundancy" not in plain.history_[1]
    # the same first partition (same l2 residuals): the corrected variances are larger
    assert entry["counts"] == plain.history_[1]["counts"]
    a, b = np.array(entry["covariances"]), np.array(plain.history_[1]["covariances"])
    assert (np.einsum("kii->ki", a) > np.einsum("kii->ki", b)).all()
    assert np.isfinite(position_error(corrected.trajectory_, problem.truth)).all()


def test_control_columns_are_scored_every_iteration_and_change_nothing(problem) -> None:
    scored = make("bce-ad", SETTINGS).fit(problem.table)
    plain = make("bce-ad", SETTINGS.replace(bce_ad={"controls": False})).fit(problem.table)
    np.testing.assert_array_equal(scored.trajectory_[["x", "y", "z"]].to_numpy(),
                                  plain.trajectory_[["x", "y", "z"]].to_numpy())
    for a, b in zip(scored.history_[1:], plain.history_[1:], strict=True):
        assert set(a["control_scores"]) == {"noise", "satellite"} and "control_scores" not in b
        assert a["scores"] == b["scores"] and a["selected"] == b["selected"]
        assert len(a["scores_with_controls"]) == len(a["features"])


def test_control_columns_are_seeded_per_measurement_and_per_satellite() -> None:
    sats = np.array(["G01", "G07", "G01", "R03", "G07", "G01"])
    a, b = control_columns(sats, 3), control_columns(sats, 3)
    np.testing.assert_array_equal(a, b)
    assert len(np.unique(a[:, 0])) == 6  # noise: one value per measurement
    assert a[0, 1] == a[2, 1] == a[5, 1] and a[1, 1] == a[4, 1] != a[0, 1]
    assert not np.array_equal(control_columns(sats, 4), a)


def test_residual_graph_scores_the_metadata_and_forces_the_residuals(problem) -> None:
    settings = SETTINGS.replace(bce_ad={"keep_residuals": False, "mcfs": {"graph": "residuals"}})
    est = make("bce-ad", settings).fit(problem.table)
    for h in est.history_[1:]:
        assert h["scores"][:2] == [None, None] or all(np.isnan(h["scores"][:2]))
        assert h["feature_states"]["rho"] == h["feature_states"]["phi"] == "forced"
        assert all(np.isfinite(h["scores"][2:]))


def test_choice_rules_for_k_and_the_selection(problem) -> None:
    settings = SETTINGS.replace(bce_ad={"mcfs": {"n_clusters_rule": "eigengap",
                                                 "selection": "controls"}})
    est = make("bce-ad", settings).fit(problem.table)
    k = settings.bce_ad.mcfs.n_clusters
    for h in est.history_[1:]:
        assert 1 <= len(h["graph_eigenvalues"]) <= k
        bar = max(h["control_scores"].values())
        chosen = [f for f, st in h["feature_states"].items() if st == "mcfs"]
        assert all(h["scores_with_controls"][h["features"].index(f)] > bar for f in chosen)


@pytest.mark.parametrize("vdp", [{"warm_start": True}, {"max_samples": 200}])
def test_warm_start_and_subsample_of_the_clustering(problem, vdp) -> None:
    est = make("bce-ad", SETTINGS.replace(bce_ad={"vdp": vdp})).fit(problem.table)
    assert len(est.history_) >= 2
    assert est._labels_final.shape == (est.problem_.layout.n_meas,)
    assert np.isfinite(position_error(est.trajectory_, problem.truth)).all()


def test_the_clustering_subsample_is_recorded(problem) -> None:
    full = make("bce-ad", SETTINGS).fit(problem.table)
    n = full.problem_.layout.n_meas
    assert n > 300 and all(h["clustered_rows"] == n for h in full.history_[1:])
    small = make("bce-ad", SETTINGS.replace(bce_ad={"vdp": {"max_samples": n // 3}})).fit(
        problem.table)
    rows = [h["clustered_rows"] for h in small.history_[1:]]
    step = -(-n // (n // 3))  # every step-th row of each satellite
    satellites = len(set(small._satellites))
    assert rows and all(abs(r - n / step) <= satellites for r in rows)
