"""The one documented configuration of estimation (every parameter of every estimator).

Nested frozen dataclasses; every field carries its unit, meaning and source in its metadata, so
:func:`settings_table` renders the reference documentation and :meth:`Settings.from_mapping`
checks a YAML/JSON mapping against it (unknown key or bad value -> :class:`InputError` naming the
key path). Defaults are the authors' values where their code has one (reference-implementation.md
sections 3-4, cited per field) and otherwise chosen from principle (documented per field). Quirks of
the authors' code are explicit switches whose defaults are the CORRECT behaviour; the ``authors``
preset (:data:`PRESETS`) switches every quirk to the authors' behaviour for the paper reproduction.

Examples
--------
>>> s = Settings.from_mapping({"preset": "authors", "bce": {"max_iterations": 5}})
>>> s.model.mode, s.bce.mean_sign, s.bce.max_iterations
('paper', 'authors', 5)
>>> Settings.from_mapping(s.to_dict()) == s
True
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from os import PathLike

from bcead.errors import InputError
from bcead.fields import Validated, build, fields_table, merge, to_plain
from bcead.fields import field_ as _f

RI = "reference-implementation.md"


@dataclass(frozen=True)
class ModelSettings(Validated):
    """Measurement model and state layout."""

    mode: str = _f("standard", "'paper': the authors' linear model at the fixed nominal point "
                   "(table.attrs['nominal']); 'standard': nonlinear ranges relinearised at every "
                   "iteration, true elevation, bcead.obs corrections; works on any table",
                   source=f"{RI} 3.1-3.5", choices=("paper", "standard"))
    systems: tuple[str, ...] | None = _f(None, "constellation letters to use, first = clock "
                                         "reference; None = every system in the table (GPS first)")
    use_phase: bool = _f(True, "use the carrier phase where the table has it (one float "
                         "ambiguity per arc); rows without phase are then dropped")
    tropo_state: bool = _f(True, "estimate a residual zenith troposphere per epoch (always on in "
                           "the paper model)", source=f"{RI} 3.1")
    min_elevation_deg: float = _f(0.0, "extra elevation mask on top of the table's", "deg",
                                  low=-90.0, high=90.0)
    min_cn0_dbhz: float | None = _f(None, "C/N0 mask: drop measurements whose C/N0 is below "
                                    "this (rows without C/N0 are kept); None = no mask. Urban "
                                    "recordings: low C/N0 flags NLOS / multipath delays "
                                    "(docs/real_data.md)", "dB-Hz", low=0.0, high=100.0)
    init: str = _f("spp", "standard mode start: 'spp' = bcead.model.spp.solve_spp of the table, "
                   "'table' = the table's rx_x/y/z with a per-epoch median clock",
                   choices=("spp", "table"))
    sagnac: bool = _f(False, "standard mode: add the Earth-rotation term w_e (x_s y - y_s x) / c "
                      "to the range, for satellite positions NOT rotated into the receive-time "
                      "frame (the convention of gtsam's PseudorangeFactor / CarrierPhaseFactor); "
                      "bcead tables are already rotated (bcead.obs)")
    min_system_measurements: int = _f(100, "a constellation with fewer used measurements than "
                                      "this is dropped from the problem (log warning naming the "
                                      "system and count) instead of getting its own clock "
                                      "offset; 100 = e.g. 20 s of one satellite at 5 Hz, "
                                      "enough to pin a nearly constant offset", low=0)
    paper_elevation: str = _f("authors", "paper mode elevation: 'authors' e' = atan(sin e) "
                              "(calcEl quirk) or 'true' e", source=f"{RI} 3.2",
                              choices=("authors", "true"))
    paper_windup_m_per_rad: float = _f(0.017, "paper mode phase_c = phase - this * windup "
                                       "(authors' iono-free lambda/2pi, not L1's 0.0303)",
                                       "m/rad", f"{RI} 1.1")


@dataclass(frozen=True)
class NoiseSettings(Validated):
    """A-priori measurement noise (diagonal; range and phase uncorrelated)."""

    code_var_m2: float = _f(6.25, "pseudorange base variance (2.5 m)^2", "m^2",
                            f"{RI} 3.3 --rangeWeight 2.5", low=1e-12)
    phase_var_m2: float = _f(0.00390625, "carrier-phase base variance (6.25 cm)^2 (authors "
                             "square 2.5^2/100)", "m^2", f"{RI} 3.3 --phaseScale 100", low=1e-12)
    weighting: str = _f("inverse_sin", "variance = base * f: 'inverse_sin' f = 1/sin(e) (authors), "
                        "'inverse_sin2' 1/sin^2(e), 'cn0' 10^((cn0_ref - C/N0)/10), 'none' 1, "
                        "'source' the table's pr_variance for code (phase: inverse_sin)",
                        source=f"{RI} 3.3; algorithms.md 4",
                        choices=("inverse_sin", "inverse_sin2", "cn0", "none", "source"))
    cn0_ref_dbhz: float = _f(45.0, "C/N0 at which the 'cn0' weighting gives the base variance",
                             "dB-Hz")
    min_sin_elevation: float = _f(0.05, "floor of sin(e) in weighting and mapping (about 3 deg)",
                                  low=1e-6, high=1.0)


@dataclass(frozen=True)
class PriorSettings(Validated):
    """Priors: first epoch (about the start point), ambiguities, inter-system biases."""

    position_var_m2: float | None = _f(None, "first-epoch position variance per axis; None = 1 "
                                       "(authors, about the nominal point) in paper mode and no "
                                       "prior in standard mode (ranges and the random walk fix "
                                       "every epoch; a prior about a poor start would bias)",
                                       "m^2", f"{RI} 3.4", low=1e-12)
    clock_var_m2: float = _f(3e6, "first-epoch receiver clock variance", "m^2", f"{RI} 3.4",
                             low=1e-12)
    tropo_var_m2: float = _f(0.1, "first-epoch residual zenith tropo variance", "m^2",
                             f"{RI} 3.4", low=1e-12)
    isb_var_m2: float = _f(1e6, "first-epoch inter-system clock offset variance (weak)", "m^2",
                           low=1e-12)
    ambiguity_var_m2: float = _f(3e6, "float ambiguity prior variance about phase - code of the "
                                 "arc's first measurement", "m^2", f"{RI} 3.4", low=1e-12)


@dataclass(frozen=True)
class RandomWalkSettings(Validated):
    """Random walk between consecutive epochs: variance = q * dt (authors: (0.5, 1e3, 1e-3) x
    10 dt, i.e. per 0.1 s)."""

    position_m2_per_s: float = _f(5.0, "position random walk per axis (motion.model "
                                  "random_walk; constant_velocity replaces it)", "m^2/s",
                                  f"{RI} 3.4", low=1e-12)
    clock_m2_per_s: float = _f(1e4, "receiver clock random walk", "m^2/s", f"{RI} 3.4",
                               low=1e-12)
    tropo_m2_per_s: float = _f(1e-2, "residual zenith tropo random walk", "m^2/s", f"{RI} 3.4",
                               low=1e-12)
    isb_m2_per_s: float = _f(1e-3, "inter-system clock offset random walk (hardware delay, "
                             "nearly constant)", "m^2/s", low=1e-12)


@dataclass(frozen=True)
class MotionSettings(Validated):
    """How the receiver moves between consecutive epochs (the clock, tropo and inter-system
    offsets keep their random walk under both models)."""

    model: str = _f("random_walk", "'random_walk': position random walk of "
                    "random_walk.position_m2_per_s (the authors'); 'constant_velocity': "
                    "velocity states vx, vy, vz per epoch and white-noise acceleration "
                    "(cov of [p, v] over dt: S [[dt^3/3, dt^2/2], [dt^2/2, dt]] per axis), the "
                    "standard model of GNSS batch and filter estimation",
                    source=f"{RI} 3.4; Groves 2013 sec. 9.4.2.2",
                    choices=("random_walk", "constant_velocity"))
    acceleration_psd: float = _f(10.0, "constant_velocity: acceleration power spectral density "
                                 "S per ECEF axis. A car: accelerations of ~2 m/s^2 that change "
                                 "over ~2-3 s, S ~ sigma_a^2 tau ~ 10; Groves gives ~1 for a "
                                 "pedestrian or ship, 10 for a car, 100 for a military aircraft",
                                 "m^2/s^3", "Groves 2013 sec. 9.4.2.2", low=1e-12)
    velocity_var_m2_per_s2: float = _f(1e4, "constant_velocity: first-epoch velocity prior "
                                       "variance per axis about the start's finite-difference "
                                       "velocity, (100 m/s)^2: weak, only keeps the first "
                                       "velocity defined", "m^2/s^2", low=1e-12)


@dataclass(frozen=True)
class SolverSettings(Validated):
    """Gauss-Newton with Levenberg-Marquardt fallback over the sparse normal equations."""

    backend: str = _f("sparse", "'sparse': CHOLMOD on the fixed-pattern normal matrix; 'gtsam': "
                      "the same linearisation as gtsam JacobianFactors, gtsam elimination",
                      choices=("sparse", "gtsam"))
    ordering: str = _f("arc_end", "'arc_end': epochs in time order, each ambiguity right after "
                       "the last epoch of its arc (never first); 'auto': CHOLMOD AMD / gtsam "
                       "COLAMD", source="performance.md", choices=("arc_end", "auto"))
    max_iterations: int = _f(100, "linearisations per solve", source=f"{RI} 3.5", low=1)
    relative_tol: float = _f(1e-5, "stop when the cost decrease / cost <= this", source=f"{RI} 3.5",
                             low=0.0)
    absolute_tol: float = _f(1e-5, "stop when the cost decrease <= this", source=f"{RI} 3.5",
                             low=0.0)
    linearization_tol_m: float = _f(1e-6, "stop after an undamped step that changed no range's "
                                    "linearisation by more than this (|dp|^2 / 2r)", "m",
                                    low=0.0)
    lambda_initial: float = _f(1e-5, "LM damping after a rejected Gauss-Newton step",
                               source=f"{RI} 3.5", low=0.0)
    lambda_factor: float = _f(10.0, "LM damping growth per rejected step", source=f"{RI} 3.5",
                              low=1.0)
    lambda_max: float = _f(1e5, "give up when the damping exceeds this", source=f"{RI} 3.5",
                           low=0.0)


@dataclass(frozen=True)
class DCSSettings(Validated):
    """Dynamic covariance scaling (Agarwal et al. 2013) as gtsam's mEstimator.DCS."""

    c: float = _f(2.5, "kernel width Phi on the SQUARED whitened error (gtsam convention)",
                  source=f"{RI} 4.2 --kernelWidth 2.5", low=1e-12)
    block: bool = _f(True, "True: one weight per measurement from the [code, phase] whitened "
                     "norm^2 (authors); False: one weight per observable", source=f"{RI} 4.2")


