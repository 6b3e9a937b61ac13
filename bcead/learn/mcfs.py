"""Multi-cluster feature selection (MCFS; Cai, Zhang & He, KDD 2010).

BCE-AD selects, anew in every robust iteration, which of the augmented features (pseudorange and
carrier-phase residuals, elevation, azimuth, signal strength) the clustering should use:

1. standardise the features and build a p-nearest-neighbour graph (heat, 0/1 or cosine
   weights), connected by the edges of a minimum spanning tree between its components;
2. take the K eigenvectors of L y = lambda D y with the smallest non-trivial eigenvalues (the
   soft indicators of K clusters);
3. regress each on the features by least-angle regression stopped at d non-zero coefficients;
4. score feature j by max_k |a_kj| and select by the rule chosen.

A feature may span several columns (``groups``): a circular quantity such as the azimuth enters
as its (sin, cos) pair, standardised with one common scale (so the circle stays a circle), and
is scored, selected and reported as one feature, by the largest score of its columns.

References
----------
D. Cai, C. Zhang, X. He, "Unsupervised feature selection for multi-cluster data", KDD 2010.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bcead.learn._checks import check_data, check_positive, single_blas_thread
from bcead.learn._graph import neighbour_graph, spectral_embedding
from bcead.learn._lars import lar_coefficients
from bcead.learn.settings import MCFSSettings
from bcead.timing import stage

__all__ = ["SELECTIONS", "FeatureSelection", "mcfs"]

log = logging.getLogger(__name__)

SELECTIONS = ("threshold", "top", "support", "controls")


@dataclass(frozen=True)
class FeatureSelection:
    """The result of :func:`mcfs`.

    Attributes
    ----------
    selected : ndarray of int
        Indices of the selected features (column groups), ascending.
    scores : ndarray, shape (G,)
        MCFS score max_k |a_kj| of every feature, the largest of its columns' (standardised
        units); G = D without ``groups``.
    coefficients : ndarray, shape (K, D)
        LARS coefficients of every cluster eigenvector on the standardised columns.
    eigenvalues : ndarray, shape (K,)
        Generalised eigenvalues lambda of those eigenvectors, ascending (0 for the indicator of a
        disconnected component).
    n_graph_components : int
        Connected components of the neighbour graph used (1 unless ``connect="none"``).
    bandwidth : float
        The global heat-kernel t used (nan for local scaling and the other kernels).
    n_samples_used : int
        Samples in the graph (after the optional subsample).
    n_knn_components : int
        Connected components of the plain p-NN graph, before the connecting edges.
    n_bridges : int
        Edges added to connect the p-NN graph.
    control_scores : ndarray, shape (C,)
        Score of every control column (``controls``), from the LARS of the eigenvectors on the
        columns of X and the controls together (empty without controls).
    scores_with_controls : ndarray, shape (G,)
        Every feature's score in that same LARS (empty without controls); the selection rule
        ``"controls"`` compares these with ``control_scores``.
    eigenvalues_searched : ndarray
        Every eigenvalue computed: the K used, and under ``n_clusters_rule="eigengap"`` the
        ``n_clusters + 1`` whose largest gap chose K.
    """

    selected: np.ndarray
    scores: np.ndarray
    coefficients: np.ndarray
    eigenvalues: np.ndarray
    n_graph_components: int
    bandwidth: float
    n_samples_used: int
    n_knn_components: int = 1
    n_bridges: int = 0
    control_scores: np.ndarray = field(default_factory=lambda: np.zeros(0))
    scores_with_controls: np.ndarray = field(default_factory=lambda: np.zeros(0))
    eigenvalues_searched: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def mask(self) -> np.ndarray:
        """Boolean (D,) mask of the selected features."""
        out = np.zeros(len(self.scores), dtype=bool)
        out[self.selected] = True
        return out

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready summary for diagnostics."""
        return {
            "selected": self.selected.tolist(),
            "scores": self.scores.tolist(),
            "coefficients": self.coefficients.tolist(),
            "eigenvalues": self.eigenvalues.tolist(),
            "n_graph_components": int(self.n_graph_components),
            "bandwidth": None if np.isnan(self.bandwidth) else float(self.bandwidth),
            "n_samples_used": int(self.n_samples_used),
            "n_knn_components": int(self.n_knn_components),
            "n_bridges": int(self.n_bridges),
            "control_scores": self.control_scores.tolist(),
            "scores_with_controls": self.scores_with_controls.tolist(),
            "eigenvalues_searched": self.eigenvalues_searched.tolist(),
        }


