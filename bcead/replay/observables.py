"""Assembling the observables and their labels from the true geometry and the error models.

Sign conventions are those of :mod:`bcead.obs`::

    C1 = rho + c dt_rx - sat_clock + relativity + code_bias + I + T + shapiro + e_code
    L1 = rho + c dt_rx - sat_clock + relativity - I + T + shapiro + windup lambda / 2 pi
         + lambda (N + slips) + e_phase                                  (metres; cycles in RINEX)
    D1 = -(d rho/dt + c d(dt_rx)/dt - d(sat_clock - relativity)/dt) / lambda + e_doppler   (Hz)

with ``e_code = thermal + multipath + NLOS excess path (+ the optional persistent error of
ReplayOptions.persistent_code_bias_m)`` and ``e_phase = thermal + multipath +
NLOS phase``, the NLOS phase being the excess path as the PLL tracks it: continuous between
abrupt changes of the tracked signal, where it jumps by the change modulo a wavelength
(:func:`tracked_nlos_phase`).

The true code bias is ``-(beta DCB_P1P2 + DCB_P1C1) c`` from the CODE DCB
files when given (beta = f2^2 / (f1^2 - f2^2)), else ``c TGD``. The integer ambiguity of each lock
is chosen so that the phase starts within a cycle of the code, as receivers align it; each slip
adds its integer number of cycles for the rest of the lock.

The ``code_error`` label is the receiver's and the environment's part (thermal + multipath +
NLOS); atmosphere residuals and broadcast orbit/clock errors are labelled separately (they are
model errors common to every receiver, not faulty measurements). ``fault`` is
``|code_error| > 3 code_sigma``, ``code_sigma`` being the thermal DLL jitter of that row.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from bcead.constants import C_LIGHT, GPS_L1_HZ, GPS_L1_WAVELENGTH, GPS_L2_HZ
from bcead.model.atmosphere import klobuchar, tropo_slant
from bcead.model.geometry import shapiro_delay
from bcead.replay import environment as envmod
from bcead.replay.atmosphere_residual import (
    iono_factor_grid,
    iono_true,
    tropo_mapping,
    tropo_zenith_residual,
)
from bcead.replay.multipath import code_multipath_m, composite_power, loop_gain, phase_multipath_rad
from bcead.replay.processes import gauss_markov, group_cumsum, group_start_index, stream
from bcead.replay.signal import estimated_cn0, estimator_sigma_db, nominal_cn0
from bcead.replay.sky import clock_rate_m, range_rate
from bcead.replay.tracking import VARIANTS, lock_state, tracked_nlos_phase
from bcead.replay.windup import antenna_axes, sun_position_ecef, unwrap_tracks, windup_raw

log = logging.getLogger(__name__)

N_SAT = 32
VARIANT_CODE = {"hq": 1, "lq": 2}
BETA_P1P2 = GPS_L2_HZ**2 / (GPS_L1_HZ**2 - GPS_L2_HZ**2)
LAMBDA = GPS_L1_WAVELENGTH
_CYCLE_M = LAMBDA / (2.0 * np.pi)


def persistent_code_error(seed: int, vcode: int, n_grid: int, sigma_m: float,
                          corr_s: float) -> np.ndarray:
    """Optional per-satellite persistent code error of the receiver on the epoch grid, m.

    A first-order Gauss-Markov process per satellite (standard deviation ``sigma_m``,
    correlation time ``corr_s``), from the receiver's own stream; zeros (and no draw) when
    ``sigma_m`` is 0, the default of :class:`bcead.replay.scenario.ReplayOptions`.
    """
    if sigma_m == 0.0:
        return np.zeros((n_grid, N_SAT))
    return sigma_m * gauss_markov(stream(seed, "code-persistent", vcode), n_grid, 0.1, corr_s,
                                  N_SAT)


def true_code_bias(sats: np.ndarray, tgd_m: np.ndarray, dcb: dict | None) -> np.ndarray:
    """True C1 satellite code bias, m (see module doc)."""
    if not dcb:
        return np.nan_to_num(tgd_m)
    p1p2, p1c1 = dcb.get("P1-P2", {}), dcb.get("P1-C1", {})
    ns_p1p2 = np.array([p1p2.get(s, np.nan) for s in sats], dtype=float)
    ns_p1c1 = np.array([p1c1.get(s, 0.0) for s in sats], dtype=float)
    bias = -(BETA_P1P2 * ns_p1p2 + ns_p1c1) * C_LIGHT * 1e-9
    return np.where(np.isfinite(bias), bias, np.nan_to_num(tgd_m))


def _outages(t: np.ndarray, distance: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """(distance m, duration s) of the gaps between the reference's own epochs."""
    t_ref, s_ref = t[reference], distance[reference]
    gap = np.diff(t_ref)
    where = np.flatnonzero(gap > 0.15)
    return np.column_stack((s_ref[where], gap[where]))


