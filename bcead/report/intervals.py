"""Bootstrap intervals as tables and a figure: the ``_ci`` and ``_diff`` CSVs and best sets.

One dataset's runs are bootstrapped together (:mod:`bcead.evaluate.bootstrap`); this module turns
the result into the two committed tables of a target:

- ``<stem>_ci.csv``: ``dataset,estimator,statistic,value,ci_low,ci_high,best_set``; the maximum
  has a value and no interval, and is never in a best set;
- ``<stem>_diff.csv``: ``dataset,estimator,baseline,statistic,difference,ci_low,ci_high``, the
  paired difference of every run to L2, to the row's best and, for a variant run
  (``tukey@wls_start``), to its plain estimator (``baseline`` names it; a run is not compared
  with itself and a pair is listed once),

the table marks (:func:`best_set_marks`: bold / green cells are exactly the best sets) and the
figure of the intervals (:func:`interval_figure`). Peers (other tools' published figures) are not
runs: they have no interval and are never marked.
"""

from __future__ import annotations

import io
from collections.abc import Iterable, Mapping, Sequence
from os import PathLike
from pathlib import Path

import numpy as np
import pandas as pd

from bcead.errors import InputError
from bcead.evaluate.bootstrap import CI_STATISTICS, VALUE_ONLY, BootstrapResult, best_sets
from bcead.evaluate.stats import SUMMARY_STATISTICS
from bcead.files.atomic import write_text
from bcead.files.text import read_json, read_text
from bcead.variants import split_run

__all__ = ["BASELINE", "CI_COLUMNS", "DIFF_COLUMNS", "PLOTTED", "best_set_marks",
           "dataset_note", "interval_figure", "interval_frames", "read_bootstrap",
           "read_intervals", "to_csv"]

CI_COLUMNS = ("dataset", "estimator", "statistic", "value", "ci_low", "ci_high", "best_set")
DIFF_COLUMNS = ("dataset", "estimator", "baseline", "statistic", "difference", "ci_low",
                "ci_high")
BASELINE = "l2"
"""The run every other is compared with, besides the row's best."""
PLOTTED = ("median", "rmse", "p95")
"""Statistics drawn in the interval figure."""
NOTE = ("Bold (green in LaTeX): the row's best set - the lowest value and every estimator whose "
        "paired {level:.0%} moving-block bootstrap interval of the difference to it contains 0 "
        "({source}). {unmarked}")
UNMARKED = "The maximum has no interval and is never marked."


def interval_frames(dataset: str, result: BootstrapResult, baseline: str = BASELINE
                    ) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The ``_ci`` and ``_diff`` rows of one dataset (statistics in summary order, runs in
    run order)."""
    sets = best_sets(result)
    ci_rows, diff_rows = [], []
    for s in (x for x in SUMMARY_STATISTICS if x in (*CI_STATISTICS, *VALUE_ONLY)):
        for run in result.runs:
            ci_rows.append((dataset, run, s, result.values.at[run, s], result.low.at[run, s],
                            result.high.at[run, s], run in sets.get(s, ())))
        if s not in CI_STATISTICS:
            continue
        bases = list(dict.fromkeys([b for b in (baseline, result.best(s)) if b in result.runs]))
        pairs = [(run, base) for base in bases for run in result.runs if run != base]
        pairs += [(run, plain) for run in result.runs
                  if (plain := split_run(run)[0]) != run and plain in result.runs
                  and (run, plain) not in pairs]
        diff_rows += [(dataset, run, base, s, *result.difference(run, base, s))
                      for run, base in pairs]
    return (pd.DataFrame(ci_rows, columns=list(CI_COLUMNS)),
            pd.DataFrame(diff_rows, columns=list(DIFF_COLUMNS)))


def to_csv(frame: pd.DataFrame, decimals: int = 3) -> str:
    """CSV text with fixed float formats (``best_set`` as ``true`` / ``false``)."""
    out = frame.copy()
    for col in out.columns:
        if out[col].dtype == bool:
            out[col] = np.where(out[col], "true", "false")
        elif pd.api.types.is_float_dtype(out[col]):
            out[col] = [("" if not np.isfinite(v) else f"{v:.{decimals}f}") for v in out[col]]
    return out.to_csv(index=False, lineterminator="\n")


def write_csv(frame: pd.DataFrame, path: str | PathLike, decimals: int = 3) -> Path:
    """Write :func:`to_csv` atomically."""
    write_text(path, to_csv(frame, decimals))
    return Path(path)


def read_intervals(path: str | PathLike, columns: Sequence[str] = CI_COLUMNS) -> pd.DataFrame:
    """A ``_ci`` (or, with ``columns=DIFF_COLUMNS``, ``_diff``) CSV, checked; ``best_set`` bool."""
    text = read_text(Path(path), "a CSV of bootstrap intervals")
    frame = pd.read_csv(io.StringIO(text), keep_default_na=True)
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise InputError(path, f"no column {missing} in the header; expected "
                               f"{','.join(columns)}", line=1)
    if "best_set" in columns:
        bad = ~frame["best_set"].astype(str).str.lower().isin(["true", "false"])
        if bad.any():
            raise InputError(path, "best_set must be true or false",
                             line=int(np.flatnonzero(bad)[0]) + 2)
        frame["best_set"] = frame["best_set"].astype(str).str.lower() == "true"
    return frame


def concat(frames: Iterable[pd.DataFrame], columns: Sequence[str]) -> pd.DataFrame:
    """Several datasets' rows in one table (no dataset twice)."""
    frames = list(frames)
    if not frames:
        return pd.DataFrame(columns=list(columns))
    out = pd.concat(frames, ignore_index=True)
    return out[list(columns)]


