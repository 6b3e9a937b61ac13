"""Which rows of the observation table are used, the variables they touch, and the ordering.

Variables: one state block per epoch ``[x, y, z, clock, (tropo), (isb_<S> per extra system),
(vx, vy, vz) | (heading, grade)]`` (``n_state`` each, epochs in time order; the velocities only
under ``motion.model: constant_velocity``, the odometry states only under ``odometry``, last
because no measurement touches them), then one float ambiguity per phase arc, then the motion
model's constants over the recording (``odometry``: ``gyro_bias, odo_scale, lever_arm``). A
constellation with fewer than ``model.min_system_measurements`` used measurements (other than
the largest) is dropped (log warning) rather than given an inter-system offset. The elimination
ordering ``arc_end`` puts each ambiguity right after the last epoch of its arc, so the
separator of every epoch holds only the arcs alive at that time (never the ambiguities first:
performance.md).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
import pandas as pd

from bcead.core.settings import CoreSettings
from bcead.errors import InputError
from bcead.obs import time_seconds

log = logging.getLogger(__name__)

SYSTEM_ORDER = "GRECJS"
"""Default system order: the first system present is the clock reference."""

VELOCITY = ("vx", "vy", "vz")
"""Velocity state names (m/s, ECEF) of the constant-velocity motion model."""
ODOMETRY = ("heading", "grade")
"""Epoch state names of the odometry motion model (rad; docs/odometry.md)."""
ODOMETRY_CONSTANTS = ("gyro_bias", "odo_scale", "lever_arm")
"""The odometry model's constants over the recording (rad/s, -, m): the last variables."""


