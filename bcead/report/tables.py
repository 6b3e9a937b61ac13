"""Statistic tables: estimators as columns, statistics as rows; CSV, Markdown and LaTeX.

Number formats are fixed (``decimals`` places, counts as integers) so that the same inputs always
give the same bytes. Marks are given (``marks``): the statistic tables of a dataset and a target's
summary bold (green in LaTeX, xcolor's ``\\cellcolor``) exactly the best sets of the bootstrap
(:func:`bcead.report.intervals.best_set_marks`). Without given marks (the fault-detection table,
which has no intervals) the row minimum is marked green and the row maximum red, bold and italic
in Markdown (for precision / recall / F1 rows, where more is better, the other way round); values
are compared as printed, so ties are marked together and a row whose printed values are all equal
is not marked.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from os import PathLike
from pathlib import Path

import pandas as pd

from bcead.evaluate.stats import (
    EXTRA_STATISTICS,
    PAPER_STATISTICS,
    STATISTIC_UNITS,
    SUMMARY_STATISTICS,
)
from bcead.files.atomic import write_text

__all__ = ["DISPLAY_NAMES", "EXTRA_STATISTICS", "PAPER_STATISTICS", "PEER_PREFIX", "as_written",
           "display_name", "format_value", "latex_escape", "statistics_table", "summary_table",
           "to_csv", "to_latex", "to_markdown", "write_all"]

DISPLAY_NAMES = {"l2": "L2", "dcs": "DCS", "mm": "MM", "bce": "BCE", "bce-ad": "BCE-AD",
                 "huber": "Huber", "cauchy": "Cauchy", "geman-mcclure": "GM", "tukey": "Tukey",
                 "welsch": "Welsch", "gnc-gm": "GNC-GM", "gnc-tls": "GNC-TLS", "stmm": "STMM",
                 "stsm": "STSM", "wls": "WLS", "raim-fde": "RAIM-FDE"}
"""How estimator ids are printed in tables and figures (others: upper case)."""

WIDE_COLUMNS = 8
"""A LaTeX table with more estimator columns than this is scaled to the text width."""

ROW_LABELS = {"median": "median", "variance": "variance", "max": "max", "mean": "mean",
              "std": "std. dev.", "rmse": "RMSE", "p95": "95th pct.", "min": "min",
              "n_matched": "matched epochs", "n_measurements": "measurements",
              "n_faults": "faulty (labels)", "n_downweighted": "down-weighted",
              "fault_share": "faulty share", "downweighted_share": "down-weighted share",
              "true_positives": "down-weighted and faulty", "false_positives":
              "down-weighted, not faulty", "false_negatives": "faulty, not down-weighted",
              "precision": "precision", "recall": "recall", "f1": "F1",
              "share": "share of rows", "bias": "mean (bias)", "robust_std": "robust std. dev.",
              "p95_abs": "95th pct. of abs. error", "large_share": "share abs. error > 5 m",
              "persistent_std": "std. dev., 10-s mean", "fast_std": "std. dev., rest",
              "satellite_bias_std": "spread of satellite means",
              "auc_cn0": "AUC C/N0, abs. error > 5 m",
              "auc_elevation": "AUC elevation, abs. error > 5 m"}
INTEGER_ROWS = frozenset({"n_matched", "n_measurements", "n_faults", "n_downweighted",
                          "true_positives", "false_positives", "false_negatives"})
NOT_HIGHLIGHTED = INTEGER_ROWS | {"fault_share", "downweighted_share", "min"}
HIGHER_IS_BETTER = frozenset({"precision", "recall", "f1"})
"""Rows whose maximum is the best value (marked green); elsewhere the minimum is."""


PEER_PREFIX = "peer:"
"""Column prefix of a peer's results (another tool's figures: printed, never highlighted)."""


def display_name(estimator: str) -> str:
    """Printed name of an estimator id or run (``bce-ad`` -> ``BCE-AD``; ``peer:X`` ->
    ``X (peer)``; a variant run ``tukey@wls_start`` -> ``Tukey (wls start)``)."""
    if estimator.startswith(PEER_PREFIX):
        return f"{estimator.removeprefix(PEER_PREFIX)} (peer)"
    base, sep, variant = estimator.partition("@")
    name = DISPLAY_NAMES.get(base, base.upper())
    return f"{name} ({variant.replace('_', ' ')})" if sep else name


def summary_table(summaries: Mapping[tuple[str, str], Mapping[str, object]],
                  rows: Sequence[str] = SUMMARY_STATISTICS,
                  peers: Mapping[str, Sequence[tuple[str, Mapping[str, float]]]] | None = None
                  ) -> pd.DataFrame:
    """One paper-style table over several datasets.

    Parameters
    ----------
    summaries : mapping
        ``(dataset, estimator)`` -> run summary, in order.
    rows : sequence of str
        Statistics per dataset.
    peers : mapping, optional
        ``dataset`` -> ``[(peer name, {statistic: value})]``: results of other tools on the
        same recording, appended as columns ``peer:<name>`` (NaN where a peer gives none).

    Returns
    -------
    pandas.DataFrame
        Index ``(dataset, statistic)`` tuples, columns the estimators (in first-seen order), then
        the peers.
    """
    datasets = list(dict.fromkeys(d for d, _ in summaries))
    estimators = list(dict.fromkeys(e for _, e in summaries))
    index = [(d, r) for d in datasets for r in rows]
    data = {e: [_as_float(summaries.get((d, e), {}).get(r)) for d, r in index]
            for e in estimators}
    given = {(d, name): values for d, results in (peers or {}).items() for name, values in results}
    for name in dict.fromkeys(name for _, name in given):
        data[PEER_PREFIX + name] = [_as_float(given.get((d, name), {}).get(r)) for d, r in index]
    return pd.DataFrame(data, index=pd.Index(index, tupleize_cols=False), dtype="float64")


def statistics_table(summaries: Mapping[str, Mapping[str, object]],
                     rows: Sequence[str] = PAPER_STATISTICS) -> pd.DataFrame:
    """Collect per-run summaries into one table.

    Parameters
    ----------
    summaries : mapping
        Estimator id -> summary of :func:`bcead.evaluate.rsos.evaluate_run` (m, m^2), in column
        order.
    rows : sequence of str
        Statistics to tabulate, in row order.

    Returns
    -------
    pandas.DataFrame
        Index ``rows``, columns the estimator ids, float values (NaN where absent).
    """
    data = {est: [_as_float(s.get(r)) for r in rows] for est, s in summaries.items()}
    return pd.DataFrame(data, index=list(rows), dtype="float64")


def _as_float(value: object) -> float:
    return float("nan") if value is None else float(value)  # type: ignore[arg-type]


def _stat(row: object) -> str:
    """The statistic of a row key: ``"median"`` or ``("dataset", "median")``."""
    return str(row[-1]) if isinstance(row, tuple) else str(row)


def _row_label(row: object, labels: Mapping[str, str] | None = None) -> str:
    """Printed label of a row: the table's own (``attrs["row_labels"]``, e.g. a window that
    follows the data's interval), else :data:`ROW_LABELS`."""
    label = (labels or {}).get(_stat(row)) or ROW_LABELS.get(_stat(row), _stat(row))
    return f"{row[0]} {label}" if isinstance(row, tuple) else label


