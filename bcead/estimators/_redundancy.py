"""Local redundancy of every measurement, for the optional redundancy correction of BCE-AD.

A least-squares residual understates its measurement's error where the fit absorbs it: with the
design A (measurements x variables), weights W and normal matrix N = A' W A + priors, the
residual covariance is R Sigma with R = I - A N^-1 A' W, and r_i = 1 - h_ii (h_ii the diagonal
of A N^-1 A' W, per observable) is the measurement's local redundancy (Foerstner 1979). The sum
of the squared residuals of a group of measurements estimates its variance times the group's
summed redundancy, so the group's variance is its residuals' second moment divided by the mean
redundancy (Helmert's variance components, Koch, Parameter Estimation and Hypothesis Testing in
Linear Models, sec. 3.6).

h_ii are estimated without forming N^-1: Hutchinson's estimator diag(S) = E[v * (S v)] for
Rademacher probes v (fixed seed) on the symmetric S = W^1/2 A N^-1 A' W^1/2 (same diagonal for
uncorrelated observables; its probe variance, sum_j S_ij^2 <= S_ii, stays small where the
oblique A N^-1 A' W would mix the code rows with the phase rows 1600 times heavier), each probe
one back-substitution with the factor of N at the solution (the problem's CHOLMOD backend). The
per-cluster means average the probes over the members, so their error falls with the cluster
size.
"""

from __future__ import annotations

import numpy as np

from bcead.core.assemble import LinearSystem
from bcead.core.problem import Problem
from bcead.core.solve import Solution, SparseBackend

MIN_REDUNDANCY = 0.05
"""Floor of a cluster's mean redundancy (a cluster the fit absorbs almost entirely would
otherwise get an unbounded covariance)."""


def leverages(problem: Problem, solution: Solution, n_probes: int, seed: int) -> np.ndarray:
    """(N, d) Hutchinson estimate of h_ii = diag(W^1/2 A N^-1 A' W^1/2) at ``solution``."""
    normal, layout = problem.normal, problem.layout
    info, x = solution.weighting.info, solution.x
    n, d = solution.r.shape
    backend = _factorised(problem, LinearSystem(solution.H, np.zeros((n, d)), info, x))
    prior_gradient = normal.prior_gradient(x)
    design = normal.design(solution.H)
    root, inverse_root = _roots(info)
    rng = np.random.default_rng(seed)
    total = np.zeros((n, d))
    for _ in range(int(n_probes)):  # one back-substitution per probe
        v = rng.choice([-1.0, 1.0], size=(n, d))
        e = np.einsum("nij,nj->ni", inverse_root, v)
        # gradient() is -A' W e - grad(prior): with e = W^-1/2 v, A' W^1/2 v
        rhs = -(normal.gradient(LinearSystem(solution.H, e, info, x)) + prior_gradient)
        step = _apply(design, layout, backend.back_substitute(rhs))
        total += v * np.einsum("nij,nj->ni", root, step)
    return total / int(n_probes)


def _roots(info: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Symmetric W^1/2 and W^-1/2 of a stack of SPD weight matrices."""
    vals, vecs = np.linalg.eigh(info)
    root = np.einsum("nij,nj,nkj->nik", vecs, np.sqrt(vals), vecs)
    inverse_root = np.einsum("nij,nj,nkj->nik", vecs, 1.0 / np.sqrt(vals), vecs)
    return root, inverse_root


def cluster_redundancy(problem: Problem, solution: Solution, labels: np.ndarray,
                       n_clusters: int, n_probes: int, seed: int) -> np.ndarray:
    """(K, d) mean redundancy 1 - h_ii of each cluster's members, floored at MIN_REDUNDANCY."""
    h = leverages(problem, solution, n_probes, seed)
    counts = np.bincount(labels, minlength=n_clusters).astype(float)
    sums = np.stack([np.bincount(labels, h[:, k], n_clusters) for k in range(h.shape[1])], 1)
    mean_h = sums / np.maximum(counts, 1.0)[:, None]
    return np.maximum(1.0 - mean_h, MIN_REDUNDANCY)


def _factorised(problem: Problem, system: LinearSystem):
    """A backend holding the factor of N at ``system`` (the problem's, if it is CHOLMOD)."""
    backend = problem.backend
    if not isinstance(backend, SparseBackend):
        backend = SparseBackend(problem.normal,
                                problem.layout.ordering(problem.settings.solver.ordering))
    backend.factorize(problem.normal.matrix(system))
    return backend


def _apply(design: np.ndarray, layout, delta: np.ndarray) -> np.ndarray:
    """(N, d) A delta: every measurement's rows over its epoch state (and ambiguity)."""
    local = delta[layout.epoch_cols()]
    if layout.dim == 2:
        local = np.concatenate([local, delta[layout.amb_cols()][:, None]], axis=1)
    return np.einsum("ndl,nl->nd", design, local)
