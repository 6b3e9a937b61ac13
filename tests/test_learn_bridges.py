"""The compiled Boruvka step of MCFS's connecting edges equals a brute-force search."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.distance import cdist

from bcead.learn._bridges import build_tree, nearest_outsiders
from bcead.learn._graph import neighbour_graph


def _brute_force(x: np.ndarray, labels: np.ndarray) -> list[tuple[int, int]]:
    """Per label (ascending): the closest (member, outsider) pair, lowest indices on ties."""
    dist = cdist(x, x, "sqeuclidean")
    out = []
    for label in np.unique(labels):
        inside, outside = np.flatnonzero(labels == label), np.flatnonzero(labels != label)
        block = dist[np.ix_(inside, outside)]
        a, b = np.unravel_index(np.argmin(block), block.shape)  # first minimum: row-major
        out.append((min(inside[a], outside[b]), max(inside[a], outside[b])))
    return out


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("leaf_size", [1, 4, 16])
def test_closest_pair_of_every_component_is_exact(seed, leaf_size):
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(240, 3)) * [1.0, 3.0, 0.2]
    labels = rng.integers(0, 9, size=240) * 7  # labels need not be 0 .. C-1
    tree = build_tree(x, leaf_size)
    assert nearest_outsiders(x, labels, tree) == _brute_force(x, labels)


def test_ties_take_the_lowest_indices():
    x = np.array([[0.0], [1.0], [2.0], [3.0], [4.0], [5.0]])  # equal gaps everywhere
    labels = np.array([0, 0, 1, 1, 2, 2])
    assert nearest_outsiders(x, labels, build_tree(x, 2)) == [(1, 2), (1, 2), (3, 4)]


def test_spatial_clumps_are_joined_by_their_closest_pairs():
    rng = np.random.default_rng(3)
    centres = rng.uniform(-50, 50, size=(12, 4))
    x = np.vstack([c + rng.normal(scale=0.3, size=(40, 4)) for c in centres])
    graph = neighbour_graph(x, 5, "heat", "mean", "mst")
    assert graph.knn_components == 12 and graph.components == 1
    assert graph.n_bridges == 11
