"""Start-up: the CLI's parser and the workflow's plan load none of the heavy libraries (the
deterministic side of bench.startup, whose timings need a quiet machine), and the benchmark runs."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from bench import startup

ROOT = Path(__file__).resolve().parents[1]
HEAVY = ("numpy", "pandas", "pyarrow", "scipy", "sklearn", "numba", "gtsam", "cvxopt",
         "georinex", "xarray", "matplotlib", "sksparse")


def _loaded(code: str) -> list[str]:
    probe = f"{code}\nimport json, sys\nprint(json.dumps(sorted({{m.split('.')[0] for m in " \
            f"sys.modules}} & set({list(HEAVY)!r}))))"
    done = subprocess.run([sys.executable, "-c", probe], cwd=ROOT, capture_output=True,
                          text=True, env={"PYTHONPATH": str(ROOT), "PATH": ""})
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("code", [
    "from bcead.cli import build_parser; build_parser()",                     # bcead --help
    "from bcead.cli import build_parser; build_parser('estimate')",           # estimate --help
    "import bcead.plan",
])
def test_parsers_and_the_plan_load_no_heavy_library(code):
    assert _loaded(code) == []


def test_the_startup_benchmark_reports_each_command_against_numpy():
    figures = startup.run(repeat=1, with_snakemake=False)
    assert set(figures["seconds"]) == set(startup.COMMANDS)
    assert figures["ratio_to_numpy"]["import numpy"] == 1.0
    assert all(v > 0 for v in figures["seconds"].values()) and figures["limit_ratio"] == 5.0
