"""The odometry an observation table carries, and its integration between GNSS epochs.

A recording's wheel odometry (libRSF's ``odom3`` records: body-frame velocity and turn rates with
their variances) travels with its observation table: :func:`attach` puts an :class:`Odometry` in
``table.attrs["odometry"]`` (the table's columns stay :data:`bcead.obs.COLUMNS`, so a table
without odometry is unchanged), :func:`of` reads it back, and :func:`bcead.obs.write_table` /
:func:`~bcead.obs.read_table` keep it in the same Parquet file (metadata key ``bcead.odometry``).

Records (:data:`COLUMNS`): ``week``, ``tow`` (the table's time base), velocities ``vx`` forward,
``vy`` left, ``vz`` up (m/s, body frame), turn rates ``wx wy wz`` (rad/s, ``wz`` positive
counter-clockwise seen from above) and the variance of each (``var_*``). Odometry and GNSS epochs
have their own time stamps: :func:`integrate` integrates the records over each interval between
consecutive epochs (docs/odometry.md, "Time alignment").
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from os import PathLike

import numpy as np
import pandas as pd

from bcead.constants import SECONDS_PER_WEEK
from bcead.errors import InputError

SIGNALS = ("vx", "vy", "vz", "wx", "wy", "wz")
"""Body velocities (m/s) and turn rates (rad/s) of a record."""
VARIANCES = tuple(f"var_{s}" for s in SIGNALS)
"""Their variances ((m/s)^2, (rad/s)^2)."""
COLUMNS = ("week", "tow", *SIGNALS, *VARIANCES)
"""Columns of :attr:`Odometry.records`, in order."""
USED = ("vx", "vy", "vz", "wz")
"""What the motion model integrates: distance, lateral and vertical motion, heading change."""
MAX_SPEED = 100.0
"""m/s: a car's speed in any direction is below it; a larger value is a corrupt record."""
MAX_TURN_RATE = 10.0
"""rad/s: a car's turn rates are below it (about 1 rad/s at most in a tight turn)."""
ATTR = "odometry"
"""Key of the odometry in ``table.attrs``."""
METADATA_KEY = b"bcead.odometry"
"""Key of the odometry in the Parquet metadata of an observation table."""
INTEGRATIONS = ("trapezoid", "hold")
"""How :func:`integrate` reads the records between their stamps."""


def first_violation(frame: pd.DataFrame) -> tuple[int, str] | None:
    """``(row, message)`` of the first record that breaks the odometry's rules, else None:
    finite numbers, time stamps strictly increasing, variances >= 0, speeds below
    :data:`MAX_SPEED`, turn rates below :data:`MAX_TURN_RATE`."""
    t = frame["week"].to_numpy(float) * SECONDS_PER_WEEK + frame["tow"].to_numpy(float)
    values = frame[[*SIGNALS, *VARIANCES]].to_numpy(float)
    checks = [(~np.isfinite(values).all(axis=1), "values must be finite numbers"),
              (np.r_[False, np.diff(t) <= 0], "time stamps must increase strictly, found "
                                              "{tow:g} after the previous record"),
              ((values[:, 6:] < 0).any(axis=1), "variances must be >= 0"),
              ((np.abs(values[:, :3]) > MAX_SPEED).any(axis=1),
               f"speeds must be below {MAX_SPEED:g} m/s (a car)"),
              ((np.abs(values[:, 3:6]) > MAX_TURN_RATE).any(axis=1),
               f"turn rates must be below {MAX_TURN_RATE:g} rad/s (a car)")]
    first = None
    for mask, what in checks:
        if mask.any() and (first is None or int(np.argmax(mask)) < first[0]):
            row = int(np.argmax(mask))
            first = (row, what.format(tow=frame["tow"].iloc[row]))
    return first


@dataclass(frozen=True, eq=False)
class Odometry:
    """A recording's odometry records (immutable: copying a table shares them).

    Attributes
    ----------
    records : DataFrame
        Columns :data:`COLUMNS`, float64 (``week`` int32), in time order.
    source : str
        The file the records were read from (for messages).
    """

    records: pd.DataFrame
    source: str = ""

    @classmethod
    def from_frame(cls, frame: pd.DataFrame, source: str | PathLike | None = None) -> Odometry:
        """Checked records from a frame with the :data:`COLUMNS` (InputError names
        ``source``)."""
        missing = [c for c in COLUMNS if c not in frame.columns]
        if missing:
            raise InputError(source, f"odometry lacks the columns {missing}")
        records = frame[list(COLUMNS)].astype({c: np.float64 for c in COLUMNS[1:]})
        records = records.astype({"week": np.int32}).reset_index(drop=True)
        bad = first_violation(records)
        if bad is not None:
            raise InputError(source, f"odometry record {bad[0] + 1}: {bad[1]}")
        return cls(records, "" if source is None else str(source))

    def __len__(self) -> int:
        return len(self.records)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Odometry) and self.records.equals(other.records)

    __hash__ = None

    def __deepcopy__(self, memo: dict) -> Odometry:
        return self   # immutable: pandas deep-copies attrs on every operation

    def time_seconds(self) -> np.ndarray:
        """Continuous time of each record, ``week * 604800 + tow`` (s)."""
        return self.records["week"].to_numpy(float) * SECONDS_PER_WEEK + \
            self.records["tow"].to_numpy()

    def to_json(self) -> bytes:
        """The records as JSON (floats exactly: Python's shortest round-trip repr)."""
        data = {c: self.records[c].tolist() for c in COLUMNS}
        return json.dumps({"source": self.source, "columns": data}).encode()

    @classmethod
    def from_json(cls, raw: bytes, path: str | PathLike) -> Odometry:
        """Inverse of :meth:`to_json`; InputError names ``path`` (the table file)."""
        try:
            doc = json.loads(raw)
            frame = pd.DataFrame(doc["columns"])
            source = doc.get("source", "")
        except (ValueError, KeyError, TypeError) as exc:
            raise InputError(path, f"the table's odometry metadata is not readable ({exc})") \
                from None
        odometry = cls.from_frame(frame, path)
        return cls(odometry.records, source)