@single_blas_thread
def mcfs(
    X: np.ndarray,
    params: MCFSSettings | None = None,
    *,
    groups: Sequence[int] | None = None,
    random_state: int | np.random.Generator | None = 0,
    eigen_tol: float = 1e-6,
    local_scaling: bool = False,
    controls: np.ndarray | None = None,
    graph_columns: Sequence[int] | None = None,
) -> FeatureSelection:
    """Select the features that carry the multi-cluster structure of ``X``.

    Parameters
    ----------
    X : array_like, shape (N, D)
        Samples x columns, any units (each column is standardised to zero mean and unit
        variance first, a group's columns with one common scale; a constant column scores 0).
    params : MCFSSettings, optional
        Every parameter of the selection as one object (default ``MCFSSettings()``, documented
        there with its source, gtsam's parameter-object style): ``n_clusters`` K, the number of
        cluster eigenvectors (the paper does not state its K); ``n_features`` d, the number of
        non-zero LARS coefficients per eigenvector (capped at D), also the count kept by
        ``selection="top"``; ``n_neighbors`` p of the p-NN graph (Cai et al.'s default 5);
        ``kernel`` ``"heat"``, ``"binary"`` or ``"cosine"``: edge weights exp(-||xi - xj||^2 /
        t), 1, or max(cos(xi, xj), 0); ``bandwidth``, ``max_samples``, ``selection``,
        ``threshold`` and ``connect`` as below.

        ``bandwidth``: heat-kernel t. None: one global t, the mean squared distance of the p
        neighbours. A float: that global t (standardised units squared). A global t keeps the
        graph density-sensitive: cuts through sparse regions are cheap, so the eigenvectors
        follow the multi-modal features (on ``bench/learn.py`` data: residuals, elevation,
        C/N0). On heavy-tailed residuals a global t gives the edges to tail samples weights
        ~1e-300; with ``connect="mst"`` t is raised until the longest edge of the connected
        graph keeps a weight of 1e-12 (``_graph.WEIGHT_FLOOR``), else such edges are dropped and
        the samples become isolated (eigenvector entries 0) or small components.

        ``max_samples``: build the graph on a seeded random subsample of this size when N is
        larger (None: all samples). The kd-tree and the eigensolver grow faster than N on these
        graphs (``bench/learn.py``: 2e4 samples about 0.5 s, all 1e5 several seconds to a
        minute).

        ``selection``: ``"top"``: the d highest scores (classic MCFS, always d features).
        ``"support"``: every feature with a non-zero coefficient for some eigenvector (the
        union of the LARS supports). ``"threshold"``: features scoring at least ``threshold``
        (in [0, 1]) times the best score. It lets the count vary between calls, as in the
        paper's tables (2 to 4 of 5), while discarding the d-th LARS entrant whose coefficient
        stays near zero when fewer than d features explain an eigenvector -- which
        ``"support"`` would keep. ``"controls"``: the features whose score in the regression
        beside the ``controls`` passes that threshold and beats the best control's: a feature
        must explain the graph's structure better than a column of no information does (with
        d LARS entrants a noise feature may still enter beside the controls and beat them by
        chance; the threshold keeps such small coefficients out).

        ``n_clusters_rule``: ``"fixed"``: K = ``n_clusters``. ``"eigengap"``: the
        ``n_clusters + 1`` smallest non-trivial eigenvalues are computed and K is the count
        before their largest gap on a log scale (:func:`eigengap_count`), at most
        ``n_clusters``.

        ``connect``: ``"mst"``: add the edges of a Euclidean minimum spanning tree between the
        connected components of the p-NN graph (Boruvka), so the graph is connected by
        construction. ``"none"``: the plain p-NN graph; when it falls apart a warning is logged
        and the components' indicators stand for lambda = 0 (ordered by size).
    eigen_tol : float, default=1e-6
        ARPACK relative tolerance on the shift-invert eigenvalues 1 / (lambda + 1e-6) (one
        sparse Cholesky factor of the shifted normalised Laplacian, then ARPACK on its
        inverse), so a relative tolerance on lambda + 1e-6: eigenvalues down to ~1e-12 are
        resolved. ARPACK on the affinity itself (tolerance on 1 - lambda) could not separate the
        eigenvalues below 1e-4 of GNSS metadata graphs from each other and took minutes at 1e-8.
    groups : sequence of int, optional
        Feature index of every column (length D, values 0 .. G-1, each used): columns of one
        feature are standardised together and the feature is scored by its best column.
        None: every column is its own feature.
    random_state : int, Generator or None, default=0
        Seed of the subsample and of ARPACK's start vector (fixed for determinism).
    local_scaling : bool, default=False
        Self-tuning heat kernel t_ij = s_i s_j instead of ``params.bandwidth``, s_i the distance
        of sample i to its p-th neighbour (Zelnik-Manor & Perona 2004). Local scaling, like the
        binary kernel, evens out density, and the slowest mode of a uniformly spread feature
        (azimuth) then dominates.
    controls : array_like, shape (N, C), optional
        Control columns, e.g. noise: subsampled and standardised with X, never in the graph and
        never selected, scored by a second LARS of the same eigenvectors on the columns of X
        and the controls together (``control_scores``, ``scores_with_controls``). A feature that
        does not beat them is scored for structure a column without information has too (the
        random probe of Stoppiglia et al., JMLR 2003). Required by ``selection="controls"``.
    graph_columns : sequence of int, optional
        The columns of X the neighbour graph is built on (None: all), whole features (column
        groups). Their structure is what the eigenvectors describe, so they are not scored
        (score nan, never selected): the regression runs on the other columns, which are scored
        by how well they explain the structure of these.

    Returns
    -------
    FeatureSelection
        ``selected`` is empty only if every score is 0 (no feature explains any eigenvector).

    Warns
    -----
    A logged warning when the graph used is not connected (only possible with
    ``connect="none"``).

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> centres = rng.choice([-4.0, 4.0], size=(600, 2))
    >>> x = np.hstack([centres + rng.normal(size=(600, 2)), rng.normal(size=(600, 3))])
    >>> mcfs(x, MCFSSettings(n_clusters=3, n_features=2)).selected.tolist()
    [0, 1]
    """
    x = check_data(X, name="X", min_samples=2)
    p = MCFSSettings() if params is None else params
    n_clusters, n_features, n_neighbors = _check_counts(p.n_clusters, p.n_features,
                                                        p.n_neighbors, x)
    kernel, selection, threshold, connect = p.kernel, p.selection, p.threshold, p.connect
    max_samples = p.max_samples
    group = _check_groups(groups, x.shape[1])
    bandwidth = "local" if local_scaling else \
        ("mean" if p.bandwidth is None else check_positive("bandwidth", p.bandwidth))
    ctrl = _check_controls(controls, len(x), selection)
    columns = _check_columns(graph_columns, x.shape[1])
    rng = np.random.default_rng(random_state)
    with stage("scaling"):
        if max_samples is not None and len(x) > int(max_samples):
            if int(max_samples) < 2:
                raise ValueError(
                    f"The parameter 'max_samples' should be >= 2, got {max_samples!r}.")
            rows = np.sort(rng.choice(len(x), size=int(max_samples), replace=False))
            x, ctrl = x[rows], ctrl[rows]
        z = _standardise(x, group)
        zc = _standardise(ctrl)
    graph = neighbour_graph(z[:, columns], n_neighbors, kernel, bandwidth, connect)
    if graph.components > 1:
        log.warning("MCFS: the %d-NN graph of %d samples has %d connected components; its "
                    "lowest eigenvectors are component indicators (connect='mst' joins them)",
                    n_neighbors, len(z), graph.components)
    eigengap = p.n_clusters_rule == "eigengap"
    with stage("eigensolver"):
        y, lam, n_comp = spectral_embedding(graph.w, n_clusters + eigengap, rng,
                                            check_positive("eigen_tol", eigen_tol))
    searched = lam
    if eigengap:
        keep = eigengap_count(lam, n_clusters)
        y, lam = y[:, :keep], lam[:keep]
    # the columns the graph is built from define its structure: only the others are scored
    graph_groups = np.unique(group[columns]) if graph_columns is not None else np.zeros(0, int)
    if not np.array_equal(np.flatnonzero(np.isin(group, graph_groups)),
                          columns if graph_columns is not None else []):
        raise ValueError("The parameter 'graph_columns' should hold whole features (every "
                         f"column of a group), but got {graph_columns!r}.")
    candidates = np.flatnonzero(~np.isin(group, graph_groups))
    with stage("lars"):
        coef = _coefficients(z, candidates, y, n_features)
        scores = _group_scores(coef, group, graph_groups)
        control_scores = with_controls = np.zeros(0)
        if zc.shape[1]:
            both = _coefficients(np.hstack([z, zc]), np.r_[candidates, z.shape[1] +
                                                           np.arange(zc.shape[1])], y, n_features)
            control_scores = np.abs(both[:, z.shape[1]:]).max(axis=0, initial=0.0)
            with_controls = _group_scores(both[:, :z.shape[1]], group, graph_groups)
    chosen = _select(scores, selection, n_features, float(threshold), with_controls,
                     control_scores)
    return FeatureSelection(
        selected=chosen,
        scores=scores,
        coefficients=coef,
        eigenvalues=lam,
        n_graph_components=n_comp,
        bandwidth=graph.bandwidth,
        n_samples_used=len(z),
        n_knn_components=graph.knn_components,
        n_bridges=graph.n_bridges,
        control_scores=control_scores,
        scores_with_controls=with_controls,
        eigenvalues_searched=searched,
    )