def format_value(value: float, row: object, decimals: int) -> str:
    """Fixed-format text of one cell (empty for NaN)."""
    if not math.isfinite(value):
        return ""
    if _stat(row) in INTEGER_ROWS:
        return str(round(value))
    return f"{value:.{decimals}f}"


def _marks(table: pd.DataFrame, decimals: int) -> dict[tuple[str, str], str]:
    """(row, column) -> 'best' or 'worst', comparing the printed values (best = the minimum,
    or the maximum for :data:`HIGHER_IS_BETTER` rows)."""
    marks: dict[tuple[str, str], str] = {}
    for row in table.index:
        if _stat(row) in NOT_HIGHLIGHTED:
            continue
        printed = {c: format_value(table.at[row, c], row, decimals) for c in table.columns
                   if not c.startswith(PEER_PREFIX)}
        values = {c: float(t) for c, t in printed.items() if t}
        if len(values) < 2 or min(values.values()) == max(values.values()):
            continue
        best, worst = min(values.values()), max(values.values())
        if _stat(row) in HIGHER_IS_BETTER:
            best, worst = worst, best
        for col, v in values.items():
            if v == best:
                marks[(row, col)] = "best"
            elif v == worst:
                marks[(row, col)] = "worst"
    return marks


def to_csv(table: pd.DataFrame, decimals: int = 3) -> str:
    """CSV text: ``statistic`` (after ``dataset`` for summary rows), one column per estimator."""
    keyed = any(isinstance(row, tuple) for row in table.index)
    lines = [",".join([*(["dataset"] if keyed else []), "statistic", *table.columns])]
    for row in table.index:
        cells = [format_value(table.at[row, c], row, decimals) for c in table.columns]
        key = [str(row[0]), _stat(row)] if keyed else [_stat(row)]
        lines.append(",".join([*key, *cells]))
    return "\n".join(lines) + "\n"


Marks = Mapping[tuple[object, str], str]
"""``(row, column) -> "best" | "worst"``: cells to mark instead of the row's printed extremes
(e.g. the best sets of :func:`bcead.report.intervals.best_set_marks`)."""


def _chosen_marks(table: pd.DataFrame, decimals: int, highlight: bool,
                  marks: Marks | None) -> Marks:
    if not highlight:
        return {}
    if marks is None:
        return _marks(table, decimals)
    return {k: v for k, v in marks.items() if k[0] in table.index and k[1] in table.columns
            and not k[1].startswith(PEER_PREFIX)}


