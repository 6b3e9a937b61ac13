"""Code errors at the reference trajectory: what every pseudorange says about the receiver.

The reference trajectory stands for the antenna's true position, so each pseudorange can be
checked on its own::

    r = pseudorange - code_correction - |sat - rx_reference|      (bcead.obs conventions)
    e = r - median of r over the epoch's other satellites of the same constellation

The median of the others stands for the receiver clock of that constellation: robust to a
minority of faulty satellites, and a measurement never enters its own clock (constellations with
fewer than :data:`MIN_SATELLITES` satellites at an epoch are dropped there). ``e`` keeps what
no model removes: multipath, NLOS, thermal noise, the residual atmosphere and the broadcast
orbit and clock errors, each less the median of the others. It is the same quantity for a real
file and a replay, so a replay's calibration can be compared with the real collect on any
machine that has the real files; on a replay it equals the labels' injected errors treated the
same way (tested).

Statistics per group (all rows, C/N0 bins, elevation bins): share of the rows, mean (the bias),
median, robust standard deviation (1.4826 MAD), 95th percentile of ``|e|``, share of ``|e| > 5
m``, and the split of ``e`` into a *persistent* part, the centred moving mean over
:data:`PERSISTENT_WINDOW_S` (or :data:`MIN_WINDOW_EPOCHS` epochs of the file, whichever is
longer: 300 s for a 30-s station file) along each satellite's continuous track (a gap is over
:data:`TRACK_GAP_S` and over :data:`GAP_FACTOR` sampling intervals), and the *fast* rest.
The persistent part is what a batch solution whose epochs are tied together by the carrier
phase cannot average away; white noise of standard deviation s leaves about s / sqrt(N) in it
(N samples per window, 100 at 10 Hz). For all rows also:
the spread (standard deviation) of the satellites' mean errors over the data set, and the ROC AUC
of C/N0 and of elevation (lower = more suspect) as detectors of ``|e| > 5 m``.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pandas as pd

from bcead.errors import InputError
from bcead.evaluate.match import DEFAULT_TOLERANCE_S, match_times
from bcead.io.truth import reference_at
from bcead.obs import code_correction

__all__ = ["ERROR_STATISTICS", "MIN_SATELLITES", "PERSISTENT_WINDOW_S", "code_error_table",
           "persistent_window", "reference_code_errors", "robust_std", "sampling_interval"]

MIN_SATELLITES = 4
"""Fewest matched satellites for an epoch's median to stand for the receiver clock."""

PERSISTENT_WINDOW_S = 10.0
"""Length of the centred moving mean that defines the persistent part, s."""

MIN_WINDOW_EPOCHS = 10
"""The persistent window spans at least this many sampling intervals."""

TRACK_GAP_S = 1.0
GAP_FACTOR = 5.0
"""A gap between two epochs of one satellite longer than :data:`TRACK_GAP_S` (s) and than
:data:`GAP_FACTOR` sampling intervals starts a new track."""

LARGE_ERROR_M = 5.0
"""Absolute threshold of a large code error, m (the label of the AUC rows)."""

MAD_TO_SIGMA = 1.482602218505602
"""Robust standard deviation = this x median absolute deviation (normal distribution)."""

CN0_EDGES = (30.0, 35.0, 40.0, 45.0)
ELEVATION_EDGES = (10.0, 20.0, 30.0, 45.0)

ERROR_STATISTICS = ("n_measurements", "share", "bias", "median", "robust_std", "p95_abs",
                    "large_share", "persistent_std", "fast_std", "satellite_bias_std",
                    "auc_cn0", "auc_elevation")
"""Rows of :func:`code_error_table`, in order (the last three for all rows only)."""