def eigengap_count(eigenvalues: np.ndarray, largest: int) -> int:
    """K of the eigengap rule: the eigenvectors before the largest gap of log lambda among the
    ``largest + 1`` smallest non-trivial eigenvalues, 1 <= K <= ``largest`` (fewer when the
    graph has fewer non-trivial directions).

    The eigengap heuristic (von Luxburg, "A tutorial on spectral clustering", Stat. Comput. 17,
    2007, sec. 8.3: lambda_1 .. lambda_K small, lambda_(K+1) large) on a log scale: the spectra
    of p-NN graphs of GNSS data span decades (1e-10 .. 1e-5 on the real part-1 recordings), and
    there the absolute gap always falls at the cap. Eigenvalues are floored at the smallest
    normal double (component indicators have lambda = 0).
    """
    lam = np.maximum(np.asarray(eigenvalues, dtype=float)[: largest + 1], np.finfo(float).tiny)
    if len(lam) <= 1:
        return len(lam)
    return int(np.argmax(np.diff(np.log(lam)))) + 1


def _coefficients(z: np.ndarray, candidates: np.ndarray, y: np.ndarray, n_nonzero: int
                  ) -> np.ndarray:
    """(K, D) LARS coefficients of the eigenvectors on the ``candidates`` columns of ``z``
    (zero in the other columns)."""
    coef = np.zeros((y.shape[1], z.shape[1]))
    if len(candidates):
        coef[:, candidates] = _lars_coefficients(z[:, candidates], y, n_nonzero)
    return coef