def to_markdown(table: pd.DataFrame, *, title: str, decimals: int = 2,
                highlight: bool = True, marks: Marks | None = None,
                note: str | None = None) -> str:
    """Markdown text with a heading; the row's best value **bold**, its worst *italic* (or the
    given ``marks``, explained by ``note``)."""
    given = marks is not None
    marks = _chosen_marks(table, decimals, highlight, marks)
    header = ["statistic", *[display_name(c) for c in table.columns]]
    lines = [f"# {title}", "", "| " + " | ".join(header) + " |",
             "|---|" + "---:|" * len(table.columns)]
    for row in table.index:
        cells = []
        for col in table.columns:
            text = format_value(table.at[row, col], row, decimals) or "-"
            mark = marks.get((row, col))
            cells.append(f"**{text}**" if mark == "best" else f"*{text}*" if mark == "worst"
                         else text)
        unit = STATISTIC_UNITS.get(_stat(row), "-")
        label = _row_label(row, table.attrs.get("row_labels")) + \
            ("" if unit == "-" else f" ({unit})")
        lines.append("| " + " | ".join([label, *cells]) + " |")
    if given and highlight and note:
        lines += ["", note]
    elif marks and not given:
        lines += ["", "Bold: best of the row (green in LaTeX); italic: worst (red)."]
    if any(c.startswith(PEER_PREFIX) for c in table.columns):
        lines += ["", "(peer): figures another tool reported on the same recording, not run by "
                      "bcead and never highlighted; '-': not reported."]
    return "\n".join(lines) + "\n"


def latex_escape(text: str) -> str:
    """Escape LaTeX special characters in plain text."""
    out = text.replace("\\", r"\textbackslash{}")
    for ch in "&%$#_{}":
        out = out.replace(ch, "\\" + ch)
    return out.replace("~", r"\textasciitilde{}").replace("^", r"\textasciicircum{}")


LATEX_UNITS = {"m": "m", "m^2": r"m$^2$", "-": ""}


def to_latex(table: pd.DataFrame, *, caption: str, label: str, decimals: int = 2,
             highlight: bool = True, marks: Marks | None = None) -> str:
    """A LaTeX ``table`` (booktabs rules; ``\\cellcolor`` needs ``\\usepackage[table]{xcolor}``);
    ``marks`` as in :func:`to_markdown`."""
    marks = _chosen_marks(table, decimals, highlight, marks)
    colour = {"best": r"\cellcolor{green!25}", "worst": r"\cellcolor{red!25}"}
    wide = len(table.columns) > WIDE_COLUMNS
    needs = r"\usepackage{booktabs}, \usepackage{graphicx}" if wide else r"\usepackage{booktabs}"
    lines = [rf"% generated by bcead; needs {needs} and \usepackage[table]{{xcolor}}",
             r"\begin{table}[t]", r"\centering",
             rf"\caption{{{latex_escape(caption)}}}", rf"\label{{{label}}}",
             *([r"\resizebox{\textwidth}{!}{%"] if wide else []),
             r"\begin{tabular}{l" + "r" * len(table.columns) + "}", r"\toprule",
             " & ".join(["", *[latex_escape(display_name(c)) for c in table.columns]]) + r" \\",
             r"\midrule"]
    for row in table.index:
        unit = LATEX_UNITS.get(STATISTIC_UNITS.get(_stat(row), "-"), "")
        cells = [latex_escape(_row_label(row, table.attrs.get("row_labels")))
                 + (f" ({unit})" if unit else "")]
        for col in table.columns:
            text = format_value(table.at[row, col], row, decimals) or "--"
            cells.append(colour.get(marks.get((row, col), ""), "") + text)
        lines.append(" & ".join(cells) + r" \\")
    lines += [r"\bottomrule", r"\end{tabular}" + ("}" if wide else ""), r"\end{table}"]
    return "\n".join(lines) + "\n"


def as_written(table: pd.DataFrame, decimals: int) -> pd.DataFrame:
    """``table`` with every cell as :func:`to_csv` prints it with ``decimals`` places, so that
    a coarser rendering rounds the CSV's number (21.405 -> 21.41, as a reader of the CSV would)
    and not the unrounded one (21.4049 -> 21.40)."""
    out = table.astype(float)
    for row in table.index:
        for col in table.columns:
            text = format_value(float(table.at[row, col]), row, decimals)
            out.at[row, col] = float(text) if text else float("nan")
    out.attrs = dict(table.attrs)
    return out


def write_all(table: pd.DataFrame, stem: str | PathLike, *, title: str, label: str,
              csv_decimals: int = 3, decimals: int = 2, highlight: bool = True,
              marks: Marks | None = None, note: str | None = None) -> list[Path]:
    """Write ``<stem>.csv``, ``<stem>.md`` and ``<stem>.tex`` atomically; return the paths. The
    Markdown and LaTeX show the CSV's numbers (:func:`as_written`), so the three never differ
    in a last digit."""
    stem = Path(stem)
    paths = [stem.with_name(stem.name + ext) for ext in (".csv", ".md", ".tex")]
    write_text(paths[0], to_csv(table, csv_decimals))
    table = as_written(table, csv_decimals)
    write_text(paths[1], to_markdown(table, title=title, decimals=decimals, highlight=highlight,
                                     marks=marks, note=note))
    write_text(paths[2], to_latex(table, caption=title, label=label, decimals=decimals,
                                  highlight=highlight, marks=marks))
    return paths
