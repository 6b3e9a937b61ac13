"""Deterministic figures: PNG + PDF + a CSV of the plotted data; box plots and ground traces.

Figures are drawn on :class:`matplotlib.figure.Figure` objects (no pyplot state, Agg canvas) and
saved without the metadata that would change between runs (software version, creation date), so the
same data give the same bytes on one installation. Byte equality across matplotlib or FreeType
versions is not promised: what CI compares is the CSV of the plotted data written beside each
figure (``<stem>.csv``), in fixed float formats.
"""

from __future__ import annotations

import functools
import math
import textwrap
from collections.abc import Callable, Mapping
from os import PathLike
from pathlib import Path
from typing import ParamSpec, TypeVar

import numpy as np
import pandas as pd
from matplotlib import cbook
from matplotlib.figure import Figure

from bcead.estimators.names import groups
from bcead.files.atomic import atomic_path, write_text
from bcead.report.tables import display_name

__all__ = ["FIGURE_SUFFIXES", "GAP_FACTOR", "box_plot", "break_gaps", "data_csv", "fit_title",
           "gap_threshold", "ground_trace", "new_figure", "save_figure", "series_style",
           "styled", "subsample"]

P = ParamSpec("P")
R = TypeVar("R")

FIGURE_SUFFIXES = (".png", ".pdf", ".csv")
"""What :func:`save_figure` writes for one stem."""

PNG_METADATA = {"Software": None}
PDF_METADATA = {"Creator": None, "Producer": None, "CreationDate": None}
RC = {"font.family": "DejaVu Sans", "font.size": 9, "axes.grid": True, "grid.alpha": 0.3,
      "svg.hashsalt": "bcead", "pdf.compression": 6}
ESTIMATOR_COLOURS = {"reference": "black", "l2": "#1f77b4", "dcs": "#ff7f0e", "mm": "#2ca02c",
                     "bce": "#9467bd", "bce-ad": "#d62728", "huber": "#8c564b",
                     "cauchy": "#e377c2", "geman-mcclure": "#7f7f7f", "tukey": "#bcbd22",
                     "welsch": "#17becf", "gnc-gm": "#aec7e8", "gnc-tls": "#ffbb78",
                     "stmm": "#98df8a", "stsm": "#c5b0d5", "wls": "#c49c94",
                     "raim-fde": "#f7b6d2"}
"""One colour per estimator (the paper's five as before); the extended ones are drawn dashed."""
PAPER_ESTIMATORS = frozenset(groups()["paper"])
CROWDED = 8
"""With more estimators than this, box plot labels are slanted and the trace legend has two
columns."""
GAP_FACTOR = 5.0
"""Lines are broken where consecutive epochs are more than this many median intervals apart."""
SUBSAMPLE_SEED = 0
"""Seed of the fixed subsample of large scatter plots (:func:`subsample`)."""


def styled(draw: Callable[P, R]) -> Callable[P, R]:
    """Decorator: run a drawing function inside the house style (fonts, grid), so every text
    and line it creates takes it, without touching matplotlib's global state."""

    @functools.wraps(draw)
    def wrapper(*args: P.args, **kwargs: P.kwargs) -> R:
        import matplotlib

        with matplotlib.rc_context(RC):
            return draw(*args, **kwargs)

    return wrapper


def new_figure(width_in: float = 6.0, height_in: float = 4.0) -> Figure:
    """A figure (constrained layout, not registered with pyplot); draw it inside :func:`styled`."""
    return Figure(figsize=(width_in, height_in), dpi=100, layout="constrained")


def fit_title(fig: Figure, title: str, *, panels: int = 1) -> str:
    """``title`` wrapped to the width of one of the figure's ``panels`` (about 10 characters
    per inch at the house title size), so that no title is cut off."""
    width = max(int(fig.get_figwidth() / max(panels, 1) * 10), 20)
    return textwrap.fill(title, width)


