"""Each estimator's settings section (the keys ``dcs``, ``mm``, ``bce``, ``bce_ad``, ...).

Documented fields (:mod:`bcead.fields`) with unit, meaning and source; :data:`SECTIONS` maps each
section key to its class, in table order, and :mod:`bcead.estimators.settings` composes them
with the core's sections (:mod:`bcead.core.settings`) into :class:`bcead.settings.Settings`.
Quirks of the authors' code are explicit switches whose defaults are the CORRECT behaviour; the
``authors`` preset switches every quirk to the authors' behaviour for the paper reproduction.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from bcead.fields import Validated
from bcead.fields import field_ as _f
from bcead.learn.settings import MCFSSettings, VDPSettings
from bcead.sources import BCE_DCS, BCE_LM, BCE_MAXMIX, BCE_TEST, BCE_VDP, ICE_MERGE


@dataclass(frozen=True)
class DCSSettings(Validated):
    """Dynamic covariance scaling (Agarwal et al. 2013) as gtsam's mEstimator.DCS."""

    c: float = _f(2.5, "kernel width Phi on the SQUARED whitened error (gtsam convention)",
                  source=f"{BCE_DCS} --kernelWidth 2.5", low=1e-12)
    block: bool = _f(True, "True: one weight per measurement from the [code, phase] whitened "
                     "norm^2 (authors); False: one weight per observable", source=f"{BCE_DCS}")


@dataclass(frozen=True)
class MaxMixtureSettings(Validated):
    """Static two-component max-mixture (Olson & Agarwal 2013): inlier and null hypothesis."""

    null_scale: float = _f(1e-6, "w: null covariance = inlier covariance / w",
                           source=f"{BCE_MAXMIX} --mixWeight 1e-6", low=1e-300, high=1.0)
    null_weight: float = _f(1e-6, "mixture weight of the null (inlier: 1 - this); 0 = never "
                            "null. With both 1e-6 the null wins beyond chi2 = 55 (2-D)",
                            low=0.0, high=0.5)
    null_hypothesis: str = _f("correct", "'correct': the larger weighted Gaussian density "
                              "(with log-det) wins; 'authors': the null is never selected "
                              "(their m^-1/2 'likelihood')", source=f"{BCE_MAXMIX}",
                              choices=("correct", "authors"))
    inlier: str = _f("apriori", "inlier covariance: 'apriori' (weighted as configured) or "
                     "'unweighted' (base variances, authors)", source=f"{BCE_MAXMIX}",
                     choices=("apriori", "unweighted"))
    warm_start: bool = _f(True, "start from the l2 solution (authors: from the initial values)",
                          source=f"{BCE_MAXMIX}")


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
                                  source=f"paper-bce-ad.tex sec. III-A footnote; {ICE_MERGE}")
    max_samples: int | None = _f(150_000, "fit the DP-GMM on at most this many measurements (every "
                                 "k-th of each satellite in time), then assign every measurement "
                                 "by one E-step of that model. Above every collect of the paper "
                                 "(the largest, replayed drive 3 hq standard, 123,783 rows), so "
                                 "their tables are fit on all rows as the paper does; it bounds "
                                 "the cost of longer ones: 120 min of replayed drive 2 lq (4.5e5 "
                                 "rows) 6.0 -> 3.0 s per robust iteration. Fit on fewer rows, the "
                                 "committed replays' medians moved by 0.01-0.03 m at 1e5 and up to "
                                 "0.41 m at 5e4 (replayed drive 1 hq paper, CI [0.52, 1.27]), "
                                 "within their bootstrap CIs: the outer loop's path changes with "
                                 "any change of the clustering. None = fit on all", low=10)


