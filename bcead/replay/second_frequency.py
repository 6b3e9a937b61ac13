"""The replay's optional second GPS frequency (``ReplayOptions.dual_frequency``): the L1 P(Y)
code P1 and the L2 observables P2 and L2 of a geodetic receiver's semi-codeless tracking.

Sign conventions are those of :mod:`bcead.obs` and :mod:`bcead.replay.observables`; with
``gamma = (f1 / f2)^2`` (IS-GPS-200)::

    P1 = rho + c dt_rx - sat_clock + relativity + b_P1 + I + T + shapiro + e_P1
    P2 = rho + c dt_rx - sat_clock + relativity + b_P2 + gamma I + T + shapiro + e_P2
    L2 = rho + c dt_rx - sat_clock + relativity - gamma I + T + shapiro + windup lambda2 / 2 pi
         + lambda2 (N2 + slips) + e_L2

- Satellite biases: with the CODE P1-P2 DCB of a satellite, ``b_P1 = -beta c DCB(P1-P2)`` and
  ``b_P2 = b_P1 - c DCB(P1-P2)`` (beta = f2^2 / (f1^2 - f2^2)), the C1 bias being ``b_P1 - c
  DCB(P1-C1)``; without it, ``b_P1 = c TGD`` and ``b_P2 = gamma c TGD`` (IS-GPS-200
  20.3.3.3.3.2). Either way the P1 / P2 ionosphere-free combination has no bias, as the
  broadcast and IGS clocks define.
- Receiver errors: each code keeps the L1 multipath, NLOS excess path and persistent error of
  C1 (one antenna, one reflection geometry) and draws its own thermal noise of C1's DLL jitter
  (streams ``code-thermal-p1``, ``code-thermal-l2``); the L2 phase has the L1 carrier's jitter
  and multipath in radians (so ``lambda2 / lambda1`` of them in metres, its own draw), the NLOS
  excess path tracked modulo ``lambda2``, and L1's lock, slips (the same cycle counts) and loss
  of lock indicators: a semi-codeless L2 loop is aided by L1. Losses specific to
  semi-codeless tracking (a few dB of C/N0) are not modelled.

Every draw is a stream of its own, so the L1 observables are bit for bit those of a replay
without the option.
"""

from __future__ import annotations

import numpy as np

from bcead.obs import C_LIGHT, GPS_L1_HZ, GPS_L1_WAVELENGTH
from bcead.replay.processes import gauss_markov, group_cumsum, group_start_index, stream
from bcead.replay.tracking import tracked_nlos_phase

__all__ = ["GAMMA", "GPS_L2_HZ", "LAMBDA_2", "satellite_biases", "second_frequency"]

GPS_L2_HZ = 1227.60e6
"""GPS L2 carrier, Hz."""
GAMMA = (GPS_L1_HZ / GPS_L2_HZ) ** 2
"""(f1 / f2)^2: the L2 ionospheric delay over the L1 one (1.6469)."""
BETA = GPS_L2_HZ**2 / (GPS_L1_HZ**2 - GPS_L2_HZ**2)
LAMBDA_2 = C_LIGHT / GPS_L2_HZ
"""GPS L2 wavelength, m."""


def satellite_biases(sats: np.ndarray, tgd_m: np.ndarray, dcb: dict | None
                     ) -> tuple[np.ndarray, np.ndarray]:
    """True satellite biases ``(b_P1, b_P2)`` of the P1 and P2 codes, m (module doc)."""
    p1p2 = (dcb or {}).get("P1-P2", {})
    ns = np.array([p1p2.get(s, np.nan) for s in sats], dtype=float)
    d12 = ns * C_LIGHT * 1e-9
    tgd = np.nan_to_num(tgd_m)
    b_p1 = np.where(np.isfinite(d12), -BETA * d12, tgd)
    b_p2 = np.where(np.isfinite(d12), b_p1 - d12, GAMMA * tgd)
    return b_p1, b_p2


def second_frequency(scene, atm, sig, trk, common: np.ndarray, n_sat: int
                     ) -> dict[str, np.ndarray]:
    """P1, P2 and L2 of every visible row (:mod:`bcead.replay.observables` inputs; ``n_sat``
    its satellite columns).

    Returns
    -------
    dict
        ``pseudorange_p1``, ``pseudorange_2``, ``phase_2`` (m), ``lli_2``, ``wavelength_2``.
    """
    s, col, n = scene, scene.col, len(scene.ep)
    b_p1, b_p2 = satellite_biases(s.sky.sat, s.sky.geometry.tgd_m, s.dcb)
    shared = sig.code_multipath + sig.sample.nlos_delay_m + trk.code_persistent
    thermal = {name: trk.code_sigma * gauss_markov(stream(s.seed, name, s.vcode), s.n_grid, 0.1,
                                                   s.loops.code_corr_s(), n_sat)[s.g, col]
               for name in ("code-thermal-p1", "code-thermal-l2")}
    p1 = common + b_p1 + atm.iono + atm.tropo + shared + thermal["code-thermal-p1"]
    p2 = common + b_p2 + GAMMA * atm.iono + atm.tropo + shared + thermal["code-thermal-l2"]
    ratio = LAMBDA_2 / GPS_L1_WAVELENGTH
    phase_thermal = (ratio * trk.phase_sigma_m
                     * stream(s.seed, "phase-thermal-l2", s.vcode).standard_normal(n))
    nlos = tracked_nlos_phase(sig.sample.nlos_delay_m, trk.signal_changed, trk.new_lock,
                              LAMBDA_2)
    free = (common - GAMMA * atm.iono + atm.tropo + atm.windup * LAMBDA_2 / (2.0 * np.pi)
            + phase_thermal + ratio * sig.phase_multipath + nlos)
    start = group_start_index(trk.new_lock)
    ambiguity = np.rint((p2 - free) / LAMBDA_2)[start]
    phase_2 = free + LAMBDA_2 * (ambiguity + group_cumsum(trk.cycles, trk.new_lock))
    return {"pseudorange_p1": p1, "pseudorange_2": p2, "phase_2": phase_2,
            "lli_2": trk.lli, "wavelength_2": np.full(n, LAMBDA_2)}

