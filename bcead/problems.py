"""Synthetic observation tables with known truth, controlled faults and metadata.

A generator of :mod:`bcead.obs` tables directly, without the replay simulator's physics: a
receiver moving near a nominal point, satellites on slowly drifting sky tracks, every correction
column filled with non-zero values so the sign conventions are exercised, carrier-phase arcs (one
slip), optional GLONASS with an inter-system clock offset, and faults (code/phase biases and extra
noise, persistent per satellite like NLOS, optionally with lower C/N0). Nothing here knows about the
estimators; the tests and ``bench.estimators`` use it as problems of known truth.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from bcead.constants import GPS_L1_WAVELENGTH
from bcead.core.frames import enu_of
from bcead.obs import conform, validate

NOMINAL = np.array([856514.1467, -4843013.0689, 4047939.8237])
"""The authors' 'greenhouse' nominal point, ECEF m ([BCE] examples/rnx_2_gtsam.cpp)."""

ORBIT_RADIUS = 26_560e3
EARTH_RADIUS = 6_371e3


@dataclass(frozen=True)
class Faults:
    """Faulty satellite-epochs: persistent windows (mean ``dwell_s``) on a ``fraction`` of them.

    Code error of a faulty measurement: ``sign * U(code_bias_m) + N(0, code_sigma_m^2)`` (sign
    positive for NLOS-like faults); phase ``N(phase_bias_m, phase_sigma_m^2)``; C/N0 lowered by
    ``snr_drop_db``. ``low_elevation`` makes low satellites up to 3x more likely to be faulty.
    """

    fraction: float = 0.1
    code_bias_m: tuple[float, float] = (20.0, 40.0)
    code_sigma_m: float = 3.0
    phase_bias_m: float = 0.0
    phase_sigma_m: float = 0.5
    positive: bool = False
    snr_drop_db: float = 0.0
    low_elevation: bool = False
    dwell_s: float = 10.0


@dataclass
class SyntheticProblem:
    """A table with its truth: ``truth`` (week, tow, x, y, z, clock), ``faulty`` per table row."""

    table: pd.DataFrame
    truth: pd.DataFrame
    faulty: np.ndarray
    info: dict = field(default_factory=dict)


def _enu_to_ecef(enu: np.ndarray, origin: np.ndarray) -> np.ndarray:
    """Rotate ENU vectors (N, 3) about ``origin`` into ECEF (the inverse of ``enu_of``)."""
    e_axis = enu_of(origin + np.array([[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]]), origin)
    return enu @ e_axis.T


