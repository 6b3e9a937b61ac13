"""Variational Dirichlet-process Gaussian mixture with greedy splits (libcluster's ``learnVDP``).

This is the clustering inside BCE and BCE-AD, ported from the behaviour of Steinberg's libcluster
as the authors ran it ([BCE] 3rdparty/LibCluster/src/cluster.cpp): start with every sample in one
cluster, run VBEM, prune clusters with N < 0.1, then try to split clusters one at a time (fewest
failed attempts first, then largest free-energy contribution) along the principal eigenvector of
their scale matrix; keep the first split that lowers the free energy, and repeat until none does.

That search costs O(K^2 N) sample-cluster evaluations to reach K clusters (a full-data VBEM after
every accepted split, two full-data passes per candidate). ``cell_size`` runs it on the leaves of a
kd-tree instead, their samples' responsibilities tied (Kurihara et al. 2006): the same model and
search on ~N / cell_size rows with exact statistics, then a VBEM over every sample.
``max_clusters`` is the truncation level M* of the BCE-AD paper (libcluster's ``maxclusters``).

References
----------
K. Kurihara, M. Welling, N. Vlassis, "Accelerated variational Dirichlet process mixtures",
NIPS 2006. D. M. Steinberg, libcluster (github.com/dsteinberg/libcluster), ``cluster.cpp``.
"""

from __future__ import annotations

import dataclasses
import logging
import warnings

import numpy as np

from bcead.learn import _split, _vb
from bcead.learn._cells import kd_cells
from bcead.learn._checks import check_data, check_positive, make_prior, single_blas_thread
from bcead.learn._split import principal_axis
from bcead.learn.mixture import MixtureFit, fit_sklearn, ordered_fit
from bcead.learn.settings import VDPSettings
from bcead.timing import stage

__all__ = ["MixtureFit", "fit_sklearn", "fit_vdp", "principal_axis"]

log = logging.getLogger(__name__)

_DEFAULTS = VDPSettings()
"""Defaults of the priors and the search: those of :class:`bcead.learn.settings.VDPSettings`,
their one home."""


