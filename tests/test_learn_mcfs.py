"""MCFS: informative features are found, results are deterministic, degenerate graphs work."""

from __future__ import annotations

import numpy as np
import pytest

from bcead.learn._graph import neighbour_graph
from bcead.learn.mcfs import FeatureSelection, _standardise, mcfs
from bcead.learn.settings import MCFSSettings


def _params(**kw) -> MCFSSettings:
    """MCFS parameters with K = 3 clusters unless given (the other defaults: MCFSSettings')."""
    return MCFSSettings(**{"n_clusters": 3, **kw})


def _two_informative(n: int, seed: int) -> np.ndarray:
    """Four blobs in features 0-1; features 2-4 are noise of assorted scales."""
    rng = np.random.default_rng(seed)
    centres = rng.choice([-4.0, 4.0], size=(n, 2))
    noise = rng.normal(size=(n, 3)) * [1.0, 30.0, 0.01]
    return np.hstack([centres + rng.normal(size=(n, 2)), noise])


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize(
    ("kernel", "local"), [("heat", False), ("heat", True), ("binary", False), ("cosine", False)]
)
def test_picks_the_two_informative_features(seed, kernel, local):
    x = _two_informative(1500, seed)
    for selection in ("threshold", "top"):
        sel = mcfs(x, _params(n_features=2, kernel=kernel, selection=selection),
                   local_scaling=local)
        assert sel.selected.tolist() == [0, 1], (selection, sel.scores)
    # the union of supports also keeps the d-th LARS entrant of an eigenvector that one feature
    # explains alone, which is why it is not the default
    sel = mcfs(x, _params(n_features=2, kernel=kernel, selection="support"), local_scaling=local)
    assert {0, 1} <= set(sel.selected.tolist())
    # with d = 3 the third LARS entrant is noise with a near-zero coefficient
    sel = mcfs(x, _params(n_features=3, kernel=kernel), local_scaling=local)
    assert sel.selected.tolist() == [0, 1]
    assert sel.scores[2:].max() < 0.1 * sel.scores[:2].min()


def test_result_shapes_and_rules():
    x = _two_informative(800, 3)
    sel = mcfs(x, _params(n_clusters=4, n_features=3, selection="top"))
    assert isinstance(sel, FeatureSelection)
    assert sel.coefficients.shape == (4, 5) and sel.scores.shape == (5,)
    assert len(sel.selected) == 3  # top-d always keeps d
    assert np.all(np.diff(sel.eigenvalues) >= -1e-12) and sel.eigenvalues[0] >= -1e-9
    assert (np.count_nonzero(sel.coefficients, axis=1) <= 3).all()
    np.testing.assert_allclose(sel.scores, np.abs(sel.coefficients).max(axis=0))
    assert sel.mask.sum() == 3 and sel.n_samples_used == 800
    assert sel.bandwidth > 0  # global t by default
    assert np.isnan(mcfs(x, _params(n_clusters=4, n_features=3), local_scaling=True).bandwidth)


def test_deterministic():
    x = _two_informative(3000, 4)
    a = mcfs(x, _params(max_samples=1500), random_state=7)
    b = mcfs(x, _params(max_samples=1500), random_state=7)
    np.testing.assert_array_equal(a.coefficients, b.coefficients)
    np.testing.assert_array_equal(a.selected, b.selected)
    assert a.n_samples_used == 1500


def _two_far_blobs() -> np.ndarray:
    rng = np.random.default_rng(5)
    return np.vstack(
        [rng.normal(size=(300, 3)), rng.normal(size=(200, 3)) + np.array([1000.0, 0.0, 0.0])]
    )