def make_problem(*, n_epochs: int = 120, rate_hz: float = 1.0, systems: tuple[str, ...] = ("G",),
                 sats_per_system: int = 8, phase: bool = True, nominal: bool = True,
                 code_sigma: float = 2.5, phase_sigma: float = 0.0625, path_m: float = 40.0,
                 faults: Faults | None = None, isb_m: float = 25.0, iono_m: float = 0.0,
                 windup: bool = False, slip: bool = True, line_speed: float | None = None,
                 enu: np.ndarray | None = None, seed: int = 0) -> SyntheticProblem:
    """Generate an observation table and its truth.

    Noise: code and phase variances ``sigma^2 / sin(e)`` (the a-priori model of the estimators
    with default weighting). ``path_m`` is the size of the receiver's loop about the nominal point;
    ``line_speed`` (m/s) drives a straight line north-east at that constant speed instead;
    ``enu`` (n_epochs, 3) gives the receiver's path (east, north, up about the nominal point).
    """
    rng = np.random.default_rng(seed)
    t = np.arange(n_epochs) / rate_hz
    # Truth trajectory: a smooth loop in the local horizontal plane, start 0.5 m from nominal.
    w = 2 * np.pi / max(t[-1], 1.0)
    if enu is None:
        enu = np.stack([path_m * np.sin(w * t), path_m * (1 - np.cos(w * t)) * 0.5,
                        0.2 * path_m * np.sin(2 * w * t) * 0.1], axis=1) + \
            np.array([0.3, -0.4, 0.2])
    if line_speed is not None:
        enu = np.array([0.3, -0.4, 0.2]) + line_speed * t[:, None] * np.array([0.6, 0.8, 0.0])
    rx = NOMINAL + _enu_to_ecef(enu, NOMINAL)
    clock = 3000.0 + 0.8 * t + np.cumsum(rng.normal(0, 0.3, n_epochs))
    sats = [f"{s}{p:02d}" for s in systems for p in range(1, sats_per_system + 1)]
    n_sat = len(sats)
    # Stratified sky: every system spans low to high elevations and all azimuths.
    per = sats_per_system
    az0 = (np.tile(np.arange(per) * 360.0 / per, len(systems)) + rng.uniform(0, 360, 1)
           + rng.uniform(-15, 15, n_sat)) % 360.0
    sin_el = np.linspace(np.sin(np.radians(12)), 0.95, per)
    el0 = np.degrees(np.arcsin(np.concatenate([rng.permutation(sin_el) for _ in systems])))
    el_rate = rng.uniform(-0.004, 0.004, n_sat)
    az_rate = rng.uniform(-0.006, 0.006, n_sat)
    el = np.clip(el0[None, :] + el_rate[None, :] * t[:, None], 8.0, 89.0)   # (T, S) deg
    az = (az0[None, :] + az_rate[None, :] * t[:, None]) % 360.0
    e, a = np.radians(el), np.radians(az)
    slant = np.sqrt(ORBIT_RADIUS**2 - (EARTH_RADIUS * np.cos(e)) ** 2) - EARTH_RADIUS * np.sin(e)
    los = np.stack([np.cos(e) * np.sin(a), np.cos(e) * np.cos(a), np.sin(e)], axis=-1)
    sat_pos = NOMINAL + _enu_to_ecef((los * slant[..., None]).reshape(-1, 3), NOMINAL)
    sat_pos = sat_pos.reshape(n_epochs, n_sat, 3)

    rows = pd.DataFrame({
        "epoch": np.repeat(np.arange(n_epochs), n_sat),
        "sat": np.tile(sats, n_epochs),
    })
    rows["system"] = rows["sat"].str[0]
    rows["prn"] = rows["sat"].str[1:].astype(int)
    k = rows["epoch"].to_numpy()
    s_idx = np.tile(np.arange(n_sat), n_epochs)
    sp = sat_pos.reshape(-1, 3)
    rxr = rx[k]
    geo = np.linalg.norm(sp - rxr, axis=1)
    el_true = np.degrees(np.arcsin(np.clip(np.einsum("ij,ij->i", enu_of(sp, rxr),
                                                     np.array([[0, 0, 1.0]])) / geo, -1, 1)))
    sin_e = np.sin(np.radians(el_true))
    n = len(rows)
    sat_clock = rng.uniform(-2e5, 2e5, n_sat)[s_idx] + 0.01 * k
    relativity = rng.uniform(-10, 10, n_sat)[s_idx]
    code_bias = rng.uniform(-3, 3, n_sat)[s_idx]
    tropo = 2.4 / np.maximum(sin_e, 0.05)
    shapiro = np.full(n, 0.015)
    sat_pco = rng.uniform(-1, 1, n_sat)[s_idx]
    windup_rad = (0.3 * np.sin(0.01 * k + s_idx) if windup else np.zeros(n))
    iono = iono_m / np.maximum(sin_e, 0.2)
    isb = np.where(rows["system"].to_numpy() == systems[0], 0.0, isb_m)
    wavelength = np.full(n, GPS_L1_WAVELENGTH)
    arc = s_idx.copy()
    if slip and n_epochs > 4:
        arc = np.where((s_idx == 0) & (k >= n_epochs // 2), n_sat, arc)
    ambiguity = rng.uniform(-1e3, 1e3, n_sat + 1)[arc]
    sd = np.sqrt(1.0 / np.maximum(sin_e, 0.05))
    code_err = rng.normal(0, code_sigma, n) * sd
    phase_err = rng.normal(0, phase_sigma, n) * sd
    snr = 32.0 + 14.0 * sin_e + rng.normal(0, 1.5, n)
    faulty = np.zeros(n, dtype=bool)
    if faults is not None:
        faulty = _fault_mask(faults, el_true.reshape(n_epochs, n_sat), rate_hz, rng).ravel()
        nf = int(faulty.sum())
        sign = np.ones(nf) if faults.positive else rng.choice([-1.0, 1.0], nf)
        code_err[faulty] += sign * rng.uniform(*faults.code_bias_m, nf) + \
            rng.normal(0, faults.code_sigma_m, nf)
        phase_err[faulty] += rng.normal(faults.phase_bias_m, faults.phase_sigma_m, nf)
        snr[faulty] -= faults.snr_drop_db
    common = geo + clock[k] + isb - sat_clock + relativity + tropo + shapiro - sat_pco
    rows["pseudorange"] = common + code_bias + iono + code_err
    rows["phase"] = (common - iono + windup_rad * wavelength / (2 * np.pi) + ambiguity
                     + phase_err) if phase else np.nan
    rows["snr"], rows["lli"], rows["doppler"], rows["pr_variance"] = snr, 0, np.nan, np.nan
    rows[["sat_x", "sat_y", "sat_z"]] = sp
    for name, value in [("sat_clock", sat_clock), ("relativity", relativity),
                        ("code_bias", code_bias), ("iono", iono), ("tropo", tropo),
                        ("shapiro", shapiro), ("sat_pco", sat_pco), ("windup", windup_rad),
                        ("wavelength", wavelength)]:
        rows[name] = value
    rows["elevation"] = el_true
    rows["azimuth"] = az.ravel()
    rows["arc"] = arc if phase else -1
    rows[["rx_x", "rx_y", "rx_z"]] = rxr + rng.normal(0, 3.0, (n, 3))
    rows["week"] = 2032
    rows["tow"] = 498_000.0 + t[k]
    table = conform(rows)
    table.attrs = {"source": "synthetic", "format": "synthetic", "time_system": "GPS",
                   "elevation_mask_deg": 8.0}
    if nominal:
        table.attrs["nominal"] = NOMINAL.tolist()
    validate(table)
    key = rows["epoch"].astype(str) + rows["sat"]
    faulty = pd.Series(faulty, index=key).reindex(table["epoch"].astype(str) + table["sat"])
    truth = pd.DataFrame({"week": 2032, "tow": 498_000.0 + t, "x": rx[:, 0], "y": rx[:, 1],
                          "z": rx[:, 2], "clock": clock})
    return SyntheticProblem(table, truth, faulty.to_numpy(dtype=bool),
                            {"isb_m": isb_m})


def _fault_mask(f: Faults, el: np.ndarray, rate_hz: float, rng: np.random.Generator
                ) -> np.ndarray:
    """(T, S) persistent fault windows: a two-state Markov chain per satellite."""
    n_t, n_s = el.shape
    leave = 1.0 / max(f.dwell_s * rate_hz, 1.0)               # P(faulty -> clean) per epoch
    base = np.full(n_s, f.fraction)
    if f.low_elevation:
        weight = np.clip((60.0 - el.mean(axis=0)) / 20.0, 0.3, 3.0)
        base = np.clip(f.fraction * weight / weight.mean(), 0.0, 0.9)
    enter = leave * base / np.maximum(1.0 - base, 1e-9)      # stationary fraction = base
    state = rng.random(n_s) < base
    out = np.zeros((n_t, n_s), dtype=bool)
    u = rng.random((n_t, n_s))
    for i in range(n_t):                                       # loop over epochs of a small table
        state = np.where(state, u[i] >= leave, u[i] < enter)
        out[i] = state
    return out


def position_error(trajectory: pd.DataFrame, truth: pd.DataFrame) -> np.ndarray:
    """(T,) 3-D position error per epoch, m (epochs matched on tow)."""
    merged = trajectory.merge(truth, on=["week", "tow"], suffixes=("", "_t"))
    d = merged[["x", "y", "z"]].to_numpy() - merged[["x_t", "y_t", "z_t"]].to_numpy()
    return np.linalg.norm(d, axis=1)


def outlier_problem(seed: int = 1, **kw) -> SyntheticProblem:
    """Code and phase outliers on 12 % of the satellite-epochs, metadata uninformative."""
    faults = Faults(fraction=0.12, code_bias_m=(15.0, 40.0), code_sigma_m=3.0,
                    phase_sigma_m=0.6, dwell_s=8.0)
    return make_problem(faults=faults, seed=seed, **kw)


def snr_separable_problem(seed: int = 2, **kw) -> SyntheticProblem:
    """NLOS-like faults of moderate size (residuals overlap the clean ones), C/N0 12 dB lower."""
    faults = Faults(fraction=0.2, code_bias_m=(5.0, 12.0), code_sigma_m=2.0, positive=True,
                    phase_sigma_m=0.0, snr_drop_db=12.0, dwell_s=15.0)
    kw = {"phase": False, "sats_per_system": 9, **kw}
    return make_problem(faults=faults, seed=seed, **kw)


def residual_separable_problem(seed: int = 3, **kw) -> SyntheticProblem:
    """Rare, large code faults (80-150 m) that the residuals alone reveal (carrier phase keeps
    the l2 solution close); their C/N0 is also 12 dB lower."""
    faults = Faults(fraction=0.06, code_bias_m=(80.0, 150.0), code_sigma_m=3.0,
                    phase_sigma_m=0.0, snr_drop_db=12.0, dwell_s=5.0)
    return make_problem(faults=faults, seed=seed, **kw)


def urban_problem(seed: int = 4, n_epochs: int = 600, **kw) -> SyntheticProblem:
    """smartLoc-like: GPS + GLONASS at 5 Hz, code only, no nominal point, NLOS errors of tens of
    metres on low-C/N0, mostly low-elevation signals."""
    faults = Faults(fraction=0.25, code_bias_m=(10.0, 60.0), code_sigma_m=5.0, positive=True,
                    phase_sigma_m=0.0, snr_drop_db=10.0, low_elevation=True, dwell_s=6.0)
    kw = {"systems": ("G", "R"), "rate_hz": 5.0, "phase": False, "nominal": False,
          "sats_per_system": 7, "path_m": 200.0, "code_sigma": 3.0, **kw}
    return make_problem(faults=faults, seed=seed, n_epochs=n_epochs, **kw)


@dataclass(frozen=True)
class Car:
    """The truth of a synthetic drive with odometry: what the sensors get wrong.

    ``scale``: the odometer reads ``1 / (1 + scale)`` of the true speed; ``gyro_bias`` (rad/s)
    is added to the turn rate; the antenna sits ``lever_arm`` (m) ahead of the point the
    odometry describes; the road climbs at ``grade`` (rad) in the drive's second half (reached in
10 s). Records at
    ``rate_hz`` from before the first GNSS epoch to after the last, ``offset_s`` off the epochs'
    stamps (stamps of their own), with white noise of the odom3 file's sigmas.
    """

    speed: float = 8.0
    scale: float = 0.02
    gyro_bias: float = 0.005
    lever_arm: float = 1.2
    grade: float = 0.03
    rate_hz: float = 10.0
    offset_s: float = 0.05
    sigma_v: tuple[float, float, float] = (0.05, 0.03, 0.03)
    sigma_w: float = 0.002


def drive_problem(n_epochs: int = 300, rate_hz: float = 5.0, car: Car | None = None,
                  seed: int = 5, **kw) -> SyntheticProblem:
    """A car driving straight, turning left and right (GPS + GLONASS code, 5 Hz) with its
    odometry attached to the table (:mod:`bcead.odometry`): ``info`` holds the true
    ``heading`` (ENU, from east, counter-clockwise) of each epoch and the :class:`Car`."""
    from bcead.odometry import COLUMNS, Odometry, attach

    car = car or Car()
    rng = np.random.default_rng(seed + 1000)
    duration = (n_epochs - 1) / rate_hz
    fine = np.arange(-1.0, duration + 1.0 + 1e-9, 1e-3)         # 1 ms integration grid
    turn_rate = 0.3 * np.sin(2 * np.pi * fine / 40.0) ** 3      # smooth left and right turns
    heading = 0.4 + np.cumsum(turn_rate) * 1e-3
    speed = car.speed * (1.0 + 0.3 * np.sin(2 * np.pi * fine / 23.0))
    grade = car.grade * np.clip((fine - duration / 2) / 10.0, 0.0, 1.0)   # a 10-s vertical curve
    step = speed[:, None] * np.stack([np.cos(heading) * np.cos(grade),
                                      np.sin(heading) * np.cos(grade), np.sin(grade)], axis=1)
    axle = np.cumsum(step, axis=0) * 1e-3
    axle -= axle[np.searchsorted(fine, -1e-9)]                   # at the origin at t = 0
    antenna = axle + car.lever_arm * np.stack([np.cos(heading), np.sin(heading),
                                               np.zeros_like(heading)], axis=1)
    t = np.arange(n_epochs) / rate_hz
    at = np.searchsorted(fine, t - 1e-9)
    problem = make_problem(n_epochs=n_epochs, rate_hz=rate_hz, enu=antenna[at], seed=seed,
                           **{"systems": ("G", "R"), "phase": False, "nominal": False,
                              "sats_per_system": 7, "code_sigma": 3.0, **kw})
    tr = np.arange(car.offset_s - 0.5, duration + 0.5, 1.0 / car.rate_hz)
    rec = np.searchsorted(fine, tr - 1e-9)
    n = len(tr)
    records = {"week": np.full(n, 2032), "tow": 498_000.0 + tr,
               "vx": speed[rec] / (1.0 + car.scale) + rng.normal(0, car.sigma_v[0], n),
               "vy": rng.normal(0, car.sigma_v[1], n), "vz": rng.normal(0, car.sigma_v[2], n),
               "wx": np.zeros(n), "wy": np.zeros(n),
               "wz": turn_rate[rec] + car.gyro_bias + rng.normal(0, car.sigma_w, n)}
    for name, sigma in zip(("vx", "vy", "vz"), car.sigma_v, strict=True):
        records[f"var_{name}"] = np.full(n, sigma**2)
    for name in ("wx", "wy", "wz"):
        records[f"var_{name}"] = np.full(n, car.sigma_w**2)
    odometry = Odometry.from_frame(pd.DataFrame(records)[list(COLUMNS)], "synthetic")
    attach(problem.table, odometry)
    problem.info.update({"heading": heading[at], "car": car})
    return problem