def reference_code_errors(table: pd.DataFrame, reference: pd.DataFrame,
                          tolerance: float = DEFAULT_TOLERANCE_S,
                          source: str | None = None) -> pd.DataFrame:
    """Code error ``e`` of every measurement at an epoch matched to the reference.

    Parameters
    ----------
    table : pandas.DataFrame
        Observation table (:mod:`bcead.obs`).
    reference : pandas.DataFrame
        ``tow, x, y, z`` of :func:`bcead.io.truth.read_reference`, same time base as the table,
        or a :func:`~bcead.io.truth.static_reference` (every epoch at that point).
    tolerance : float
        Epochs pair with the first reference row closer than this, s.
    source : str, optional
        The table's file, named in errors.

    Returns
    -------
    pandas.DataFrame
        ``epoch tow sat elevation snr error`` (m), sorted by ``(sat, tow)``.

    Raises
    ------
    InputError
        No epoch of the table matches the reference with at least :data:`MIN_SATELLITES`
        satellites.
    """
    epochs = table.drop_duplicates("epoch")[["epoch", "week", "tow"]]
    reference = reference_at(reference, epochs["week"].to_numpy(), epochs["tow"].to_numpy())
    i_epoch, i_ref = match_times(epochs["tow"].to_numpy(), reference["tow"].to_numpy(), tolerance)
    first = np.unique(i_epoch, return_index=True)[1]
    position = pd.DataFrame(reference[["x", "y", "z"]].to_numpy()[i_ref[first]],
                            columns=["ref_x", "ref_y", "ref_z"])
    position["epoch"] = epochs["epoch"].to_numpy()[i_epoch[first]]
    rows = table.merge(position, on="epoch", how="inner")
    sat = rows[["sat_x", "sat_y", "sat_z"]].to_numpy()
    rx = rows[["ref_x", "ref_y", "ref_z"]].to_numpy()
    raw = rows["pseudorange"].to_numpy() - code_correction(rows) - np.linalg.norm(sat - rx, axis=1)
    clock_group = rows.groupby(["epoch", "system"], sort=False).ngroup().to_numpy()
    keep = np.bincount(clock_group)[clock_group] >= MIN_SATELLITES
    if not keep.any():
        raise InputError(source,
                         f"no epoch matches the reference within {tolerance} s with at least "
                         f"{MIN_SATELLITES} satellites (time bases differ?)")
    error = deviation_from_others(raw[keep], clock_group[keep])
    out = rows[keep].assign(error=error)[["epoch", "tow", "sat", "elevation", "snr", "error"]]
    return out.sort_values(["sat", "tow"], kind="stable").reset_index(drop=True)


