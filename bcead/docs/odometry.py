"""The generated parts of docs/odometry.md: GNSS only against GNSS + odometry on part 1, from
the committed results of the ``real`` target.

- ``odometry-table``: median / RMSE / max of every run on each recording's random-walk dataset
  and its odometry variant (``results/summary_real.csv``), the best sets of the median and the
  RMSE in bold (``summary_real_ci.csv``);
- ``odometry-findings``: per recording, the runs whose RMSE and maximum fall with the odometry,
  and those whose fall is resolved: the 95 % intervals of the two datasets do not overlap (an
  unpaired test, so conservative: the epochs are the same in both).

::

    python -m bcead.docs --write       # every generated file, after regenerating results/
    python -m bcead.docs.odometry --check
"""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd

from bcead.docs import generated
from bcead.docs.readme import ROOT, best_sets, load_summary, splice_blocks
from bcead.estimators import ESTIMATORS
from bcead.estimators.epochwise import EpochWise
from bcead.report.claims import STATISTIC_WORDS, load_claims, names
from bcead.report.tables import PEER_PREFIX, display_name

ODOMETRY = Path("docs") / "odometry.md"
COMMAND = "python -m bcead.docs --write"
RECORDINGS = {"receiver": ("smartloc_berlin_pp_part1", "smartloc_berlin_pp_part1_odo"),
              "RTKLIB": ("smartloc_rtk_berlin_pp_part1", "smartloc_rtk_berlin_pp_part1_odo")}
"""Recording -> (GNSS-only dataset, GNSS + odometry dataset) of the real target."""
STATISTICS = (("median", 2), ("rmse", 2), ("max", 1))
NOT_YET = ("Not generated yet: `results/summary_real.csv` has no {what}; `snakemake --cores 2 "
           "real`, then `{cmd}`.")


def _datasets() -> list[str]:
    return [d for pair in RECORDINGS.values() for d in pair]


def _missing(summary: pd.DataFrame) -> str | None:
    present = set(summary.index.get_level_values(0))
    absent = [d for d in _datasets() if d not in present]
    return NOT_YET.format(what=f"rows of {absent}", cmd=COMMAND) if absent else None


def _per_epoch(run: str) -> bool:
    """A per-epoch estimator (:class:`~bcead.estimators.epochwise.EpochWise`): GNSS only in
    both datasets, it has no motion model to add the odometry to."""
    cls = ESTIMATORS.get(run)
    return cls is not None and issubclass(cls, EpochWise)


def _runs(summary: pd.DataFrame) -> list[str]:
    """Every plain run (no settings variant) in all four datasets, then every peer in any."""
    def has(run: str, d: str) -> bool:
        return bool(pd.notna(summary.loc[(d, "median"), run]))

    ours = [c for c in summary.columns if not c.startswith(PEER_PREFIX) and "@" not in c
            and all(has(c, d) for d in _datasets())]
    peers = [c for c in summary.columns if c.startswith(PEER_PREFIX)
             and any(has(c, d) for d in _datasets())]
    return ours + peers


def odometry_table(root: Path = ROOT) -> str:
    """Runs x (recording, GNSS only | + odometry): median / RMSE / max; best sets in bold."""
    summary = load_summary(root, "real")
    missing = _missing(summary)
    if missing:
        return missing
    best = best_sets(root, "real") or {}
    runs = _runs(summary)
    columns = [(label, d, kind) for label, pair in RECORDINGS.items()
               for d, kind in zip(pair, ("GNSS only", "GNSS + odometry"), strict=True)]
    lines = ["| estimator | " + " | ".join(f"{label}, {kind}" for label, _, kind in columns)
             + " |", "|---|" + "---|" * len(columns)]
    for run in runs:
        cells = []
        for _, d, _ in columns:
            parts = []
            for s, k in STATISTICS:
                value = summary.loc[(d, s), run]
                text = "-" if pd.isna(value) else f"{value:.{k}f}"
                parts.append(f"**{text}**" if run in best.get((d, s), ()) else text)
            cells.append(" / ".join(parts))
        lines.append(f"| {display_name(run)} | " + " | ".join(cells) + " |")
    lines += ["", "Median / RMSE / max (m). Bold: the best set of the median and of the RMSE "
              "in that dataset (`results/summary_real_ci.csv`); the maximum has no interval. "
              f"{names([r for r in runs if _per_epoch(r)])} are GNSS only in both columns of "
              "a recording."]
    return "\n".join(lines)


def _interval(ci: pd.DataFrame, dataset: str, run: str, statistic: str) -> tuple[float, float]:
    row = ci[(ci["dataset"] == dataset) & (ci["estimator"] == run)
             & (ci["statistic"] == statistic)]
    if row.empty:
        return float("nan"), float("nan")
    return float(row["ci_low"].iloc[0]), float(row["ci_high"].iloc[0])


def odometry_findings(root: Path = ROOT) -> str:
    """Per recording: whose RMSE and maximum fall with the odometry, and whose fall of the
    RMSE or the median is resolved (the two datasets' intervals apart)."""
    summary = load_summary(root, "real")
    missing = _missing(summary)
    claims = load_claims(root, "real")
    if missing:
        return missing
    runs = [r for r in _runs(summary) if not r.startswith(PEER_PREFIX) and not _per_epoch(r)]

    def value(d: str, s: str, run: str) -> float:
        return float(summary.loc[(d, s), run])

    lines = []
    for label, (alone, odo) in RECORDINGS.items():
        both = [r for r in runs if value(odo, "rmse", r) < value(alone, "rmse", r)
                and value(odo, "max", r) < value(alone, "max", r)]
        rises = [r for r in runs if value(odo, "median", r) > value(alone, "median", r)]
        text = (f"- **{label}**: RMSE and maximum fall with the odometry for {len(both)} of "
                f"{len(runs)} batch runs ({'every one' if len(both) == len(runs) else names(both)})"
                f"; the median rises for {names(rises)}.")
        if claims is not None:
            for s in ("rmse", "median"):
                resolved = [r for r in runs
                            if _interval(claims.ci, odo, r, s)[1] < _interval(claims.ci, alone,
                                                                              r, s)[0]]
                text += (f" Resolved fall of the {STATISTIC_WORDS[s]} (intervals apart): "
                         f"{names(resolved)}.")
        lines.append(text)
    if claims is None:
        lines.append("No fall is called resolved: `results/summary_real_ci.csv` is not "
                     f"generated yet; `snakemake --cores 2 real`, then `{COMMAND}`.")
    return "\n".join(lines)


def blocks(root: Path = ROOT) -> dict[str, str]:
    """Every generated part of docs/odometry.md, by marker name."""
    return {"odometry-table": odometry_table(root), "odometry-findings": odometry_findings(root)}


def odometry_text(current: str, root: Path = ROOT) -> str:
    """docs/odometry.md with every generated part replaced."""
    return splice_blocks(current, blocks(root), ODOMETRY, COMMAND)


def main(argv: list[str] | None = None) -> int:
    return generated.main(argv, __doc__.split("\n")[0],
                          lambda root: {ODOMETRY: lambda text: odometry_text(text, root)},
                          ROOT, COMMAND)


if __name__ == "__main__":
    sys.exit(main())
