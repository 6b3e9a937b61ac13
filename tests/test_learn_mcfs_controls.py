"""MCFS's control columns, its residual-only graph and the eigengap rule for K."""

from __future__ import annotations

import numpy as np
import pytest

from bcead.learn.mcfs import eigengap_count, mcfs
from bcead.learn.settings import MCFSSettings


def _tracks(n_sat: int = 8, n_epochs: int = 600, seed: int = 0):
    """[rho, elevation, C/N0] of a parked receiver, the satellite of every row, and two controls
    (noise, a random constant per satellite). Faults (+12 m code) fall on low elevations only,
    and C/N0 is a per-satellite level unrelated to them (a metadata column that labels the
    tracks and nothing else)."""
    rng = np.random.default_rng(seed)
    rows, sats = [], []
    for s in range(n_sat):
        el = 10.0 + 75.0 * (s + 0.5) / n_sat + 0.01 * np.arange(n_epochs)
        fault = rng.random(n_epochs) < (0.5 if el[0] < 35.0 else 0.0)
        rows.append(np.column_stack([rng.normal(0.0, 1.0, n_epochs) + 12.0 * fault, el,
                                     rng.uniform(30.0, 50.0) + rng.normal(0.0, 0.3, n_epochs)]))
        sats.append(np.full(n_epochs, s))
    x, sat = np.vstack(rows), np.concatenate(sats)
    crng = np.random.default_rng(99)
    controls = np.column_stack([crng.normal(size=len(x)), crng.normal(size=n_sat)[sat]])
    return x, sat, controls


def test_controls_are_scored_and_leave_the_selection_alone():
    x, _, controls = _tracks()
    params = MCFSSettings(n_clusters=6, n_features=2)
    plain = mcfs(x, params)
    scored = mcfs(x, params, controls=controls)
    np.testing.assert_array_equal(plain.selected, scored.selected)
    np.testing.assert_array_equal(plain.scores, scored.scores)
    assert plain.control_scores.size == 0 and scored.control_scores.shape == (2,)
    assert scored.scores_with_controls.shape == (3,)
    assert scored.as_dict()["control_scores"] == scored.control_scores.tolist()


def test_the_residual_graph_scores_metadata_by_the_residual_structure():
    x, _, controls = _tracks()
    params = MCFSSettings(n_clusters=6, n_features=2)
    tracks = mcfs(x, params, controls=controls)
    residual = mcfs(x, params, controls=controls, graph_columns=[0])
    # on the graph of every feature the eigenvectors cut the satellite tracks, and C/N0, which
    # labels the tracks and says nothing about the faults, is chosen
    assert 2 in tracks.selected.tolist()
    # on the residuals' graph the residual is not scored (it is the structure), elevation
    # explains it (the faults are at low elevation), C/N0 does no better than the controls
    assert np.isnan(residual.scores[0]) and 0 not in residual.selected.tolist()
    assert residual.scores_with_controls[1] > residual.control_scores.max()
    assert residual.scores_with_controls[2] <= residual.control_scores.max()
    by_controls = mcfs(x, MCFSSettings(n_clusters=6, n_features=2, selection="controls"),
                       controls=controls, graph_columns=[0])
    assert by_controls.selected.tolist() == [1]


def test_a_control_that_explains_more_removes_a_feature_the_threshold_keeps():
    x, _, controls = _tracks()
    fault = (x[:, 0] > 6.0).astype(float)
    strong = np.column_stack([controls[:, 0], fault + 0.01 * controls[:, 0]])
    params = MCFSSettings(n_clusters=6, n_features=2, threshold=0.05)
    kept = mcfs(x, params, controls=strong, graph_columns=[0])
    dropped = mcfs(x, MCFSSettings(n_clusters=6, n_features=2, threshold=0.05,
                                   selection="controls"), controls=strong, graph_columns=[0])
    assert 1 in kept.selected.tolist() and 1 not in dropped.selected.tolist()


@pytest.mark.parametrize("n_blobs", [3, 5])
def test_eigengap_counts_the_clusters(n_blobs):
    rng = np.random.default_rng(n_blobs)
    angle = 2 * np.pi * np.arange(n_blobs) / n_blobs  # equally far apart: one scale of clusters
    centres = 30.0 * np.column_stack([np.cos(angle), np.sin(angle)])
    x = np.vstack([c + rng.normal(size=(150, 2)) for c in centres])
    sel = mcfs(x, MCFSSettings(n_clusters=8, n_features=2, n_clusters_rule="eigengap"))
    assert len(sel.eigenvalues_searched) == 9
    assert len(sel.eigenvalues) == n_blobs - 1  # the non-trivial indicators of the blobs
    fixed = mcfs(x, MCFSSettings(n_clusters=8, n_features=2))
    assert len(fixed.eigenvalues) == 8


def test_eigengap_count_and_bad_arguments():
    assert eigengap_count(np.array([1e-9, 2e-9, 0.3, 0.31]), 3) == 2
    assert eigengap_count(np.array([0.1, 0.2, 0.3, 9.0]), 2) == 1  # at most the cap
    assert eigengap_count(np.array([0.0, 0.0, 1e-3, 2e-3]), 3) == 2  # indicators: lambda = 0
    assert eigengap_count(np.array([0.5]), 4) == 1
    x, _, controls = _tracks(n_epochs=40)
    with pytest.raises(ValueError, match="needs control columns"):
        mcfs(x, MCFSSettings(selection="controls"))
    with pytest.raises(ValueError, match="'controls' should have"):
        mcfs(x, controls=controls[:10])
    with pytest.raises(ValueError, match="'graph_columns'"):
        mcfs(x, graph_columns=[3])
    with pytest.raises(ValueError, match="whole features"):
        mcfs(x, groups=[0, 1, 1], graph_columns=[0, 1])
