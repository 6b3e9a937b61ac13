"""Final pseudorange residuals against elevation and C/N0, per measurement.

:func:`residuals_vs_signal` draws, for each given estimator (one row of panels), the final code
residual of every measurement (``code_residual_final`` of ``bcead estimate --measurements``) against
the satellite's elevation and against its C/N0, the down-weighted measurements apart from the kept
ones, with the median and the 16-84 % band per bin on top (the kept measurements over the
down-weighted). Large collects are drawn from a fixed-seed subsample
(:func:`bcead.report.figures.subsample`); the data CSV holds the binned statistics of every
measurement, not only the drawn ones. A file without signal strength gets the elevation panels only.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from os import PathLike

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from bcead import runs
from bcead.report.figures import fit_title, new_figure, series_style, styled, subsample
from bcead.report.tables import display_name

__all__ = ["AXES", "RESIDUAL_COLUMNS", "binned_residuals", "read_residuals",
           "residuals_vs_signal"]

RESIDUAL_COLUMNS = ("week", "tow", "sat", "code_residual_final", "elevation", "snr",
                    "downweighted")
"""Columns of the per-measurement results this figure reads."""

AXES = {"elevation": ("elevation (deg)", 5.0), "snr": ("C/N0 (dB-Hz)", 2.0)}
"""x axis of each panel: label and bin width of the binned statistics."""

BAND = (16.0, 84.0)
"""Percentiles of the band drawn around each bin's median (one sigma of a normal)."""

TAIL = 0.5
"""Percent of the drawn residuals left outside the y axis at each end (they are counted)."""


def read_residuals(path: str | PathLike) -> pd.DataFrame:
    """Per-measurement results of ``bcead estimate`` (Parquet) with :data:`RESIDUAL_COLUMNS`."""
    return runs.read_measurements(path, RESIDUAL_COLUMNS)


def _edges(x: np.ndarray, width: float) -> np.ndarray:
    lo, hi = math.floor(np.min(x) / width) * width, math.ceil(np.max(x) / width) * width
    return np.arange(lo, max(hi, lo + width) + width / 2, width)


def binned_residuals(x: np.ndarray, r: np.ndarray, downweighted: np.ndarray,
                     width: float) -> pd.DataFrame:
    """Per bin of ``x`` (``width`` wide, aligned on multiples of it): ``bin_low``,
    ``bin_high``, ``n``, ``n_downweighted``, ``median``, ``p16``, ``p84`` and ``rms`` of the
    residuals ``r`` (m); empty bins are left out."""
    edges = _edges(x, width)
    index = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, edges.size - 2)
    rows = []
    for b in np.unique(index):
        sel = index == b
        values = r[sel]
        low, high = np.percentile(values, BAND)
        rows.append({"bin_low": edges[b], "bin_high": edges[b + 1], "n": int(sel.sum()),
                     "n_downweighted": int(downweighted[sel].sum()),
                     "median": float(np.median(values)), "p16": float(low),
                     "p84": float(high), "rms": float(np.sqrt(np.mean(values ** 2)))})
    return pd.DataFrame(rows)


def _limits(ax, r: np.ndarray) -> None:
    """y limits around the central residuals, noting how many drawn points lie outside."""
    if r.size < 50:
        return
    low, high = np.percentile(r, [TAIL, 100.0 - TAIL])
    pad = 0.1 * (high - low) if high > low else 1.0
    ax.set_ylim(low - pad, high + pad)
    outside = int(((r < low - pad) | (r > high + pad)).sum())
    if outside:
        ax.annotate(f"{outside} points outside the axes", (0.02, 0.02),
                    xycoords="axes fraction", fontsize=6, color="0.3")


def _panel(ax, name: str, axis: str, x: np.ndarray, r: np.ndarray, down: np.ndarray,
           drawn: np.ndarray) -> pd.DataFrame:
    colour = series_style(name)["color"] or "C0"
    for mask, style in ((down, {"color": "0.6", "label": "down-weighted"}),
                        (~down, {"color": colour, "label": "kept"})):
        sel = drawn[mask[drawn]]
        if sel.size:
            ax.scatter(x[sel], r[sel], s=2, alpha=0.4, linewidths=0, rasterized=True, **style)
    stats = binned_residuals(x, r, down, AXES[axis][1])
    centre = 0.5 * (stats["bin_low"] + stats["bin_high"])
    ax.fill_between(centre, stats["p16"], stats["p84"], color="black", alpha=0.12,
                    linewidth=0, label="16-84 % per bin")
    ax.plot(centre, stats["median"], color="black", linewidth=1.0, marker="o", markersize=2,
            label="median per bin")
    ax.axhline(0.0, color="0.3", linewidth=0.5)
    _limits(ax, r[drawn])
    ax.set_xlabel(AXES[axis][0])
    ax.set_ylabel(f"{display_name(name)} final code residual (m)")
    return stats.assign(estimator=name, axis=axis)


@styled
def residuals_vs_signal(frames: Mapping[str, pd.DataFrame], *, title: str,
                        max_points: int = 20000) -> tuple[Figure, pd.DataFrame]:
    """Final code residuals against elevation and C/N0, one row of panels per estimator.

    Parameters
    ----------
    frames : mapping
        Estimator id -> its per-measurement results (:func:`read_residuals`), in row order.
    title : str
        Figure title.
    max_points : int
        Most measurements drawn per panel (fixed-seed subsample).

    Returns
    -------
    (Figure, pandas.DataFrame)
        The figure and :func:`binned_residuals` of every measurement per estimator and axis
        (columns ``estimator``, ``axis`` first).
    """
    axes_of = [a for a in AXES if any(np.isfinite(f[a].to_numpy(float)).any()
                                      for f in frames.values())]
    fig = new_figure(3.6 * len(axes_of), 2.9 * len(frames) + 0.5)
    grid = fig.subplots(len(frames), len(axes_of), squeeze=False)
    tables = []
    for row, (name, frame) in zip(grid, frames.items(), strict=True):
        r = frame["code_residual_final"].to_numpy(float)
        down = frame["downweighted"].to_numpy(bool)
        for ax, axis in zip(row, axes_of, strict=True):
            x = frame[axis].to_numpy(float)
            ok = np.isfinite(x) & np.isfinite(r)
            if not ok.any():
                ax.text(0.5, 0.5, f"no {AXES[axis][0]}", transform=ax.transAxes, ha="center")
                continue
            drawn = subsample(int(ok.sum()), max_points)
            tables.append(_panel(ax, name, axis, x[ok], r[ok], down[ok], drawn))
        row[0].legend(loc="upper right", fontsize=6, markerscale=3, framealpha=0.8)
    fig.suptitle(fit_title(fig, title))
    data = pd.concat(tables, ignore_index=True)
    return fig, data[["estimator", "axis", *[c for c in data.columns
                                             if c not in ("estimator", "axis")]]]