def _group_scores(coef: np.ndarray, group: np.ndarray, unscored: np.ndarray) -> np.ndarray:
    """Per feature: max over the eigenvectors and the feature's columns of |coefficient|; nan
    for the ``unscored`` features (those the graph is built from)."""
    column = np.abs(coef).max(axis=0, initial=0.0)
    scores = np.zeros(group.max() + 1)
    np.maximum.at(scores, group, column)
    scores[unscored] = np.nan
    return scores


def _check_controls(controls: np.ndarray | None, n: int, selection: str) -> np.ndarray:
    if controls is None:
        if selection == "controls":
            raise ValueError("selection='controls' needs control columns (controls=...)")
        return np.zeros((n, 0))
    ctrl = check_data(controls, name="controls", min_samples=1)
    if len(ctrl) != n:
        raise ValueError(f"The parameter 'controls' should have {n} rows (one per sample of "
                         f"X), but got {len(ctrl)}.")
    return ctrl


def _check_columns(columns: Sequence[int] | None, n_columns: int) -> np.ndarray:
    if columns is None:
        return np.arange(n_columns)
    out = np.unique(np.asarray(columns))
    if not out.size or not np.issubdtype(out.dtype, np.integer) or out[0] < 0 \
            or out[-1] >= n_columns:
        raise ValueError(f"The parameter 'graph_columns' should name columns 0 .. "
                         f"{n_columns - 1}, but got {columns!r}.")
    return out.astype(np.intp)