def test_disconnected_graph_is_connected_by_mst_edges():
    sel = mcfs(_two_far_blobs(), _params(n_clusters=2, n_features=1))
    assert (sel.n_knn_components, sel.n_bridges, sel.n_graph_components) == (2, 1, 1)
    # the cheapest cut is the single bridge: a tiny but resolved eigenvalue, not an exact 0
    assert 0.0 < sel.eigenvalues[0] < 1e-6 < sel.eigenvalues[1]
    # its eigenvector is (nearly) the indicator of one blob: feature 0 alone explains it
    np.testing.assert_allclose(np.abs(sel.coefficients[0]), [1.0, 0.0, 0.0], atol=1e-3)
    assert mcfs(_two_far_blobs(), _params(n_clusters=1, n_features=1)).selected.tolist() == [0]


def test_unconnected_graph_warns_and_uses_component_indicators(caplog):
    with caplog.at_level("WARNING", logger="bcead.learn.mcfs"):
        sel = mcfs(_two_far_blobs(), _params(n_clusters=2, n_features=1, connect="none"))
    assert "2 connected components" in caplog.text
    assert sel.n_graph_components == 2 and sel.n_bridges == 0
    assert sel.eigenvalues[0] == 0.0 and sel.eigenvalues[1] > 0.0
    np.testing.assert_allclose(np.abs(sel.coefficients[0]), [1.0, 0.0, 0.0], atol=1e-3)


def test_constant_feature_and_duplicates():
    rng = np.random.default_rng(6)
    x = _two_informative(600, 6)
    x[:, 3] = 5.0  # constant
    x[:100] = x[0]  # a hundred identical samples
    sel = mcfs(x, _params(n_features=3))
    assert np.isfinite(sel.scores).all() and sel.scores[3] == 0.0
    assert 3 not in sel.selected
    assert set(sel.selected.tolist()) >= {0, 1}
    tiny = mcfs(rng.normal(size=(4, 3)), _params(n_clusters=5, n_features=2))
    assert np.isfinite(tiny.scores).all()


def test_self_is_removed_even_among_duplicates():
    z = np.vstack([np.zeros((4, 2)), np.ones((3, 2))])
    w = neighbour_graph(z, 2, "binary", None, "none").w
    assert w.diagonal().sum() == 0
    assert (np.asarray(w.sum(axis=1)).ravel() >= 2).all()


def test_scales_to_1e5_by_subsampling():
    rng = np.random.default_rng(8)
    x = np.hstack([_two_informative(100_000, 8)[:, :2], rng.normal(size=(100_000, 3))])
    sel = mcfs(x, _params(n_features=2))
    assert sel.n_samples_used == 20_000
    assert sel.selected.tolist() == [0, 1]


def test_bad_parameters():
    x = _two_informative(50, 9)
    with pytest.raises(ValueError, match=r"MCFSSettings\.kernel' must be one of"):
        mcfs(x, _params(kernel="gauss"))
    with pytest.raises(ValueError, match=r"MCFSSettings\.selection' must be one of"):
        mcfs(x, _params(selection="best"))
    with pytest.raises(ValueError, match=r"MCFSSettings\.n_features' must lie in"):
        mcfs(x, _params(n_features=0))
    with pytest.raises(ValueError, match=r"MCFSSettings\.bandwidth' must be float"):
        mcfs(x, _params(bandwidth="wide"))
    with pytest.raises(ValueError, match=r"MCFSSettings\.threshold' must lie in"):
        mcfs(x, _params(threshold=2.0))
    with pytest.raises(ValueError, match="at least 2"):
        mcfs(x[:1])
    with pytest.raises(ValueError, match=r"MCFSSettings\.connect' must be one of"):
        mcfs(x, _params(connect="knn"))


def _satellite_tracks(n_sat: int = 8, n_epochs: int = 1500, seed: int = 0) -> np.ndarray:
    """[rho, phi, elevation, sin az, cos az, C/N0] of a parked receiver: every satellite's
    metadata lie on its own short track; 20-80-epoch fault episodes (+15 m code) on every
    satellite carry the fault structure in the code residual only."""
    rng = np.random.default_rng(seed)
    t = np.arange(n_epochs, dtype=float)
    rows = []
    for s in range(n_sat):
        el = 15.0 + 70.0 * (s + 0.5) / n_sat + 0.002 * t
        az = np.radians((360.0 * s / n_sat + 10.0 + 0.002 * t) % 360.0)
        fault = np.zeros(n_epochs, bool)
        start = 0
        while start < n_epochs:
            length = int(rng.integers(20, 80))
            fault[start : start + length] = rng.random() < 0.2
            start += length
        rows.append(np.column_stack([
            rng.normal(0.0, 1.0, n_epochs) + 15.0 * fault, rng.normal(0.0, 0.01, n_epochs),
            el, np.sin(az), np.cos(az),
            30.0 + 15.0 * np.sin(np.radians(el)) + rng.normal(0.0, 1.0, n_epochs)]))
    return np.vstack(rows)


