"""Whole ``bcead estimate`` runs on the embedded real part-1 recordings, interpreter start
included: what a user waits for per run (issue 22's acceptance: bce-ad at most 5 s, reported as
a ratio to l2 measured in the same run).

For each recording its table and spec are built once, untimed, into a scratch folder (``bcead
observations --spec``, as the workflow does); then every estimator's ``bcead estimate`` runs
``--repeat`` times in a fresh interpreter (after one untimed run: bytecode, the compiled kernels'
cache and the page cache warm) and the median wall time is reported, with its ratio to l2's.

    python -m bench.real_runs [--estimators l2,bce,bce-ad] [--repeat 5] [--json FILE]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path

import yaml

from bcead.plan import Plan
from bench.startup import ROOT, wall
from bench.timing import emit

RECORDINGS = ("smartloc_berlin_pp_part1", "smartloc_rtk_berlin_pp_part1")
"""The two embedded preprocessings of part 1, with the settings the workflow gives them."""
LIMIT_S = 5.0
"""The acceptance: bce-ad's whole run at most this many seconds."""


def bcead(*args: str) -> list[str]:
    """The console script's command line (``bcead.cli:main``) in this interpreter."""
    return [sys.executable, "-m", "bcead.cli", *args]


def prepare(dataset: str, folder: Path, config: Path) -> tuple[Path, Path]:
    """The dataset's spec and observation table, written into ``folder`` (untimed)."""
    spec = folder / f"{dataset}.yaml"
    table = folder / f"{dataset}.parquet"
    plan = Plan.from_config(yaml.safe_load(config.read_text()), source=config)
    plan.dataset(dataset).write(spec)
    wall(bcead("observations", "--spec", str(spec), "--out", str(table)), ROOT, 1)
    return spec, table


def time_runs(dataset: str, estimators: list[str], repeat: int, folder: Path,
              config: Path) -> dict:
    """Median wall time per estimator of whole ``bcead estimate`` runs on ``dataset``."""
    spec, table = prepare(dataset, folder, config)
    seconds = {}
    for name in estimators:
        out = folder / f"{dataset}_{name}.csv"
        command = bcead("estimate", str(table), "--estimator", name, "--spec", str(spec),
                        "--out", str(out))
        wall(command, ROOT, 1)
        seconds[name] = wall(command, ROOT, repeat)
    base = seconds.get("l2")
    return {"seconds": seconds,
            "ratio_to_l2": {k: v / base for k, v in seconds.items()} if base else {}}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--estimators", default="l2,bce,bce-ad")
    parser.add_argument("--recordings", nargs="+", default=list(RECORDINGS))
    parser.add_argument("--repeat", type=int, default=5, help="runs per estimator (median)")
    parser.add_argument("--config", type=Path, default=ROOT / "config" / "config.yaml")
    parser.add_argument("--json", help="write the figures to this file")
    args = parser.parse_args(argv)
    estimators = args.estimators.split(",")
    with tempfile.TemporaryDirectory() as scratch:
        figures = {d: time_runs(d, estimators, args.repeat, Path(scratch), args.config)
                   for d in args.recordings}
    emit({"repeat": args.repeat, "limit_s": LIMIT_S, "recordings": figures,
          "cpus": os.cpu_count(),
          "python": sys.version.split()[0]}, args.json)


if __name__ == "__main__":
    main()