def _check_counts(k: int, d: int, p: int, x: np.ndarray) -> tuple[int, int, int]:
    for name, value in (("n_clusters", k), ("n_features", d), ("n_neighbors", p)):
        if int(value) != value or int(value) < 1:
            raise ValueError(
                f"The parameter {name!r} should be an integer >= 1, but got {value!r}."
            )
    return int(k), min(int(d), x.shape[1]), int(p)


def _check_groups(groups: Sequence[int] | None, n_columns: int) -> np.ndarray:
    """Feature index per column, validated (every index 0 .. G-1 used)."""
    if groups is None:
        return np.arange(n_columns)
    group = np.asarray(groups)
    if group.shape != (n_columns,) or not np.issubdtype(group.dtype, np.integer) or \
            not np.array_equal(np.unique(group), np.arange(group.max(initial=-1) + 1)):
        raise ValueError(f"The parameter 'groups' should give each of the {n_columns} columns "
                         f"a feature index 0 .. G-1, all used, but got {groups!r}.")
    return group.astype(np.intp)


def _standardise(x: np.ndarray, group: np.ndarray | None = None) -> np.ndarray:
    """Zero mean per column, unit variance per feature: a group's columns share one scale (the
    root mean variance of its columns); a constant feature becomes all zeros."""
    z = x - x.mean(axis=0)
    var = z.var(axis=0)
    if group is not None:
        var = (np.bincount(group, var) / np.bincount(group))[group]
    sd = np.sqrt(var)
    return np.divide(z, sd, out=np.zeros_like(z), where=sd > 0)


def _lars_coefficients(z: np.ndarray, y: np.ndarray, n_nonzero: int) -> np.ndarray:
    """LARS of every standardised eigenvector on the centred features, stopped at d entrants
    (:func:`bcead.learn._lars.lar_coefficients` on the shared Gram matrix: scikit-learn's
    ``Lars(n_nonzero_coefs=d)`` with an intercept, as features and targets are centred)."""
    zc = z - z.mean(axis=0)
    gram = zc.T @ zc
    coefs = np.zeros((y.shape[1], z.shape[1]))
    for k in range(y.shape[1]):  # K regressions of N samples each
        target = y[:, k] - y[:, k].mean()
        sd = target.std()
        if not sd > 0:
            continue
        target /= sd
        coefs[k] = lar_coefficients(gram, zc.T @ target, len(zc), n_nonzero)
    return coefs


def _select(scores: np.ndarray, rule: str, d: int, threshold: float,
            with_controls: np.ndarray, control_scores: np.ndarray) -> np.ndarray:
    """The chosen features (unscored ones, nan, never)."""
    if rule == "controls":
        scores = with_controls
    scored = np.nan_to_num(scores, nan=-1.0)
    best = scored.max(initial=0.0)
    if rule == "controls":
        bar = control_scores.max(initial=0.0)
        chosen = np.flatnonzero((scored > bar) & (scored >= threshold * best))
    elif rule == "top":
        chosen = np.argsort(-scored, kind="stable")[:d]
        chosen = chosen[scored[chosen] >= 0]
    elif rule == "support":
        chosen = np.flatnonzero(scored > 0)
    else:
        chosen = np.flatnonzero((scored > 0) & (scored >= threshold * best))
    return np.sort(chosen).astype(np.intp)