@dataclass(frozen=True)
class Scene:
    """What the observables are made from: the receiver's epochs (``trajectory`` with its
    ``reference`` flags, 10-Hz ``grid`` index, clock ``bias`` / ``drift``, kinematics ``kin``), the
    satellites in view (``sky``, one row per visible epoch x satellite), the satellites' truth
    ephemeris, the navigation data, DCBs, seed, options and day of year."""

    trajectory: Any
    reference: np.ndarray
    grid: np.ndarray
    bias: np.ndarray
    drift: np.ndarray
    kin: Any
    sky: Any
    truth: Any
    nav: Any
    dcb: dict | None
    seed: int
    options: Any
    doy: float

    @property
    def ep(self) -> np.ndarray:
        """Epoch of each visible row."""
        return self.sky.epoch

    @property
    def col(self) -> np.ndarray:
        """Satellite column (PRN - 1) of each visible row."""
        return self.sky.prn.astype(np.int64) - 1

    @property
    def g(self) -> np.ndarray:
        """Grid index of each visible row."""
        return self.grid[self.ep]

    @property
    def n_grid(self) -> int:
        return int(self.grid[-1]) + 1

    @property
    def rx(self) -> np.ndarray:
        """Antenna position of each visible row, ECEF m."""
        return np.asarray(self.trajectory.pos, dtype=float)[self.ep]

    @property
    def loops(self):
        """The variant's tracking loops (:data:`bcead.replay.tracking.VARIANTS`)."""
        return VARIANTS[self.options.variant]

    @property
    def vcode(self) -> int:
        return VARIANT_CODE[self.options.variant]


@dataclass(frozen=True)
class Atmosphere:
    """True propagation terms of each visible row, m (windup in rad)."""

    klobuchar: np.ndarray
    iono: np.ndarray
    tropo: np.ndarray
    tropo_residual: np.ndarray
    shapiro: np.ndarray
    code_bias: np.ndarray
    windup: np.ndarray


@dataclass(frozen=True)
class Signal:
    """Environment sample, C/N0 through each loop (dB-Hz) and multipath of each visible row."""

    sample: Any
    base: np.ndarray
    cn0_inst: np.ndarray
    cn0_pll: np.ndarray
    cn0_dll: np.ndarray
    cn0_avg: np.ndarray
    los: np.ndarray
    nlos: np.ndarray
    code_multipath: np.ndarray
    phase_multipath: np.ndarray


@dataclass(frozen=True)
class Tracking:
    """Lock, slips, loss-of-lock flags and thermal / persistent errors of each visible row."""

    tracked: np.ndarray
    new_lock: np.ndarray
    slip: np.ndarray
    cycles: np.ndarray
    flagged: np.ndarray
    lli: np.ndarray
    reacquired: np.ndarray
    code_sigma: np.ndarray
    code_thermal: np.ndarray
    code_persistent: np.ndarray
    phase_sigma_m: np.ndarray
    phase_thermal: np.ndarray
    phase_nlos: np.ndarray
    doppler_noise: np.ndarray
    snr: np.ndarray
    signal_changed: np.ndarray


def assemble(scene: Scene) -> tuple[pd.DataFrame, pd.DataFrame, dict]:
    """Observations frame, labels frame and a summary dict (see module doc): the atmosphere,
    the environment and signal, the tracking loops, then the observables."""
    atmosphere = true_atmosphere(scene)
    signal = environment_signal(scene)
    loops = tracking(scene, signal)
    return observables(scene, atmosphere, signal, loops)