@dataclass(frozen=True)
class MaxMixtureSettings(Validated):
    """Static two-component max-mixture (Olson & Agarwal 2013): inlier and null hypothesis."""

    null_scale: float = _f(1e-6, "w: null covariance = inlier covariance / w",
                           source=f"{RI} 4.3 --mixWeight 1e-6", low=1e-300, high=1.0)
    null_weight: float = _f(1e-6, "mixture weight of the null (inlier: 1 - this); 0 = never "
                            "null. With both 1e-6 the null wins beyond chi2 = 55 (2-D)",
                            low=0.0, high=0.5)
    null_hypothesis: str = _f("correct", "'correct': the larger weighted Gaussian density "
                              "(with log-det) wins; 'authors': the null is never selected "
                              "(their m^-1/2 'likelihood')", source=f"{RI} 4.3",
                              choices=("correct", "authors"))
    inlier: str = _f("apriori", "inlier covariance: 'apriori' (weighted as configured) or "
                     "'unweighted' (base variances, authors)", source=f"{RI} 4.3",
                     choices=("apriori", "unweighted"))
    warm_start: bool = _f(True, "start from the l2 solution (authors: from the initial values)",
                          source=f"{RI} 4.3")


@dataclass(frozen=True)
class VDPSettings(Validated):
    """Variational DP-GMM priors, passed by name to bcead.learn.vdp.fit_vdp / fit_sklearn
    (libcluster's defaults, reference-implementation.md 4.6)."""

    alpha: float = _f(1.0, "DP concentration: sticks Beta(1, alpha)", source=f"{RI} 4.6",
                      low=1e-12)
    beta0: float = _f(1.0, "prior pseudo-count of the cluster means (m0 = 0)",
                      source=f"{RI} 4.6", low=1e-12)
    nu0: float | None = _f(None, "Wishart degrees of freedom (None = D)", source=f"{RI} 4.6",
                           low=1e-12)
    w0_inv_scale: float = _f(1.0, "clusterprior c: W0^-1 = nu0 * c * I in data units",
                             "data unit^2", f"{RI} 4.6", low=1e-12)
    tol: float = _f(1e-5, "VBEM convergence and split acceptance: |dF/F| (tol_mode "
                    "'relative') or |dF| / N nats (tol_mode 'per_sample')", source=f"{RI} 4.6",
                    low=1e-15)
    tol_mode: str = _f("per_sample", "'relative': |dF/F| <= tol (libcluster); 'per_sample': "
                       "|dF| <= tol * N. The zero of F moves with the data units (N D log unit), "
                       "so the relative tests depend on the units and grow arbitrarily strict "
                       "where F crosses 0 (replay drive 2 lq, bce-ad iteration 6, F = 4918 on "
                       "1.1e5 x 5: 472 passes, 8.1 s; per sample: 397, 4.0 s)",
                       choices=("relative", "per_sample"))
    split_iterations: int = _f(15, "refinement passes of a candidate split", source=f"{RI} 4.6",
                               low=0)
    prune: float = _f(0.1, "drop clusters with expected count below this", source=f"{RI} 4.6",
                      low=0.0)
    min_split_count: float = _f(4.0, "never split clusters smaller than this",
                                source=f"{RI} 4.6", low=0.0)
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


