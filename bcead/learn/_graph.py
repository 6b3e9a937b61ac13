"""The p-nearest-neighbour graph of MCFS, connected by construction, and its spectral embedding.

Graph (:func:`neighbour_graph`): the symmetrised p-NN graph plus, with ``connect="mst"``, the
edges of a Euclidean minimum spanning tree between its connected components (Boruvka: every
component's shortest edge to another one, until a single component remains). On GNSS metadata
the plain p-NN graph falls apart into groups of satellite tracks (replayed drive 1 ``lq``, paper
model: 30 components on 2e4 rows, 22 of them single rows held by nothing); the spectral
embedding of such a graph is a set of component indicators with eigenvalue 0, ordered by
nothing but size. A heat-kernel bandwidth that would push an edge of the connected graph below
``WEIGHT_FLOOR`` is raised just enough to keep it (see :func:`edge_weights`), so the graph stays
connected in floating point too.

Embedding (:func:`spectral_embedding`): the smallest non-trivial generalised eigenpairs of
L y = lambda D y (L = D - W), through the normalised Laplacian I - D^-1/2 W D^-1/2 in
shift-invert mode (one sparse Cholesky factor, CHOLMOD; ARPACK on the inverse with the
trivial eigenvectors projected out): eigenvalues down to 1e-12 are resolved, where ARPACK on
the affinity itself cannot separate them from 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components
from scipy.sparse.linalg import LinearOperator, eigsh
from scipy.spatial import cKDTree

from bcead.learn._bridges import LEAF_SIZE, build_tree, nearest_outsiders
from bcead.timing import stage

KERNELS = ("heat", "binary", "cosine")
CONNECTIONS = ("mst", "none")
WEIGHT_FLOOR = 1e-12
"""Smallest edge weight kept. Below it a sample's D^-1/2 and the eigenvalue of its cut lose
their meaning in double precision; without ``connect="mst"`` such edges are dropped (a sample
whose every weight is ~1e-300 becomes isolated)."""
MIN_EDGE_WEIGHT = 1e-6
"""With ``connect="mst"``, the weight the longest edge keeps (the heat bandwidth is raised
until it does)."""
SHIFT = 1e-6
"""Shift of the shift-invert eigensolver: (L_sym + SHIFT I) is factorised."""
_DENSE_MAX = 300  # up to this many samples the eigenproblem is solved densely


@dataclass(frozen=True)
class Graph:
    """A neighbour graph for MCFS.

    Attributes
    ----------
    w : scipy.sparse.csr_matrix
        Symmetric affinity (N, N), zero diagonal.
    bandwidth : float
        The global heat-kernel t used (nan for local scaling and the other kernels).
    knn_components : int
        Connected components of the plain p-NN graph (before any connecting edge).
    n_bridges : int
        Edges added to connect it.
    components : int
        Connected components of ``w`` (1 with ``connect="mst"``).
    """

    w: sp.csr_matrix
    bandwidth: float
    knn_components: int
    n_bridges: int
    components: int


def neighbour_graph(z: np.ndarray, n_neighbors: int, kernel: str, bandwidth: float | str,
                    connect: str = "mst") -> Graph:
    """The p-NN affinity of ``z`` (N, D), connected by MST edges unless ``connect="none"``.

    Neighbours come from a kd-tree (Euclidean; for the cosine kernel, on unit-normalised rows,
    which orders neighbours by cosine similarity). A sample's own index is removed even when
    duplicates make it appear later than first. Weights: :func:`edge_weights`.
    """
    with stage("knn"):
        pts = _kernel_points(z, kernel)
        dist, idx = _neighbours(pts, n_neighbors)
        n, p = dist.shape
        rows, cols = np.repeat(np.arange(n), p), idx.ravel()
        knn_components, labels = _components(rows, cols, n)
    bridges = np.zeros((0, 2), dtype=np.int64)
    if connect == "mst" and knn_components > 1:
        with stage("mst"):
            bridges = _bridges(pts, labels)
    with stage("graph_weights"):
        i = np.concatenate([rows, bridges[:, 0]])
        j = np.concatenate([cols, bridges[:, 1]])
        i, j = _undirected(i, j, n)
        weights, t = edge_weights(pts, i, j, dist, kernel, bandwidth,
                                  keep_all=connect == "mst")
        keep = weights >= WEIGHT_FLOOR
        i, j, weights = i[keep], j[keep], weights[keep]
        w = sp.csr_matrix((np.r_[weights, weights], (np.r_[i, j], np.r_[j, i])), shape=(n, n))
        components, _ = _components(i, j, n)
    return Graph(w, t, knn_components, len(bridges), components)


def _kernel_points(z: np.ndarray, kernel: str) -> np.ndarray:
    if kernel != "cosine":
        return z
    norm = np.linalg.norm(z, axis=1, keepdims=True)
    return np.divide(z, norm, out=np.zeros_like(z), where=norm > 0)


def _neighbours(pts: np.ndarray, n_neighbors: int) -> tuple[np.ndarray, np.ndarray]:
    """(N, p) distances and indices of every sample's p nearest others."""
    n = len(pts)
    p = min(int(n_neighbors), n - 1)
    dist, idx = cKDTree(pts).query(pts, k=p + 1)
    is_self = idx == np.arange(n)[:, None]
    no_self = ~is_self.any(axis=1)
    is_self[no_self, -1] = True  # a duplicate hid the sample itself: drop the farthest instead
    keep = ~is_self
    return dist[keep].reshape(n, p), idx[keep].reshape(n, p)


