"""Tracking loops: thermal jitter of code and carrier, loss of lock, re-acquisition, cycle slips.

Loop parameters of the two variants. Both are the same open-source software receiver (the
release's files are named ``sensitivity_00N``: one SDR, different settings); the paper's exact
settings are in Watson et al. 2019, sec. IV, not available offline. ``hq`` is a good SDR
configuration: GNSS-SDR's default DLL bandwidth for GPS L1 C/A (``dll_bw_hz = 2``), carrier
aided, with a half-chip early-late spacing (GNSS-SDR's default ``early_late_space_chips = 0.5``
is early-to-prompt: a 1-chip early-late spacing) and the PLL narrowed after bit
synchronisation; its ``B D`` of 1 Hz chip is what the authors' published HQ residuals require
(the textbook 1 Hz x 0.2 chip is too quiet). ``lq`` keeps the loops it acquires with:
GNSS-SDR's 1-ms PLL default (``pll_bw_hz = 50``) and its pull-in DLL bandwidth
(``dll_bw_init_hz = 20``), the standard 1-chip correlator and no carrier aiding of the code
loop (an unaided DLL needs the wide bandwidth to follow the dynamics).
The 20-Hz DLL is also what the authors' published LQ residuals require: with it the dominant
VDP cluster of the replay's L2 residuals has sigma_range ~5 m as theirs (4.9 m; fitted, see
``docs/replay.md``).

========================  ==========  ==========  ==============================================
parameter                 ``hq``      ``lq``      note
========================  ==========  ==========  ==============================================
PLL noise bandwidth       15 Hz       50 Hz       3rd-order Costas PLL (Kaplan & Hegarty 8.4)
DLL noise bandwidth       2 Hz        20 Hz       non-coherent early-minus-late DLL
carrier aiding of DLL     yes         no          unaided: bandwidth must cover the dynamics
early-late spacing D      0.5 chip    1.0 chip    half-chip vs standard correlator
predetection time T       20 ms       1 ms        after / without bit synchronisation
re-acquisition dwell      1 s         2 s         C/N0 above threshold + 3 dB for this long
lock loss (computed)      25.0 dB-Hz  27.3 dB-Hz  C/N0 detector / carrier-lock indicator
code sigma 45/35 dB-Hz    1.17/3.7 m  5.4/21 m    thermal, the formula below
========================  ==========  ==========  ==============================================

Thermal jitter (Kaplan & Hegarty, *Understanding GPS/GNSS*, 3rd ed., 2017, sec. 8.5)::

    sigma_DLL = chip * sqrt(B_dll D / (2 c/n0) * (1 + 2 / (T (2 - D) c/n0)))        [m]
    sigma_PLL = sqrt(B_pll / c/n0 * (1 + 1 / (2 T c/n0)))                           [rad]

(``c/n0`` in Hz), with the oscillator's Allan-deviation jitter added in quadrature to the PLL,
``theta_A = 160 sigma_y f_L / B_pll`` deg for a 3rd-order loop (same section), ``sigma_y = 1e-10``
(TCXO at 0.1 s). The code noise is time-correlated like the loop's output, a Gauss-Markov process
of correlation time ``1 / (4 B_dll)``; the carrier and Doppler noise are white at 10 Hz. Doppler
jitter: ``sigma_f = sigma_PLL omega_n / (2 pi)``, ``omega_n = B_pll / 0.7845`` (3rd order).

Loss of lock: the SDR's own lock detectors, as an open-source software receiver has them
(GNSS-SDR's tracking blocks: a C/N0 detector, ``cn0_min = 25`` dB-Hz on the estimated C/N0, and
a carrier-lock indicator ``cos(2 dphi) >= carrier_lock_th = 0.7``, i.e. a phase error within
22.8 deg), not a textbook margin. For a Gaussian phase error of the loop's jitter sigma the
indicator's mean is ``exp(-2 sigma^2)``: it fails for ``sigma_PLL > 24.2 deg``; the code loop
holds while ``3 sigma_DLL <= D`` chips (Kaplan & Hegarty 8.5). A channel is dropped when the
receiver's C/N0 estimate falls below ``cn0_min`` or the loop-averaged C/N0 below the loops'
limit (the larger of the two C/N0, :meth:`TrackingConfig.tracking_threshold_dbhz`), or the
signal is blocked; it re-acquires after the dwell above both plus 3 dB, with a new carrier
ambiguity. So the degraded loops of ``lq`` keep tracking signals down to ~26 dB-Hz, where
their jitter is large and their carrier slips every second or so ("tracking weak signals"),
and lose them earlier than the good loops of ``hq`` (25 dB-Hz, the C/N0 detector). A
satellite rising through the 10-deg output mask is already tracked (the receiver tracks
below the mask).

Cycle slips: the mean time between slips of a Costas loop with loop SNR ``rho = 1/sigma^2`` is
``pi^2 x I0(x)^2 / (2 B_pll)``, ``x = rho / 4`` (Viterbi 1963, first-order-loop result, applied
to the instantaneous C/N0 so that fading dips count), and a change between LOS and NLOS slips with
probability 0.5. Slip sizes are integer cycles: 1 (60 %), 2 (24 %), ... (geometric); 90 % of the
slips are flagged by the receiver (LLI bit 0); the rest must be found by the arc detector.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import i0e

from bcead.constants import GPS_L1_HZ, GPS_L1_WAVELENGTH
from bcead.replay.multipath import CHIP_M
from bcead.replay.processes import group_cumsum
from bcead.replay.signal import to_linear


@dataclass(frozen=True)
class TrackingConfig:
    """Tracking-loop parameters of one receiver variant (see module table)."""

    name: str
    pll_bandwidth_hz: float
    dll_bandwidth_hz: float
    spacing_chips: float
    integration_s: float
    reacquisition_s: float
    acquisition_margin_db: float = 3.0
    oscillator_allan: float = 1e-10
    transition_slip: float = 0.5
    slip_flagged: float = 0.9
    slip_geometric_p: float = 0.6
    cn0_min_dbhz: float = 25.0
    """C/N0 detector of the SDR: the channel is dropped below this estimated C/N0, dB-Hz."""
    carrier_lock_threshold: float = 0.7
    """Carrier-lock indicator threshold on ``cos(2 dphi)`` (GNSS-SDR ``carrier_lock_th``)."""
    carrier_aided: bool = True
    """The code loop is aided by the carrier (its noise bandwidth can then be narrow)."""

    def code_sigma_m(self, cn0_dbhz: np.ndarray) -> np.ndarray:
        """Thermal code jitter, m, of the non-coherent early-minus-late DLL."""
        cn0 = to_linear(cn0_dbhz)
        d, t = self.spacing_chips, self.integration_s
        var = self.dll_bandwidth_hz * d / (2.0 * cn0) * (1.0 + 2.0 / (t * (2.0 - d) * cn0))
        return CHIP_M * np.sqrt(var)

    def phase_sigma_rad(self, cn0_dbhz: np.ndarray) -> np.ndarray:
        """Carrier jitter, rad: thermal Costas-PLL jitter and oscillator jitter in quadrature."""
        cn0 = to_linear(cn0_dbhz)
        thermal = self.pll_bandwidth_hz / cn0 * (1.0 + 1.0 / (2.0 * self.integration_s * cn0))
        osc = np.radians(160.0 * self.oscillator_allan * GPS_L1_HZ / self.pll_bandwidth_hz)
        return np.sqrt(thermal + osc * osc)

    def doppler_sigma_hz(self, cn0_dbhz: np.ndarray) -> np.ndarray:
        """Doppler jitter, Hz: ``sigma_PLL omega_n / (2 pi)``."""
        omega_n = self.pll_bandwidth_hz / 0.7845
        return self.phase_sigma_rad(cn0_dbhz) * omega_n / (2.0 * np.pi)

    def code_corr_s(self) -> float:
        """Correlation time of the DLL output noise, s."""
        return 1.0 / (4.0 * self.dll_bandwidth_hz)

    def loop_threshold_dbhz(self) -> float:
        """Loop-averaged C/N0 below which the loops fail, dB-Hz: the carrier-lock indicator's
        mean ``exp(-2 sigma_PLL^2)`` below its threshold, or ``3 sigma_DLL > D``."""
        grid = np.arange(5.0, 50.0, 0.01)
        sigma_max = np.sqrt(-np.log(self.carrier_lock_threshold) / 2.0)
        pll_ok = self.phase_sigma_rad(grid) <= sigma_max
        dll_ok = 3.0 * self.code_sigma_m(grid) / CHIP_M <= self.spacing_chips
        ok = pll_ok & dll_ok
        return float(grid[np.argmax(ok)]) if ok.any() else float("inf")

    def tracking_threshold_dbhz(self) -> float:
        """C/N0 below which the receiver drops the channel, dB-Hz (loops or C/N0 detector)."""
        return max(self.loop_threshold_dbhz(), self.cn0_min_dbhz)

    def mean_time_to_slip_s(self, cn0_dbhz: np.ndarray) -> np.ndarray:
        """Mean time between cycle slips of the Costas loop, s (Viterbi 1963)."""
        x = 1.0 / (4.0 * self.phase_sigma_rad(cn0_dbhz) ** 2)
        log_t = (np.log(np.pi**2 * x / (2.0 * self.pll_bandwidth_hz))
                 + 2.0 * (np.log(i0e(x)) + x))
        return np.exp(np.minimum(log_t, 700.0))


VARIANTS: dict[str, TrackingConfig] = {
    "hq": TrackingConfig("hq", pll_bandwidth_hz=15.0, dll_bandwidth_hz=2.0, spacing_chips=0.5,
                         integration_s=0.020, reacquisition_s=1.0, carrier_aided=True),
    "lq": TrackingConfig("lq", pll_bandwidth_hz=50.0, dll_bandwidth_hz=20.0, spacing_chips=1.0,
                         integration_s=0.001, reacquisition_s=2.0, carrier_aided=False),
}
"""The two receiver variants of the release."""


def lock_state(t: np.ndarray, visible: np.ndarray, available: np.ndarray, cn0_dbhz: np.ndarray,
               config: TrackingConfig, detector_dbhz: np.ndarray | None = None
               ) -> tuple[np.ndarray, np.ndarray]:
    """Which (epoch, satellite) cells are tracked, and where a new lock starts.

    Parameters
    ----------
    t : numpy.ndarray
        ``(n,)`` epoch times, s.
    visible : numpy.ndarray of bool
        ``(n, m)`` satellite above the output mask.
    available : numpy.ndarray of bool
        ``(n, m)`` a signal reaches the antenna (not blocked).
    cn0_dbhz : numpy.ndarray
        ``(n, m)`` loop-averaged C/N0, dB-Hz (NaN where not visible).
    config : TrackingConfig
        The loops.
    detector_dbhz : numpy.ndarray, optional
        ``(n, m)`` the receiver's C/N0 estimate, dB-Hz, for its C/N0 detector (default: the
        loop-averaged C/N0).

    Returns
    -------
    tracked, new_lock : numpy.ndarray of bool
        ``(n, m)``: the satellite is tracked; this epoch starts a new carrier lock (new ambiguity).
    """
    loops = config.loop_threshold_dbhz()
    ok = visible & available
    margin = np.where(ok, cn0_dbhz - loops, -np.inf)
    if detector_dbhz is None:
        detector_dbhz = cn0_dbhz
    margin = np.minimum(margin, np.where(ok, detector_dbhz - config.cn0_min_dbhz, -np.inf))
    lost = visible & (margin < 0.0)
    acq_ok = visible & (margin >= config.acquisition_margin_db)
    prev_acq = np.vstack([np.zeros((1, acq_ok.shape[1]), bool), acq_ok[:-1]])
    start = np.where(acq_ok & ~prev_acq, t[:, None], -np.inf)
    start = np.maximum.accumulate(start, axis=0)
    dwell = t[:, None] - start
    prev_vis = np.vstack([np.zeros((1, visible.shape[1]), bool), visible[:-1]])
    rising = acq_ok & ~prev_vis  # enters the output mask already tracked
    event = np.zeros(visible.shape, np.int8)
    event[acq_ok & (dwell >= config.reacquisition_s)] = 1
    event[rising] = 1
    event[lost | ~visible] = -1
    idx = np.arange(event.shape[0])[:, None]
    pos = np.maximum.accumulate(np.where(event != 0, idx, -1), axis=0)
    state = np.take_along_axis(event, np.maximum(pos, 0), axis=0)
    tracked = (pos >= 0) & (state == 1) & visible
    prev_tracked = np.vstack([np.zeros((1, tracked.shape[1]), bool), tracked[:-1]])
    return tracked, tracked & ~prev_tracked


def tracked_nlos_phase(excess_m: np.ndarray, changed: np.ndarray, new_lock: np.ndarray,
                       wavelength: float = GPS_L1_WAVELENGTH) -> np.ndarray:
    """Carrier-phase error of the tracked reflection, m, as a phase-locked loop sees it.

    The carrier phase is only known modulo a cycle: where the tracked signal changes abruptly
    (LOS to NLOS and back, or from one reflector to another), the loop pulls in to the nearest
    cycle of the new signal, so the phase jumps by the excess-path change modulo a wavelength
    (``wavelength``: L1's, or L2's for :mod:`bcead.replay.second_frequency`)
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
    jump = np.where(changed & ~np.asarray(new_lock, bool), np.rint(step / wavelength), 0.0)
    return excess - wavelength * group_cumsum(jump, new_lock)
