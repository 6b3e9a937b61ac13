"""How the estimators partition the measurements: the paper's partition and separability figures.

Both figures read the per-measurement results of ``bcead estimate --measurements`` (columns of
:data:`MEASUREMENT_COLUMNS`: residuals at the first and final iteration, metadata, cluster labels).

- :func:`final_partitions`: the residual domain (pseudorange vs carrier-phase residual) coloured by
  cluster at the final iteration, one panel per estimator (BCE beside BCE-AD).
- :func:`domain_scatter`: the first robust iteration's input (the l2 residuals) in the residual
  domain and in two views of the augmented domain (residual vs elevation, residual vs signal
  strength), coloured by the injected-fault labels of replay data or by the first clustering.

Without carrier phase (pseudorange-only data) the residual-domain panels show the pseudorange
residual against elevation instead. Large collects are drawn from a fixed-seed subsample; the data
CSV summarises every group (count, mean and standard deviation of the plotted coordinates).
"""

from __future__ import annotations

from collections.abc import Mapping
from os import PathLike

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from bcead import runs
from bcead.report.figures import fit_title, new_figure, styled, subsample
from bcead.report.tables import display_name

__all__ = ["MEASUREMENT_COLUMNS", "domain_scatter", "final_partitions", "read_measurements"]

MEASUREMENT_COLUMNS = ("week", "tow", "sat", "code_residual_first", "phase_residual_first",
                       "code_residual_final", "phase_residual_final", "elevation", "azimuth",
                       "snr", "label_first", "label_final", "downweighted")
"""Columns of the per-measurement results these figures need."""

AXIS_LABELS = {"code": "pseudorange residual (m)", "phase": "carrier-phase residual (m)",
               "elevation": "elevation (deg)", "snr": "C/N0 (dB-Hz)"}


def read_measurements(path: str | PathLike) -> pd.DataFrame:
    """Per-measurement results of ``bcead estimate`` (Parquet) with the needed columns."""
    return runs.read_measurements(path, MEASUREMENT_COLUMNS)


def _group_summary(panel: str, x_name: str, y_name: str, x: np.ndarray, y: np.ndarray,
                   groups: np.ndarray) -> list[dict[str, object]]:
    rows = []
    for g in np.unique(groups):
        sel = groups == g
        rows.append({"panel": panel, "group": str(g), "n": int(sel.sum()), "x": x_name,
                     "y": y_name, "x_mean": float(np.mean(x[sel])), "x_std": float(np.std(x[sel])),
                     "y_mean": float(np.mean(y[sel])), "y_std": float(np.std(y[sel]))})
    return rows


def _scatter(ax, x: np.ndarray, y: np.ndarray, groups: np.ndarray, keep: np.ndarray,
             names: Mapping[object, str] | None = None) -> None:
    values, counts = np.unique(groups, return_counts=True)
    order = values[np.argsort(-counts, kind="stable")]
    colours = [f"C{i % 10}" for i in range(len(order))]
    for value, colour in zip(order, colours, strict=True):
        sel = keep[groups[keep] == value]
        label = (names or {}).get(value, f"cluster {value}")
        ax.scatter(x[sel], y[sel], s=2, alpha=0.5, color=colour, label=label, rasterized=True,
                   linewidths=0)
    if len(order) <= 12:
        ax.legend(loc="best", fontsize=6, markerscale=4)
    _robust_limits(ax, x[keep], y[keep])


def _robust_limits(ax, x: np.ndarray, y: np.ndarray, tail: float = 0.5) -> None:
    """Axis limits around the central 99 % of the drawn points (outliers would squash the
    structure), noting how many points lie outside."""
    if x.size < 50:
        return
    inside = np.ones(x.size, bool)
    for values, setter in ((x, ax.set_xlim), (y, ax.set_ylim)):
        low, high = np.percentile(values, [tail, 100 - tail])
        pad = 0.15 * (high - low) if high > low else 1.0
        setter(low - pad, high + pad)
        inside &= (values >= low - pad) & (values <= high + pad)
    if not inside.all():
        ax.annotate(f"{int((~inside).sum())} points outside the axes", (0.02, 0.02),
                    xycoords="axes fraction", fontsize=6, color="0.3")