@dataclass(frozen=True)
class BCEADVDPSettings(VDPSettings):
    """The DP-GMM of BCE-AD over the standardised features (its own section: the paper sets a
    truncation level M*, and the metadata need more clusters than the residuals)."""

    max_clusters: int | None = _f(20, "M*, the truncation level of the BCE-AD paper (its "
                                  "number of clusters is chosen by the free energy up to M*); "
                                  "20 = the authors' own truncation in their ICE code "
                                  "(mergeMixtureModel truncLevel). A GMM tiles the satellite "
                                  "tracks of the metadata: unbounded, 30-45 clusters and 30-80 s "
                                  "per iteration on 1.4e5 x 5 replay features (libcluster); at "
                                  "20 with cells 3-7 s. The authors preset keeps M* and the "
                                  "cells: the paper cites the accelerated (kd-tree) VDP for "
                                  "M*", low=1,
                                  source=f"paper-bce-ad.tex sec. III-A footnote; {RI} 4.8")


@dataclass(frozen=True)
class BCESettings(Validated):
    """Batch covariance estimation (Watson et al. 2019): VDP clustering of the residuals."""

    max_iterations: int = _f(100, "robust iterations after l2", source=f"{RI} 4.5 --robustIter",
                             low=1)
    stopping: str = _f("consecutive", "'consecutive': stop when the cost decrease between "
                       "iterations is below tolerance (paper); 'authors': compare every cost with "
                       "the first l2 cost (stale lastError); 'never': run max_iterations",
                       source=f"{RI} 4.5 f", choices=("consecutive", "authors", "never"))
    cost: str = _f("nll", "what bce's stopping rule compares (bce-ad: bce_ad.cost): 'nll' = 0.5 "
                   "sum e' S^-1 e + 0.5 sum "
                   "log det S (+ priors), which each refit / re-solve lowers; 'error' = gtsam's "
                   "error without log-det (authors' LM error; it jumps with every new noise "
                   "model)", source=f"{RI} 3.5, 4.5 f", choices=("nll", "error"))
    relative_tol: float = _f(1e-5, "relative decrease tolerance of the 'error' cost",
                             source=f"{RI} 4.5 f", low=0.0)
    absolute_tol: float = _f(1e-5, "absolute decrease tolerance of the 'error' cost",
                             source=f"{RI} 4.5 f", low=0.0)
    nll_tol: float = _f(1e-4, "'nll' cost: stop when it falls by less than this per measurement "
                        "(the NLL's zero is arbitrary, so a relative test is meaningless; 1e-4 "
                        "nats/measurement is far below the sampling noise of a mean "
                        "log-likelihood)", "nats", low=0.0)
    mean_sign: str = _f("correct", "'correct': measurement + cluster mean of h(x) - z (residual "
                        "centred), clustering raw residuals; 'authors': measurement - mean "
                        "(doubles the bias), clustering residuals of the shifted factors",
                        source=f"{RI} 4.5", choices=("correct", "authors"))
    offsets: str = _f("none", "'none': zero-mean cluster models whose covariance is the "
                      "cluster's second moment about 0 (its bias becomes variance); 'mean': "
                      "cluster covariance plus the cluster mean as a measurement offset (authors). "
                      "Default 'none' because a mean estimated at the current solution is "
                      "confounded with the state error when clusters follow satellite geometry "
                      "(elevation/azimuth/C/N0 bands): every solution is then a fixed point and "
                      "the l2 error is locked in", source=f"{RI} 4.5 d",
                      choices=("none", "mean"))
    clustering: str = _f("vdp", "'vdp': bcead.learn.vdp.fit_vdp (split-based, libcluster); "
                         "'sklearn': BayesianGaussianMixture; also the backend of bce-ad (whose "
                         "settings are bce_ad.vdp)", choices=("vdp", "sklearn"))
    vdp: VDPSettings = field(default_factory=VDPSettings)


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
                         "synthetic NLOS problems of bcead/replay/synthetic.py, and bce-ad "
                         "lost its lead over bce there (mean error 7.2 against 4.4 m)",
                         source=f"{RI} 4.5; tests/test_estimators_robust.py", low=1)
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
                        "non-zero LARS coefficient; 'top': the d best (MCFS paper)",
                        choices=("threshold", "support", "top"))
    threshold: float = _f(0.1, "relative score cut of 'threshold'", low=0.0, high=1.0)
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


