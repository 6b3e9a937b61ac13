"""The core's settings sections: model, noise, priors, random walk, motion, solver, diagnostics.

Documented fields (:mod:`bcead.fields`): every field carries its unit, meaning and source.
They are the sections of the composed :class:`bcead.settings.Settings` the core reads
(:class:`CoreSettings`); each estimator's own section is in :mod:`bcead.estimators.sections`.
Defaults are the authors' values where their code has one (the public files of their
repositories, bcead.sources, cited per field) and otherwise chosen from principle.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

from bcead.fields import Validated
from bcead.fields import field_ as _f
from bcead.sources import BCE_FACTOR, BCE_LM, BCE_RNX, BCE_STATES, BCE_TEST

__all__ = ["CoreSettings", "DiagnosticsSettings", "ModelSettings", "MotionSettings",
           "NoiseSettings", "PriorSettings", "RandomWalkSettings", "SolverSettings"]



@dataclass(frozen=True)
class ModelSettings(Validated):
    """Measurement model and state layout."""

    mode: str = _f("standard", "'paper': the authors' linear model at the fixed nominal point "
                   "(table.attrs['nominal']); 'standard': nonlinear ranges relinearised at every "
                   "iteration, true elevation, bcead.obs corrections; works on any table",
                   source=f"{BCE_TEST}", choices=("paper", "standard"))
    systems: tuple[str, ...] | None = _f(None, "constellation letters to use, first = clock "
                                         "reference; None = every system in the table (GPS first)")
    use_phase: bool = _f(True, "use the carrier phase where the table has it (one float "
                         "ambiguity per arc); rows without phase are then dropped")
    tropo_state: bool = _f(True, "estimate a residual zenith troposphere per epoch (always on in "
                           "the paper model)", source=f"{BCE_STATES}")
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
                              "(calcEl quirk) or 'true' e", source=f"{BCE_FACTOR}",
                              choices=("authors", "true"))
    paper_windup_m_per_rad: float = _f(0.017, "paper mode phase_c = phase - this * windup "
                                       "(authors' iono-free lambda/2pi, not L1's 0.0303)",
                                       "m/rad", f"{BCE_RNX}")


@dataclass(frozen=True)
class NoiseSettings(Validated):
    """A-priori measurement noise (diagonal; range and phase uncorrelated)."""

    code_var_m2: float = _f(6.25, "pseudorange base variance (2.5 m)^2", "m^2",
                            f"{BCE_TEST} --rangeWeight 2.5", low=1e-12)
    phase_var_m2: float = _f(0.00390625, "carrier-phase base variance (6.25 cm)^2 (authors "
                             "square 2.5^2/100)", "m^2", f"{BCE_TEST} --phaseScale 100", low=1e-12)
    weighting: str = _f("inverse_sin", "variance = base * f: 'inverse_sin' f = 1/sin(e) (authors), "
                        "'inverse_sin2' 1/sin^2(e), 'cn0' 10^((cn0_ref - C/N0)/10), 'none' 1, "
                        "'source' the table's pr_variance for code (phase: inverse_sin)",
                        source=f"{BCE_TEST}; algorithms.md 4",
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
                                       "m^2", f"{BCE_TEST}", low=1e-12)
    clock_var_m2: float = _f(3e6, "first-epoch receiver clock variance", "m^2", f"{BCE_TEST}",
                             low=1e-12)
    tropo_var_m2: float = _f(0.1, "first-epoch residual zenith tropo variance", "m^2",
                             f"{BCE_TEST}", low=1e-12)
    isb_var_m2: float = _f(1e6, "first-epoch inter-system clock offset variance (weak)", "m^2",
                           low=1e-12)
    ambiguity_var_m2: float = _f(3e6, "float ambiguity prior variance about phase - code of the "
                                 "arc's first measurement", "m^2", f"{BCE_TEST}", low=1e-12)


@dataclass(frozen=True)
class RandomWalkSettings(Validated):
    """Random walk between consecutive epochs: variance = q * dt (authors: (0.5, 1e3, 1e-3) x
    10 dt, i.e. per 0.1 s)."""

    position_m2_per_s: float = _f(5.0, "position random walk per axis (motion.model "
                                  "random_walk; constant_velocity replaces it)", "m^2/s",
                                  f"{BCE_TEST}", low=1e-12)
    clock_m2_per_s: float = _f(1e4, "receiver clock random walk", "m^2/s", f"{BCE_TEST}",
                               low=1e-12)
    tropo_m2_per_s: float = _f(1e-2, "residual zenith tropo random walk", "m^2/s", f"{BCE_TEST}",
                               low=1e-12)
    isb_m2_per_s: float = _f(1e-3, "inter-system clock offset random walk (hardware delay, "
                             "nearly constant)", "m^2/s", low=1e-12)


ODO = "docs/odometry.md"


@dataclass(frozen=True)
class OdometrySettings(Validated):
    """motion.model odometry: the car's odometry (the table's odom3 records) between epochs,
    with a heading and road grade per epoch and the gyro bias, odometer scale and antenna lever
    arm as constants of the recording (docs/odometry.md; priors and processes from the sensors'
    and roads' physics, none tuned on a recording)."""

    integration: str = _f("trapezoid", "how the records are integrated over each interval "
                          "between GNSS epochs: 'trapezoid' samples at their stamps, linear "
                          "between them; 'hold' each record held over the span ending at its "
                          "stamp (libRSF's Odom4 factor)", source=f"{ODO} (time alignment)",
                          choices=("trapezoid", "hold"))
    max_gap_s: float = _f(1.0, "an interval across a spacing of records above this is not "
                          "covered by the odometry and falls back to the random walk", "s",
                          low=0.0)
    heading_rate_sigma_rad_s: float = _f(1.0, "heading random walk where no odometry covers "
                                         "an interval: sigma = this * dt (a car's turn rate "
                                         "stays below about 1 rad/s)", "rad/s", low=1e-9)
    heading_var_rad2: float = _f(9.8696, "first-epoch heading variance about the start's "
                                 "heading (pi^2: weak, only defines it while standing)",
                                 "rad^2", low=1e-12)
    gyro_bias_sigma_rad_s: float = _f(0.02, "prior sigma of the yaw-rate sensor's bias, a "
                                      "constant of the recording (1.1 deg/s: an automotive MEMS "
                                      "yaw-rate sensor before its offset compensation)", "rad/s",
                                      ODO, low=1e-12)
    scale_sigma: float = _f(0.05, "prior sigma of the odometer's relative scale error, a "
                            "constant of the recording (rolling radius 1-3 %; a speedometer may "
                            "read up to 10 % high, UN ECE R39)", source=ODO, low=1e-12)
    lever_arm_sigma_m: float = _f(2.0, "prior sigma of the antenna's forward offset from the "
                                  "point the lateral constraint holds at (the rear axle), a "
                                  "constant", "m", ODO, low=1e-12)
    grade_sigma_rad: float = _f(0.03, "road grade, a first-order Gauss-Markov process: its "
                                "stationary sigma (3 %: urban roads are designed to at most "
                                "about 6 %), also the first epoch's prior", "rad", ODO,
                                low=1e-12)
    grade_time_s: float = _f(18.0, "the grade process's correlation time: a vertical curve "
                             "changes the grade by about 1 % per second, 2 sigma^2 / tau = "
                             "1e-4 rad^2/s", "s", ODO, low=1e-6)
    kernel: str = _f("none", "robust kernel on the odometry factors (IRLS on their whitened "
                     "norm; the estimators robustify the GNSS factors): 'none', 'huber' "
                     "(k 1.345) or 'cauchy' (k 2.3849)", source="gtsam 4.3 "
                     "noiseModel::mEstimator", choices=("none", "huber", "cauchy"))
    kernel_c: float | None = _f(None, "the kernel's constant; None = its 95 % efficiency "
                                "constant (huber 1.345, cauchy 2.3849)", "whitened", low=1e-12)


@dataclass(frozen=True)
class MotionSettings(Validated):
    """How the receiver moves between consecutive epochs (the clock, tropo and inter-system
    offsets keep their random walk under every model)."""

    model: str = _f("random_walk", "'random_walk': position random walk of "
                    "random_walk.position_m2_per_s (the authors'); 'constant_velocity': "
                    "velocity states vx, vy, vz per epoch and white-noise acceleration "
                    "(cov of [p, v] over dt: S [[dt^3/3, dt^2/2], [dt^2/2, dt]] per axis), the "
                    "standard model of GNSS batch and filter estimation; 'odometry': the "
                    "table's odometry integrated between epochs (motion.odometry; standard "
                    "mode; intervals without odometry fall back to the random walk)",
                    source=f"{BCE_TEST}; Groves 2013 sec. 9.4.2.2; {ODO}",
                    choices=("random_walk", "constant_velocity", "odometry"))
    acceleration_psd: float = _f(10.0, "constant_velocity: acceleration power spectral density "
                                 "S per ECEF axis. A car: accelerations of ~2 m/s^2 that change "
                                 "over ~2-3 s, S ~ sigma_a^2 tau ~ 10; Groves gives ~1 for a "
                                 "pedestrian or ship, 10 for a car, 100 for a military aircraft",
                                 "m^2/s^3", "Groves 2013 sec. 9.4.2.2", low=1e-12)
    velocity_var_m2_per_s2: float = _f(1e4, "constant_velocity: first-epoch velocity prior "
                                       "variance per axis about the start's finite-difference "
                                       "velocity, (100 m/s)^2: weak, only keeps the first "
                                       "velocity defined", "m^2/s^2", low=1e-12)
    odometry: OdometrySettings = field(default_factory=OdometrySettings)


@dataclass(frozen=True)
class SolverSettings(Validated):
    """Gauss-Newton with Levenberg-Marquardt fallback over the sparse normal equations."""

    backend: str = _f("sparse", "'sparse': CHOLMOD on the fixed-pattern normal matrix; 'gtsam': "
                      "the same linearisation as gtsam JacobianFactors, gtsam elimination",
                      choices=("sparse", "gtsam"))
    ordering: str = _f("arc_end", "'arc_end': epochs in time order, each ambiguity right after "
                       "the last epoch of its arc (never first); 'auto': CHOLMOD AMD / gtsam "
                       "COLAMD", source="performance.md", choices=("arc_end", "auto"))
    factorization: str = _f("supernodal", "sparse backend: CHOLMOD's factorisation, "
                            "'supernodal' (cvxopt's default, the committed results'), "
                            "'simplicial', or 'auto' (CHOLMOD's own choice from the factor's "
                            "flops per non-zero: simplicial for the narrow fronts of the part-1 "
                            "recordings, 1.7x faster there)", source="CHOLMOD User Guide, "
                            "Common->supernodal", choices=("supernodal", "simplicial", "auto"))
    max_iterations: int = _f(300, "linearisations per solve (the authors': 100, gtsam's LM "
                             "default; a re-weighted solve on real urban data needs up to ~180 "
                             "to converge, solver.step_tol_m)", source=f"{BCE_LM}", low=1)
    relative_tol: float = _f(1e-5, "stop when the cost decrease / cost <= this", source=f"{BCE_LM}",
                             low=0.0)
    absolute_tol: float = _f(1e-5, "stop when the cost decrease <= this", source=f"{BCE_LM}",
                             low=0.0)
    step_tol_m: float | None = _f(1e-3, "re-weighted solves (IRLS, max-mixtures) stop only "
                                  "when, besides the cost test, the largest epoch position "
                                  "step of the last undamped step and the distance to the "
                                  "minimum that the contraction of the last steps implies "
                                  "(step q / (1 - q)) are below this: a small cost decrease "
                                  "alone stopped Welsch 5 m from its minimum on real data. "
                                  "None: the cost test alone (gtsam's LM; the authors)",
                                  "m", "bcead.core.solve.StepMonitor", low=1e-12)
    outer_step_tol_m: float | None = _f(1e-4, "estimators that iterate to a fixed point "
                                        "(GNC, stmm / stsm) stop only when, besides their own "
                                        "rule, the last robust iteration moved no epoch by "
                                        "more than this and the contraction of the last "
                                        "iterations implies no more than this to the fixed "
                                        "point (as step_tol_m; or the last two moved less than "
                                        "step_tol_m, the solves' own precision). 100x below "
                                        "the 1 cm a converged answer may move: at 1e-3 a "
                                        "max-mixture stopped while still creeping towards a "
                                        "component switch that moved it 0.22 m on real data. "
                                        "None: their own rule alone (the authors)", "m",
                                        "bcead.core.base.RobustEstimator._settled", low=1e-12)
    extrapolate: bool = _f(True, "re-weighted solves (and the self-tuning mixtures' refits): "
                           "once the position steps shrink by a steady factor q (linear "
                           "convergence, e.g. q = 0.94 for Geman-McClure on real data), jump "
                           "to the limit x + step q / (1 - q) (Aitken), in a solve kept only "
                           "where it lowers the cost; the iteration goes on from there to the "
                           "same minimum in fewer linearisations. False: plain IRLS",
                           source="Aitken 1926; bcead.core.solve")
    reuse_factor: int = _f(2, "re-weighted solves, sparse backend, within 1 m of the fixed point "
                           "(the contraction's estimate): after each factorisation up to this "
                           "many steps with the same factor (the chord method: the new weights' "
                           "gradient, the previous normal matrix; a back substitution instead of "
                           "a factorisation), each kept only while it lowers the cost and is "
                           "shorter than the step before; 0: a factorisation per step",
                           source="bcead.core.solve.SparseBackend.chord", low=0)
    linearization_tol_m: float = _f(1e-6, "stop after an undamped step that changed no range's "
                                    "linearisation by more than this (|dp|^2 / 2r)", "m",
                                    low=0.0)
    lambda_initial: float = _f(1e-5, "LM damping after a rejected Gauss-Newton step",
                               source=f"{BCE_LM}", low=0.0)
    lambda_factor: float = _f(10.0, "LM damping growth per rejected step", source=f"{BCE_LM}",
                              low=1.0)
    lambda_max: float = _f(1e5, "give up when the damping exceeds this", source=f"{BCE_LM}",
                           low=0.0)




@dataclass(frozen=True)
class DiagnosticsSettings(Validated):
    """How the per-measurement diagnostics flag a down-weighted measurement."""

    downweight_ratio: float = _f(2.0, "flag when the final (effective) code sigma exceeds this "
                                 "times the a-priori code sigma", low=1.0)



class CoreSettings(Protocol):
    """What the core reads of the composed settings (:class:`bcead.settings.Settings`)."""

    model: ModelSettings
    noise: NoiseSettings
    prior: PriorSettings
    random_walk: RandomWalkSettings
    motion: MotionSettings
    solver: SolverSettings
    diagnostics: DiagnosticsSettings
    seed: int
    start: str
