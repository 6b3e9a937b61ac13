"""The defaults of :mod:`bcead.learn`: the DP-GMM priors and search (:class:`VDPSettings`) and
the multi-cluster feature selection (:class:`MCFSSettings`), as documented settings sections.

``fit_vdp`` / ``fit_sklearn`` take their defaults from :class:`VDPSettings` and ``mcfs`` takes a
:class:`MCFSSettings` whole (one home for each default); BCE and BCE-AD use them as the sections
``bce.vdp``, ``bce_ad.vdp`` and ``bce_ad.mcfs`` of :class:`bcead.settings.Settings`.
"""

from __future__ import annotations

from dataclasses import dataclass

from bcead.fields import Validated
from bcead.fields import field_ as _f
from bcead.sources import BCE_TEST, BCE_VDP

__all__ = ["MCFSSettings", "VDPSettings"]



@dataclass(frozen=True)
class VDPSettings(Validated):
    """Variational DP-GMM priors, passed by name to bcead.learn.vdp.fit_vdp / fit_sklearn
    (libcluster's defaults, [BCE] 3rdparty/LibCluster/src/cluster.cpp)."""

    alpha: float = _f(1.0, "DP concentration: sticks Beta(1, alpha)", source=f"{BCE_VDP}",
                      low=1e-12)
    beta0: float = _f(1.0, "prior pseudo-count of the cluster means (m0 = 0)",
                      source=f"{BCE_VDP}", low=1e-12)
    nu0: float | None = _f(None, "Wishart degrees of freedom (None = D)", source=f"{BCE_VDP}",
                           low=1e-12)
    w0_inv_scale: float = _f(1.0, "clusterprior c: W0^-1 = nu0 * c * I in data units",
                             "data unit^2", f"{BCE_VDP}", low=1e-12)
    tol: float = _f(1e-5, "VBEM convergence and split acceptance: |dF/F| (tol_mode "
                    "'relative') or |dF| / N nats (tol_mode 'per_sample')", source=f"{BCE_VDP}",
                    low=1e-15)
    tol_mode: str = _f("per_sample", "'relative': |dF/F| <= tol (libcluster); 'per_sample': "
                       "|dF| <= tol * N. The zero of F moves with the data units (N D log unit), "
                       "so the relative tests depend on the units and grow arbitrarily strict "
                       "where F crosses 0 (replay drive 2 lq, bce-ad iteration 6, F = 4918 on "
                       "1.1e5 x 5: 472 passes, 8.1 s; per sample: 397, 4.0 s)",
                       choices=("relative", "per_sample"))
    split_iterations: int = _f(15, "refinement passes of a candidate split", source=f"{BCE_VDP}",
                               low=0)
    prune: float = _f(0.1, "drop clusters with expected count below this", source=f"{BCE_VDP}",
                      low=0.0)
    min_split_count: float = _f(4.0, "never split clusters smaller than this",
                                source=f"{BCE_VDP}", low=0.0)
    max_clusters: int | None = _f(None, "cap on clusters (None = unbounded, libcluster)", low=1)
    cell_size: int | None = _f(32, "model search on kd-tree leaves of at most this many "
                               "measurements whose responsibilities are tied (the accelerated "
                               "VDP: exact statistics, an upper bound of the free energy, about "
                               "N/cell_size rows per pass), then a VBEM over every measurement; "
                               "None = one row per measurement, libcluster pass for pass (a "
                               "search to K clusters costs O(K^2 N)). Replay drive 3 hq, 1.4e5 "
                               "residuals: first BCE iteration 9.8 -> 2.8 s, later 3.3 -> 0.6 s; "
                               "free energy 0.2599-0.2604 vs 0.2600-0.2606 nats per residual on "
                               "three 99 % subsamples. Smaller leaves tighten the bound at a "
                               "proportional cost", low=1, source="Kurihara et al. NIPS 2006")
    refine_passes: int | None = _f(None, "full-data VBEM passes after a cell search (None = "
                                   "until tol: the model is a VBEM fixed point of all "
                                   "measurements, as libcluster's)", low=1)
    n_components: int = _f(20, "truncation of the 'sklearn' backend", source="algorithms.md 1",
                           low=1)
    max_samples: int | None = _f(None, "fit the model (search and refinement) on a subsample "
                                 "of at most this many measurements, every k-th of each "
                                 "satellite in time, and assign every measurement by one "
                                 "E-step of that model; None = fit on all", low=10)
    warm_start: bool = _f(False, "start every robust iteration's model search from the "
                          "previous iteration's responsibilities (its clusters, then VBEM, "
                          "prune and greedy splits as usual) instead of from one cluster "
                          "(libcluster); 'vdp' backend only", source="Kurihara et al. NIPS 2006")