@dataclass(frozen=True)
class BCEADSettings(Validated):
    """BCE over the augmented data space: residuals + metadata, MCFS, residual-domain stats."""

    features: tuple[str, ...] = _f(("rho", "phi", "elevation", "azimuth", "snr"),
                                   "candidate features (absent ones skipped: phi without phase, "
                                   "snr without C/N0)", source="paper.md loop b")
    keep_residuals: bool = _f(True, "always cluster over the residual features (rho, phi) and let "
                              "MCFS choose the metadata added to them (a residual MCFS did not "
                              "choose is 'forced' in the diagnostics and tables); False: MCFS "
                              "may drop the residuals too. The paper's tables keep a residual "
                              "feature in every iteration, and the lowest eigenvectors of GNSS "
                              "metadata graphs are satellite-track cuts that MCFS explains with "
                              "elevation and azimuth (docs/bce-vs-l2.md)",
                              source="paper.md feature tables")
    standardize: str = _f("zscore", "per-feature scaling before MCFS and clustering: 'zscore', "
                          "'robust' (median / 1.4826 MAD) or 'none'",
                          choices=("zscore", "robust", "none"))
    prior_count: float = _f(2.0, "nu0: pseudo-measurements of the a-priori covariance in each "
                            "cluster's residual covariance (Gauss-Wishart posterior; floors tiny "
                            "clusters at the a-priori model; = D as libcluster's nu0)",
                            low=1e-3)
    mean_count: float = _f(1.0, "beta0: pseudo-count shrinking each cluster mean toward 0 "
                           "(as libcluster's reported means)", source=f"{RI} 4.6", low=0.0)
    stopping: str | None = _f(None, "stopping rule of bce-ad (choices as bce.stopping); None = "
                              "bce.stopping. The authors preset sets 'consecutive': the BCE-AD "
                              "paper (no public code) iterates 'until the error decrease between "
                              "consecutive iterations is less than a threshold or an iteration "
                              "limit'; only BCE's code compares with the stale l2 cost",
                              source="paper-bce-ad.tex sec. III-D (Algorithm Overview)",
                              choices=("consecutive", "authors", "never"))
    cost: str = _f("nll", "what bce-ad's stopping rule compares (choices and tolerances as "
                   "bce.cost; bce.cost itself applies to bce only). 'nll' in every preset: the "
                   "'error' without log-det jumps with every new noise model, so comparing it "
                   "across iterations stopped bce-ad after 2 iterations on every paper-mode "
                   "replay (the paper ran 5-9); BCE-AD has no public code whose quirk to follow",
                   source="paper-bce-ad.tex sec. III-D", choices=("nll", "error"))
    redundancy: str = _f("none", "'cluster': divide the sample part of each cluster's residual "
                         "covariance by the cluster's mean redundancy r = 1 - h_ii per observable "
                         "(Helmert / Foerstner variance components: least-squares residuals "
                         "understate the errors where the fit absorbs them), h_ii estimated by "
                         "Hutchinson probes; 'none': the residuals' own moments (authors)",
                         source="Foerstner 1979; Koch, Parameter Estimation, sec. 3.6",
                         choices=("none", "cluster"))
    redundancy_probes: int = _f(32, "Rademacher probes of the Hutchinson estimate of h_ii (fixed "
                                "seed); the cluster means average them over the members", low=1)
    mcfs: MCFSSettings = field(default_factory=MCFSSettings)
    vdp: BCEADVDPSettings = field(default_factory=BCEADVDPSettings)