def test_residual_fault_structure_across_separate_satellite_tracks():
    x = _satellite_tracks()
    groups = [0, 1, 2, 3, 3, 4]  # the azimuth's (sin, cos) pair is one feature
    sel = mcfs(x, _params(n_features=3), groups=groups)
    assert sel.n_knn_components > 1  # the plain 5-NN graph falls apart into track groups
    assert sel.n_graph_components == 1 and sel.n_bridges >= sel.n_knn_components - 1
    assert (sel.eigenvalues > 0).all()  # real eigenvectors, no component indicators
    assert 0 in sel.selected.tolist() and 1 not in sel.selected.tolist()
    assert sel.scores[0] == sel.scores.max()
    # without the connecting edges the components' indicators stand in for the eigenvectors
    assert mcfs(x, _params(n_features=3, connect="none"), groups=groups
                ).n_graph_components > 1


def test_column_groups_share_one_scale_and_one_score():
    rng = np.random.default_rng(11)
    az = np.radians(np.r_[rng.normal(5.0, 3.0, 400), rng.normal(355.0, 3.0, 400)])
    x = np.column_stack([np.sin(az), np.cos(az), rng.normal(size=800)])
    sel = mcfs(x, _params(n_clusters=2, n_features=2), groups=[0, 0, 1])
    assert sel.scores.shape == (2,) and sel.coefficients.shape == (2, 3)
    np.testing.assert_allclose(sel.scores[0], np.abs(sel.coefficients[:, :2]).max())
    z = _standardise(x, np.array([0, 0, 1]))
    assert z[:, 0].std() == pytest.approx(z[:, 1].std() * x[:, 0].std() / x[:, 1].std())
    np.testing.assert_allclose((z[:, :2] ** 2).sum(axis=0).sum() / 800, 2.0)
    for bad in ([0, 0], [0, 2, 2], [0.0, 0.0, 1.0]):
        with pytest.raises(ValueError, match="'groups'"):
            mcfs(x, groups=bad)


@pytest.mark.parametrize("connect", ["mst", "none"])
def test_sparse_shift_invert_equals_the_dense_eigenproblem(monkeypatch, connect):
    """The CHOLMOD shift-invert path (graphs above the dense size) finds the eigenpairs of
    L y = lambda D y that the dense solver finds on the same graph."""
    from bcead.learn import _graph

    rng = np.random.default_rng(5)
    z = np.vstack([rng.normal(0.0, 1.0, (250, 3)), rng.normal(6.0, 1.0, (250, 3))])
    graph = _graph.neighbour_graph(z, 5, "heat", "mean", connect)
    sparse_y, sparse_lam, comps = _graph.spectral_embedding(
        graph.w, 4, np.random.default_rng(0), 1e-12)
    monkeypatch.setattr(_graph, "_DENSE_MAX", 10_000)
    dense_y, dense_lam, dense_comps = _graph.spectral_embedding(
        graph.w, 4, np.random.default_rng(0), 1e-12)
    assert comps == dense_comps
    np.testing.assert_allclose(sparse_lam, dense_lam, rtol=1e-7, atol=1e-10)
    for a, b in zip(sparse_y.T, dense_y.T, strict=True):  # eigenvectors up to sign
        cos = abs(a @ b) / (np.linalg.norm(a) * np.linalg.norm(b))
        assert cos == pytest.approx(1.0, abs=1e-6)