@dataclass(frozen=True)
class Layout:
    """Measurements and variables of one batch problem.

    Attributes
    ----------
    rows : ndarray of int, (N,)
        Row positions (``iloc``) in the observation table of the used measurements.
    epoch : ndarray of int, (N,)
        0-based problem epoch of each measurement.
    week, tow, t : ndarray, (n_epochs,)
        GPS week, seconds of week (s) and continuous time (s) of each problem epoch.
    table_epoch : ndarray of int, (n_epochs,)
        The table's ``epoch`` value of each problem epoch.
    systems : tuple of str
        Used systems; the first is the clock reference.
    state_names : tuple of str
        Names of the per-epoch state entries (m; velocities ``vx vy vz`` m/s; the odometry
        states of :data:`ODOMETRY`).
    isb_col : ndarray of int, (N,)
        Index into the epoch state of the measurement's inter-system offset, -1 for the reference.
    dim : int
        1 (code only) or 2 (code and phase) observables per measurement.
    amb : ndarray of int, (N,)
        Ambiguity index of each measurement (-1 when ``dim == 1``).
    arc_ids : ndarray of int, (n_amb,)
        The table's arc id of each ambiguity.
    arc_first : ndarray of int, (n_amb,)
        Measurement index of the first observation of each arc.
    constants : tuple of str
        The motion model's constants over the recording (:data:`ODOMETRY_CONSTANTS` under
        ``motion.model: odometry``, else none), the last variables.
    """

    rows: np.ndarray
    epoch: np.ndarray
    week: np.ndarray
    tow: np.ndarray
    t: np.ndarray
    table_epoch: np.ndarray
    systems: tuple[str, ...]
    state_names: tuple[str, ...]
    isb_col: np.ndarray
    dim: int
    amb: np.ndarray
    arc_ids: np.ndarray
    arc_first: np.ndarray
    constants: tuple[str, ...] = ()

    @property
    def n_meas(self) -> int:
        return len(self.rows)

    @property
    def n_epochs(self) -> int:
        return len(self.t)

    @property
    def n_state(self) -> int:
        return len(self.state_names)

    @property
    def n_amb(self) -> int:
        return len(self.arc_ids)

    @property
    def n_constants(self) -> int:
        return len(self.constants)

    @property
    def n_vars(self) -> int:
        return self.n_epochs * self.n_state + self.n_amb + self.n_constants

    def constant_col(self, name: str) -> int:
        """Variable index of the motion model's constant ``name``."""
        return self.n_epochs * self.n_state + self.n_amb + self.constants.index(name)

    @property
    def velocity_cols(self) -> np.ndarray:
        """Indices of ``vx, vy, vz`` in the epoch state (empty under the random walk)."""
        return np.array([i for i, s in enumerate(self.state_names) if s in VELOCITY],
                        dtype=np.int64)

    @property
    def odometry_cols(self) -> np.ndarray:
        """Indices of the :data:`ODOMETRY` states in the epoch state (empty unless
        ``motion.model: odometry``)."""
        return np.array([i for i, s in enumerate(self.state_names) if s in ODOMETRY],
                        dtype=np.int64)

    @property
    def n_measured(self) -> int:
        """Leading epoch states that measurements touch (all but the trailing velocities or
        odometry states)."""
        return self.n_state - len(self.velocity_cols) - len(self.odometry_cols)

    @property
    def tropo_col(self) -> int:
        return self.state_names.index("tropo") if "tropo" in self.state_names else -1

    def epoch_cols(self) -> np.ndarray:
        """(N, n_state) global variable index of every measurement's epoch state."""
        return self.epoch[:, None] * self.n_state + np.arange(self.n_state)[None, :]

    def amb_cols(self) -> np.ndarray:
        """(N,) global variable index of every measurement's ambiguity (-1 without phase)."""
        base = self.n_epochs * self.n_state
        return np.where(self.amb >= 0, base + self.amb, -1)

    def ordering(self, kind: str = "arc_end") -> np.ndarray | None:
        """Elimination permutation of the variables (None = let the solver choose)."""
        if kind == "auto":
            return None
        n_s = self.n_state
        last_epoch = np.full(self.n_amb, -1, dtype=np.int64)
        np.maximum.at(last_epoch, self.amb[self.amb >= 0], self.epoch[self.amb >= 0])
        # Sort key: epoch blocks at 2k, ambiguities ending at epoch k at 2k + 1, the constants
        # last (their rows of the factor are dense, and only theirs).
        epoch_vars = np.arange(self.n_epochs * n_s)
        keys = np.concatenate([2 * (epoch_vars // n_s), 2 * last_epoch + 1,
                               np.full(self.n_constants, 2 * self.n_epochs + 2)])
        order = np.argsort(keys, kind="stable")
        return order.astype(np.int64)


def build_layout(table: pd.DataFrame, settings: CoreSettings) -> Layout:
    """Select the rows the configured model uses and lay out the variables."""
    source = table.attrs.get("source")
    ms = settings.model
    in_table = set(pd.unique(table["system"]))
    present = [s for s in SYSTEM_ORDER if s in in_table]
    present += sorted(in_table - set(present))
    systems = tuple(ms.systems) if ms.systems is not None else tuple(present)
    keep = table["system"].isin(systems).to_numpy().copy()
    elevation = table["elevation"].to_numpy()
    keep &= ~(elevation < ms.min_elevation_deg)  # NaN elevations are kept
    if ms.min_cn0_dbhz is not None:
        keep &= ~(table["snr"].to_numpy() < ms.min_cn0_dbhz)  # NaN C/N0 is kept
    phase_ok = np.isfinite(table["phase"].to_numpy()) & (table["arc"].to_numpy() >= 0)
    dim = 2 if ms.use_phase and np.any(phase_ok & keep) else 1
    if dim == 2:
        dropped = int(np.sum(keep & ~phase_ok))
        if dropped:
            log.info("dropping %d code-only rows of a phase problem", dropped)
        keep &= phase_ok
    keep &= _enough_per_system(table["system"].to_numpy(), keep, ms.min_system_measurements)
    rows = np.flatnonzero(keep)
    if len(rows) == 0:
        raise InputError(source, f"no measurements left for systems {list(systems)}")
    used = set(pd.unique(table["system"].to_numpy()[rows]))
    systems = tuple(s for s in systems if s in used)
    sub = table.iloc[rows]
    table_epoch, epoch = np.unique(sub["epoch"].to_numpy(), return_inverse=True)
    first = np.r_[0, np.flatnonzero(np.diff(epoch)) + 1]
    t = time_seconds(sub).to_numpy()[first]
    names = ["x", "y", "z", "clock"] + (["tropo"] if ms.tropo_state else [])
    names += [f"isb_{s}" for s in systems[1:]]
    sys_pos = {s: i for i, s in enumerate(systems)}
    sys_idx = sub["system"].map(sys_pos).to_numpy(dtype=np.int64)
    isb0 = len(names) - (len(systems) - 1)
    if settings.motion.model == "constant_velocity":
        names += list(VELOCITY)
    elif settings.motion.model == "odometry":
        names += list(ODOMETRY)
    constants = ODOMETRY_CONSTANTS if settings.motion.model == "odometry" else ()
    isb_col = np.where(sys_idx > 0, isb0 + sys_idx - 1, -1)
    if dim == 2:
        arc_ids, arc_first, amb = np.unique(sub["arc"].to_numpy(), return_index=True,
                                            return_inverse=True)
    else:
        arc_ids = arc_first = np.zeros(0, dtype=np.int64)
        amb = np.full(len(rows), -1, dtype=np.int64)
    return Layout(rows=rows, epoch=epoch.astype(np.int64),
                  week=sub["week"].to_numpy()[first].astype(np.int64),
                  tow=sub["tow"].to_numpy()[first], t=t, table_epoch=table_epoch,
                  systems=systems, state_names=tuple(names), isb_col=isb_col, dim=dim,
                  amb=amb.astype(np.int64), arc_ids=arc_ids.astype(np.int64),
                  arc_first=arc_first.astype(np.int64), constants=constants)


def _enough_per_system(system: np.ndarray, keep: np.ndarray, minimum: int) -> np.ndarray:
    """Mask of rows whose system has at least ``minimum`` kept rows (the system with the most
    rows always stays); warns per dropped system."""
    names, counts = np.unique(system[keep], return_counts=True)
    largest = int(np.argmax(counts)) if len(counts) else -1
    few = [(str(s), int(c)) for i, (s, c) in enumerate(zip(names, counts, strict=True))
           if c < minimum and i != largest]
    for s, c in few:
        log.warning("system %s dropped: %d measurements, fewer than model."
                    "min_system_measurements = %d", s, c, minimum)
    return ~np.isin(system, [s for s, _ in few])