GTSAM_M = "gtsam 4.3 noiseModel::mEstimator"


@dataclass(frozen=True)
class HuberSettings(Validated):
    """Huber M-estimator (IRLS on the whitened error, warm-started from l2)."""

    c: float = _f(1.345, "k: weight 1 up to k, k / |e| beyond (|e| the whitened error norm)",
                  "whitened", f"{GTSAM_M}::Huber default k", low=1e-12)
    block: bool = _f(True, "True: one weight per measurement from the [code, phase] whitened "
                     "norm (gtsam's Robust on a 2-D factor); False: one per observable",
                     source=f"{GTSAM_M}::Base::Block")


@dataclass(frozen=True)
class CauchySettings(Validated):
    """Cauchy M-estimator: w = k^2 / (k^2 + e^2)."""

    c: float = _f(2.3849, "k, the 95 % Gaussian-efficiency constant (the convention of "
                  "gtsam's own Huber, Tukey and Welsch defaults). gtsam's Cauchy default k = 0.1 "
                  "down-weights every whitened error above 0.1, so the measurements keep ~1 % of "
                  "their information against the random walk and the trajectory breaks down "
                  "(replayed drive 2 lq: 61.6 m median, 975 m max, l2 1.04 / 28.2 m)",
                  "whitened", "Holland and Welsch, Commun. Stat. 1977; gtsam 4.3 "
                  "noiseModel::mEstimator::Cauchy (weight and loss)", low=1e-12)
    block: bool = _f(True, "as huber.block", source=f"{GTSAM_M}::Base::Block")