def true_atmosphere(scene: Scene) -> Atmosphere:
    """Standard model + residual of ionosphere and troposphere, Shapiro, code bias, windup."""
    s, kin, sky, nav = scene, scene.kin, scene.sky, scene.nav
    ep, el = s.ep, sky.elevation
    alpha = nav.ion_alpha if nav.ion_alpha is not None else np.zeros(4)
    beta = nav.ion_beta if nav.ion_beta is not None else np.zeros(4)
    if nav.ion_alpha is None:
        log.warning("%s has no Klobuchar coefficients: the replay has no ionosphere", nav.source)
    klob = klobuchar(alpha, beta, kin.lat[ep], kin.lon[ep], el, sky.azimuth,
                     s.trajectory.tow[ep])
    factor = iono_factor_grid(stream(s.seed, "iono-common"), stream(s.seed, "iono-sat"),
                              s.n_grid, 0.1, N_SAT, s.options.atmosphere)
    tropo_model = tropo_slant(kin.lat[ep], kin.height[ep], el, s.doy, mapping="niell")
    tropo_res = tropo_zenith_residual(stream(s.seed, "tropo"), s.n_grid, 0.1,
                                      s.options.atmosphere)[s.g] * tropo_mapping(el)
    iono = {"residual": iono_true(klob, factor[s.g, s.col]), "klobuchar": klob,
            "none": np.zeros_like(klob)}[s.options.ionosphere]
    fwd, left = antenna_axes(s.rx, kin.heading_deg[ep])
    sun = sun_position_ecef(s.trajectory.t)[ep]
    wind = unwrap_tracks(windup_raw(sky.geometry.sat_pos, s.rx, sun, fwd, left), s.col)
    return Atmosphere(klob, iono, tropo_model + tropo_res,
                      tropo_res, shapiro_delay(s.rx, sky.geometry.sat_pos),
                      true_code_bias(sky.sat, sky.geometry.tgd_m, s.dcb), wind)


def environment_signal(scene: Scene) -> Signal:
    """The route environment sampled at each visible row, its C/N0 and multipath."""
    s, kin, sky, opts = scene, scene.kin, scene.sky, scene.options
    t, ep, cfg = s.trajectory.t, s.ep, s.loops
    pos = np.asarray(s.trajectory.pos, dtype=float)
    horiz = np.hypot(*_enu_offset(pos, np.asarray(opts.nominal, dtype=float), kin)[:2])
    env = envmod.RouteEnvironment(
        s.seed, float(kin.distance[-1]), N_SAT, _outages(t, kin.distance, s.reference),
        lambda d: np.interp(d, kin.distance, horiz), opts.environment, opts.budget)
    sample = env.sample(kin.distance[ep], t[ep] - t[0], kin.speed[ep], kin.heading_deg[ep],
                        sky.elevation, sky.azimuth, s.col)
    offsets = np.array([stream(s.seed, "sat-power", prn).normal(0.0,
                                                                 opts.budget.satellite_sigma_db)
                        for prn in range(1, N_SAT + 1)])
    base = nominal_cn0(sky.elevation, offsets[s.col], opts.budget) - sample.attenuation_db
    a, th, f = sample.alpha, sample.theta, sample.fading_hz

    def cn0(gain):
        return base + 10.0 * np.log10(composite_power(a, th, gain))

    los = (sample.state == envmod.LOS) | (sample.state == envmod.SHADOWED)
    code_mp = np.where(los, code_multipath_m(a, sample.tau_m, th, f, cfg.spacing_chips,
                                             cfg.dll_bandwidth_hz), 0.0)
    phase_mp = np.where(los, phase_multipath_rad(a, th, f, cfg.pll_bandwidth_hz) * _CYCLE_M, 0.0)
    return Signal(sample, base, cn0(1.0), cn0(loop_gain(f, cfg.pll_bandwidth_hz)),
                  cn0(loop_gain(f, cfg.dll_bandwidth_hz)), cn0(loop_gain(f, 0.25)), los,
                  sample.state == envmod.NLOS, code_mp, phase_mp)


