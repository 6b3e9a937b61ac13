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

import numpy as np
import pandas as pd

from bcead.model.atmosphere import klobuchar, tropo_slant
from bcead.model.geometry import shapiro_delay
from bcead.obs import C_LIGHT, GPS_L1_HZ, GPS_L1_WAVELENGTH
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
from bcead.replay.tracking import VARIANTS, lock_state
from bcead.replay.windup import antenna_axes, sun_position_ecef, unwrap_tracks, windup_raw

log = logging.getLogger(__name__)

N_SAT = 32
VARIANT_CODE = {"hq": 1, "lq": 2}
GPS_L2_HZ = 1227.60e6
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


def assemble(*, trajectory, reference, grid, bias, drift, kin, sky, truth, nav, dcb, seed,
             options, doy):
    """Observations frame, labels frame and a summary dict (see module doc)."""
    cfg = VARIANTS[options.variant]
    vcode = VARIANT_CODE[options.variant]
    t = trajectory.t
    pos = np.asarray(trajectory.pos, dtype=float)
    ep, col, geo = sky.epoch, sky.prn.astype(np.int64) - 1, sky.geometry
    el, az = sky.elevation, sky.azimuth
    g, n_grid, n = grid[ep], int(grid[-1]) + 1, len(ep)
    rx = pos[ep]

    # --- atmosphere: standard model + residual
    alpha = nav.ion_alpha if nav.ion_alpha is not None else np.zeros(4)
    beta = nav.ion_beta if nav.ion_beta is not None else np.zeros(4)
    if nav.ion_alpha is None:
        log.warning("%s has no Klobuchar coefficients: the replay has no ionosphere", nav.source)
    klob = klobuchar(alpha, beta, kin.lat[ep], kin.lon[ep], el, az, trajectory.tow[ep])
    factor = iono_factor_grid(stream(seed, "iono-common"), stream(seed, "iono-sat"), n_grid,
                              0.1, N_SAT, options.atmosphere)
    iono = {"residual": iono_true(klob, factor[g, col]), "klobuchar": klob,
            "none": np.zeros_like(klob)}[options.ionosphere]
    tropo_model = tropo_slant(kin.lat[ep], kin.height[ep], el, doy, mapping="niell")
    tropo_res = tropo_zenith_residual(stream(seed, "tropo"), n_grid, 0.1,
                                      options.atmosphere)[g] * tropo_mapping(el)
    tropo = tropo_model + tropo_res
    shapiro = shapiro_delay(rx, geo.sat_pos)
    code_bias = true_code_bias(sky.sat, geo.tgd_m, dcb)
    fwd, left = antenna_axes(rx, kin.heading_deg[ep])
    wind = unwrap_tracks(windup_raw(geo.sat_pos, rx, sun_position_ecef(t)[ep], fwd, left), col)

    # --- environment and signal
    nominal = np.asarray(options.nominal, dtype=float)
    horiz = np.hypot(*_enu_offset(pos, nominal, kin)[:2])
    env = envmod.RouteEnvironment(
        seed, float(kin.distance[-1]), N_SAT, _outages(t, kin.distance, reference),
        lambda s: np.interp(s, kin.distance, horiz), options.environment, options.budget)
    sample = env.sample(kin.distance[ep], t[ep] - t[0], kin.speed[ep], kin.heading_deg[ep],
                        el, az, col)
    sigma_db = options.budget.satellite_sigma_db
    offsets = np.array([stream(seed, "sat-power", prn).normal(0.0, sigma_db)
                        for prn in range(1, N_SAT + 1)])
    base = nominal_cn0(el, offsets[col], options.budget) - sample.attenuation_db
    a, th, f = sample.alpha, sample.theta, sample.fading_hz

    def cn0(gain):
        return base + 10.0 * np.log10(composite_power(a, th, gain))

    cn0_inst, cn0_pll = cn0(1.0), cn0(loop_gain(f, cfg.pll_bandwidth_hz))
    cn0_dll, cn0_avg = cn0(loop_gain(f, cfg.dll_bandwidth_hz)), cn0(loop_gain(f, 0.25))
    state = sample.state
    los = (state == envmod.LOS) | (state == envmod.SHADOWED)
    nlos = state == envmod.NLOS
    code_mp = np.where(los, code_multipath_m(a, sample.tau_m, th, f, cfg.spacing_chips,
                                             cfg.dll_bandwidth_hz), 0.0)
    phase_mp = np.where(los, phase_multipath_rad(a, th, f, cfg.pll_bandwidth_hz) * _CYCLE_M, 0.0)
    nlos_err = sample.nlos_delay_m

    # --- tracking: lock, slips, thermal noise
    n_ep = len(t)
    visible = np.zeros((n_ep, N_SAT), bool)
    visible[ep, col] = True
    available = np.zeros((n_ep, N_SAT), bool)
    available[ep, col] = state != envmod.BLOCKED
    cn0_est = estimated_cn0(base, a, th, f, loop_gain(f, 0.25), options.budget)
    cn0_grid = np.full((n_ep, N_SAT), np.nan)
    cn0_grid[ep, col] = cn0_pll
    detector = np.full((n_ep, N_SAT), np.nan)
    detector[ep, col] = cn0_est
    tracked_g, new_g = lock_state(t, visible, available, cn0_grid, cfg, detector)
    tracked, new_lock = tracked_g[ep, col], new_g[ep, col]
    same = np.r_[False, col[1:] == col[:-1]]
    dt_prev = np.where(same, np.r_[np.inf, np.diff(t[ep])], np.inf)
    p_slip = 1.0 - np.exp(-np.minimum(dt_prev, 1.0) / cfg.mean_time_to_slip_s(cn0_inst))
    changed = same & ((nlos != np.r_[False, nlos[:-1]])
                      | (sample.reflector != np.r_[-1, sample.reflector[:-1]]))
    p_slip = 1.0 - (1.0 - p_slip) * (1.0 - cfg.transition_slip * changed)
    rs = stream(seed, "slips", vcode)
    slip = tracked & ~new_lock & (rs.random(n) < p_slip)
    size = rs.geometric(cfg.slip_geometric_p, n) * np.where(rs.random(n) < 0.5, -1, 1)
    flagged = rs.random(n) < cfg.slip_flagged
    cycles = np.where(slip, size, 0).astype(np.int64)
    reacquired = new_lock & same
    lli = ((slip & flagged) | reacquired).astype(np.int8)

    code_sigma = cfg.code_sigma_m(cn0_dll)
    unit = gauss_markov(stream(seed, "code-thermal", vcode), n_grid, 0.1, cfg.code_corr_s(), N_SAT)
    code_thermal = code_sigma * unit[g, col]
    code_persistent = persistent_code_error(seed, vcode, n_grid, options.persistent_code_bias_m,
                                            options.persistent_code_bias_corr_s)[g, col]
    phase_sigma_m = cfg.phase_sigma_rad(cn0_pll) * _CYCLE_M
    phase_thermal = phase_sigma_m * stream(seed, "phase-thermal", vcode).standard_normal(n)
    dop_noise = (cfg.doppler_sigma_hz(cn0_pll)
                 * stream(seed, "doppler-thermal", vcode).standard_normal(n))
    est = gauss_markov(stream(seed, "cn0-estimate", vcode), n_grid, 0.1,
                       options.budget.estimator_corr_s, N_SAT)[g, col]
    snr = cn0_est + estimator_sigma_db(cn0_est, options.budget) * est
    phase_nlos = tracked_nlos_phase(nlos_err, changed, new_lock)

    # --- observables
    common = geo.range_m + C_LIGHT * bias[ep] - geo.sat_clock_m + geo.relativity_m + shapiro
    code_error = code_thermal + code_mp + nlos_err + code_persistent
    phase_error = phase_thermal + phase_mp + phase_nlos
    pseudorange = common + code_bias + iono + tropo + code_error
    phase_free = common - iono + tropo + wind * _CYCLE_M + phase_error
    arc_start = group_start_index(new_lock)
    ambiguity = np.rint((pseudorange - phase_free) / LAMBDA)[arc_start]
    slips_so_far = group_cumsum(cycles, new_lock)
    phase = phase_free + LAMBDA * (ambiguity + slips_so_far)
    rate = (range_rate(geo, kin.vel[ep], rx) + C_LIGHT * drift[ep]
            - clock_rate_m(truth, sky.sat, geo.t_tx))
    doppler = -rate / LAMBDA + dop_noise

    week = np.full(n, trajectory.week, np.int32)
    tow = np.asarray(trajectory.tow, dtype=float)[ep]
    labels = pd.DataFrame({
        "week": week, "tow": tow, "epoch": ep.astype(np.int64), "reference": reference[ep],
        "sat": sky.sat.astype(str),
        "prn": sky.prn, "elevation": el, "azimuth": az,
        "state": np.array(envmod.STATE_NAMES)[state], "los": los, "tracked": tracked,
        "lock_start": new_lock, "slip": slip, "slip_cycles": cycles, "slip_flagged": slip & flagged,
        "lli": lli, "cn0": cn0_avg, "snr": snr, "attenuation_db": sample.attenuation_db,
        "code_sigma": code_sigma, "code_error": code_error, "code_thermal": code_thermal,
        "code_multipath": code_mp, "code_nlos": nlos_err, "code_persistent": code_persistent,
        "phase_error": phase_error,
        "phase_nlos": phase_nlos,
        "phase_thermal": phase_thermal, "phase_multipath": phase_mp, "phase_sigma": phase_sigma_m,
        "iono": iono, "iono_klobuchar": klob, "iono_residual": iono - klob, "tropo": tropo,
        "tropo_residual": tropo_res, "windup": wind, "code_bias": code_bias,
        "rx_clock": C_LIGHT * bias[ep], "fault": np.abs(code_error) > 3.0 * code_sigma,
    })
    keep = tracked
    observations = pd.DataFrame({
        "week": week[keep], "tow": tow[keep], "system": "G", "prn": sky.prn[keep],
        "sat": sky.sat[keep].astype(str), "pseudorange": pseudorange[keep],
        "phase": phase[keep], "doppler": doppler[keep], "snr": snr[keep],
        "lli": lli[keep], "epoch_flag": np.zeros(int(keep.sum()), np.int8),
        "wavelength": LAMBDA, "_epoch": ep[keep]})
    order = np.lexsort((observations["prn"].to_numpy(), observations["_epoch"].to_numpy()))
    observations = observations.iloc[order].drop(columns="_epoch").reset_index(drop=True)
    labels = labels.iloc[np.lexsort((labels["prn"].to_numpy(), labels["epoch"].to_numpy()))]
    labels = labels.reset_index(drop=True)
    meta = {"variant": cfg.name, "tracking_threshold_dbhz": cfg.tracking_threshold_dbhz(),
            "rows_visible": int(n), "rows_tracked": int(keep.sum()),
            "slips": int(slip.sum()), "reacquisitions": int(reacquired.sum())}
    return observations, labels, meta


