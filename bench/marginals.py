"""The cost of the per-epoch position covariances (bcead.core.marginals) beside the solve.

On one observation table: an ``l2`` fit, then the marginal covariance of every epoch's position
by selected inversion of the CHOLMOD factor (a numeric factorisation of the final normal matrix
with the problem's ordering, ``cholmod.getfactor``, the compiled Takahashi recursion, the
per-epoch 3 x 3 blocks). Reports the problem size (measurements, epochs, variables, non-zeros of
the normal matrix's lower triangle and of the factor), the CPU and wall time of each step (the
compiled kernels are warmed up on a tiny problem first) and the ratio to the l2 fit.

    python -m bench.marginals --table resources/observations/replay_drive_2_lq_standard.parquet
        [--json FILE]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from bcead.core.assemble import LinearSystem
from bcead.core.marginals import cholesky_factor, epoch_blocks, selected_inverse
from bcead.estimators import make
from bcead.obs import read_table
from bcead.settings import Settings
from bench.timing import emit


class Clock:
    """Wall and CPU seconds of the steps run under it."""

    def __init__(self):
        self.steps: dict[str, dict[str, float]] = {}

    def run(self, name: str, func, *args):
        wall, cpu = time.perf_counter(), time.process_time()
        out = func(*args)
        self.steps[name] = {"wall_s": time.perf_counter() - wall,
                            "cpu_s": time.process_time() - cpu}
        return out


def warm_up() -> None:
    """Compile the kernels (numba) before anything is timed."""
    a = np.array([2.0, 1.0, 3.0])
    selected_inverse(np.array([0, 2, 3]), np.array([0, 1, 1]), a)


def measure(table_path: Path) -> dict:
    warm_up()
    table = read_table(table_path)
    clock = Clock()
    estimator = clock.run("l2_fit", make("l2", Settings()).fit, table)
    problem, solution = estimator.problem_, estimator.solution_
    w = solution.weighting
    system = LinearSystem(solution.H, w.effective(solution.r), w.info, solution.x)
    values = clock.run("assembly", problem.normal.matrix, system)
    ordering = problem.layout.ordering(problem.settings.solver.ordering)
    factor = clock.run("factor", cholesky_factor, problem.normal, values, ordering)
    sigma = clock.run("selected_inverse", selected_inverse, *factor[:3])
    cov = clock.run("epoch_blocks", epoch_blocks, problem.normal, factor, sigma)
    lay, steps = problem.layout, clock.steps
    total = {k: sum(steps[s][k] for s in ("assembly", "factor", "selected_inverse",
                                           "epoch_blocks")) for k in ("wall_s", "cpu_s")}
    return {"table": str(table_path), "n_measurements": lay.n_meas, "n_epochs": lay.n_epochs,
            "n_variables": problem.normal.n, "nnz_normal_lower": len(problem.normal.I),
            "nnz_factor": len(factor[2]), "steps": steps, "marginals_total": total,
            "marginals_over_l2_cpu": total["cpu_s"] / steps["l2_fit"]["cpu_s"],
            "median_position_sigma_m": float(np.median(np.sqrt(np.trace(cov, axis1=1,
                                                                       axis2=2))))}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--table", type=Path, required=True)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args(argv)
    emit(measure(args.table), args.json)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