def attach(table: pd.DataFrame, odometry: Odometry | None) -> pd.DataFrame:
    """``table`` carrying ``odometry`` (None: none), in place; returns it."""
    if odometry is None:
        table.attrs.pop(ATTR, None)
    else:
        table.attrs[ATTR] = odometry
    return table


def of(table: pd.DataFrame) -> Odometry | None:
    """The odometry ``table`` carries, or None."""
    value = table.attrs.get(ATTR)
    return value if isinstance(value, Odometry) else None


@dataclass(frozen=True)
class Increments:
    """The odometry integrated over each interval between consecutive epochs.

    Attributes
    ----------
    covered : ndarray of bool, (n_epochs - 1,)
        Whether records cover the interval (else the motion model falls back to the random walk).
    delta : ndarray, (n_epochs - 1, 4)
        Integrals of ``vx, vy, vz`` (m) and ``wz`` (rad) over each interval (0 where not
        covered).
    variance : ndarray, (n_epochs - 1, 4)
        Their variances (row-sum lumping of the records' shared variances; inf where not
        covered).
    records : int
        Records that contribute to a covered interval.
    """

    covered: np.ndarray
    delta: np.ndarray
    variance: np.ndarray
    records: int


def integrate(odometry: Odometry, t: np.ndarray, *, integration: str = "trapezoid",
              max_gap_s: float = 1.0) -> Increments:
    """Integrate the records over every interval ``[t_k, t_k+1]`` of the epoch times ``t``.

    ``trapezoid``: the signals are linear between records (samples at their stamps);
    ``hold``: a record holds over the span that ends at its stamp (libRSF's use of ``odom3``).
    Each integral is ``C v`` with ``C`` the weights of the records; its variance is the row sum
    ``sum_i C_ki (sum_k' C_k'i) var_i`` over the covered intervals, which keeps the variance of
    the distance over any run of intervals exact although the factors are independent. An
    interval is covered when records span it with no spacing above ``max_gap_s``.

    Raises
    ------
    InputError
        A record that contributes has a zero variance of a used signal (:data:`USED`).
    """
    if integration not in INTEGRATIONS:
        raise ValueError(f"integration must be one of {INTEGRATIONS}")
    t = np.asarray(t, dtype=float)
    n_int = max(len(t) - 1, 0)
    tr = odometry.time_seconds()
    values = odometry.records[list(USED)].to_numpy()
    var = odometry.records[[f"var_{s}" for s in USED]].to_numpy()
    rows, cols, weights, gap = _pieces(t, tr, integration, max_gap_s)
    covered = np.zeros(n_int, dtype=bool)
    if len(tr) > 1:
        inside = (t[:-1] >= tr[0]) & (t[1:] <= tr[-1])
        covered = inside & ~np.isin(np.arange(n_int), rows[gap])
    keep = covered[rows]
    rows, cols, weights = rows[keep], cols[keep], weights[keep]
    delta = np.zeros((n_int, 4))
    variance = np.full((n_int, 4), np.inf)
    variance[covered] = 0.0
    column_sum = np.bincount(cols, weights, minlength=len(tr))
    for j in range(4):
        delta[:, j] = np.bincount(rows, weights * values[cols, j], minlength=n_int)
        lumped = np.bincount(rows, weights * column_sum[cols] * var[cols, j], minlength=n_int)
        variance[covered, j] = lumped[covered]
    used = np.unique(cols[weights > 0])
    zero = used[(var[used] <= 0).any(axis=1)]
    if len(zero):
        row = int(zero[0])
        names = [f"var_{s}" for s, v in zip(USED, var[row], strict=True) if v <= 0]
        raise InputError(odometry.source or None, f"odometry record {row + 1} (tow "
                                                  f"{odometry.records['tow'].iloc[row]:g}): "
                                                  f"{', '.join(names)} must be > 0 to weigh "
                                                  "its integral")
    return Increments(covered, delta, variance, len(used))


def _pieces(t: np.ndarray, tr: np.ndarray, integration: str, max_gap_s: float
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Integration weights ``(interval, record, weight)`` of the elementary pieces between the
    union of the epoch and record stamps, and whether each lies in a gap between records."""
    empty = np.zeros(0, dtype=np.int64)
    if len(t) < 2 or len(tr) < 2:
        return empty, empty, np.zeros(0), np.zeros(0, dtype=bool)
    lo, hi = max(t[0], tr[0]), min(t[-1], tr[-1])
    cuts = np.unique(np.concatenate([t, tr]))
    cuts = cuts[(cuts >= lo) & (cuts <= hi)]
    p, q = cuts[:-1], cuts[1:]
    mid = 0.5 * (p + q)
    k = np.searchsorted(t, mid) - 1                      # interval of each piece
    s = np.searchsorted(tr, mid) - 1                     # record segment [tr[s], tr[s + 1]]
    h = tr[s + 1] - tr[s]
    gap = h > max_gap_s
    if integration == "hold":
        return k, s + 1, q - p, gap
    left = ((tr[s + 1] - p) ** 2 - (tr[s + 1] - q) ** 2) / (2.0 * h)
    right = ((q - tr[s]) ** 2 - (p - tr[s]) ** 2) / (2.0 * h)
    return (np.concatenate([k, k]), np.concatenate([s, s + 1]), np.concatenate([left, right]),
            np.concatenate([gap, gap]))