def gap_threshold(t: np.ndarray, factor: float = GAP_FACTOR) -> float:
    """Longest step between epochs ``t`` (s) that is not a data gap: ``factor`` times their
    median interval (inf for fewer than two distinct epochs), so that a 30-s station file and a
    10-Hz drive are both drawn as lines."""
    steps = np.diff(np.asarray(t, float))
    steps = steps[steps > 0]
    return float(factor * np.median(steps)) if steps.size else math.inf


def break_gaps(t: np.ndarray, xy: np.ndarray, max_gap_s: float | None = None) -> np.ndarray:
    """Copy of ``xy`` (N, k) with a NaN row inserted wherever ``t`` jumps by more than
    ``max_gap_s`` seconds (None: :func:`gap_threshold` of ``t``), so that lines are not drawn
    across data gaps."""
    t = np.asarray(t, float)
    limit = gap_threshold(t) if max_gap_s is None else max_gap_s
    gaps = np.flatnonzero(np.diff(t) > limit) + 1
    return np.insert(np.asarray(xy, float), gaps, np.nan, axis=0)


def subsample(n: int, max_points: int, seed: int = SUBSAMPLE_SEED) -> np.ndarray:
    """Sorted indices of at most ``max_points`` of ``n`` items: all of them, or a fixed-seed
    random choice (the same points on every run)."""
    if n <= max_points:
        return np.arange(n)
    return np.sort(np.random.default_rng(seed).choice(n, size=max_points, replace=False))


def series_style(name: str) -> dict[str, object]:
    """Colour, line style and label of an estimator's line (the paper's five solid, the
    extended ones dashed)."""
    return {"label": display_name(name), "color": ESTIMATOR_COLOURS.get(name),
            "linestyle": "-" if name in PAPER_ESTIMATORS else "--"}


def data_csv(frame: pd.DataFrame, decimals: int = 3) -> str:
    """CSV text of plotted data with a fixed float format."""
    return frame.to_csv(index=False, float_format=f"%.{decimals}f", lineterminator="\n")


def save_figure(fig: Figure, stem: str | PathLike, data: pd.DataFrame, *,
                decimals: int = 3, dpi: int = 150) -> list[Path]:
    """Write ``<stem>.png``, ``<stem>.pdf`` and the plotted data ``<stem>.csv`` atomically."""
    import matplotlib

    stem = Path(stem)
    paths = [stem.with_name(stem.name + s) for s in FIGURE_SUFFIXES]
    with matplotlib.rc_context(RC):
        with atomic_path(paths[0]) as tmp:
            fig.savefig(tmp, format="png", dpi=dpi, metadata=PNG_METADATA)
        with atomic_path(paths[1]) as tmp:
            fig.savefig(tmp, format="pdf", metadata=PDF_METADATA)
    write_text(paths[2], data_csv(data, decimals))
    return paths


@styled
def box_plot(errors: Mapping[str, np.ndarray], *, title: str,
             ylabel: str = "horizontal RSOS error (m)",
             scale: str = "auto") -> tuple[Figure, pd.DataFrame]:
    """One box per estimator (whiskers at 1.5 IQR, fliers drawn small).

    Parameters
    ----------
    errors : mapping
        Estimator id -> horizontal errors per matched epoch, m, in plotting order.
    title : str
        Figure title.
    scale : {"auto", "linear", "log"}
        y axis; ``auto`` is logarithmic when the largest error exceeds 20 times the largest
        third quartile (heavy tails would flatten every box), else linear.

    Returns
    -------
    (Figure, pandas.DataFrame)
        The figure and the plotted box statistics per estimator (m).
    """
    names = list(errors)
    stats = [cbook.boxplot_stats(np.asarray(errors[n], float), whis=1.5)[0] for n in names]
    crowded = len(names) > CROWDED
    width = 1.5 + 0.6 * len(names) if crowded else 1.0 + 0.9 * max(len(names), 2)
    fig = new_figure(width, 4.0 if crowded else 3.6)
    ax = fig.add_subplot()
    ax.bxp(stats, showfliers=True, flierprops={"markersize": 2, "alpha": 0.4},
           medianprops={"color": "black"})
    if crowded:
        ax.set_xticks(range(1, len(names) + 1), [display_name(n) for n in names], rotation=40,
                      ha="right", rotation_mode="anchor")
    else:
        ax.set_xticks(range(1, len(names) + 1), [display_name(n) for n in names])
    ax.set_ylabel(ylabel)
    ax.set_title(fit_title(fig, title))
    top = max(float(np.max(errors[n])) for n in names)
    if scale == "log" or (scale == "auto" and top > 20 * max(s["q3"] for s in stats)):
        ax.set_yscale("log")
        ax.set_ylabel(f"{ylabel}, log scale")
    else:
        ax.set_ylim(bottom=0.0)
    table = pd.DataFrame({
        "estimator": names,
        "n": [len(errors[n]) for n in names],
        "whisker_low": [s["whislo"] for s in stats], "q1": [s["q1"] for s in stats],
        "median": [s["med"] for s in stats], "q3": [s["q3"] for s in stats],
        "whisker_high": [s["whishi"] for s in stats], "mean": [s["mean"] for s in stats],
        "n_fliers": [len(s["fliers"]) for s in stats],
        "max": [float(np.max(errors[n])) for n in names],
    })
    return fig, table