@single_blas_thread
def fit_vdp(
    X: np.ndarray,
    *,
    alpha: float = _DEFAULTS.alpha,
    beta0: float = _DEFAULTS.beta0,
    nu0: float | None = _DEFAULTS.nu0,
    w0_inv_scale: float = _DEFAULTS.w0_inv_scale,
    m0: float | np.ndarray = 0.0,
    tol: float = _DEFAULTS.tol,
    tol_mode: str = _DEFAULTS.tol_mode,
    split_iterations: int = _DEFAULTS.split_iterations,
    prune: float = _DEFAULTS.prune,
    min_split_count: float = _DEFAULTS.min_split_count,
    max_clusters: int | None = _DEFAULTS.max_clusters,
    max_iter: int | None = 2000,
    cell_size: int | None = _DEFAULTS.cell_size,
    refine_passes: int | None = _DEFAULTS.refine_passes,
    init: np.ndarray | None = None,
    fit_rows: np.ndarray | None = None,
    random_state: int | None = None,
) -> MixtureFit:
    """Fit libcluster's variational DP Gaussian mixture by greedy split-and-test model search.

    Parameters
    ----------
    X : array_like, shape (N, D)
        Samples in their own units (metres for raw residuals; no whitening is applied, as in
        the authors' BCE).

    Every default except ``m0``, ``max_iter`` and ``random_state`` is that of
    :class:`bcead.learn.settings.VDPSettings` (named the same there, documented with its source);
    ``tol_mode="relative", cell_size=None`` is libcluster pass for pass (the ``authors``
    preset).

    alpha : float, default=1.0
        DP concentration: every stick has the prior Beta(1, alpha).
    beta0 : float, default=1.0
        Prior pseudo-count of the cluster means.
    nu0 : float, optional
        Wishart degrees of freedom; default D. Must exceed D - 1.
    w0_inv_scale : float, default=1.0
        libcluster's ``clusterprior`` c: the Wishart inverse scale is W0^-1 = nu0 * c * I
        (data units squared; 2 I m^2 for 2-D residuals).
    m0 : float or array_like of shape (D,), default=0.0
        Prior mean of every cluster (data units).
    tol : float, default=1e-5
        VBEM stops when |dF/F| <= tol; a split is accepted when it lowers F by more than
        tol * |F| (libcluster CONVERGE).
    tol_mode : {"relative", "per_sample"}, default="per_sample"
        ``"per_sample"``: the same tests on |dF| <= tol * N (nats; N samples) instead. The
        zero of F moves with the data units (N D log(unit) nats), so the relative tests depend
        on the units and become arbitrarily strict where F crosses 0 (hundreds of VBEM passes,
        splits accepted for tiny gains); ``"relative"`` is libcluster's.
    split_iterations : int, default=15
        libcluster SPLITITER: the refinement VBEM of a candidate split runs at most
        ``split_iterations + 1`` passes on the cluster's own samples.
    prune : float, default=0.1
        Clusters whose expected count falls below this are deleted (ZEROCUTOFF).
    min_split_count : float, default=4
        Clusters with a smaller expected count are never split.
    max_clusters : int, optional
        Truncation level: stop splitting at this many clusters (libcluster ``maxclusters``;
        default unbounded).
    max_iter : int or None, default=2000
        Cap on the passes of each full-data VBEM run (libcluster has none). Reaching it raises a
        ``ConvergenceWarning``; None removes the cap.
    cell_size : int or None, default=32
        Search the model on the leaves of a kd-tree of at most this many samples, whose
        responsibilities are tied (Kurihara et al. 2006; exact statistics, an upper bound of
        the free energy; :mod:`bcead.learn._cells`), then refine the found model by a VBEM on
        every sample (no further splits). None: every sample on its own, as libcluster.
    refine_passes : int or None, default=None
        With ``cell_size``: at most this many VBEM passes over every sample after the search
        (each an M-step and an E-step; >= 1); None: until converged (``tol``).
    init : ndarray of shape (K, N), optional
        Responsibilities to start from (e.g. ``MixtureFit.train_responsibilities`` of a fit
        on earlier values of the same N samples): the model search starts with their K clusters
        (their cells' mean responsibilities with ``cell_size``) instead of one cluster, then
        runs as usual (VBEM, prune, greedy splits). None: libcluster's one-cluster start.
    fit_rows : array_like of int, optional
        Fit the model (search and refinement) on these rows only, then give every row its
        responsibilities by one E-step of that model (the reported free energy is that of the
        E-step over every row). None: fit on every row.
    random_state : None
        Accepted for interface symmetry with :func:`fit_sklearn`; unused, because the algorithm
        is deterministic (one-cluster start, deterministic eigenvector splits).

    Returns
    -------
    MixtureFit
        Clusters ordered by descending count; ``backend="vdp"``.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> x = np.vstack([rng.normal(-5, 1, (300, 2)), rng.normal(5, 1, (200, 2))])
    >>> fit = fit_vdp(x, tol_mode="relative", cell_size=None)  # libcluster pass for pass
    >>> fit.n_components, np.round(fit.weights_normalized, 2).tolist()
    (2, [0.6, 0.4])
    >>> fit_vdp(x).n_components
    2
    """
    del random_state  # deterministic algorithm
    x = check_data(X, name="X", min_samples=1)
    prior = make_prior(
        x.shape[1], alpha=alpha, beta0=beta0, nu0=nu0, w0_inv_scale=w0_inv_scale, m0=m0
    )
    if max_clusters is not None and int(max_clusters) < 1:
        raise ValueError(
            f"The parameter 'max_clusters' should be at least 1, but got {max_clusters!r}."
        )
    if tol_mode not in ("relative", "per_sample"):
        raise ValueError(
            f"The parameter 'tol_mode' should be 'relative' or 'per_sample', but got {tol_mode!r}."
        )
    if refine_passes is not None and int(refine_passes) < 1:
        raise ValueError(
            f"The parameter 'refine_passes' should be at least 1, but got {refine_passes!r}."
        )
    if cell_size is not None and (int(cell_size) != cell_size or int(cell_size) < 1):
        raise ValueError(
            f"The parameter 'cell_size' should be an integer >= 1, but got {cell_size!r}."
        )
    everything = x
    if fit_rows is not None:
        rows = np.unique(np.asarray(fit_rows))
        if not rows.size or not np.issubdtype(rows.dtype, np.integer) or rows[0] < 0 \
                or rows[-1] >= len(x):
            raise ValueError(f"The parameter 'fit_rows' should hold row indices 0 .. "
                             f"{len(x) - 1}, but got {fit_rows!r}.")
        x = x[rows]
        if init is not None:
            init = np.asarray(init, dtype=float)[:, rows] if np.ndim(init) == 2 else init
    with stage("vdp_design"):
        design = _vb.Design(x)
        search_design, cell = design, None
        if cell_size is not None:
            cell, n_cells = kd_cells(x, int(cell_size))
            search_design = _vb.Design.cells(design, cell, n_cells)
    search = _split.Search(
        design=search_design,
        prior=prior.shifted(design.offset),
        tol=check_positive("tol", tol),
        split_iterations=int(check_positive("split_iterations", split_iterations, strict=False)),
        prune=check_positive("prune", prune, strict=False),
        min_split_count=check_positive("min_split_count", min_split_count, strict=False),
        max_clusters=None if max_clusters is None else int(max_clusters),
        max_iter=None if max_iter is None else int(check_positive("max_iter", max_iter)),
        per_sample=tol_mode == "per_sample",
    )
    start = np.ones((1, search_design.n)) if init is None else \
        _start(init, len(x), cell, search_design.n)
    with stage("vdp_search"):
        state, f_last = _model_search(search, start)
    if cell is not None:
        passes = None if refine_passes is None else int(refine_passes)
        with stage("vdp_refine"):
            state, f_last = _refine(design, state.q[:, cell], search, passes)
    if fit_rows is not None:
        with stage("vdp_assign"):
            q, f_data = _vb.e_step(_vb.Design(everything, offset=design.offset), state.post)
        state = dataclasses.replace(state, q=q)
        f_last = f_data + state.post.kl
    post = state.post
    return ordered_fit(
        state.q,
        post.means + design.offset,
        post.iw / post.nu[:, None, None],
        post.log_weights,
        post.nu,
        post.beta,
        free_energy=f_last,
        n_iter=search.n_iter,
        converged=state.converged,
        backend="vdp",
        keep_responsibilities=True,
    )