@dataclass(frozen=True)
class GemanMcClureSettings(Validated):
    """Geman-McClure M-estimator: w = c^4 / (c^2 + e^2)^2."""

    c: float = _f(1.0, "c", "whitened", f"{GTSAM_M}::GemanMcClure default c", low=1e-12)
    block: bool = _f(True, "as huber.block", source=f"{GTSAM_M}::Base::Block")


@dataclass(frozen=True)
class TukeySettings(Validated):
    """Tukey biweight M-estimator: w = (1 - (e/c)^2)^2 within c, 0 beyond."""

    c: float = _f(4.6851, "c (95 % efficiency at the Gaussian)", "whitened",
                  f"{GTSAM_M}::Tukey default c", low=1e-12)
    block: bool = _f(True, "as huber.block", source=f"{GTSAM_M}::Base::Block")


@dataclass(frozen=True)
class WelschSettings(Validated):
    """Welsch M-estimator: w = exp(-(e/c)^2)."""

    c: float = _f(2.9846, "c (95 % efficiency at the Gaussian)", "whitened",
                  f"{GTSAM_M}::Welsch default c", low=1e-12)
    block: bool = _f(True, "as huber.block", source=f"{GTSAM_M}::Base::Block")


GNC_SOURCE = "Yang, Antonante, Tzoumas, Carlone, RA-L 2020; gtsam GncParams / GncOptimizer"


@dataclass(frozen=True)
class GNCSettings(Validated):
    """Graduated non-convexity (gnc-gm, gnc-tls): weighted least squares with weights from a
    surrogate whose non-convexity grows by mu_step per outer iteration, warm-started from l2."""

    inlier_probability: float = _f(0.99, "inlier threshold barc^2 = 0.5 chi2inv(p, d) on the "
                                   "factor error 0.5 e' W e (d = observables per measurement)",
                                   source=f"{GNC_SOURCE} (setInlierCostThresholdsAtProbability,"
                                   " constructor default)", low=1e-9, high=1.0 - 1e-12)
    mu_step: float = _f(1.4, "GM: mu /= step (down to 1); TLS: mu *= step",
                        source=f"{GNC_SOURCE} (muStep)", low=1.0 + 1e-9)
    relative_cost_tol: float = _f(1e-5, "stop when |cost - previous| / previous < this",
                                  source=f"{GNC_SOURCE} (relativeCostTol)", low=0.0)
    weights_tol: float = _f(1e-4, "TLS: stop when every weight is within this of 0 or 1",
                            source=f"{GNC_SOURCE} (weightsTol)", low=0.0)
    max_iterations: int = _f(100, "outer GNC iterations", source=f"{GNC_SOURCE} (maxIterations)",
                             low=1)


