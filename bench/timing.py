"""Timing helpers shared by the benchmarks."""

from __future__ import annotations

import json
import os
import sys
import time
from collections.abc import Callable

import numpy as np

from bcead.files.atomic import write_text


def median_time(fn: Callable[[], object], repeat: int) -> tuple[float, object]:
    """Median wall time (s) of ``repeat`` calls of ``fn`` and the last call's result."""
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times)), out


def warm_up_kernels() -> float:
    """Seconds of one solve of a tiny synthetic collect: it loads the core's compiled kernels
    (numba's start, once per process), which the benchmarks report apart from what they time."""
    from bcead.core.problem import Problem
    from bcead.problems import make_problem
    from bcead.settings import Settings

    prob = make_problem(n_epochs=5, sats_per_system=5, systems=("G", "R"), seed=0)
    settings = Settings.from_mapping({"model": {"init": "table", "min_system_measurements": 0}})
    t0 = time.perf_counter()
    problem = Problem(prob.table, settings)
    problem.solve(problem.initial_state(), problem.apriori)
    return time.perf_counter() - t0


def warm_up_learn() -> float:
    """Seconds of one VDP fit and one MCFS selection on 200 samples: they load the compiled
    kernels of :mod:`bcead.learn` (once per process), which the benchmarks report apart."""
    from bcead.learn.mcfs import mcfs
    from bcead.learn.vdp import fit_vdp

    rng = np.random.default_rng(0)
    x = np.vstack([rng.normal(0.0, 1.0, (100, 3)), rng.normal(8.0, 1.0, (100, 3))])
    t0 = time.perf_counter()
    fit_vdp(x)
    far = x[1::2] + np.array([0.0, 50.0, 0.0])
    mcfs(np.vstack([x[::2], far]))  # two p-NN components: the MST runs too
    return time.perf_counter() - t0


def emit(figures: dict, path: str | None) -> None:
    """Print ``figures`` as JSON, with the load average now, and write them to ``path`` (atomic)."""
    figures.setdefault("load_average", list(os.getloadavg()))
    text = json.dumps(figures, indent=2) + "\n"
    sys.stdout.write(text)
    if path:
        write_text(path, text)