def _components(i: np.ndarray, j: np.ndarray, n: int) -> tuple[int, np.ndarray]:
    """Connected components of the undirected graph with edges (i, j) on n vertices."""
    adjacency = sp.csr_matrix((np.ones(len(i)), (i, j)), shape=(n, n))
    count, labels = connected_components(adjacency, directed=False)
    return int(count), labels


def _undirected(i: np.ndarray, j: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Each undirected edge once, as (low, high) pairs in ascending order."""
    low, high = np.minimum(i, j), np.maximum(i, j)
    key = np.unique(low.astype(np.int64) * n + high)
    return key // n, key % n


def _bridges(pts: np.ndarray, labels: np.ndarray) -> np.ndarray:
    """(B, 2) edges of a Euclidean MST between the components given by ``labels`` (Boruvka:
    every component's closest pair to another one, :mod:`bcead.learn._bridges`, until one
    component remains)."""
    tree = build_tree(np.ascontiguousarray(pts, dtype=float), LEAF_SIZE)
    edges: list[tuple[int, int]] = []
    while True:
        if len(np.unique(labels)) == 1:
            return np.asarray(edges, dtype=np.int64).reshape(-1, 2)
        found = nearest_outsiders(pts, labels, tree)
        edges += sorted(set(found) - set(edges))
        labels = _merge(labels, found)


def _merge(labels: np.ndarray, edges: list[tuple[int, int]]) -> np.ndarray:
    """Component labels after joining the components the ``edges`` connect."""
    uniq, compact = np.unique(labels, return_inverse=True)
    a = compact[[e[0] for e in edges]]
    b = compact[[e[1] for e in edges]]
    _, merged = _components(a, b, len(uniq))
    return merged[compact]


def edge_weights(pts: np.ndarray, i: np.ndarray, j: np.ndarray, knn_dist: np.ndarray,
                 kernel: str, bandwidth: float | str, keep_all: bool) -> tuple[np.ndarray, float]:
    """Weights of the edges (i, j) and the global heat bandwidth t (nan if none).

    ``knn_dist`` (N, p) are the distances of every sample to its p nearest neighbours.

    binary 1; cosine max(cos, 0); heat exp(-d_ij^2 / t_ij) with t_ij = s_i s_j, s_i the
    distance of sample i to its p-th neighbour (``bandwidth="local"``, self-tuning:
    Zelnik-Manor & Perona 2004), t = the mean squared p-NN distance (``"mean"``) or t =
    ``bandwidth`` (a float). ``keep_all``: every edge must keep a weight of at least
    ``WEIGHT_FLOOR``, so when the longest edge would fall below it the bandwidth is multiplied
    by the factor that puts it at the floor (global t: t is raised; local: every t_ij), and a
    cosine edge between orthogonal rows gets the floor.
    """
    if kernel == "binary":
        return np.ones(len(i)), float("nan")
    if kernel == "cosine":
        cos = np.einsum("nd,nd->n", pts[i], pts[j])
        return np.maximum(cos, WEIGHT_FLOOR if keep_all else 0.0), float("nan")
    d2 = np.einsum("nd,nd->n", pts[i] - pts[j], pts[i] - pts[j])
    t = float("nan")
    if bandwidth == "local":
        scale = knn_dist[:, -1]
        positive = scale[scale > 0]
        s = np.maximum(scale, positive.min() if positive.size else 1.0)
        exponent = d2 / (s[i] * s[j])
    else:
        t = float(np.mean(knn_dist**2)) if bandwidth == "mean" else float(bandwidth)
        if not t > 0:
            t = 1.0  # all neighbours coincide: any positive bandwidth gives weight 1
        exponent = d2 / t
    limit = -np.log(MIN_EDGE_WEIGHT)
    if keep_all and exponent.size and exponent.max() > limit:
        factor = exponent.max() / limit
        exponent = exponent / factor
        t = t * factor
    return np.exp(-exponent), t


def spectral_embedding(w: sp.csr_matrix, n_vectors: int, rng: np.random.Generator, tol: float
                       ) -> tuple[np.ndarray, np.ndarray, int]:
    """The ``n_vectors`` eigenvectors y of L y = lambda D y of smallest non-trivial lambda.

    A disconnected graph (possible only with ``connect="none"``) is handled deterministically:
    with c connected components (isolated samples of zero degree excluded) lambda = 0 has
    multiplicity c, and its non-trivial part is represented by the indicator vectors of the
    components ordered by size (largest dropped, as it is the constant minus the others). The
    remaining vectors come from the shift-invert solver with all component vectors projected
    out, started from a seeded ``v0``.

    Returns
    -------
    y : ndarray, shape (N, k)
        Eigenvectors (k <= n_vectors when the graph has fewer non-trivial directions).
    lam : ndarray, shape (k,)
        Their generalised eigenvalues, ascending.
    n_components : int
        Number of connected components with positive degree.
    """
    n = w.shape[0]
    deg = np.asarray(w.sum(axis=1)).ravel()
    active = deg > 0
    inv_sqrt = np.zeros(n)
    inv_sqrt[active] = 1.0 / np.sqrt(deg[active])
    _, labels = connected_components(w, directed=False)
    comps = _components_by_size(labels, active)
    u = np.zeros((n, len(comps)))
    for j, members in enumerate(comps):  # a loop over components, not samples
        u[members, j] = np.sqrt(deg[members])
        u[:, j] /= np.linalg.norm(u[:, j])
    ys = [(u[:, j] > 0).astype(float) for j in range(1, min(len(comps), n_vectors + 1))]
    lam = [0.0] * len(ys)
    need = min(n_vectors - len(ys), int(active.sum()) - len(comps))
    if need > 0:
        a = (sp.diags(inv_sqrt) @ w @ sp.diags(inv_sqrt)).tocsr()
        values, vecs = _smallest_eigen(a, active, u, need, rng, tol)
        ys.extend((inv_sqrt[:, None] * vecs).T)
        lam.extend(values)
    y = np.column_stack(ys) if ys else np.zeros((n, 0))
    return y, np.asarray(lam, dtype=float), len(comps)


def _components_by_size(labels: np.ndarray, active: np.ndarray) -> list[np.ndarray]:
    """Member indices of each component with positive degree, largest first (ties: first index)."""
    lab = labels[active]
    idx = np.flatnonzero(active)
    uniq, first, size = np.unique(lab, return_index=True, return_counts=True)
    order = np.lexsort((idx[first], -size))
    groups = np.argsort(lab, kind="stable")
    bounds = np.concatenate(([0], np.cumsum(size)))
    members = [idx[groups[bounds[i] : bounds[i + 1]]] for i in range(len(uniq))]
    return [members[i] for i in order]


def _smallest_eigen(a: sp.csr_matrix, active: np.ndarray, u: np.ndarray, k: int,
                    rng: np.random.Generator, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Smallest k eigenpairs lambda of I - A (active samples) orthogonal to the columns of u.

    Dense for small graphs; else ARPACK on P (L_sym + SHIFT I)^-1 P (P projects out u), whose
    largest eigenvalues 1 / (lambda + SHIFT) are the smallest lambda, well separated. The matrix
    is symmetric positive definite: it is factorised by CHOLMOD (fill-reducing ordering), far
    less fill than a general LU on kNN graphs of several features.
    """
    n = a.shape[0]
    if n <= _DENSE_MAX or k >= n - 1:
        dense = a.toarray()
        proj = np.eye(n) - u @ u.T
        vals, vecs = scipy.linalg.eigh(proj @ dense @ proj, subset_by_index=[n - k, n - 1])
        return 1.0 - vals[::-1], vecs[:, ::-1]
    idx = np.flatnonzero(active)
    sub = a[idx][:, idx]
    solve = _spd_solver(sp.identity(len(idx), format="csc") * (1.0 + SHIFT) - sub)
    basis = u[idx]

    def project(v: np.ndarray) -> np.ndarray:
        return v - basis @ (basis.T @ v)

    def matvec(v: np.ndarray) -> np.ndarray:
        return project(solve(project(np.ravel(v))))

    op = LinearOperator((len(idx), len(idx)), matvec=matvec, dtype=float)
    theta, vecs = eigsh(op, k=k, which="LA", v0=project(rng.standard_normal(len(idx))), tol=tol)
    order = np.argsort(-theta, kind="stable")
    full = np.zeros((n, k))
    full[idx] = vecs[:, order]
    return 1.0 / theta[order] - SHIFT, full


def _spd_solver(m: sp.spmatrix):
    """``b -> m^-1 b`` for a sparse symmetric positive definite ``m`` (CHOLMOD, via cvxopt).

    The factor is simplicial: its back-substitutions, some 40 per eigensolve, take 3.4 against
    4.8 ms with CHOLMOD's own choice (supernodal) on the 2e4-row graphs of a replayed drive; the
    option is cvxopt's module-wide one, so it is restored after the analysis.
    """
    from cvxopt import cholmod, matrix, spmatrix

    lower = sp.tril(m, format="coo")
    a = spmatrix(lower.data, matrix(lower.row.astype(np.int64)),
                 matrix(lower.col.astype(np.int64)), m.shape)
    before = cholmod.options.get("supernodal")
    cholmod.options["supernodal"] = 0
    try:
        factor = cholmod.symbolic(a)
    finally:
        if before is None:
            del cholmod.options["supernodal"]
        else:
            cholmod.options["supernodal"] = before
    cholmod.numeric(a, factor)

    def solve(b: np.ndarray) -> np.ndarray:
        x = matrix(np.asarray(b, dtype=float))
        cholmod.solve(factor, x)
        return np.asarray(x).ravel()

    return solve