@dataclass(frozen=True)
class SelfTuningSettings(Validated):
    """Self-tuning mixtures (stmm max-mixture, stsm sum-mixture): a Gaussian mixture WITH means
    of the residuals fitted by EM between solves (Pfeifer and Protzel, ICRA 2019; libRSF)."""

    domain: str = _f("whitened", "'whitened': the mixture models the residuals divided by their "
                     "a-priori sigmas (the configured elevation / C/N0 weighting is kept and the "
                     "mixture learns what it leaves unexplained); 'metres': raw residuals, one "
                     "mixture for every measurement (libRSF's unweighted error)",
                     source="libRSF ICRA19_GNSS TuneErrorModel",
                     choices=("whitened", "metres"))
    observables: str = _f("code", "what the mixture models: 'code' the pseudorange residuals "
                          "(libRSF's GNSS error model; the carrier phase keeps its a-priori "
                          "noise) or 'all' the [code, phase] residuals jointly. A float-ambiguity "
                          "batch shrinks the phase residuals (ambiguities and troposphere absorb "
                          "them), so a mixture refitted to them narrows without bound: replay "
                          "drive 2 lq, phase component sigma 0.4 mm after 20 refits, the NLL "
                          "still falling", source="libRSF ICRA19_GNSS (pseudoranges)",
                          choices=("code", "all"))
    max_components: int = _f(4, "largest component count tried; the count is chosen by BIC on "
                             "the l2 residuals (EM for K = 1..max), then kept, each later refit "
                             "warm-starting EM from the previous mixture", low=1)
    init_scale: float = _f(10.0, "EM start of component k: mean 0, std init_scale^k (whitened or "
                           "m), weights 1/K (libRSF starts at std 10^(k+1) m, unweighted)",
                           source="libRSF ICRA19_GNSS TuneErrorModel", low=1.0 + 1e-9)
    em_tol: float = _f(1e-6, "EM stops when the mean log-likelihood rises by less than this",
                       "nats", low=0.0)
    em_max_iterations: int = _f(200, "EM iterations per fit", low=1)
    min_variance: float = _f(1e-6, "floor added to every component variance (keeps a "
                             "component on a few identical residuals regular)",
                             "whitened^2 or m^2", low=0.0)
    max_iterations: int = _f(20, "refit -> re-solve iterations after l2", low=1)
    nll_tol: float = _f(1e-4, "stop when the mixture NLL falls by less than this per "
                        "measurement between iterations (as bce.nll_tol)", "nats", low=0.0)


@dataclass(frozen=True)
class WLSSettings(Validated):
    """Per-epoch weighted least squares (wls, and the solves of raim-fde): no dynamics, code
    only, one clock per epoch and one inter-system offset per extra system, as a receiver's
    single-point solution."""

    weighting: str = _f("rtklib", "'rtklib': RTKLIB pntpos code variance a^2 + b^2 / sin(el) + "
                        "code bias, ephemeris, Klobuchar and troposphere model variances "
                        "(bcead.model.spp, the table's pr_variance replacing the elevation part "
                        "where given); 'apriori': the batch estimators' a-priori code noise",
                        source="RTKLIB pntpos varerr (bcead.model.spp.SppSettings)",
                        choices=("rtklib", "apriori"))
    max_iterations: int = _f(10, "Gauss-Newton steps per epoch", source="RTKLIB pntpos MAXITR",
                             low=1)
    tolerance_m: float = _f(1e-4, "an epoch has converged when its step is below this", "m",
                            source="RTKLIB pntpos", low=0.0)


@dataclass(frozen=True)
class RAIMSettings(Validated):
    """Receiver autonomous integrity monitoring with fault detection and exclusion."""

    false_alarm_probability: float = _f(1e-3, "chi-square global test of the weighted squared "
                                        "residuals at this probability of false alarm (RTKLIB's "
                                        "pntpos validation uses alpha = 0.001)",
                                        source="RTKLIB pntpos valsol; Parkinson and Axelrad, "
                                        "Navigation 1988", low=1e-12, high=0.5)
    max_exclusions: int = _f(3, "exclusions per epoch at most (worst normalised residual "
                             "first), each only while the redundancy stays >= 1", low=0)


@dataclass(frozen=True)
class DiagnosticsSettings(Validated):
    """How the per-measurement diagnostics flag a down-weighted measurement."""

    downweight_ratio: float = _f(2.0, "flag when the final (effective) code sigma exceeds this "
                                 "times the a-priori code sigma", low=1.0)


