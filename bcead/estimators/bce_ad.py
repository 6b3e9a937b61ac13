"""BCE-AD: BCE over the augmented data space (Watson et al., the paper this project reproduces).

Every robust iteration: augment the residuals with metadata ``[rho, Phi, elevation, azimuth,
signal strength]`` (absent features skipped: no Phi without phase, no SS without C/N0; the
azimuth, a circular quantity, as its (sin, cos) pair: 359 and 1 deg are neighbours),
standardise, select features anew with MCFS (:func:`bcead.learn.mcfs`, on a neighbour graph
connected by construction), cluster the selected features with the DP-GMM, then compute each
cluster's mean and covariance in the RESIDUAL domain from the measurements assigned to it, and
use those as the new noise model (paper.md loop e-f).

Feature states, per iteration (history key ``feature_states``): ``mcfs`` (chosen by MCFS),
``forced`` (not chosen, but clustered on because ``bce_ad.keep_residuals`` keeps the residual
features) or ``unused``. The history also records the MCFS ``scores`` and the graph
(``graph_components``, ``graph_eigenvalues``, ...).

Controls (``bce_ad.controls``, on by default): every iteration also scores two columns without
any error information, i.i.d. noise and a random constant per satellite
(:func:`control_columns`, seeded), by the same eigenvectors in a regression beside the
features (``control_scores``; the features' scores in that regression:
``scores_with_controls``). They are never clustered on and, unless ``bce_ad.mcfs.selection``
is ``controls`` (a feature must beat them), they do not change the selection: a feature that
scores no better than a satellite's random constant is chosen for how it labels the satellite
tracks, not for what it says about the errors. ``bce_ad.mcfs.graph: residuals`` builds MCFS's
graph from the residual features alone, so that the metadata are scored by how well they
explain the residuals' structure (the residual features themselves are then not scored, score
None, and always clustered on: ``forced``); ``bce_ad.mcfs.n_clusters_rule: eigengap`` chooses
K by the eigengap.

Tiny clusters: the residual statistics are the Gauss-Wishart posterior with the members' mean
a-priori covariance as prior guess worth ``bce_ad.prior_count`` (nu0) measurements and a mean
shrunk toward 0 by ``bce_ad.mean_count`` (beta0) pseudo-counts,
``mu = N xbar / (beta0 + N)``, ``S = (nu0 S0 + scatter + beta0 N / (beta0 + N) xbar xbar') /
(nu0 + N)``: a one-member cluster gets about the a-priori model, a large one its sample moments
(libcluster's reporting convention with a physically scaled prior instead of ``D I``). Clusters
no measurement is assigned to are dropped (labels renumbered), so no empty cluster reaches the
noise model or any output. Optionally (``bce_ad.redundancy: cluster``) the sample part of each
covariance is divided by the cluster's mean redundancy (:mod:`bcead.estimators._redundancy`).

Clustering: ``bce_ad.vdp`` (the paper's truncation level M* and the kd-tree acceleration of the
VDP it cites), the backend of ``bce.clustering``; iterations: ``bce.max_iterations``,
``bce_ad.stopping`` (else ``bce.stopping``) on the cost ``bce_ad.cost`` (the NLL by default, in
every preset: BCE-AD has no public code whose cost quirk to follow).
"""

from __future__ import annotations

from dataclasses import dataclass
from time import perf_counter

import numpy as np

from bcead.core.problem import Problem
from bcead.core.solve import Solution
from bcead.estimators.bce import BCE, summary
from bcead.estimators.sections import BCEADSettings
from bcead.timing import stage

RESIDUAL_FEATURES = ("rho", "phi")
CONTROL_FEATURES = ("noise", "satellite")
"""Control columns scored beside the features (``bce_ad.controls``): i.i.d. standard normal
noise per measurement, a standard normal constant per satellite."""
CIRCULAR_FEATURES = ("azimuth",)
"""Features in degrees on a circle: they enter as their (sin, cos) pair."""
FEATURE_STATES = ("mcfs", "forced", "unused")


@dataclass(frozen=True)
class Features:
    """The augmented data: ``data`` (N, C) columns, one ``names`` entry per feature and the
    feature index of every column (``groups``, (C,)); a circular feature has two columns."""

    data: np.ndarray
    names: list[str]
    groups: np.ndarray

    def columns(self, features: np.ndarray) -> np.ndarray:
        """Column mask of the feature indices ``features``."""
        return np.isin(self.groups, features)