@dataclass(frozen=True)
class BCESettings(Validated):
    """Batch covariance estimation (Watson et al. 2019): VDP clustering of the residuals."""

    max_iterations: int = _f(100, "robust iterations after l2", source=f"{BCE_TEST} --robustIter",
                             low=1)
    stopping: str = _f("consecutive", "'consecutive': stop when the cost decrease between "
                       "iterations is below tolerance (paper); 'authors': compare every cost with "
                       "the first l2 cost (stale lastError); 'never': run max_iterations",
                       source=f"{BCE_TEST}", choices=("consecutive", "authors", "never"))
    cost: str = _f("nll", "what bce's stopping rule compares (bce-ad: bce_ad.cost): 'nll' = 0.5 "
                   "sum e' S^-1 e + 0.5 sum "
                   "log det S (+ priors), which each refit / re-solve lowers; 'error' = gtsam's "
                   "error without log-det (authors' LM error; it jumps with every new noise "
                   "model)", source=f"{BCE_LM}; {BCE_TEST}", choices=("nll", "error"))
    relative_tol: float = _f(1e-5, "relative decrease tolerance of the 'error' cost",
                             source=f"{BCE_TEST}", low=0.0)
    absolute_tol: float = _f(1e-5, "absolute decrease tolerance of the 'error' cost",
                             source=f"{BCE_TEST}", low=0.0)
    nll_tol: float = _f(1e-4, "'nll' cost: stop when it falls by less than this per measurement "
                        "(the NLL's zero is arbitrary, so a relative test is meaningless; 1e-4 "
                        "nats/measurement is far below the sampling noise of a mean "
                        "log-likelihood)", "nats", low=0.0)
    mean_sign: str = _f("correct", "'correct': measurement + cluster mean of h(x) - z (residual "
                        "centred), clustering raw residuals; 'authors': measurement - mean "
                        "(doubles the bias), clustering residuals of the shifted factors",
                        source=f"{BCE_TEST}", choices=("correct", "authors"))
    offsets: str = _f("none", "'none': zero-mean cluster models whose covariance is the "
                      "cluster's second moment about 0 (its bias becomes variance); 'mean': "
                      "cluster covariance plus the cluster mean as a measurement offset (authors). "
                      "Default 'none' because a mean estimated at the current solution is "
                      "confounded with the state error when clusters follow satellite geometry "
                      "(elevation/azimuth/C/N0 bands): every solution is then a fixed point and "
                      "the l2 error is locked in", source=f"{BCE_TEST}",
                      choices=("none", "mean"))
    clustering: str = _f("vdp", "'vdp': bcead.learn.vdp.fit_vdp (split-based, libcluster); "
                         "'sklearn': BayesianGaussianMixture; also the backend of bce-ad (whose "
                         "settings are bce_ad.vdp)", choices=("vdp", "sklearn"))
    vdp: VDPSettings = field(default_factory=VDPSettings)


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
                           "(as libcluster's reported means)", source=f"{BCE_VDP}", low=0.0)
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
    controls: bool = _f(True, "score two control columns in every iteration beside the "
                        "features: i.i.d. standard normal noise per measurement and a random "
                        "constant per satellite (seeded); never clustered on, their scores go "
                        "to the diagnostics (control_scores) and the feature tables. A feature "
                        "that does not beat them is chosen for structure a column without any "
                        "error information has too (random probes: Stoppiglia et al., JMLR 3, "
                        "2003); mcfs.selection 'controls' selects by them",
                        source="Stoppiglia, Dreyfus, Dubois, Oussar, JMLR 3, 2003")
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
    mu0: str = _f("start", "where mu starts (Remark 5): 'start' from the measurements' errors "
                  "at the start solution (l2 or wls, the first weights' residuals); 'gtsam' as "
                  "GncOptimizer::initializeMu: from EVERY factor (measurements, priors, random "
                  "walk, motion), each with the threshold of its dimension, at the initial "
                  "values (the state the l2 solve starts from)",
                  source=f"{GNC_SOURCE} (initializeMu)", choices=("start", "gtsam"))
    converge: bool = _f(True, "go on to the fixed point: GM down to mu = 1 whatever the cost "
                        "change, then the surrogate at mu = 1 solved to its minimum (re-weighted "
                        "at every linearisation); TLS stops on gtsam's rules only once the "
                        "positions settled (solver.outer_step_tol_m). False: gtsam's "
                        "checkConvergence (GM then ends on the solve whose weights came from the "
                        "previous mu)", source=f"{GNC_SOURCE} (checkConvergence)")