def deviation_from_others(values: np.ndarray, groups: np.ndarray) -> np.ndarray:
    """``values[i]`` less the median of the other values of its group (NaN in a group of one)."""
    values = np.asarray(values, dtype=float)
    order = np.lexsort((values, groups))
    v, g = values[order], np.asarray(groups)[order]
    start_flags = np.concatenate([[True], g[1:] != g[:-1]])
    starts = np.flatnonzero(start_flags)
    sizes = np.diff(np.append(starts, v.size))
    start = np.repeat(starts, sizes)
    n = np.repeat(sizes, sizes) - 1  # size of "the others"
    rank = np.arange(v.size) - start

    def other(j: np.ndarray) -> np.ndarray:
        """Value of the j-th smallest of the others (j < rank: itself, else one further)."""
        return v[np.minimum(start + j + (j >= rank), v.size - 1)]

    lower, upper = other((n - 1) // 2), other(n // 2)
    median = np.where(n > 0, 0.5 * (lower + upper), np.nan)
    out = np.empty_like(values)
    out[order] = v - median
    return out


def sampling_interval(errors: pd.DataFrame) -> float:
    """Median step between consecutive epochs of one satellite, s (``errors`` sorted by
    ``(sat, tow)``; NaN when no satellite has two epochs)."""
    tow = errors["tow"].to_numpy(float)
    same = errors["sat"].to_numpy()[1:] == errors["sat"].to_numpy()[:-1]
    steps = np.diff(tow)[same]
    steps = steps[steps > 0]
    return float(np.median(steps)) if steps.size else math.nan


def persistent_window(interval_s: float) -> float:
    """Length of the persistent part's moving mean for a sampling interval, s."""
    if not math.isfinite(interval_s):
        return PERSISTENT_WINDOW_S
    return max(PERSISTENT_WINDOW_S, MIN_WINDOW_EPOCHS * interval_s)


def persistent_part(errors: pd.DataFrame, window_s: float | None = None) -> np.ndarray:
    """Centred moving mean of ``error`` over ``window_s`` (None: :func:`persistent_window` of
    the data's interval) along each satellite's track.

    ``errors`` must be sorted by ``(sat, tow)`` as :func:`reference_code_errors` returns it.
    """
    interval = sampling_interval(errors)
    window_s = persistent_window(interval) if window_s is None else window_s
    gap = max(TRACK_GAP_S, GAP_FACTOR * interval) if math.isfinite(interval) else TRACK_GAP_S
    tow = errors["tow"].to_numpy()
    new_sat = errors["sat"].to_numpy()[1:] != errors["sat"].to_numpy()[:-1]
    new_track = np.concatenate([[True], new_sat | (np.diff(tow) > gap)])
    # tracks laid end to end on one time axis, far apart, so a window never spans two of them
    track = np.cumsum(new_track) - 1
    span = (tow.max() - tow.min()) + 2.0 * window_s + 1.0
    axis = (tow - tow.min()) + track * span
    lo = np.searchsorted(axis, axis - window_s / 2.0, side="left")
    hi = np.searchsorted(axis, axis + window_s / 2.0, side="right")
    cumulative = np.concatenate([[0.0], np.cumsum(errors["error"].to_numpy())])
    return (cumulative[hi] - cumulative[lo]) / (hi - lo)


def robust_std(values: np.ndarray) -> float:
    """Robust standard deviation: :data:`MAD_TO_SIGMA` x the median absolute deviation."""
    v = np.asarray(values, dtype=float)
    return MAD_TO_SIGMA * float(np.median(np.abs(v - np.median(v))))


def _auc(large: np.ndarray, suspicion: np.ndarray) -> float:
    """ROC AUC of ``suspicion`` as a detector of ``large`` (NaN if one class is empty)."""
    from sklearn.metrics import roc_auc_score

    keep = np.isfinite(suspicion)
    if keep.sum() == 0 or large[keep].all() or not large[keep].any():
        return math.nan
    return float(roc_auc_score(large[keep], suspicion[keep]))


def _group_statistics(e: np.ndarray, persistent: np.ndarray, n_total: int) -> dict[str, float]:
    if e.size == 0:
        return {}
    fast = e - persistent
    return {"n_measurements": float(e.size), "share": e.size / n_total, "bias": float(e.mean()),
            "median": float(np.median(e)),
            "robust_std": robust_std(e),
            "p95_abs": float(np.percentile(np.abs(e), 95.0)),
            "large_share": float(np.mean(np.abs(e) > LARGE_ERROR_M)),
            "persistent_std": float(np.std(persistent)), "fast_std": float(np.std(fast))}


def _bins(values: np.ndarray, edges: tuple[float, ...], name: str) -> list[tuple[str, np.ndarray]]:
    bounds = (-math.inf, *edges, math.inf)
    groups = []
    for lo, hi in itertools.pairwise(bounds):
        label = (f"{name} <{hi:g}" if lo == -math.inf else f"{name} >={lo:g}" if hi == math.inf
                 else f"{name} {lo:g}-{hi:g}")
        groups.append((label, (values >= lo) & (values < hi)))
    return groups


def code_error_table(errors: pd.DataFrame) -> pd.DataFrame:
    """Rows :data:`ERROR_STATISTICS`; columns ``ALL``, the C/N0 and the elevation bins.

    Bins without rows are left out (e.g. the C/N0 bins of a file without signal strength). The
    table's ``attrs`` hold ``persistent_window_s`` and the row label that names it.
    """
    e = errors["error"].to_numpy(float)
    window = persistent_window(sampling_interval(errors))
    persistent = persistent_part(errors, window)
    snr = errors["snr"].to_numpy(float)
    elevation = errors["elevation"].to_numpy(float)
    columns = {"ALL": _group_statistics(e, persistent, e.size)}
    for label, mask in _bins(snr, CN0_EDGES, "C/N0") + _bins(elevation, ELEVATION_EDGES, "EL"):
        stats = _group_statistics(e[mask], persistent[mask], e.size)
        if stats:
            columns[label] = stats
    satellite_means = errors.groupby("sat")["error"].mean()
    large = np.abs(e) > LARGE_ERROR_M
    columns["ALL"].update({"satellite_bias_std": float(satellite_means.std(ddof=0)),
                           "auc_cn0": _auc(large, -snr), "auc_elevation": _auc(large, -elevation)})
    data = {c: [stats.get(r, math.nan) for r in ERROR_STATISTICS] for c, stats in columns.items()}
    table = pd.DataFrame(data, index=list(ERROR_STATISTICS), dtype="float64")
    table.attrs.update(persistent_window_s=window,
                       row_labels={"persistent_std": f"std. dev., {window:g}-s mean"})
    return table