def augmented_features(problem: Problem, residuals: np.ndarray, wanted: tuple[str, ...]
                       ) -> Features:
    """The candidate features present in the problem; metadata NaNs are filled with the
    feature's median (circular features with their circular mean direction)."""
    model = problem.model
    columns = {"rho": residuals[:, 0],
               "phi": residuals[:, 1] if residuals.shape[1] > 1 else None,
               "elevation": model.elevation, "azimuth": model.azimuth, "snr": model.snr}
    names, data, groups = [], [], []
    for name in wanted:
        col = columns.get(name)
        if col is None or not np.isfinite(col).any():
            continue
        parts = _circular(col) if name in CIRCULAR_FEATURES else \
            [np.where(np.isfinite(col), col, np.nanmedian(col))]
        data += parts
        groups += [len(names)] * len(parts)
        names.append(name)
    return Features(np.stack(data, axis=1), names, np.asarray(groups, dtype=np.intp))


def _circular(degrees: np.ndarray) -> list[np.ndarray]:
    """(sin, cos) of an angle in degrees; NaNs take the circular mean direction."""
    rad = np.radians(degrees)
    ok = np.isfinite(rad)
    mean = np.arctan2(np.sin(rad[ok]).mean(), np.cos(rad[ok]).mean())
    rad = np.where(ok, rad, mean)
    return [np.sin(rad), np.cos(rad)]


def standardize(X: np.ndarray, how: str, groups: np.ndarray | None = None) -> np.ndarray:
    """Per-column ``zscore`` / ``robust`` (median, 1.4826 MAD) scaling, or ``none``.

    The columns of one group (a circular feature's sin and cos) are centred each and share one
    scale, the root mean square of their scales, so distances on the circle are kept.
    """
    if how == "none":
        return X
    if how == "robust":
        centre = np.median(X, axis=0)
        scale = 1.4826 * np.median(np.abs(X - centre), axis=0)
        scale = np.where(scale > 0, scale, X.std(axis=0))
    else:
        centre, scale = X.mean(axis=0), X.std(axis=0)
    if groups is not None:
        scale = np.sqrt(np.bincount(groups, scale**2) / np.bincount(groups))[groups]
    return (X - centre) / np.where(scale > 0, scale, 1.0)


def control_columns(satellites: np.ndarray, seed: int) -> np.ndarray:
    """(N, 2) control columns of :data:`CONTROL_FEATURES`: standard normal noise per
    measurement, and one standard normal value per satellite (drawn in the sorted order of
    the satellite names), from their own generator seeded with ``seed``."""
    rng = np.random.default_rng([int(seed), 0xC0])
    names, which = np.unique(np.asarray(satellites).astype(str), return_inverse=True)
    noise = rng.standard_normal(len(which))
    constant = rng.standard_normal(len(names))[which]
    return np.column_stack([noise, constant])


def drop_empty(labels: np.ndarray, n_clusters: int) -> tuple[np.ndarray, np.ndarray]:
    """Labels renumbered over the clusters that have a member, and the indices of those
    clusters (ascending; a fitted cluster no measurement is assigned to is dropped)."""
    labels = np.asarray(labels, dtype=np.int64)
    keep = np.flatnonzero(np.bincount(labels, minlength=n_clusters) > 0)
    index = np.full(max(n_clusters, 1), -1, dtype=np.int64)
    index[keep] = np.arange(len(keep))
    return index[labels], keep


def feature_states(names: list[str], chosen: np.ndarray, forced: np.ndarray) -> dict[str, str]:
    """``mcfs`` / ``forced`` / ``unused`` per feature name (indices into ``names``)."""
    return {name: "mcfs" if j in chosen else "forced" if j in forced else "unused"
            for j, name in enumerate(names)}


