"""Who wins, from resolved differences only: the best sets and paired comparisons of a target.

Reads a target's committed bootstrap tables (``results/summary_<target>_ci.csv``, ``_diff.csv``;
:mod:`bcead.report.intervals`) and states what they resolve: the best set of each statistic
(the lowest value and every run whose paired interval of the difference to it contains 0), the
runs resolved better or worse than L2 (the interval of the difference lies below or above 0),
and for each variant run whether it is resolved against its plain estimator. Nothing here
compares point values: a difference whose interval contains 0 is reported as not resolved.
The README's and docs' generated parts (:mod:`bcead.docs.readme`) are made from it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from bcead.report.intervals import CI_COLUMNS, DIFF_COLUMNS, read_intervals
from bcead.report.tables import display_name
from bcead.variants import split_run

__all__ = ["Claims", "load_claims"]

BASELINE = "l2"


@dataclass(frozen=True)
class Claims:
    """The bootstrap tables of one target (``ci``, ``diff``: the CSVs as frames)."""

    ci: pd.DataFrame
    diff: pd.DataFrame
    minima: pd.DataFrame | None = None
    """``<stem>/minima.csv`` (:mod:`bcead.report.minima`): which of a start variant and its
    plain run reached the lower cost; None when the target has none."""

    def lower_minimum(self, dataset: str, run: str) -> str | None:
        """For a start variant: the run (it or its plain run) with the lower final cost."""
        if self.minima is None:
            return None
        rows = self.minima[(self.minima["dataset"] == dataset) & (self.minima["variant"] == run)]
        return None if rows.empty else str(rows["lower"].iloc[0])

    def best_set(self, dataset: str, statistic: str) -> list[str]:
        """The best set, lowest value first."""
        rows = self._ci(dataset, statistic)
        return list(rows[rows["best_set"]].sort_values("value", kind="stable")["estimator"])

    def runs(self, dataset: str, statistic: str) -> list[str]:
        return list(self._ci(dataset, statistic)["estimator"])

    def resolved(self, dataset: str, statistic: str, baseline: str = BASELINE
                 ) -> tuple[list[str], list[str]]:
        """``(better, worse)``: runs whose interval of the difference to ``baseline`` lies
        below 0, above 0."""
        rows = self.diff[(self.diff["dataset"] == dataset) & (self.diff["statistic"] == statistic)
                         & (self.diff["baseline"] == baseline)]
        return (list(rows[rows["ci_high"] < 0]["estimator"]),
                list(rows[rows["ci_low"] > 0]["estimator"]))

    def variant_effects(self, dataset: str, statistic: str) -> list[tuple[str, float, float,
                                                                           float]]:
        """``(variant run, difference, low, high)`` to its plain estimator, for every variant
        run of the dataset."""
        rows = self.diff[(self.diff["dataset"] == dataset) & (self.diff["statistic"] == statistic)]
        out = []
        for row in rows.itertuples():
            plain = split_run(row.estimator)[0]
            if plain != row.estimator and row.baseline == plain:
                out.append((row.estimator, row.difference, row.ci_low, row.ci_high))
        return out

    def _ci(self, dataset: str, statistic: str) -> pd.DataFrame:
        return self.ci[(self.ci["dataset"] == dataset) & (self.ci["statistic"] == statistic)]


def load_claims(root: Path, target: str) -> Claims | None:
    """The claims of ``target`` from ``root/results``; None when its bootstrap tables have not
    been generated."""
    stem = Path(root) / "results" / f"summary_{target}"
    ci, diff = Path(f"{stem}_ci.csv"), Path(f"{stem}_diff.csv")
    if not (ci.is_file() and diff.is_file()):
        return None
    minima = stem / "minima.csv"
    return Claims(read_intervals(ci, CI_COLUMNS), read_intervals(diff, DIFF_COLUMNS),
                  pd.read_csv(minima) if minima.is_file() else None)


def names(runs: list[str]) -> str:
    """``Tukey, DCS and Welsch`` (display names, in the given order); ``none`` when empty."""
    shown = [display_name(r) for r in runs]
    if not shown:
        return "none"
    return shown[0] if len(shown) == 1 else ", ".join(shown[:-1]) + " and " + shown[-1]


STATISTIC_WORDS = {"median": "median", "rmse": "RMSE", "p95": "95th percentile",
                   "variance": "variance"}


def findings_table(claims: Claims, columns: dict[str, str],
                   statistics: tuple[str, ...] = ("median", "rmse")) -> str:
    """Markdown: per recording and statistic, the best set and the runs resolved better and
    worse than L2."""
    lines = ["| recording | statistic | best set (lowest first) | resolved better than L2 | "
             "resolved worse than L2 |", "|---|---|---|---|---|"]
    for dataset, label in columns.items():
        for s in statistics:
            if not claims.runs(dataset, s):
                continue
            best = claims.best_set(dataset, s)
            better, worse = claims.resolved(dataset, s)
            total = len(claims.runs(dataset, s))
            lines.append(f"| {label} | {STATISTIC_WORDS[s]} | {len(best)} of {total}: "
                         f"{names(best)} | {len(better)}: {names(better)} | {len(worse)}: "
                         f"{names(worse)} |")
    return "\n".join(lines)


def variant_table(claims: Claims, columns: dict[str, str],
                  statistics: tuple[str, ...] = ("median", "rmse")) -> str:
    """Markdown: each variant run's paired difference to its plain estimator, and whether it is
    resolved."""
    lines = ["| recording | run | " + " | ".join(f"{STATISTIC_WORDS[s]} difference (95 % CI), m"
                                                for s in statistics) + " |",
             "|---|---|" + "---|" * len(statistics)]
    for dataset, label in columns.items():
        effects = {s: {r: (d, lo, hi) for r, d, lo, hi in claims.variant_effects(dataset, s)}
                   for s in statistics}
        for run in dict.fromkeys(r for s in statistics for r in effects[s]):
            cells = []
            for s in statistics:
                d, lo, hi = effects[s][run]
                mark = "" if lo <= 0 <= hi else " (resolved)"
                cells.append(f"{d:+.2f} [{lo:+.2f}, {hi:+.2f}]{mark}")
            lower = claims.lower_minimum(dataset, run)
            if lower is not None:
                cells.append("tie" if lower == "tie" else f"{display_name(lower)}")
            lines.append(f"| {label} | {display_name(run)} | " + " | ".join(cells) + " |")
    if any(claims.lower_minimum(d, r) is not None for d in columns
           for r in claims.ci[claims.ci["dataset"] == d]["estimator"]):
        lines[0] += " lower final cost (start variants: the same cost function) |"
        lines[1] += "---|"
        lines[2:] = [line if line.count("|") == lines[0].count("|") else line + " - |"
                     for line in lines[2:]]
    return "\n".join(lines) if len(lines) > 2 else ""
