"""Start-up time: what a user waits for before bcead does anything (issue 21's acceptance).

Each command runs in a fresh interpreter, ``--repeat`` times (default 5); the median wall time is
reported beside ``python -c "import numpy"`` on the same machine, with the ratio to it and the
limit of :data:`LIMIT` times numpy:

- ``bcead --help``, ``bcead estimate --help``: the console script's parser;
- ``python -c "import bcead.plan"``: what the Snakefile imports before it can draw the DAG;
- (``--snakemake``) ``snakemake -n`` on the shipped config (every target's dry run, which also
  builds the plan of every dataset), timed once per repeat in a scratch copy of ``config/``.

Usage::

    python -m bench.startup [--json bench/results/startup.json] [--repeat 5] [--snakemake]
    python -m bench.startup --root ../old-checkout --repeat 5   # the same figures of another tree

Run it on a quiet machine: start-up is dominated by file-system and page-cache effects, which a
loaded machine inflates by a factor of several.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from bench.timing import emit

ROOT = Path(__file__).resolve().parents[1]
LIMIT = 5.0
"""The acceptance: each command at most this many times ``import numpy``."""
COMMANDS = {
    "import numpy": [sys.executable, "-c", "import numpy"],
    "bcead --help": [sys.executable, "-m", "bcead.cli", "--help"],
    "bcead estimate --help": [sys.executable, "-m", "bcead.cli", "estimate", "--help"],
    "import bcead.plan": [sys.executable, "-c", "import bcead.plan"],
}
"""Label -> command (the console script is ``bcead.cli:main``; ``-m`` runs the same code)."""


def wall(command: list[str], root: Path, repeat: int) -> float:
    """Median wall time (s) of ``repeat`` runs of ``command`` on the checkout ``root``; a
    failing run is an error."""
    env = {**os.environ, "PYTHONPATH": str(root)}
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        done = subprocess.run(command, cwd=root, env=env, capture_output=True, text=True)
        times.append(time.perf_counter() - t0)
        if done.returncode != 0:
            raise SystemExit(f"{' '.join(command)} failed:\n{done.stderr}")
    return float(np.median(times))


def snakemake_command(root: Path) -> list[str]:
    exe = Path(sys.executable).with_name("snakemake")
    return [str(exe) if exe.exists() else "snakemake", "-n", "--quiet", "all", "-s",
            str(root / "Snakefile")]


def run(repeat: int, with_snakemake: bool, root: Path = ROOT) -> dict:
    """The figures of the checkout ``root`` as a JSON-ready dict."""
    for command in COMMANDS.values():  # once untimed: bytecode and page cache warm
        wall(command, root, 1)
    seconds = {label: wall(command, root, repeat) for label, command in COMMANDS.items()}
    if with_snakemake:
        with tempfile.TemporaryDirectory() as scratch:
            shutil.copytree(root / "config", Path(scratch) / "config")
            command = [*snakemake_command(root), "--directory", scratch]
            wall(command, root, 1)
            seconds["snakemake -n"] = wall(command, root, repeat)
    numpy_s = seconds["import numpy"]
    return {"repeat": repeat, "limit_ratio": LIMIT, "seconds": seconds,
            "ratio_to_numpy": {k: v / numpy_s for k, v in seconds.items()},
            "cpus": os.cpu_count(), "python": sys.version.split()[0]}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--json", help="write the figures to this file")
    parser.add_argument("--repeat", type=int, default=5, help="runs per command (median)")
    parser.add_argument("--snakemake", action="store_true", help="also time snakemake -n")
    parser.add_argument("--root", type=Path, default=ROOT, help="the checkout to time "
                        "(default: this one)")
    args = parser.parse_args(argv)
    emit(run(args.repeat, args.snakemake, args.root.resolve()), args.json)


if __name__ == "__main__":
    main()
