"""The horizontal error per epoch: over time with the satellites in the fit, and its distribution.

- :func:`error_time`: each estimator's horizontal error against time (top) and, below, the
  number of satellites in the fit at each epoch and how many of them each given estimator kept
  at full weight. Long collects are drawn through a min / max decimation (every spike stays);
  the data CSV holds the same series as statistics per time bin.
- :func:`error_cdf`: the empirical CDF of every estimator's horizontal error, drawn through its
  quantiles on a fixed probability grid, denser in the tail; the data CSV is that grid.

Both read the per-epoch errors of ``bcead evaluate`` (``week``, ``tow``, ``horizontal``); the
satellite counts come from the per-measurement results of ``bcead estimate``
(:func:`satellites_per_epoch`).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from bcead.obs import time_seconds
from bcead.report.figures import (
    CROWDED,
    break_gaps,
    fit_title,
    gap_threshold,
    new_figure,
    series_style,
    styled,
)
from bcead.report.tables import display_name

__all__ = ["CDF_PROBABILITIES", "decimate", "error_cdf", "error_time", "heavy_tailed",
           "satellites_per_epoch"]

CDF_PROBABILITIES = np.round(np.concatenate([np.arange(0, 198) * 0.005,
                                             0.99 + np.arange(0, 10) * 0.001, [1.0]]), 6)
"""Probabilities at which :func:`error_cdf` draws and writes the quantiles: 0.5 % steps, then
0.1 % steps above 99 %, and the maximum."""

TIME_BINS = 100
"""Time bins of the :func:`error_time` data CSV."""

HEAVY_TAIL = 20.0
"""An error axis is logarithmic when the largest error exceeds this many third quartiles."""


def heavy_tailed(values: list[np.ndarray]) -> bool:
    """True when the largest value is over :data:`HEAVY_TAIL` times the largest third quartile
    (a linear axis would flatten everything else)."""
    finite = [v[np.isfinite(v)] for v in values]
    finite = [v for v in finite if v.size]
    if not finite:
        return False
    q3 = max(float(np.percentile(v, 75)) for v in finite)
    return max(float(v.max()) for v in finite) > HEAVY_TAIL * q3 > 0


def decimate(y: np.ndarray, max_points: int) -> np.ndarray:
    """Sorted indices of at most ``max_points`` of ``y`` that keep its envelope: in each of
    ``max_points // 2`` consecutive blocks, the smallest and the largest value (a spike is never
    dropped, unlike a stride)."""
    n = y.size
    if n <= max_points:
        return np.arange(n)
    blocks = np.array_split(np.arange(n), max(max_points // 2, 1))
    keep = []
    for block in blocks:
        values = np.where(np.isfinite(y[block]), y[block], np.nan)
        if np.isnan(values).all():
            keep.append(block[:1])
            continue
        keep.append(block[[np.nanargmin(values), np.nanargmax(values)]])
    return np.unique(np.concatenate(keep))


def _line(t: np.ndarray, y: np.ndarray, max_points: int) -> np.ndarray:
    """``(t, y)`` rows to draw: decimated, with NaN rows at data gaps (the gap threshold
    widened by the decimation's block length, so that decimation alone never breaks a line)."""
    keep = decimate(y, max_points)
    block = int(np.ceil(y.size / max(max_points // 2, 1))) if keep.size < y.size else 1
    limit = gap_threshold(t) * (2 * block if block > 1 else 1)
    return break_gaps(t[keep], np.column_stack([t[keep], y[keep]]), limit)


def satellites_per_epoch(measurements: pd.DataFrame) -> pd.DataFrame:
    """``week, tow, satellites, kept`` per epoch of per-measurement results (``week, tow, sat,
    downweighted``): satellites in the fit, and those not down-weighted."""
    frame = measurements[["week", "tow", "sat", "downweighted"]]
    kept = frame[~frame["downweighted"].astype(bool)]
    total = frame.groupby(["week", "tow"], sort=True)["sat"].nunique().rename("satellites")
    good = kept.groupby(["week", "tow"], sort=True)["sat"].nunique().rename("kept")
    out = pd.concat([total, good], axis=1).fillna({"kept": 0}).reset_index()
    return out.astype({"satellites": "int64", "kept": "int64"})


def _time_bins(t: np.ndarray, bins: int) -> np.ndarray:
    lo, hi = float(np.min(t)), float(np.max(t))
    return np.linspace(lo, hi if hi > lo else lo + 1.0, bins + 1)


def _binned(edges: np.ndarray, t: np.ndarray, y: np.ndarray, how: str) -> np.ndarray:
    index = np.clip(np.searchsorted(edges, t, side="right") - 1, 0, edges.size - 2)
    out = np.full(edges.size - 1, np.nan)
    frame = pd.DataFrame({"bin": index, "y": y}).dropna()
    stats = frame.groupby("bin")["y"].agg(how)
    out[stats.index.to_numpy()] = stats.to_numpy(float)
    return out


@styled
def error_time(errors: Mapping[str, pd.DataFrame], *, title: str,
               satellites: Mapping[str, pd.DataFrame] | None = None, max_points: int = 4000,
               bins: int = TIME_BINS, scale: str = "auto") -> tuple[Figure, pd.DataFrame]:
    """Horizontal error against time, with the satellites in the fit per epoch below.

    Parameters
    ----------
    errors : mapping
        Estimator id -> per-epoch errors (``week``, ``tow``, ``horizontal`` m), in legend order.
    title : str
        Figure title.
    satellites : mapping, optional
        Estimator id -> :func:`satellites_per_epoch` of its measurements: the first gives the
        satellites in the fit; each whose kept count differs from it adds its own line.
    max_points : int
        Most points drawn per line (:func:`decimate`).
    bins : int
        Time bins of the data CSV.
    scale : {"auto", "linear", "log"}
        Error axis; ``auto`` is logarithmic for heavy tails (:func:`heavy_tailed`).

    Returns
    -------
    (Figure, pandas.DataFrame)
        The figure and, per time bin (s from the first epoch), each estimator's median and
        maximum error and the fewest / most satellites in the fit and kept.
    """
    times = {k: time_seconds(e).to_numpy(float) for k, e in errors.items()}
    counts = {k: (time_seconds(s).to_numpy(float), s) for k, s in (satellites or {}).items()}
    t0 = min(float(np.min(t)) for t in [*times.values(), *(c[0] for c in counts.values())])
    fig = new_figure(7.0, 5.2 if counts else 3.8)
    axes = (fig.subplots(2, 1, sharex=True, height_ratios=[2.2, 1.0]) if counts
            else [fig.add_subplot()])
    ax = axes[0]
    values = {k: e["horizontal"].to_numpy(float) for k, e in errors.items()}
    for name, y in values.items():
        drawn = _line(times[name] - t0, y, max_points)
        ax.plot(drawn[:, 0], drawn[:, 1], linewidth=0.6, alpha=0.85, **series_style(name))
    log = scale == "log" or (scale == "auto" and heavy_tailed(list(values.values())))
    ax.set_yscale("log" if log else "linear")
    if not log:
        ax.set_ylim(bottom=0.0)
    ax.set_ylabel("horizontal error (m)" + (", log scale" if log else ""))
    ax.set_title(fit_title(fig, title))
    ax.legend(loc="upper right", fontsize=6, ncol=2 if len(values) > CROWDED // 2 else 1,
              framealpha=0.8)
    all_t = np.concatenate([*times.values(), *(c[0] for c in counts.values())]) - t0
    edges = _time_bins(all_t, bins)
    data = {"t_start_s": edges[:-1], "t_end_s": edges[1:]}
    for name, y in values.items():
        data[f"{name}_median"] = _binned(edges, times[name] - t0, y, "median")
        data[f"{name}_max"] = _binned(edges, times[name] - t0, y, "max")
    if counts:
        data.update(_satellite_panel(axes[1], counts, t0, edges, max_points))
        axes[1].set_xlabel("time since the first epoch (s)")
    else:
        ax.set_xlabel("time since the first epoch (s)")
    return fig, pd.DataFrame(data)


def _satellite_panel(ax, counts: Mapping[str, tuple[np.ndarray, pd.DataFrame]], t0: float,
                     edges: np.ndarray, max_points: int) -> dict[str, np.ndarray]:
    """Satellites in the fit (from the first estimator) and kept by each estimator."""
    data: dict[str, np.ndarray] = {}
    first = next(iter(counts))
    t, frame = counts[first]
    total = frame["satellites"].to_numpy(float)
    drawn = _line(t - t0, total, max_points)
    ax.step(drawn[:, 0], drawn[:, 1], where="post", color="black", linewidth=0.8,
            label="in the fit")
    data["satellites_min"] = _binned(edges, t - t0, total, "min")
    data["satellites_max"] = _binned(edges, t - t0, total, "max")
    for name, (t, frame) in counts.items():
        kept = frame["kept"].to_numpy(float)
        if np.array_equal(kept, frame["satellites"].to_numpy(float)):
            continue
        drawn = _line(t - t0, kept, max_points)
        style = series_style(name)
        style["label"] = f"kept by {display_name(name)}"
        ax.step(drawn[:, 0], drawn[:, 1], where="post", linewidth=0.6, alpha=0.85, **style)
        data[f"{name}_kept_min"] = _binned(edges, t - t0, kept, "min")
    ax.set_ylabel("satellites")
    ax.set_ylim(bottom=0.0)
    ax.legend(loc="lower right", fontsize=6, framealpha=0.8)
    return data


@styled
def error_cdf(errors: Mapping[str, np.ndarray], *, title: str,
              scale: str = "auto") -> tuple[Figure, pd.DataFrame]:
    """Empirical CDF of the horizontal error, one line per estimator.

    Parameters
    ----------
    errors : mapping
        Estimator id -> horizontal errors per matched epoch, m, in legend order.
    title : str
        Figure title.
    scale : {"auto", "linear", "log"}
        Error axis; ``auto`` is logarithmic for heavy tails (:func:`heavy_tailed`).

    Returns
    -------
    (Figure, pandas.DataFrame)
        The figure and the drawn quantiles: ``probability`` (:data:`CDF_PROBABILITIES`) and one
        column per estimator (m; the empirical quantile, ``inverted_cdf``).
    """
    fig = new_figure(6.0, 4.2)
    ax = fig.add_subplot()
    data = {"probability": CDF_PROBABILITIES}
    for name, values in errors.items():
        v = np.asarray(values, float)
        v = v[np.isfinite(v)]
        q = (np.quantile(v, CDF_PROBABILITIES, method="inverted_cdf") if v.size
             else np.full(CDF_PROBABILITIES.size, np.nan))
        data[name] = q
        ax.plot(q, CDF_PROBABILITIES, linewidth=1.0, **series_style(name))
    for p in (0.5, 0.95):
        ax.axhline(p, color="0.5", linewidth=0.6, linestyle=":")
    log = scale == "log" or (scale == "auto" and heavy_tailed(
        [np.asarray(v, float) for v in errors.values()]))
    if log:
        ax.set_xscale("log")
    else:
        ax.set_xlim(left=0.0)
    ax.set_ylim(0.0, 1.0)
    ax.set_xlabel("horizontal error (m)" + (", log scale" if log else ""))
    ax.set_ylabel("share of epochs with an error at most x")
    ax.set_title(fit_title(fig, title))
    ax.legend(loc="lower right", fontsize=6 if len(errors) > CROWDED else 7, framealpha=0.8,
              ncol=2 if len(errors) > CROWDED else 1)
    return fig, pd.DataFrame(data)