def tracking(scene: Scene, signal: Signal) -> Tracking:
    """Lock and slips of the variant's loops, and the thermal errors they leave."""
    s, sig, cfg, opts = scene, signal, scene.loops, scene.options
    t, ep, col, n = s.trajectory.t, s.ep, s.col, len(s.ep)
    sample = sig.sample
    visible = np.zeros((len(t), N_SAT), bool)
    visible[ep, col] = True
    available = np.zeros((len(t), N_SAT), bool)
    available[ep, col] = sample.state != envmod.BLOCKED
    cn0_est = estimated_cn0(sig.base, sample.alpha, sample.theta, sample.fading_hz,
                            loop_gain(sample.fading_hz, 0.25), opts.budget)
    cn0_grid = np.full((len(t), N_SAT), np.nan)
    cn0_grid[ep, col] = sig.cn0_pll
    detector = np.full((len(t), N_SAT), np.nan)
    detector[ep, col] = cn0_est
    tracked_g, new_g = lock_state(t, visible, available, cn0_grid, cfg, detector)
    tracked, new_lock = tracked_g[ep, col], new_g[ep, col]
    same = np.r_[False, col[1:] == col[:-1]]
    dt_prev = np.where(same, np.r_[np.inf, np.diff(t[ep])], np.inf)
    p_slip = 1.0 - np.exp(-np.minimum(dt_prev, 1.0) / cfg.mean_time_to_slip_s(sig.cn0_inst))
    changed = same & ((sig.nlos != np.r_[False, sig.nlos[:-1]])
                      | (sample.reflector != np.r_[-1, sample.reflector[:-1]]))
    p_slip = 1.0 - (1.0 - p_slip) * (1.0 - cfg.transition_slip * changed)
    rs = stream(s.seed, "slips", s.vcode)
    slip = tracked & ~new_lock & (rs.random(n) < p_slip)
    size = rs.geometric(cfg.slip_geometric_p, n) * np.where(rs.random(n) < 0.5, -1, 1)
    flagged = rs.random(n) < cfg.slip_flagged
    reacquired = new_lock & same
    code_sigma = cfg.code_sigma_m(sig.cn0_dll)
    unit = gauss_markov(stream(s.seed, "code-thermal", s.vcode), s.n_grid, 0.1,
                        cfg.code_corr_s(), N_SAT)
    persistent = persistent_code_error(s.seed, s.vcode, s.n_grid, opts.persistent_code_bias_m,
                                       opts.persistent_code_bias_corr_s)[s.g, col]
    phase_sigma_m = cfg.phase_sigma_rad(sig.cn0_pll) * _CYCLE_M
    phase_thermal = phase_sigma_m * stream(s.seed, "phase-thermal", s.vcode).standard_normal(n)
    dop_noise = (cfg.doppler_sigma_hz(sig.cn0_pll)
                 * stream(s.seed, "doppler-thermal", s.vcode).standard_normal(n))
    est = gauss_markov(stream(s.seed, "cn0-estimate", s.vcode), s.n_grid, 0.1,
                       opts.budget.estimator_corr_s, N_SAT)[s.g, col]
    snr = cn0_est + estimator_sigma_db(cn0_est, opts.budget) * est
    return Tracking(tracked, new_lock, slip, np.where(slip, size, 0).astype(np.int64), flagged,
                    ((slip & flagged) | reacquired).astype(np.int8), reacquired, code_sigma,
                    code_sigma * unit[s.g, col], persistent, phase_sigma_m, phase_thermal,
                    tracked_nlos_phase(sample.nlos_delay_m, changed, new_lock), dop_noise, snr,
                    changed)


