"""The generated parts of the top-level README (the estimator registry, the results tables and
what the bootstrap resolves); docs/real_data.md reuses its real-data tables
(:mod:`bcead.docs.real_data`).

Each part sits between ``<!-- BEGIN generated: NAME -->`` and ``<!-- END generated: NAME -->``
markers and is made from the registry (:func:`bcead.estimators.registry_table`), the committed
summaries (``results/summary_<target>.csv``) and benchmark results (``bench/results/*.json``,
:mod:`bcead.report.bench_tables`), so the README cannot drift from what the code and
the workflow produce; a test compares the committed README with what this module writes::

    python -m bcead.docs.readme --write    # after regenerating results/
    python -m bcead.docs.readme --check    # exit 1 if the README is out of date
"""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd

from bcead.docs import generated
from bcead.docs.generated import splice
from bcead.report import claims as claims_module
from bcead.report.claims import load_claims
from bcead.report.tables import PEER_PREFIX, display_name

ROOT = Path(__file__).resolve().parents[2]
README = Path("README.md")
COMMAND = "python -m bcead.docs.readme --write"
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


MISSING_INTERVALS = ("No cell is bold: the bootstrap tables of this target "
                     "(`results/summary_{target}_ci.csv`, `_diff.csv`) are not generated yet; "
                     "`snakemake --cores 2 {target}`, then `{command}`.")


def best_sets(root: Path, target: str) -> dict[tuple[str, str], set[str]] | None:
    """``(dataset, statistic) -> best set`` of a target's committed intervals (None: not
    generated)."""
    claims = load_claims(root, target)
    if claims is None:
        return None
    chosen = claims.ci[claims.ci["best_set"]]
    out: dict[tuple[str, str], set[str]] = {}
    for d, s, e in zip(chosen["dataset"], chosen["statistic"], chosen["estimator"], strict=True):
        out.setdefault((d, s), set()).add(e)
    return out


def load_summary(root: Path, target: str) -> pd.DataFrame:
    frame = pd.read_csv(root / "results" / f"summary_{target}.csv")
    return frame.set_index(["dataset", "statistic"])


def real_table(root: Path = ROOT, command: str = COMMAND) -> str:
    """Every run's (then every peer's) median / RMSE / max on the real recordings; the best set
    of the median and of the RMSE in bold (the maximum has no interval, peers none either)."""
    summary = load_summary(root, "real")
    columns = [c for c in REAL_COLUMNS if c in summary.index.get_level_values(0)]
    ours = [c for c in summary.columns if not c.startswith(PEER_PREFIX)]
    best = best_sets(root, "real")
    lines = ["| estimator | " + " | ".join(REAL_COLUMNS[c] for c in columns) + " |",
             "|---|" + "---|" * len(columns)]
    for est in summary.columns:
        cells = []
        for d in columns:
            parts = []
            for s in REAL_STATISTICS:
                value = summary.loc[(d, s), est]
                text = "-" if pd.isna(value) else f"{value:.{_DECIMALS[s]}f}"
                mine = est in ours and est in (best or {}).get((d, s), ())
                parts.append(f"**{text}**" if mine else text)
            cells.append(" / ".join(parts))
        lines.append(f"| {display_name(est)} | " + " | ".join(cells) + " |")
    if best is None:
        lines += ["", MISSING_INTERVALS.format(target="real", command=command)]
    return "\n".join(lines)


def replay_table(root: Path = ROOT, variant: str = "lq") -> str:
    """Median horizontal error per replayed drive and model (rows), estimators as columns; the
    row's best in bold."""
    summary = load_summary(root, "replay")
    summary = summary[[c for c in summary.columns if not c.startswith(PEER_PREFIX)]]
    best = best_sets(root, "replay")
    rows = [d for d in dict.fromkeys(summary.index.get_level_values(0)) if f"_{variant}_" in d]
    lines = ["| replay | model | " + " | ".join(display_name(e) for e in summary.columns) + " |",
             "|---|---|" + "---:|" * len(summary.columns)]
    for d in rows:
        members = (best or {}).get((d, "median"), set())
        drive = d.split("_")[2]
        model = d.rsplit("_", 1)[1]
        cells = [f"**{v:.2f}**" if e in members else f"{v:.2f}"
                 for e, v in summary.loc[(d, "median")].items()]
        lines.append(f"| drive {drive} | {model} | " + " | ".join(cells) + " |")
    if best is None:
        lines += ["", MISSING_INTERVALS.format(target="replay", command=COMMAND)]
    return "\n".join(lines)