def _start(init: np.ndarray, n: int, cell: np.ndarray | None, n_rows: int) -> np.ndarray:
    """Starting responsibilities (K, rows): ``init`` checked, per cell the mean of its
    samples' with cells."""
    q = np.asarray(init, dtype=float)
    if q.ndim != 2 or q.shape[1] != n or not q.shape[0] or not np.isfinite(q).all() \
            or (q < 0).any():
        raise ValueError(f"The parameter 'init' should be non-negative responsibilities of "
                         f"shape (K, {n}), but got shape {q.shape}.")
    if cell is None:
        return q
    counts = np.bincount(cell, minlength=n_rows).astype(float)
    return np.stack([np.bincount(cell, row, n_rows) for row in q]) / counts


def _refine(
    design: _vb.Design, q: np.ndarray, search: _split.Search, passes: int | None
) -> tuple[_vb.VbemResult, float]:
    """VBEM on every sample from the cells' tied responsibilities (no splits), then prune."""
    max_iter = search.max_iter if passes is None else passes - 1
    state = _vb.vbem(design, q, search.prior, tol=search.tol, max_iter=max_iter,
                     per_sample=search.per_sample)
    search.n_iter += state.n_iter
    if passes is None:
        _warn_unconverged(state, search, stacklevel=5)
    return _split.prune(state, search), state.free_energy