@dataclass(frozen=True)
class Settings(Validated):
    """Every setting of estimation; see :func:`settings_table` for the reference."""

    model: ModelSettings = field(default_factory=ModelSettings)
    noise: NoiseSettings = field(default_factory=NoiseSettings)
    prior: PriorSettings = field(default_factory=PriorSettings)
    random_walk: RandomWalkSettings = field(default_factory=RandomWalkSettings)
    motion: MotionSettings = field(default_factory=MotionSettings)
    solver: SolverSettings = field(default_factory=SolverSettings)
    dcs: DCSSettings = field(default_factory=DCSSettings)
    mm: MaxMixtureSettings = field(default_factory=MaxMixtureSettings)
    bce: BCESettings = field(default_factory=BCESettings)
    bce_ad: BCEADSettings = field(default_factory=BCEADSettings)
    huber: HuberSettings = field(default_factory=HuberSettings)
    cauchy: CauchySettings = field(default_factory=CauchySettings)
    geman_mcclure: GemanMcClureSettings = field(default_factory=GemanMcClureSettings)
    tukey: TukeySettings = field(default_factory=TukeySettings)
    welsch: WelschSettings = field(default_factory=WelschSettings)
    gnc: GNCSettings = field(default_factory=GNCSettings)
    self_tuning: SelfTuningSettings = field(default_factory=SelfTuningSettings)
    wls: WLSSettings = field(default_factory=WLSSettings)
    raim_fde: RAIMSettings = field(default_factory=RAIMSettings)
    diagnostics: DiagnosticsSettings = field(default_factory=DiagnosticsSettings)
    seed: int = _f(0, "seed of every random choice (MCFS subsample, sklearn init)", low=0)

    @classmethod
    def from_mapping(cls, mapping: dict, source: str | PathLike | None = None) -> Settings:
        """Build from a nested mapping; an optional top-level ``preset`` is applied first."""
        if not isinstance(mapping, dict):
            raise InputError(source, "settings must be a mapping of sections")
        mapping = dict(mapping)
        preset = mapping.pop("preset", None)
        if preset is not None:
            if preset not in PRESETS:
                raise InputError(source, f"preset: unknown '{preset}', expected one of "
                                         f"{sorted(PRESETS)}")
            mapping = merge(PRESETS[preset], mapping)
        return build(cls, mapping, "", source)

    def to_dict(self) -> dict:
        """Nested plain mapping (tuples as lists) that :meth:`from_mapping` reads back."""
        return to_plain(dataclasses.asdict(self))

    @classmethod
    def from_config(cls, value: dict, key: str, source: str | PathLike | None) -> Settings:
        """The settings of a configuration key ``key`` (a field of a dataset spec)."""
        return cls.from_mapping(value, key if source is None else f"{source}: {key}")

    def to_config(self) -> dict:
        """:meth:`to_dict` (the form a dataset spec writes)."""
        return self.to_dict()

    @classmethod
    def json_schema(cls) -> dict:
        """A mapping of sections (checked by :meth:`from_mapping`, not by the schema); in a
        configuration it is merged over other settings, so its default is the empty mapping."""
        return {"type": "object", "default": {}}

    def replace(self, **sections: dict) -> Settings:
        """Copy with some fields changed, e.g. ``s.replace(dcs={"c": 1e9})``."""
        return Settings.from_mapping(merge(self.to_dict(), sections))


PRESETS: dict[str, dict] = {
    # Every quirk of the authors' code (reference-implementation.md 3-4): paper reproduction.
    "authors": {
        "model": {"mode": "paper", "systems": ["G"], "tropo_state": True,
                  "paper_elevation": "authors", "paper_windup_m_per_rad": 0.017},
        "noise": {"weighting": "inverse_sin"},
        "mm": {"null_hypothesis": "authors", "inlier": "unweighted", "warm_start": False},
        "bce": {"stopping": "authors", "mean_sign": "authors", "clustering": "vdp",
                "cost": "error", "offsets": "mean",
                "vdp": {"cell_size": None, "tol_mode": "relative"}},
        # BCE-AD has no public code: its paper's own stopping rule on the NLL (the default
        # bce_ad.cost; bce.cost 'error' is BCE's code quirk), M* (the default), no
        # redundancy correction (the default)
        "bce_ad": {"stopping": "consecutive", "cost": "nll", "redundancy": "none"},
        "dcs": {"block": True},
    },
    # gtsam 4.3's own default constants of noiseModel.mEstimator (Create(k) defaults) where
    # bcead's differ: Cauchy k = 0.1 (bcead: 2.3849, the 95 % efficiency constant, as gtsam's
    # Huber / Tukey / Welsch defaults are; with 0.1 every whitened error above 0.1 is
    # down-weighted, see docs/estimators.md)
    "gtsam": {"cauchy": {"c": 0.1}},
}
"""Named presets: partial mappings merged under the user's own settings."""


def load_settings(path: str | PathLike) -> Settings:
    """Read a YAML settings file (empty file = defaults); raise :class:`InputError` when bad."""
    import yaml

    try:
        with open(path, encoding="utf-8") as handle:
            data = yaml.safe_load(handle)
    except yaml.YAMLError as exc:
        line = getattr(getattr(exc, "problem_mark", None), "line", None)
        raise InputError(path, f"not valid YAML ({exc.__class__.__name__})",
                         None if line is None else line + 1) from None
    return Settings.from_mapping(data or {}, path)


def settings_table() -> str:
    """Markdown reference of every field: key, default, unit, meaning, source."""
    return fields_table(Settings)