def tracked_nlos_phase(excess_m: np.ndarray, changed: np.ndarray,
                       new_lock: np.ndarray) -> np.ndarray:
    """Carrier-phase error of the tracked reflection, m, as a phase-locked loop sees it.

    The carrier phase is only known modulo a cycle: where the tracked signal changes abruptly
    (LOS to NLOS and back, or from one reflector to another), the loop pulls in to the nearest
    cycle of the new signal, so the phase jumps by the excess-path change modulo a wavelength
    and the integer part never enters the measurement. Between such changes the phase follows
    the reflection's excess path continuously, like the code. So within one lock the error is
    ``excess - lambda K``, ``K`` the running sum of ``round(jump / lambda)`` over the changes
    since the lock started (rows sorted by satellite, then time).

    Examples
    --------
    >>> lam = GPS_L1_WAVELENGTH
    >>> e = np.array([0.0, 30.0 * lam + 0.02, 30.0 * lam + 0.05, 0.0])
    >>> out = tracked_nlos_phase(e, np.array([0, 1, 0, 1], bool), np.array([1, 0, 0, 0], bool))
    >>> np.round(out, 3).tolist()
    [0.0, 0.02, 0.05, 0.0]
    """
    excess = np.asarray(excess_m, dtype=float)
    step = np.diff(excess, prepend=0.0)
    jump = np.where(changed & ~np.asarray(new_lock, bool), np.rint(step / LAMBDA), 0.0)
    return excess - LAMBDA * group_cumsum(jump, new_lock)


def _enu_offset(pos: np.ndarray, origin: np.ndarray, kin) -> tuple[np.ndarray, ...]:
    """East, north, up of positions about an ECEF origin, m."""
    import pymap3d

    lat, lon, h = pymap3d.ecef2geodetic(*origin, deg=True)
    e, nn, u = pymap3d.ecef2enu(pos[:, 0], pos[:, 1], pos[:, 2], lat, lon, h, deg=True)
    return np.asarray(e), np.asarray(nn), np.asarray(u)