@dataclass(frozen=True)
class MCFSSettings(Validated):
    """Multi-cluster feature selection (Cai, Zhang, He 2010) by bcead.learn.mcfs.mcfs, anew in
    every iteration (the paper gives neither K nor d: chosen here, algorithms.md 2)."""

    n_clusters: int = _f(10, "K cluster eigenvectors of the kNN graph. Every satellite's track is "
                         "a near-separate group of the augmented data (8-12 in view), and the "
                         "lowest eigenvectors of the connected graph are their indicators, "
                         "explained by elevation and azimuth: K must exceed the number of track "
                         "groups for any other structure (C/N0 bands, residual faults) to be "
                         "scored. K = 3 (the 2-4 residual clusters the authors' VDP found at "
                         "iteration 0) saw the tracks only: C/N0 was never chosen on the "
                         "synthetic NLOS problems of bcead/problems.py, and bce-ad "
                         "lost its lead over bce there (mean error 7.2 against 4.4 m)",
                         source=f"{BCE_TEST}; tests/test_estimators_robust.py", low=1)
    n_features: int = _f(3, "d non-zero LARS coefficients per eigenvector (both residuals plus "
                         "one metadata feature); 'top' keeps d", low=1)
    n_neighbors: int = _f(5, "p of the p-nearest-neighbour graph", source="Cai et al. 2010",
                          low=1)
    kernel: str = _f("heat", "graph weights: 'heat' exp(-d^2/t), 'binary' or 'cosine'",
                     source="algorithms.md 2", choices=("heat", "binary", "cosine"))
    bandwidth: float | None = _f(None, "heat-kernel t (None = mean squared neighbour distance); "
                                 "with connect 'mst' raised where the longest edge would fall "
                                 "below 1e-6", "std units^2", low=1e-12)
    selection: str = _f("threshold", "'threshold': score >= threshold * best (count varies per "
                        "iteration, as in the paper's tables); 'support': every feature with a "
                        "non-zero LARS coefficient; 'top': the d best (MCFS paper); 'controls': "
                        "'threshold' in the regression beside the control columns (bce-ad's "
                        "noise and satellite constant), and the feature must beat the best "
                        "control's score (random probes, Stoppiglia et al., JMLR 3, 2003)",
                        choices=("threshold", "support", "top", "controls"))
    threshold: float = _f(0.1, "relative score cut of 'threshold' and 'controls'", low=0.0,
                          high=1.0)
    max_samples: int | None = _f(20000, "seeded subsample of rows for the graph (None = all; "
                                 "graph and eigensolver grow faster than the rows; at 2e4 rows "
                                 "MCFS takes 1-2.7 s per iteration, replayed drives)", low=10)
    connect: str = _f("mst", "'mst': the p-NN graph plus the edges of a Euclidean minimum "
                      "spanning tree between its components (connected by construction; a heat "
                      "bandwidth that would leave an edge below 1e-6 is raised). 'none': the "
                      "plain p-NN graph, which on GNSS metadata falls apart into groups of "
                      "satellite tracks (replayed drive 1 lq, paper model: 30 components on "
                      "2e4 rows) whose indicators, ordered by size, replace the eigenvectors "
                      "(a warning is logged)", source="von Luxburg 2007, sec. 8.1",
                      choices=("mst", "none"))
    graph: str = _f("augmented", "columns bce-ad builds the graph (and so the eigenvectors) "
                    "on: 'augmented' every candidate feature (paper: metadata is scored by how "
                    "it splits the satellite tracks); 'residuals' the residual features only "
                    "(rho, Phi: metadata is scored by how well it explains the residuals' "
                    "structure); every feature stays a candidate of the regression",
                    source="Cai, Zhang, He, KDD 2010, sec. 3", choices=("augmented", "residuals"))
    n_clusters_rule: str = _f("fixed", "'fixed': K = n_clusters; 'eigengap': K before the "
                              "largest gap of log lambda among the n_clusters + 1 smallest "
                              "non-trivial eigenvalues of the graph Laplacian (1 <= K <= "
                              "n_clusters; on a log scale because these spectra span decades, "
                              "where the absolute gap always falls at the cap)",
                              source="von Luxburg, Stat. Comput. 17, 2007, sec. 8.3",
                              choices=("fixed", "eigengap"))
