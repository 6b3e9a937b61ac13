"""The generated parts of the top-level README: the estimator registry and the results tables.

Each part sits between ``<!-- BEGIN generated: NAME -->`` and ``<!-- END generated: NAME -->``
markers and is made from the registry (:func:`bcead.estimators.registry_table`), the committed
summaries (``results/summary_<target>.csv``) and benchmark results (``bench/results/*.json``,
:mod:`bcead.report.bench_tables`), so the README cannot drift from what the code and
the workflow produce; a test compares the committed README with what this module writes::

    python -m bcead.report.readme --write    # after regenerating results/
    python -m bcead.report.readme --check    # exit 1 if the README is out of date
"""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd

from bcead.io import generated
from bcead.io.generated import splice
from bcead.report.tables import PEER_PREFIX, display_name

ROOT = Path(__file__).resolve().parents[2]
README = Path("README.md")
COMMAND = "python -m bcead.report.readme --write"
REAL_COLUMNS = {
    "smartloc_berlin_pp_part1": "receiver, random walk",
    "smartloc_berlin_pp_part1_cv": "receiver, constant velocity",
    "smartloc_berlin_pp_part1_odo": "receiver, GNSS + odometry",
    "smartloc_rtk_berlin_pp_part1": "RTKLIB, random walk",
    "smartloc_rtk_berlin_pp_part1_cv": "RTKLIB, constant velocity",
    "smartloc_rtk_berlin_pp_part1_odo": "RTKLIB, GNSS + odometry",
}
"""The real datasets of the README's table (columns), in order: GNSS only (two motion models)
beside GNSS + odometry, per preprocessing."""
REAL_STATISTICS = ("median", "rmse", "max")
_DECIMALS = {"median": 2, "rmse": 2, "max": 1}


def _printed(value: float, statistic: str) -> float:
    """``value`` as the table prints it (ties are marked together); NaN as infinity."""
    return float("inf") if pd.isna(value) else float(f"{value:.{_DECIMALS[statistic]}f}")


def _summary(root: Path, target: str) -> pd.DataFrame:
    frame = pd.read_csv(root / "results" / f"summary_{target}.csv")
    return frame.set_index(["dataset", "statistic"])


def real_table(root: Path = ROOT) -> str:
    """Every estimator's (then every peer's) median / RMSE / max on the real recordings; the
    best of each statistic and column among bcead's estimators in bold."""
    summary = _summary(root, "real")
    columns = [c for c in REAL_COLUMNS if c in summary.index.get_level_values(0)]
    ours = [c for c in summary.columns if not c.startswith(PEER_PREFIX)]
    best = {(d, s): min(_printed(v, s) for v in summary.loc[(d, s), ours])
            for d in columns for s in REAL_STATISTICS}
    lines = ["| estimator | " + " | ".join(REAL_COLUMNS[c] for c in columns) + " |",
             "|---|" + "---|" * len(columns)]
    for est in summary.columns:
        cells = []
        for d in columns:
            parts = []
            for s in REAL_STATISTICS:
                value = summary.loc[(d, s), est]
                text = "-" if pd.isna(value) else f"{value:.{_DECIMALS[s]}f}"
                mine = est in ours and _printed(value, s) == best[(d, s)]
                parts.append(f"**{text}**" if mine else text)
            cells.append(" / ".join(parts))
        lines.append(f"| {display_name(est)} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def replay_table(root: Path = ROOT, variant: str = "lq") -> str:
    """Median horizontal error per replayed drive and model (rows), estimators as columns; the
    row's best in bold."""
    summary = _summary(root, "replay")
    summary = summary[[c for c in summary.columns if not c.startswith(PEER_PREFIX)]]
    rows = [d for d in dict.fromkeys(summary.index.get_level_values(0)) if f"_{variant}_" in d]
    lines = ["| replay | model | " + " | ".join(display_name(e) for e in summary.columns) + " |",
             "|---|---|" + "---:|" * len(summary.columns)]
    for d in rows:
        medians = [_printed(v, "median") for v in summary.loc[(d, "median")]]
        drive = d.split("_")[2]
        model = d.rsplit("_", 1)[1]
        cells = [f"**{v:.2f}**" if v == min(medians) else f"{v:.2f}" for v in medians]
        lines.append(f"| drive {drive} | {model} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def blocks(root: Path = ROOT) -> dict[str, str]:
    """Generated part name -> its Markdown."""
    from bcead.estimators import registry_table
    from bcead.report.bench_tables import (
        benchmarks_block,
        quickstart_paragraph,
        regeneration_sentence,
    )

    return {"estimators": registry_table(), "real": real_table(root),
            "replay": replay_table(root), "benchmarks": benchmarks_block(root),
            "quickstart": quickstart_paragraph(root),
            "regeneration": regeneration_sentence(root)}


def readme_text(current: str, root: Path = ROOT) -> str:
    """``current`` README text with every generated part replaced."""
    for name, block in blocks(root).items():
        begin = f"<!-- BEGIN generated: {name} (`{COMMAND}`) -->"
        end = f"<!-- END generated: {name} -->"
        current = splice(current, begin, end, f"{begin}\n{block}\n{end}", README)
    return current


def main(argv: list[str] | None = None) -> int:
    def renderers(root: Path) -> generated.Renderers:
        return {README: lambda text: readme_text(text, root)}

    return generated.main(argv, __doc__.split("\n")[0], renderers, ROOT, COMMAND)


if __name__ == "__main__":
    sys.exit(main())