def observables(scene: Scene, atm: Atmosphere, sig: Signal, trk: Tracking
                ) -> tuple[pd.DataFrame, pd.DataFrame, dict]:
    """Code, phase and Doppler in the sign conventions of :mod:`bcead.obs`, and the labels."""
    s, sky = scene, scene.sky
    geo, ep = sky.geometry, s.ep
    rx, n = s.rx, len(ep)
    nlos_err = sig.sample.nlos_delay_m
    common = geo.range_m + C_LIGHT * s.bias[ep] - geo.sat_clock_m + geo.relativity_m + atm.shapiro
    code_error = trk.code_thermal + sig.code_multipath + nlos_err + trk.code_persistent
    phase_error = trk.phase_thermal + sig.phase_multipath + trk.phase_nlos
    pseudorange = common + atm.code_bias + atm.iono + atm.tropo + code_error
    phase_free = common - atm.iono + atm.tropo + atm.windup * _CYCLE_M + phase_error
    arc_start = group_start_index(trk.new_lock)
    ambiguity = np.rint((pseudorange - phase_free) / LAMBDA)[arc_start]
    phase = phase_free + LAMBDA * (ambiguity + group_cumsum(trk.cycles, trk.new_lock))
    rate = (range_rate(geo, s.kin.vel[ep], rx) + C_LIGHT * s.drift[ep]
            - clock_rate_m(s.truth, sky.sat, geo.t_tx))
    doppler = -rate / LAMBDA + trk.doppler_noise
    second = {}
    if s.options.dual_frequency:
        from bcead.replay.second_frequency import second_frequency

        second = second_frequency(s, atm, sig, trk, common, N_SAT)
    week = np.full(n, s.trajectory.week, np.int32)
    tow = np.asarray(s.trajectory.tow, dtype=float)[ep]
    labels = pd.DataFrame({
        "week": week, "tow": tow, "epoch": ep.astype(np.int64), "reference": s.reference[ep],
        "sat": sky.sat.astype(str),
        "prn": sky.prn, "elevation": sky.elevation, "azimuth": sky.azimuth,
        "state": np.array(envmod.STATE_NAMES)[sig.sample.state], "los": sig.los,
        "tracked": trk.tracked, "lock_start": trk.new_lock, "slip": trk.slip,
        "slip_cycles": trk.cycles, "slip_flagged": trk.slip & trk.flagged,
        "lli": trk.lli, "cn0": sig.cn0_avg, "snr": trk.snr,
        "attenuation_db": sig.sample.attenuation_db,
        "code_sigma": trk.code_sigma, "code_error": code_error, "code_thermal": trk.code_thermal,
        "code_multipath": sig.code_multipath, "code_nlos": nlos_err,
        "code_persistent": trk.code_persistent, "phase_error": phase_error,
        "phase_nlos": trk.phase_nlos,
        "phase_thermal": trk.phase_thermal, "phase_multipath": sig.phase_multipath,
        "phase_sigma": trk.phase_sigma_m,
        "iono": atm.iono, "iono_klobuchar": atm.klobuchar,
        "iono_residual": atm.iono - atm.klobuchar,
        "tropo": atm.tropo, "tropo_residual": atm.tropo_residual, "windup": atm.windup,
        "code_bias": atm.code_bias, "rx_clock": C_LIGHT * s.bias[ep],
        "fault": np.abs(code_error) > 3.0 * trk.code_sigma,
    })
    keep = trk.tracked
    observations = pd.DataFrame({
        "week": week[keep], "tow": tow[keep], "system": "G", "prn": sky.prn[keep],
        "sat": sky.sat[keep].astype(str), "pseudorange": pseudorange[keep],
        "phase": phase[keep], "doppler": doppler[keep], "snr": trk.snr[keep],
        "lli": trk.lli[keep], "epoch_flag": np.zeros(int(keep.sum()), np.int8),
        "wavelength": LAMBDA, **{k: v[keep] for k, v in second.items()}, "_epoch": ep[keep]})
    order = np.lexsort((observations["prn"].to_numpy(), observations["_epoch"].to_numpy()))
    observations = observations.iloc[order].drop(columns="_epoch").reset_index(drop=True)
    labels = labels.iloc[np.lexsort((labels["prn"].to_numpy(), labels["epoch"].to_numpy()))]
    labels = labels.reset_index(drop=True)
    meta = {"variant": s.loops.name, "tracking_threshold_dbhz": s.loops.tracking_threshold_dbhz(),
            "rows_visible": int(n), "rows_tracked": int(keep.sum()),
            "slips": int(trk.slip.sum()), "reacquisitions": int(trk.reacquired.sum())}
    return observations, labels, meta


def _enu_offset(pos: np.ndarray, origin: np.ndarray, kin) -> tuple[np.ndarray, ...]:
    """East, north, up of positions about an ECEF origin, m."""
    import pymap3d

    lat, lon, h = pymap3d.ecef2geodetic(*origin, deg=True)
    e, nn, u = pymap3d.ecef2enu(pos[:, 0], pos[:, 1], pos[:, 2], lat, lon, h, deg=True)
    return np.asarray(e), np.asarray(nn), np.asarray(u)
