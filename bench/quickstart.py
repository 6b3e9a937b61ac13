"""The README's quick start, timed in a fresh clone, and the regeneration of the committed results.

Clones the repository (its committed state) into a scratch folder with no ``../shared`` beside
it and runs the quick start's steps there, each timed: (1) ``pip install -e ".[test]"`` into a
fresh virtual environment (``--install``; else the current environment runs the clone), (2)
``snakemake --cores 2 real demo``, after which ``git status --porcelain`` must be empty (the
committed results regenerate byte for byte), (3) ``snakemake --report report.html real demo``,
(4) ``pytest -q`` (the default tests) and, with ``--full``, ``pytest -q -m slow``. With
``--regenerate MIRROR`` it also times ``real replay demo`` from scratch (as ``.ci/regenerate``)
and reports the slowest estimator job. Job counts come from Snakemake's job statistics, test
counts from pytest's summary line. The README's quick-start paragraph is generated from the
JSON this writes (:func:`bcead.report.bench_tables.quickstart_paragraph`).

    python -m bench.quickstart --json bench/results/quickstart.json [--install] [--full]
        [--regenerate ../shared/data]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench.timing import emit

ROOT = Path(__file__).resolve().parents[1]


def jobs_of(output: str) -> int | None:
    """The ``total`` of Snakemake's job statistics in ``output``."""
    found = re.findall(r"^total\s+(\d+)\s*$", output, re.M)
    return int(found[0]) if found else None


def tests_of(output: str) -> dict[str, int]:
    """pytest's summary line (``12 passed, 3 skipped, 2 deselected in ...``) as counts."""
    lines = [line for line in output.splitlines() if re.search(r"\d+ (passed|failed)", line)]
    if not lines:
        return {}
    return {word: int(n) for n, word in re.findall(r"(\d+) (\w+)", lines[-1])
            if word in ("passed", "failed", "skipped", "deselected", "errors", "xfailed")}


def _timed(argv: list[str], cwd: Path, env: dict) -> tuple[float, str, int]:
    start = time.perf_counter()
    run = subprocess.run(argv, cwd=cwd, env=env, capture_output=True, text=True)
    return time.perf_counter() - start, run.stdout + run.stderr, run.returncode


def _step(name: str, argv: list[str], cwd: Path, env: dict) -> tuple[dict, str]:
    seconds, output, code = _timed(argv, cwd, env)
    print(f"{name}: {seconds:.0f} s (exit {code})", file=sys.stderr)
    return {"seconds": round(seconds, 1), "exit_status": code}, output


def slowest_estimate(workdir: Path) -> dict:
    """The estimate job with the longest wall time (Snakemake's benchmark files)."""
    best: dict = {}
    for tsv in (workdir / "benchmarks" / "estimate").glob("*/*.tsv"):
        seconds = float(tsv.read_text().splitlines()[1].split("\t")[0])
        if seconds > best.get("seconds", -1.0):
            dataset, estimator = tsv.parent.name, tsv.stem
            diag = workdir / "resources" / "estimates" / dataset / f"{estimator}.diagnostics.json"
            iterations = json.loads(diag.read_text()).get("summary", {}).get(
                "robust_iterations") if diag.is_file() else None
            best = {"dataset": dataset, "estimator": estimator, "seconds": round(seconds, 1),
                    "robust_iterations": iterations}
    return best


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--install", action="store_true", help="step 1 in a fresh venv")
    parser.add_argument("--full", action="store_true",
                        help="also time the slow tests (pytest -q -m slow)")
    parser.add_argument("--no-tests", action="store_true", help="skip step 4 (a quick check)")
    parser.add_argument("--regenerate", metavar="MIRROR",
                        help="also time real + replay + demo from scratch with this mirror")
    parser.add_argument("--targets", nargs="+", default=["real", "demo"],
                        help="the quick start's targets (default: real demo)")
    parser.add_argument("--cores", type=int, default=2)
    parser.add_argument("--config", nargs="+", default=[], metavar="KEY=VALUE",
                        help="passed to snakemake --config (a quick check of this script: "
                             "'estimators=[l2]' --targets smartloc_berlin_pp_part1)")
    parser.add_argument("--json", help="write the figures here too")
    args = parser.parse_args(argv)
    figures: dict = {"targets": args.targets, "cores": args.cores}
    with tempfile.TemporaryDirectory(prefix="bcead-quickstart-") as scratch:
        clone = Path(scratch) / "bcead"
        subprocess.run(["git", "clone", "--quiet", str(ROOT), str(clone)], check=True)
        figures["commit"] = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=clone,
                                           capture_output=True, text=True).stdout.strip()
        env = {k: v for k, v in os.environ.items()
               if k not in ("BCEAD_DATA_MIRROR", "PYTHONPATH")}
        env["MPLBACKEND"] = "Agg"
        python = sys.executable
        if args.install:
            subprocess.run([python, "-m", "venv", str(Path(scratch) / "venv")], check=True)
            python = str(Path(scratch) / "venv" / "bin" / "python")
            figures["install"], _ = _step("install", [python, "-m", "pip", "install", "-q",
                                                      "-e", ".[test]"], clone, env)
        else:
            env["PYTHONPATH"] = str(clone)
        env["PATH"] = f"{Path(python).parent}{os.pathsep}{env.get('PATH', '')}"
        snakemake = [python, "-m", "snakemake"]
        extra = ["--config", *args.config] if args.config else []
        figures["workflow"], out = _step(
            "workflow", [*snakemake, *args.targets, "--cores", str(args.cores), *extra], clone,
            env)
        figures["workflow"]["jobs"] = jobs_of(out)
        dirty = subprocess.run(["git", "status", "--porcelain"], cwd=clone, capture_output=True,
                               text=True).stdout.splitlines()
        figures["git_status"] = {"clean": not dirty, "changed": dirty[:50]}
        figures["report"], _ = _step("report", [*snakemake, *args.targets, "--report",
                                                "report.html", *extra], clone, env)
        if not args.no_tests:
            figures["quick_tests"], out = _step("quick tests", [python, "-m", "pytest", "-q"],
                                               clone, env)
            figures["quick_tests"]["counts"] = tests_of(out)
        if args.full:
            figures["full_tests"], out = _step("slow tests", [python, "-m", "pytest", "-q", "-m",
                                                              "slow"], clone, env)
            figures["full_tests"]["counts"] = tests_of(out)
        if args.regenerate:
            work = Path(scratch) / "regenerate"
            (work / "config").mkdir(parents=True)
            for name in ("config.yaml", "datasets.tsv"):
                (work / "config" / name).write_bytes((clone / "config" / name).read_bytes())
            figures["regenerate"], out = _step(
                "regenerate", [*snakemake, "real", "replay", "demo", "--snakefile",
                               str(clone / "Snakefile"), "--directory", str(work), "--cores",
                               str(args.cores), "--config",
                               f"mirror={Path(args.regenerate).resolve()}"], clone, env)
            figures["regenerate"]["jobs"] = jobs_of(out)
            figures["regenerate"]["slowest_estimate"] = slowest_estimate(work)
    emit(figures, args.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