def read_bootstrap(stem: str | PathLike) -> tuple[pd.DataFrame, float]:
    """One dataset's ``<stem>_ci.csv`` of ``bcead report bootstrap`` and the level of its
    intervals (``<stem>.json``)."""
    meta = read_json(Path(f"{stem}.json"), "bootstrap metadata (JSON)")
    level = meta.get("level") if isinstance(meta, dict) else None
    if not isinstance(level, (int, float)) or not 0.0 < level < 1.0:
        raise InputError(f"{stem}.json", f"level must be a number in (0, 1), got {level!r}")
    return read_intervals(f"{stem}_ci.csv"), float(level)


def best_set_marks(intervals: pd.DataFrame, *, by_dataset: bool = True) -> dict:
    """``((dataset, statistic), estimator) -> "best"`` for every best-set member (the marks of
    :func:`bcead.report.tables.to_markdown` / ``to_latex``); ``by_dataset=False``: keyed
    ``(statistic, estimator)``, for the table of one dataset."""
    chosen = intervals[intervals["best_set"]]
    return {((str(d), str(s)) if by_dataset else str(s), str(e)): "best"
            for d, s, e in zip(chosen["dataset"], chosen["statistic"], chosen["estimator"],
                               strict=True)}


def note(level: float, stem: str) -> str:
    """The sentence under a summary table whose marks are best sets."""
    return NOTE.format(level=level, source=f"results/{stem}_ci.csv, _diff.csv",
                       unmarked=UNMARKED)


def dataset_note(level: float, source: str, unmarked: Sequence[str]) -> str:
    """The sentence under one dataset's statistic table whose marks are best sets:
    ``unmarked`` names its rows without an interval (never marked)."""
    rest = ("" if not unmarked else
            f"Rows without an interval ({', '.join(unmarked)}) are never marked.")
    return NOTE.format(level=level, source=source, unmarked=rest).rstrip()


def interval_figure(intervals: pd.DataFrame, *, title: str,
                    statistics: Sequence[str] = PLOTTED,
                    labels: Mapping[str, str] | None = None):
    """One panel per dataset (rows) and statistic (columns): each run's value and interval,
    best-set members filled. Returns ``(Figure, plotted data)``."""
    from bcead.report.figures import fit_title, new_figure, styled
    from bcead.report.tables import display_name

    @styled
    def draw():
        datasets = list(dict.fromkeys(intervals["dataset"]))
        data = intervals[intervals["statistic"].isin(statistics)].reset_index(drop=True)
        runs = list(dict.fromkeys(data["estimator"]))
        fig = new_figure(2.6 * len(statistics) + 1.2, 0.6 + (0.18 * len(runs) + 0.6)
                         * len(datasets))
        axes = fig.subplots(len(datasets), len(statistics), squeeze=False, sharey=True)
        y = {r: i for i, r in enumerate(runs)}
        for i, d in enumerate(datasets):
            for j, s in enumerate(statistics):
                ax = axes[i][j]
                part = data[(data["dataset"] == d) & (data["statistic"] == s)]
                ys = np.array([y[r] for r in part["estimator"]])
                values = part["value"].to_numpy(float)
                err = np.vstack([values - part["ci_low"].to_numpy(float),
                                 part["ci_high"].to_numpy(float) - values])
                best = part["best_set"].to_numpy(bool)
                ax.errorbar(values, ys, xerr=err, fmt="none", ecolor="0.4", elinewidth=0.8)
                ax.plot(values[best], ys[best], "o", color="#2ca02c", markersize=4)
                ax.plot(values[~best], ys[~best], "o", mfc="white", color="0.3", markersize=4)
                ax.set_title(f"{(labels or {}).get(d, d)}: {s}", fontsize=7)
                ax.tick_params(labelsize=6)
                if i == len(datasets) - 1:
                    ax.set_xlabel("horizontal error (m)" if s != "variance" else "m^2")
        axes[0][0].set_yticks(range(len(runs)), [display_name(r) for r in runs])
        axes[0][0].invert_yaxis()
        fig.suptitle(fit_title(fig, title))
        return fig, data

    return draw()