def _warn_unconverged(state: _vb.VbemResult, search: _split.Search, stacklevel: int) -> None:
    if not state.converged:
        from sklearn.exceptions import ConvergenceWarning  # heavy: only when warning

        warnings.warn(
            f"VBEM stopped after {state.n_iter} passes without reaching "
            f"{'|dF| / N' if search.per_sample else '|dF/F|'} <= {search.tol:g}; "
            "raise max_iter or tol.",
            ConvergenceWarning,
            stacklevel=stacklevel,
        )


def _model_search(search: _split.Search, q: np.ndarray) -> tuple[_vb.VbemResult, float]:
    """libcluster ``cluster()``: VBEM, prune, greedy split; until no split is accepted."""
    while True:
        state = _vb.vbem(search.design, q, search.prior, tol=search.tol,
                         max_iter=search.max_iter, per_sample=search.per_sample)
        search.n_iter += state.n_iter
        _warn_unconverged(state, search, stacklevel=5)
        f_model = state.free_energy
        state = _split.prune(state, search)
        accepted = _split_greedy(state, f_model, search)
        log.debug("VDP: %d clusters, F = %.10g", state.post.counts.size, f_model)
        if accepted is None:
            return state, f_model
        q = accepted.q


def _split_order(state: _vb.VbemResult, search: _split.Search) -> list[int]:
    """Candidates by (tally ascending, approximate free-energy contribution descending).

    The contribution of cluster k is KL_k - sum_n q_nk (E[log pi_k] + E[log N(x_n | k)]), with
    the weights recomputed after pruning (libcluster split_gr).
    """
    post = state.post
    joint = _vb.expected_loglike(search.design, post)  # sums over a cell's samples
    weights = search.design.weights
    joint += post.log_weights[:, None] if weights is None else np.outer(post.log_weights, weights)
    contribution = post.kl_clusters - np.einsum("kn,kn->k", state.q, joint)
    return _split.candidates(contribution, search)


def _split_greedy(
    state: _vb.VbemResult, f_model: float, search: _split.Search
) -> _vb.VbemResult | None:
    """libcluster ``split_gr``: the first split of lower free energy, or None."""
    for k in _split_order(state, search):
        search.tally[k] += 1
        if state.post.counts[k] < search.min_split_count:
            continue
        candidate = _try_split(state, k, search)
        if candidate is None:
            continue
        f_split = candidate.free_energy
        per = search.design.total if search.per_sample else None
        if f_split < f_model and _vb.change(f_model, f_split, per) > search.tol:
            search.tally[k] = 0
            return candidate
    return None


def _try_split(state: _vb.VbemResult, k: int, search: _split.Search) -> _vb.VbemResult | None:
    """Split cluster k by the sign of the projection on its principal axis, refine, re-fit."""
    design = search.design
    moved = _split.propose(state.q, state.post, k, search)
    if moved is None:
        return None
    # Hard move (libcluster auglabels): samples whose refined second side wins take all of
    # their cluster-k responsibility to a new last column.
    q_aug = np.vstack([state.q, np.zeros((1, design.n))])
    q_aug[-1, moved] = state.q[k, moved]
    q_aug[k, moved] = 0.0
    full = _vb.vbem(design, q_aug, search.prior, tol=search.tol, max_iter=1,
                    per_sample=search.per_sample)
    search.n_iter += full.n_iter
    search.n_full_trials += 1
    # libcluster checks every cluster here, not only the two halves (anyempty).
    if (full.post.counts <= 1).any():
        return None
    return full