def residual_statistics(residuals: np.ndarray, labels: np.ndarray, n_clusters: int,
                        prior_cov: np.ndarray, settings: BCEADSettings,
                        redundancy: np.ndarray | None = None
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per-cluster mean (K, d), covariance (K, d, d) and member count (K,) in residual units.

    ``redundancy`` (K, d), optional: each cluster's mean redundancy per observable; the sample
    part of the covariance (scatter and mean term, not the prior) is divided by
    sqrt(r_k r_l) element by element. Every cluster must have a member (:func:`drop_empty`).
    """
    d = residuals.shape[1]
    counts = np.bincount(labels, minlength=n_clusters).astype(float)
    if not (counts > 0).all():
        raise ValueError("residual_statistics needs a member in every cluster (drop_empty)")
    sums = np.stack([np.bincount(labels, residuals[:, i], n_clusters) for i in range(d)], 1)
    xbar = sums / counts[:, None]
    outer = np.einsum("ni,nj->nij", residuals, residuals).reshape(len(labels), d * d)
    second = np.stack([np.bincount(labels, outer[:, k], n_clusters) for k in range(d * d)], 1)
    scatter = second.reshape(n_clusters, d, d) - counts[:, None, None] * np.einsum(
        "ki,kj->kij", xbar, xbar)
    s0 = np.stack([np.bincount(labels, prior_cov.reshape(len(labels), d * d)[:, k], n_clusters)
                   for k in range(d * d)], 1).reshape(n_clusters, d, d) / counts[:, None, None]
    nu0, beta0 = settings.prior_count, settings.mean_count
    shrink = (beta0 * counts / (beta0 + counts))[:, None, None]
    sample = scatter + shrink * np.einsum("ki,kj->kij", xbar, xbar)
    if redundancy is not None:
        sample = sample / np.sqrt(np.einsum("ki,kj->kij", redundancy, redundancy))
    cov = (nu0 * s0 + sample) / (nu0 + counts)[:, None, None]
    means = counts[:, None] * xbar / (beta0 + counts)[:, None]
    return means, cov, counts


class BCEAD(BCE):
    """BCE whose partition comes from MCFS-selected augmented features (settings ``bce_ad``)."""

    name = "bce-ad"
    family = "paper"
    description = (
        "BCE over residuals augmented with elevation, azimuth and C/N0, features chosen anew each"
        " iteration by MCFS")
    source = "Watson, Gross, Taylor, Leishman, BCE-AD (paper-bce-ad.tex)"

    def _stopping(self) -> str:
        """``bce_ad.stopping``, else ``bce.stopping``."""
        return self.settings_.bce_ad.stopping or self.settings_.bce.stopping

    def _cost(self) -> str:
        """``bce_ad.cost``: the cost the stopping rule compares."""
        return self.settings_.bce_ad.cost

    def _partition(self, problem: Problem, solution: Solution, data: np.ndarray, times: dict
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict]:
        s, seed = self.settings_.bce_ad, self.settings_.seed
        t0 = perf_counter()
        with stage("scaling"):
            feats = augmented_features(problem, data, s.features)
            z = standardize(feats.data, s.standardize, feats.groups)
        sel, chosen, forced = self._select(problem, feats, z)
        used = np.union1d(chosen, forced).astype(np.intp)
        times["features"] = perf_counter() - t0
        t1 = perf_counter()
        fit = self._cluster(z[:, feats.columns(used)], self.settings_.bce.clustering, s.vdp)
        labels, keep = drop_empty(fit.labels, fit.n_components)
        times["clustering"] = perf_counter() - t1
        redundancy = None
        if s.redundancy == "cluster":
            from bcead.estimators._redundancy import cluster_redundancy

            t2 = perf_counter()
            with stage("redundancy"):
                redundancy = cluster_redundancy(problem, solution, labels, len(keep),
                                                s.redundancy_probes, seed)
            times["residuals"] = times.get("residuals", 0.0) + perf_counter() - t2
        with stage("reweight"):
            means, covs, counts = residual_statistics(data, labels, len(keep),
                                                      problem.apriori.cov, s, redundancy)
        info = summary(means, covs, counts, np.asarray(fit.weights)[keep])
        info.update(selected=[feats.names[j] for j in used], features=feats.names,
                    feature_states=feature_states(feats.names, chosen, forced),
                    scores=sel.scores.tolist(), free_energy=float(fit.free_energy),
                    clustered_rows=self._clustered_rows,
                    graph_components=int(sel.n_graph_components),
                    graph_knn_components=int(sel.n_knn_components),
                    graph_bridges=int(sel.n_bridges),
                    graph_eigenvalues=sel.eigenvalues.tolist(),
                    graph_bandwidth=None if np.isnan(sel.bandwidth) else float(sel.bandwidth))
        if len(sel.control_scores):
            info.update(control_scores=dict(zip(CONTROL_FEATURES,
                                                sel.control_scores.tolist(), strict=True)),
                        scores_with_controls=sel.scores_with_controls.tolist())
        if redundancy is not None:
            info["redundancy"] = redundancy.tolist()
        return labels, means, covs, info

    def _select(self, problem: Problem, feats: Features, z: np.ndarray):
        """MCFS on the standardised features (with the control columns, on the graph of
        ``bce_ad.mcfs.graph``): the selection, the features it chose and those forced in by
        ``keep_residuals`` or the residual graph (feature indices)."""
        from bcead.learn.mcfs import mcfs

        s, seed = self.settings_.bce_ad, self.settings_.seed
        m = s.mcfs
        controls = None
        if s.controls or m.selection == "controls":
            controls = control_columns(self._satellites[problem.layout.rows], seed)
        graph = None
        if m.graph == "residuals":
            residual = [j for j, name in enumerate(feats.names) if name in RESIDUAL_FEATURES]
            graph = np.flatnonzero(np.isin(feats.groups, residual))
        sel = mcfs(z, m, groups=feats.groups, random_state=seed, controls=controls,
                   graph_columns=graph)
        chosen = np.asarray(sel.selected, dtype=np.intp)
        wanted = [j for j, name in enumerate(feats.names) if name in RESIDUAL_FEATURES] \
            if s.keep_residuals or m.graph == "residuals" else []
        if not len(chosen) and not wanted:  # every score 0: cluster on the best anyway
            wanted = [int(np.argmax(np.nan_to_num(sel.scores, nan=-1.0)))]
        forced = np.setdiff1d(np.asarray(wanted, dtype=np.intp), chosen)
        return sel, chosen, forced