@dataclass(frozen=True)
class SelfTuningSettings(Validated):
    """Self-tuning mixtures (stmm max-mixture, stsm sum-mixture): a Gaussian mixture WITH means
    of the residuals fitted by EM between solves; bcead's variant after Pfeifer and Protzel
    (ICRA 2019) or libRSF's own method (variant)."""

    variant: str = _f("bcead", "'bcead': bcead's variant after Pfeifer and Protzel (component "
                      "count by BIC kept across refits, EM warm-started, residuals divided by "
                      "their a-priori sigmas (domain), the line of sight the largest-weight "
                      "component of the first fit); 'librsf': libRSF's "
                      "method (librsf_components re-initialised at every tuning at 10, 100, "
                      "... m, errors in metres, removeOffsetLegacy's line of sight, the mixture "
                      "evaluated at every linearisation); bcead/estimators/self_tuning.py",
                      source="libRSF (d54801a) applications/ICRA19_GNSS.cpp TuneErrorModel, "
                      "GaussianMixture::removeOffsetLegacy, MaxMixture / SumMixture",
                      choices=("bcead", "librsf"))
    evaluate: str = _f("linearisation", "variant bcead: where the mixture chooses (max) or "
                       "weighs (sum) each measurement's component: 'linearisation' at every "
                       "linearisation (the solve minimises the mixture NLL itself, as libRSF's; "
                       "the librsf variant always does); 'solve' once per refit, frozen inside "
                       "the solve (a generalised-EM step, the variant before: its max-mixture "
                       "refits did not settle in 100 iterations on real data)",
                       choices=("solve", "linearisation"))
    librsf_components: int = _f(2, "variant librsf: the fixed component count (ICRA19_GNSS: "
                                "2; IV19_GNSS: 3)", source="libRSF ICRA19_GNSS.cpp "
                                "NumberOfComponents; IV19_GNSS.h GMM_N", low=1)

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
    em_tol: float = _f(1e-9, "EM stops when the mean log-likelihood rises by less than this "
                       "(1e-6 left each refit's mixture so loose that the refit / re-solve "
                       "iterations could not settle below ~0.3 mm steps)",
                       "nats", low=0.0)
    em_max_iterations: int = _f(200, "EM iterations per fit", low=1)
    min_variance: float = _f(1.0, "added to every component variance, so no component claims "
                             "a measurement more precise than its a-priori model (whitened "
                             "domain; m^2 in metres and in the librsf variant: sigma >= 1 m). "
                             "The mixture's likelihood is unbounded otherwise: the state fits "
                             "~4 measurements per epoch exactly and a component collapses onto "
                             "them (1e-6: on the receiver part-1 recording 23 % of the "
                             "measurements at 1e-3 of their a-priori sigma). libRSF has no "
                             "floor (its online window never iterates to the collapse)",
                             "whitened^2 or m^2", low=0.0)
    max_iterations: int = _f(1000, "refit -> re-solve iterations after l2 at most (they "
                             "stop once the mixture NLL and the positions settled; the "
                             "sum-mixture's refits contract by q = 0.98 per iteration on real "
                             "data and need up to ~260)", low=1)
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


SECTIONS: dict[str, type[Validated]] = {
    "dcs": DCSSettings, "mm": MaxMixtureSettings, "bce": BCESettings, "bce_ad": BCEADSettings,
    "huber": HuberSettings, "cauchy": CauchySettings, "geman_mcclure": GemanMcClureSettings,
    "tukey": TukeySettings, "welsch": WelschSettings, "gnc": GNCSettings,
    "self_tuning": SelfTuningSettings, "wls": WLSSettings, "raim_fde": RAIMSettings,
}
"""The built-in estimators' sections by settings key (``bcead.estimators.names`` says which
estimator reads which)."""