def _residual_axes(frame: pd.DataFrame, when: str) -> tuple[str, np.ndarray, str, np.ndarray]:
    x = frame[f"code_residual_{when}"].to_numpy(float)
    phase = frame[f"phase_residual_{when}"].to_numpy(float)
    if np.isfinite(phase).any():
        return "code", x, "phase", phase
    return "code", x, "elevation", frame["elevation"].to_numpy(float)


@styled
def final_partitions(frames: Mapping[str, pd.DataFrame], *, title: str,
                     max_points: int = 20000) -> tuple[Figure, pd.DataFrame]:
    """Residual domain coloured by final cluster, one panel per estimator.

    Parameters
    ----------
    frames : mapping
        Estimator id -> its per-measurement results, in panel order.
    title : str
        Figure title.
    max_points : int
        Most points drawn per panel (fixed-seed subsample).

    Returns
    -------
    (Figure, pandas.DataFrame)
        The figure and, per panel and cluster, the count and the mean / std of both coordinates.
    """
    fig = new_figure(4.2 * len(frames), 4.0)
    axes = fig.subplots(1, len(frames), squeeze=False)[0]
    rows: list[dict[str, object]] = []
    for ax, (name, frame) in zip(axes, frames.items(), strict=True):
        x_name, x, y_name, y = _residual_axes(frame, "final")
        labels = frame["label_final"].to_numpy()
        ok = np.isfinite(x) & np.isfinite(y)
        idx = np.flatnonzero(ok)[subsample(int(ok.sum()), max_points)]
        _scatter(ax, x, y, labels, idx)
        n_clusters = len(np.unique(labels[labels >= 0]))
        ax.set_title(f"{display_name(name)}: {n_clusters} clusters")
        ax.set_xlabel(AXIS_LABELS[x_name])
        ax.set_ylabel(AXIS_LABELS[y_name])
        rows += _group_summary(name, x_name, y_name, x[ok], y[ok], labels[ok])
    fig.suptitle(fit_title(fig, title))
    return fig, pd.DataFrame(rows)


def _fault_groups(frame: pd.DataFrame, labels: pd.DataFrame) -> np.ndarray:
    from bcead.report.faults import join_labels

    fault = join_labels(frame, labels)["fault"].to_numpy()
    return np.where(fault, "faulty", "nominal")


@styled
def domain_scatter(frame: pd.DataFrame, *, title: str, labels: pd.DataFrame | None = None,
                   max_points: int = 20000) -> tuple[Figure, pd.DataFrame]:
    """Residual domain vs augmented domain of the first robust iteration (the l2 residuals).

    Parameters
    ----------
    frame : pandas.DataFrame
        Per-measurement results (BCE-AD's: its first labels are the first clustering).
    title : str
        Figure title.
    labels : pandas.DataFrame, optional
        Replay labels; when given, points are coloured faulty / nominal by them.
    max_points : int
        Most points drawn per panel.

    Returns
    -------
    (Figure, pandas.DataFrame)
        The figure and the per-panel, per-group summaries of the plotted coordinates.
    """
    first = frame["label_first"].to_numpy()
    groups = first if labels is None else _fault_groups(frame, labels)
    x_name, x, y_name, y = _residual_axes(frame, "first")
    panels = [(x_name, x, y_name, y)]
    for meta in ("elevation", "snr"):
        values = frame[meta].to_numpy(float)
        if meta != y_name and np.isfinite(values).any():
            panels.append((x_name, x, meta, values))
    fig = new_figure(4.0 * len(panels), 3.8)
    axes = fig.subplots(1, len(panels), squeeze=False)[0]
    names = {"faulty": "faulty (labels)", "nominal": "nominal (labels)"}
    rows: list[dict[str, object]] = []
    for i, (ax, (xn, xv, yn, yv)) in enumerate(zip(axes, panels, strict=True)):
        ok = np.isfinite(xv) & np.isfinite(yv)
        idx = np.flatnonzero(ok)[subsample(int(ok.sum()), max_points)]
        _scatter(ax, xv, yv, groups, idx, names)
        ax.set_xlabel(AXIS_LABELS[xn])
        ax.set_ylabel(AXIS_LABELS[yn])
        ax.set_title("residual domain" if i == 0 else "augmented domain")
        rows += _group_summary(f"{xn}-{yn}", xn, yn, xv[ok], yv[ok], groups[ok])
    fig.suptitle(fit_title(fig, title))
    return fig, pd.DataFrame(rows)