def _path_summary(name: str, east: np.ndarray, north: np.ndarray) -> dict[str, object]:
    """Count, extent, mean and length of a path that may hold NaN breaks."""
    step = np.hypot(np.diff(east), np.diff(north))
    return {"series": name, "n": int(np.isfinite(east).sum()), "east_min": np.nanmin(east),
            "east_max": np.nanmax(east), "north_min": np.nanmin(north),
            "north_max": np.nanmax(north), "east_mean": np.nanmean(east),
            "north_mean": np.nanmean(north), "path_length": float(np.nansum(step))}


@styled
def ground_trace(reference_en: np.ndarray, estimates_en: Mapping[str, np.ndarray] | None = None,
                 *, title: str, reference_t: np.ndarray | None = None,
                 estimates_t: Mapping[str, np.ndarray] | None = None,
                 reference_label: str = "reference") -> tuple[Figure, pd.DataFrame]:
    """Ground trace in the local East-North plane of the first reference point.

    Parameters
    ----------
    reference_en : array, shape (N, 2)
        Reference East, North, m.
    estimates_en : mapping, optional
        Estimator id -> (M, 2) East, North of its matched epochs, m, drawn thinner on top.
    title : str
        Figure title.
    reference_t, estimates_t : optional
        Epoch times, s, of the reference and of each estimate: each line is broken where its
        own epochs are more than :data:`GAP_FACTOR` median intervals apart (:func:`break_gaps`)
        instead of joining across the gap.
    reference_label : str
        Legend entry of the reference (e.g. ``RTK reference`` for the WVU drives).

    Returns
    -------
    (Figure, pandas.DataFrame)
        The figure and one row per drawn series: count, extent, mean and path length (m; the
        length sums only steps within the gap threshold when times are given).
    """
    fig = new_figure(5.5, 5.0)
    ax = fig.add_subplot()
    series = {"reference": (np.asarray(reference_en, float), reference_t)}
    for name, en in (estimates_en or {}).items():
        series[name] = (np.asarray(en, float), (estimates_t or {}).get(name))
    rows = []
    for name, (en, t) in series.items():
        drawn = en if t is None else break_gaps(t, en)
        style = ({"color": "black", "linewidth": 1.6, "label": reference_label}
                 if name == "reference" else
                 {"linewidth": 0.7, "alpha": 0.8, **series_style(name)})
        ax.plot(drawn[:, 0], drawn[:, 1], **style)
        rows.append(_path_summary(name, drawn[:, 0], drawn[:, 1]))
    ref = series["reference"][0]
    ax.plot(ref[0, 0], ref[0, 1], marker="o", color="black", linestyle="none")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("East (m)")
    ax.set_ylabel("North (m)")
    ax.set_title(fit_title(fig, title))
    ax.legend(loc="best", fontsize=6 if len(series) > CROWDED else 7, framealpha=0.8,
              ncol=2 if len(series) > CROWDED else 1)
    return fig, pd.DataFrame(rows)
