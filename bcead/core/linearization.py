"""Measurement models: the authors' linear ``paper`` model and the nonlinear ``standard`` one.

Both expose the same vectorised interface over the flat state ``x`` (epoch blocks, then
ambiguities, metres): :meth:`linearize` returns the Jacobian of the predicted observables with
respect to the epoch state, ``H`` (N, d, n_state) (the phase row also has +1 on its ambiguity), and
the residual ``r = h(x) - z`` (N, d) (gtsam's sign). No Python loop touches single measurements.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
import pandas as pd

from bcead.constants import C_LIGHT, OMEGA_E
from bcead.core import compiled
from bcead.core.frames import enu_of
from bcead.core.layout import ODOMETRY, Layout
from bcead.core.motion import ConstantVelocity
from bcead.core.noise import NoiseModel, apriori_noise
from bcead.core.odometry import OdometryFactors, start_headings
from bcead.core.settings import CoreSettings
from bcead.errors import InputError
from bcead.obs import code_correction, phase_correction

log = logging.getLogger(__name__)



def black_eisner(sin_e: np.ndarray) -> np.ndarray:
    """Tropo mapping ``1.001 / sqrt(0.002001 + sin^2 e)`` (:data:`bcead.sources.BCE_FACTOR`)."""
    return 1.001 / np.sqrt(0.002001 + sin_e**2)


@dataclass(frozen=True)
class Priors:
    """Prior on the first epoch, ambiguity priors, the random walk and the motion model's
    factors (constant velocity: Gaussian and linear; odometry: nonlinear). ``rw_var`` is
    ``inf`` for the states the motion model governs (under ``odometry``: in the intervals its
    factors cover)."""

    mean0: np.ndarray     # (n_state,) m (velocities m/s)
    var0: np.ndarray      # (n_state,) m^2 (velocities m^2/s^2)
    amb_mean: np.ndarray  # (n_amb,) m
    amb_var: np.ndarray   # (n_amb,) m^2
    rw_var: np.ndarray    # (n_epochs - 1, n_state) m^2
    motion: ConstantVelocity | OdometryFactors | None = None


class _Model:
    """What both models share: data columns, priors, a-priori noise, state views."""

    def __init__(self, table: pd.DataFrame, layout: Layout, settings: CoreSettings):
        self.layout, self.settings = layout, settings
        sub = table.iloc[layout.rows]
        self.sat = sub[["sat_x", "sat_y", "sat_z"]].to_numpy(dtype=float)
        self.snr = sub["snr"].to_numpy(dtype=float)
        self.pr_variance = sub["pr_variance"].to_numpy(dtype=float)
        self.elevation = sub["elevation"].to_numpy(dtype=float)
        self.azimuth = sub["azimuth"].to_numpy(dtype=float)
        self.source = table.attrs.get("source")
        self.noise_factors = (float(table.attrs.get("code_noise_factor", 1.0)),
                              float(table.attrs.get("phase_noise_factor", 1.0)))
        """Noise of the table's code and phase over one frequency's (a combination's)."""

    def split(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Views ``(epoch states (n_epochs, n_state), ambiguities (n_amb,))`` of ``x`` (the
        motion model's constants follow them)."""
        lay = self.layout
        cut = lay.n_epochs * lay.n_state
        return x[:cut].reshape(lay.n_epochs, lay.n_state), x[cut: cut + lay.n_amb]

    def _tail_jacobian(self, sin_map: np.ndarray) -> np.ndarray:
        """(N, n_state) row with zeros for position, 1 clock, mapping tropo, one-hot ISB."""
        lay = self.layout
        h = np.zeros((lay.n_meas, lay.n_state))
        h[:, 3] = 1.0
        if lay.tropo_col >= 0:
            h[:, lay.tropo_col] = black_eisner(sin_map)
        isb = lay.isb_col >= 0
        h[np.flatnonzero(isb), lay.isb_col[isb]] = 1.0
        return h

    def _priors(self, mean0: np.ndarray, amb_mean: np.ndarray, pos_var: float,
                odometry: OdometryFactors | None = None) -> Priors:
        """Priors in the layout's state order; ``mean0`` (n_state,) is the start's first epoch;
        ``odometry``: the factors of ``motion.model: odometry``."""
        lay, ps, rw = self.layout, self.settings.prior, self.settings.random_walk
        ms = self.settings.motion
        n_vel = len(lay.velocity_cols)
        q_pos = np.inf if n_vel else rw.position_m2_per_s
        var0 = [pos_var] * 3 + [ps.clock_var_m2]
        q = [q_pos] * 3 + [rw.clock_m2_per_s]
        if lay.tropo_col >= 0:
            var0.append(ps.tropo_var_m2)
            q.append(rw.tropo_m2_per_s)
        n_isb = lay.n_measured - len(var0)
        var0 += [ps.isb_var_m2] * n_isb + [ms.velocity_var_m2_per_s2] * n_vel
        q += [rw.isb_m2_per_s] * n_isb + [np.inf] * n_vel
        dt = np.diff(lay.t)
        motion = None
        if n_vel:
            motion = ConstantVelocity(pos=np.arange(3), vel=lay.velocity_cols, dt=dt,
                                      psd=ms.acceleration_psd)
        if odometry is not None:
            o = ms.odometry
            var0 += [o.heading_var_rad2, o.grade_sigma_rad**2]
            q += [o.heading_rate_sigma_rad_s**2, 2.0 * o.grade_sigma_rad**2 / o.grade_time_s]
        rw_var = dt[:, None] * np.array(q)[None, :]
        if odometry is not None:
            heading = lay.state_names.index("heading")
            rw_var[:, heading] *= dt          # sigma = rate * dt: (rate dt)^2
            rw_var[odometry.first, :3] = np.inf        # the odometry factors govern them
            rw_var[odometry.first, heading] = np.inf
            rw_var[odometry.first, lay.state_names.index("grade")] = np.inf
            motion = odometry
        return Priors(mean0=mean0, var0=np.array(var0), amb_mean=amb_mean,
                      amb_var=np.full(lay.n_amb, ps.ambiguity_var_m2), rw_var=rw_var,
                      motion=motion)

    def apriori_noise(self) -> NoiseModel:
        """The a-priori noise of every measurement (weighting as configured)."""
        unknown = int(np.count_nonzero(~np.isfinite(self.snr)))
        if self.settings.noise.weighting == "cn0" and unknown:
            log.warning("%s: noise.weighting 'cn0', but %d of %d measurements have no C/N0: "
                        "they get the base variance (C/N0 = noise.cn0_ref_dbhz)", self.source,
                        unknown, len(self.snr))
        return apriori_noise(self.settings.noise, self.layout.dim, self.sin_weight, self.snr,
                             self.pr_variance, self.noise_factors)

    def linearization_error(self, delta: np.ndarray) -> float:
        """Largest change of a measurement's linearisation caused by the step ``delta``, m."""
        return 0.0

    def state_at(self, positions: np.ndarray) -> np.ndarray:
        """The state whose epochs are at the ECEF ``positions`` (n_epochs, 3): receiver clock
        and inter-system offsets the medians of the code residuals there (as the standard
        model's start), velocities their finite differences, the rest as the initial state."""
        lay = self.layout
        x = self.initial_state()
        states, _ = self.split(x)
        ref = lay.isb_col < 0
        offsets = [3, *np.unique(lay.isb_col[~ref])]
        states[:, :3] = self._position_state(positions)
        states[:, offsets] = 0.0
        clock_and_offsets(states, -self.linearize(x)[1][:, 0], lay)
        if len(lay.velocity_cols) and lay.n_epochs > 1:
            states[:, lay.velocity_cols] = np.gradient(positions, lay.t, axis=0)
        return x

    def _position_state(self, positions: np.ndarray) -> np.ndarray:
        """The position part of the epoch states at ECEF ``positions``."""
        return positions

    def _residual(self, pred: np.ndarray, amb: np.ndarray) -> np.ndarray:
        """``h(x) - z`` (N, d) from the predicted range ``pred`` (N,) (+ ambiguity for phase)."""
        r = np.empty((len(pred), self.layout.dim))
        np.subtract(pred, self.z[:, 0], out=r[:, 0])
        if self.layout.dim == 2:
            r[:, 1] = (pred + amb[self.layout.amb]) - self.z[:, 1]
        return r


class PaperModel(_Model):
    """The authors' model ([BCE] examples/test_gnss_bce.cpp): linear at the nominal point.

    State ``[d (3), clock, (tropo), (ISBs)]`` with position = nominal - d; measurement
    ``z = (range_c - rho_c, phase_c - rho_c)``; ``h = [u, 1, m(e'), ...]`` with ``u`` the fixed
    unit vector nominal -> satellite. Everything is recomputed from the table's columns.
    """

    def __init__(self, table: pd.DataFrame, layout: Layout, settings: CoreSettings):
        super().__init__(table, layout, settings)
        if settings.motion.model == "odometry":
            raise InputError(self.source, "motion.model odometry needs model.mode standard (the "
                                          "paper model is linear at a nominal point)")
        nominal = table.attrs.get("nominal")
        if nominal is None or len(nominal) != 3:
            raise InputError(self.source, "paper mode needs table.attrs['nominal'] (ECEF, m); "
                                          "use model.mode: standard for this table")
        self.nominal = np.asarray(nominal, dtype=float)
        sub = table.iloc[layout.rows]
        diff = self.sat - self.nominal
        rho = np.linalg.norm(diff, axis=1)
        self.u = diff / rho[:, None]
        enu = enu_of(self.sat, self.nominal)
        horizontal = np.hypot(enu[:, 0], enu[:, 1])
        if settings.model.paper_elevation == "authors":
            # Authors' quirk (calcEl): atan2(U, |ENU|) = atan(sin e), so 90 deg becomes 45 deg.
            e_used = np.arctan2(enu[:, 2], np.linalg.norm(enu, axis=1))
        else:
            e_used = np.arctan2(enu[:, 2], horizontal)
        self.elevation_used = np.degrees(e_used)
        self.sin_weight = np.sin(e_used)
        col = {c: sub[c].to_numpy(dtype=float) for c in (
            "sat_clock", "relativity", "shapiro", "tropo", "iono", "sat_pco", "pseudorange",
            "code_bias", "phase", "windup")}
        # Authors' computed range: iono subtracted for BOTH observables (1.1 physics caveat).
        rho_c = (rho - col["sat_clock"] + col["relativity"] + col["shapiro"] + col["tropo"]
                 - col["iono"] - col["sat_pco"])
        range_c = col["pseudorange"] - col["code_bias"]
        z = [range_c - rho_c]
        if layout.dim == 2:
            phase_c = col["phase"] - settings.model.paper_windup_m_per_rad * col["windup"]
            z.append(phase_c - rho_c)
            self._amb_mean = (phase_c - range_c)[layout.arc_first]
            self._amb_start = (col["phase"] - col["pseudorange"])[layout.arc_first]
        else:
            self._amb_mean = self._amb_start = np.zeros(0)
        self.z = np.stack(z, axis=1)
        h = self._tail_jacobian(self.sin_weight)
        h[:, :3] = self.u
        self._h = h
        self.H = _by_state(np.ascontiguousarray(h.T), layout.dim)
        pos_var = settings.prior.position_var_m2
        self.priors = self._priors(np.zeros(layout.n_state), self._amb_mean,
                                   1.0 if pos_var is None else pos_var)

    def initial_state(self) -> np.ndarray:
        """All epoch states 0 (the nominal point), ambiguities phase - range (authors, 3.5)."""
        return np.concatenate([np.zeros(self.layout.n_epochs * self.layout.n_state),
                               self._amb_start])

    def _position_state(self, positions: np.ndarray) -> np.ndarray:
        return self.nominal[None, :] - positions

    def linearize(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        states, amb = self.split(x)
        pred = np.einsum("ns,ns->n", self._h, states[self.layout.epoch])
        return self.H, self._residual(pred, amb)

    def trajectory(self, x: np.ndarray) -> pd.DataFrame:
        states, _ = self.split(x)
        pos = self.nominal[None, :] - states[:, :3]
        return _trajectory_frame(self.layout, pos, states[:, 3])


class StandardModel(_Model):
    """Physically correct model: ``|sat - p| + clock + isb + m(e) T`` (+ ambiguity for phase).

    Code and phase are corrected with :func:`bcead.obs.code_correction` /
    :func:`~bcead.obs.phase_correction`; ranges are relinearised at every iteration.
    """

    def __init__(self, table: pd.DataFrame, layout: Layout, settings: CoreSettings):
        super().__init__(table, layout, settings)
        sub = table.iloc[layout.rows]
        z = [sub["pseudorange"].to_numpy(dtype=float) - code_correction(sub)]
        if layout.dim == 2:
            z.append(sub["phase"].to_numpy(dtype=float) - phase_correction(sub))
        self.z = np.stack(z, axis=1)
        self._start = _start_solution(table, sub, layout, settings, self)
        self._r_min = float(np.min(np.linalg.norm(self.sat - self._start[layout.epoch, :3],
                                                  axis=1)))
        rx = self._start[layout.epoch, :3]
        missing = ~np.isfinite(self.elevation) | ~np.isfinite(self.azimuth)
        if missing.any():
            enu = enu_of(self.sat[missing], rx[missing])
            self.elevation[missing] = np.degrees(np.arctan2(enu[:, 2], np.hypot(enu[:, 0],
                                                                                 enu[:, 1])))
            self.azimuth[missing] = np.degrees(np.arctan2(enu[:, 0], enu[:, 1])) % 360.0
        self.elevation_used = self.elevation
        self.sin_weight = np.sin(np.radians(self.elevation))
        self.tail = self._tail_jacobian(np.maximum(self.sin_weight,
                                                   settings.noise.min_sin_elevation))
        self._tail_t = np.ascontiguousarray(self.tail[:, 3:].T)
        self._sat_t = np.ascontiguousarray(self.sat.T)
        # each measurement's epoch state in the flat states, its ISB state and arc (32 bit: the
        # linearisation reads them at every iteration)
        index = np.int32 if layout.n_epochs * layout.n_state < 2**31 else np.int64
        self._base = (layout.epoch * layout.n_state).astype(index)
        self._isb_col = layout.isb_col.astype(np.int32)
        self._arc = layout.amb.astype(np.int32)
        self._tropo_map = np.ascontiguousarray(self.tail[:, layout.tropo_col]) \
            if layout.tropo_col >= 0 else np.zeros(0)
        amb_mean = (self.z[:, 1] - self.z[:, 0])[layout.arc_first] if layout.dim == 2 \
            else np.zeros(0)
        pos_var = settings.prior.position_var_m2
        odometry, self.odometry_records = _odometry_factors(table, layout, settings,
                                                            self._start) \
            if settings.motion.model == "odometry" else (None, 0)
        self.priors = self._priors(self._start[0].copy(), amb_mean,
                                   np.inf if pos_var is None else pos_var, odometry)

    def initial_state(self) -> np.ndarray:
        """The start (SPP or table), the ambiguities' prior means, the constants at 0."""
        return np.concatenate([self._start.ravel(), self.priors.amb_mean,
                               np.zeros(self.layout.n_constants)])

    def linearize(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Ranges and unit vectors in one compiled pass (:func:`bcead.core.compiled.ranges`):
        ``|p - s|`` as ``sqrt((dx^2 + dz^2) + dy^2)`` and the rest as ``(clock + isb) + m T``,
        the summation order of the former ``np.einsum`` over (N, n_state) rows, so solutions
        are bit-identical to it (up to two systems; with more, they differ by rounding)."""
        lay = self.layout
        states, amb = self.split(x)
        hT = np.empty((lay.n_state, lay.n_meas))     # h by state: the assembly reads rows
        r = np.empty((lay.n_meas, lay.dim))
        omega = OMEGA_E if self.settings.model.sagnac else 0.0
        compiled.ranges(states.reshape(-1), self._base, self._sat_t, self._tail_t, omega,
                       C_LIGHT, self._isb_col, self._tropo_map, lay.tropo_col, amb, self._arc,
                       self.z, hT, r)
        return _by_state(hT, lay.dim), r

    def linearization_error(self, delta: np.ndarray) -> float:
        """Second-order term of the range, ``max |dp|^2 / (2 r_min)`` (m), and of the odometry
        factors' rotation by the heading: below it the GN step of the linearised problem is
        the step of the nonlinear one."""
        lay = self.layout
        error = compiled.largest_step(delta, lay.n_epochs, lay.n_state) / (2.0 * self._r_min)
        motion = self.priors.motion
        if isinstance(motion, OdometryFactors):
            error = max(error, motion.linearization_error(delta))
        return error

    def trajectory(self, x: np.ndarray) -> pd.DataFrame:
        states, _ = self.split(x)
        return _trajectory_frame(self.layout, states[:, :3], states[:, 3])


def clock_and_offsets(states: np.ndarray, code: np.ndarray, lay: Layout) -> None:
    """Fill the receiver clock (column 3: per epoch, the median code residual of the reference
    system, gaps filled from the neighbours) and each inter-system offset (the median of its
    system's residuals minus that clock) of ``states`` in place, from the code residuals
    ``code`` (z - range, m) of the layout's measurements."""
    ref = lay.isb_col < 0
    clock = pd.Series(code[ref]).groupby(lay.epoch[ref]).median()
    states[:, 3] = clock.reindex(range(lay.n_epochs)).ffill().bfill().fillna(0.0).to_numpy()
    for col in np.unique(lay.isb_col[~ref]):
        rows = lay.isb_col == col
        states[:, col] = float(np.median(code[rows] - states[lay.epoch[rows], 3]))


def _by_state(hT: np.ndarray, dim: int) -> np.ndarray:
    """(N, dim, n_state) read-only view of the (n_state, N) rows ``hT``, shared by code and
    phase (``H[:, 0, :].T`` is ``hT`` itself, with no copy)."""
    return np.broadcast_to(hT.T[:, None, :], (hT.shape[1], dim, hT.shape[0]))


def _trajectory_frame(layout: Layout, pos: np.ndarray, clock: np.ndarray) -> pd.DataFrame:
    return pd.DataFrame({"week": layout.week.astype(np.int32), "tow": layout.tow,
                         "x": pos[:, 0], "y": pos[:, 1], "z": pos[:, 2], "clock": clock})


def _start_solution(table: pd.DataFrame, sub: pd.DataFrame, layout: Layout, settings: CoreSettings,
                    model: StandardModel) -> np.ndarray:
    """(n_epochs, n_state) start: SPP (bcead.model.spp) or the table's rx with median clocks."""
    lay = layout
    start = np.zeros((lay.n_epochs, lay.n_state))
    first = np.r_[0, np.flatnonzero(np.diff(lay.epoch)) + 1]
    start[:, :3] = sub[["rx_x", "rx_y", "rx_z"]].to_numpy(dtype=float)[first]
    if settings.model.init == "spp":
        from bcead.model.spp import solve_spp  # the one use of bcead.model by the core

        spp = solve_spp(table)
        key = pd.MultiIndex.from_arrays([lay.week, np.round(lay.tow, 6)])
        spp = spp.set_index([spp["week"].astype(np.int64), np.round(spp["tow"], 6)])
        found = spp.reindex(key)[["x", "y", "z"]].to_numpy(dtype=float)
        good = np.all(np.isfinite(found), axis=1)
        start[good, :3] = found[good]
    code_res = model.z[:, 0] - np.linalg.norm(model.sat - start[lay.epoch, :3], axis=1)
    clock_and_offsets(start, code_res, lay)
    if len(lay.velocity_cols) and lay.n_epochs > 1:
        start[:, lay.velocity_cols] = np.gradient(start[:, :3], lay.t, axis=0)
    return start


def _odometry_factors(table: pd.DataFrame, layout: Layout, settings: CoreSettings,
                      start: np.ndarray) -> tuple[OdometryFactors, int]:
    """The odometry factors of the table's odometry over the layout's epochs and the number of
    records they use; writes the start headings into ``start`` (the other odometry states
    start at 0)."""
    from bcead import odometry as odo

    records = odo.of(table)
    if records is None:
        raise InputError(table.attrs.get("source"), "motion.model odometry needs the "
                         "recording's odometry, and this table has none (libRSF odom3 records, "
                         "kept by bcead observations; table.odometry)")
    o = settings.motion.odometry
    increments = odo.integrate(records, layout.t, integration=o.integration,
                               max_gap_s=o.max_gap_s)
    names = layout.state_names
    cols = {name: names.index(name) for name in ODOMETRY}
    start[:, cols["heading"]] = start_headings(increments, layout.t, start[:, :3])
    n_fallback = int(np.sum(~increments.covered))
    if n_fallback:
        log.info("%s: %d of %d intervals without odometry fall back to the random walk",
                 table.attrs.get("source"), n_fallback, len(increments.covered))
    factors = OdometryFactors.build(increments, layout, start[:, :3],
                                    (o.gyro_bias_sigma_rad_s**2, o.scale_sigma**2,
                                     o.lever_arm_sigma_m**2),
                                    (o.grade_sigma_rad, o.grade_time_s), o.kernel, o.kernel_c)
    return factors, increments.records


def make_model(table: pd.DataFrame, layout: Layout, settings: CoreSettings) -> _Model:
    """The model the settings ask for."""
    cls = PaperModel if settings.model.mode == "paper" else StandardModel
    return cls(table, layout, settings)