def real_findings(root: Path = ROOT, command: str = COMMAND) -> str:
    """What the real target's bootstrap tables resolve: best sets, runs resolved against L2,
    variants against their plain estimators."""
    claims = load_claims(root, "real")
    if claims is None:
        return MISSING_INTERVALS.format(target="real", command=command).replace(
            "No cell is bold: the", "The")
    columns = {d: label for d, label in REAL_COLUMNS.items() if claims.runs(d, "median")}
    parts = [claims_module.findings_table(claims, columns)]
    variants = claims_module.variant_table(claims, columns)
    if variants:
        parts += ["Each variant against its plain estimator (paired; `baseline` = the plain "
                  "estimator in `results/summary_real_diff.csv`):", variants]
    return "\n\n".join(parts)


def replay_findings(root: Path = ROOT, variant: str = "lq") -> str:
    """The replay target's best sets and runs resolved against L2 (median and RMSE, ``variant``
    drives)."""
    claims = load_claims(root, "replay")
    if claims is None:
        return MISSING_INTERVALS.format(target="replay", command=COMMAND).replace(
            "No cell is bold: the", "The")
    columns = {d: f"drive {d.split('_')[2]}, {d.rsplit('_', 1)[1]}"
               for d in dict.fromkeys(claims.ci["dataset"]) if f"_{variant}_" in d}
    return claims_module.findings_table(claims, columns)


PROTOCOL_LABELS = {
    "smartloc_berlin_pp_part1_first": "receiver, 1st half",
    "smartloc_berlin_pp_part1_second": "receiver, 2nd half",
    "smartloc_rtk_berlin_pp_part1_first": "RTKLIB, 1st half",
    "smartloc_rtk_berlin_pp_part1_second": "RTKLIB, 2nd half",
}
"""Short labels of the protocol's datasets in the README."""


def protocol_block(root: Path = ROOT, name: str = "protocol") -> str:
    """The shipped dev/test protocol's table (``results/<name>.csv``) and what transferred."""
    from bcead.report import protocol as protocol_report

    path = root / "results" / f"{name}.csv"
    if not path.is_file():
        return (f"The protocol's table (`results/{name}.csv`) is not generated yet: "
                f"`snakemake --cores 2 {name}`, then `{COMMAND}`.")
    frame = protocol_report.read_csv(path)
    table = protocol_report.to_markdown(frame, title="", labels=PROTOCOL_LABELS, heading=False)
    failed = frame[~frame["transferred"]]
    where = "; ".join(f"{PROTOCOL_LABELS.get(r.dev, r.dev)} -> "
                      f"{PROTOCOL_LABELS.get(r.test, r.test)} ({display_name(r.chosen)} chosen, "
                      f"{display_name(r.hindsight)} best on test)" for r in failed.itertuples())
    summary = (f"The choice transferred on {len(frame) - len(failed)} of {len(frame)} splits"
               + (f"; it did not on {where}." if len(failed) else "."))
    return f"{table}\n\n{summary}"


def blocks(root: Path = ROOT) -> dict[str, str]:
    """Generated part name -> its Markdown."""
    from bcead.estimators import registry_table
    from bcead.report.bench_tables import (
        benchmarks_block,
        quickstart_paragraph,
        regeneration_sentence,
    )

    return {"estimators": registry_table(), "real": real_table(root),
            "real-findings": real_findings(root), "replay": replay_table(root),
            "replay-findings": replay_findings(root), "protocol": protocol_block(root),
            "benchmarks": benchmarks_block(root), "quickstart": quickstart_paragraph(root),
            "regeneration": regeneration_sentence(root)}


def splice_blocks(current: str, parts: dict[str, str], where: Path,
                  command: str = COMMAND) -> str:
    """``current`` with each ``<!-- BEGIN generated: NAME (`command`) -->`` part replaced by
    ``parts[NAME]``."""
    for name, block in parts.items():
        begin = f"<!-- BEGIN generated: {name} (`{command}`) -->"
        end = f"<!-- END generated: {name} -->"
        current = splice(current, begin, end, f"{begin}\n{block}\n{end}", where)
    return current


def readme_text(current: str, root: Path = ROOT) -> str:
    """``current`` README text with every generated part replaced."""
    return splice_blocks(current, blocks(root), README)


def main(argv: list[str] | None = None) -> int:
    def renderers(root: Path) -> generated.Renderers:
        return {README: lambda text: readme_text(text, root)}

    return generated.main(argv, __doc__.split("\n")[0], renderers, ROOT, COMMAND)


if __name__ == "__main__":
    sys.exit(main())
