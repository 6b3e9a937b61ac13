"""GNSS only against GNSS + odometry on the embedded part-1 recordings: errors, stretches, CPU.

For each recording (``receiver``, ``rtk``) and estimator, one fit with the dataset's own
settings (``smartloc_berlin_pp_part1``, random walk) and one with its odometry variant
(``..._odo``: the same settings plus ``motion.model: odometry``), both from ``config/
config.yaml`` and on the same table. Reports the horizontal median / RMSE / max (m) with
moving-block bootstrap intervals, the RMSE per stretch of ``--segment`` seconds (where the gain
comes from), the CPU time of each fit (``time.process_time``: the process's CPU, every thread;
the compiled kernels are warmed up first) and the wall time, and checks the issue's budget: an
odometry fit at most twice its random-walk fit's CPU, at most 15 s, every epoch returned.

    python -m bench.odometry [--recordings receiver rtk] [--estimators l2 dcs ...]
        [--segment 10] [--json bench/results/odometry.json]
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np
import yaml

from bcead.estimators import ESTIMATORS, make
from bcead.evaluate.rsos import evaluate_run
from bcead.ingest import load_table
from bcead.io.truth import read_reference
from bcead.plan import Plan
from bench.timing import emit, warm_up_kernels

DATASETS = {"receiver": ("smartloc_berlin_pp_part1", "smartloc_berlin_pp_part1_odo"),
            "rtk": ("smartloc_rtk_berlin_pp_part1", "smartloc_rtk_berlin_pp_part1_odo")}
"""Recording -> (GNSS-only dataset, GNSS + odometry dataset) of config/config.yaml."""
CPU_RATIO = 2.0
"""An odometry fit may cost at most this times its random-walk fit (issue 19)."""
CPU_LIMIT_S = 15.0
"""And at most this many seconds (issue 19's acceptance)."""
BLOCK_S = 10.0
"""Length of the bootstrap's blocks: errors are correlated over seconds."""
N_BOOTSTRAP = 1000


def block_bootstrap(errors: np.ndarray, t: np.ndarray, seed: int = 0) -> dict[str, list]:
    """95 % intervals of the median, RMSE and maximum by a moving-block bootstrap
    (blocks of :data:`BLOCK_S`)."""
    rng = np.random.default_rng(seed)
    n = len(errors)
    per_block = max(1, round(BLOCK_S / float(np.median(np.diff(t)))))
    starts = rng.integers(0, max(1, n - per_block + 1), (N_BOOTSTRAP, -(-n // per_block)))
    index = (starts[:, :, None] + np.arange(per_block)[None, None, :]).reshape(N_BOOTSTRAP, -1)
    sample = errors[np.minimum(index[:, :n], n - 1)]
    stats = {"median": np.median(sample, axis=1), "rmse": np.sqrt(np.mean(sample**2, axis=1)),
             "max": np.max(sample, axis=1)}
    return {k: [float(np.quantile(v, 0.025)), float(np.quantile(v, 0.975))]
            for k, v in stats.items()}


def run(spec, table, reference, estimator: str, segment_s: float) -> dict:
    """One fit: statistics, intervals, RMSE per stretch, CPU and wall time."""
    t_cpu, t_wall = time.process_time(), time.perf_counter()
    fitted = make(estimator, spec.settings).fit(table)
    cpu, wall = time.process_time() - t_cpu, time.perf_counter() - t_wall
    errors, summary = evaluate_run(fitted.trajectory_, reference, tolerance=0.01)
    e, t = errors["horizontal"].to_numpy(), errors["tow"].to_numpy()
    stretch = np.floor((t - t[0]) / segment_s).astype(int)
    rmse = [float(np.sqrt(np.mean(e[stretch == s] ** 2))) for s in np.unique(stretch)]
    return {"median": summary["median"], "rmse": summary["rmse"], "max": summary["max"],
            "ci95": block_bootstrap(e, t), "stretch_rmse": rmse, "cpu_s": cpu, "wall_s": wall,
            "epochs": len(fitted.trajectory_), "table_epochs": int(table["epoch"].nunique())}


def _warm_up_odometry() -> float:
    """Seconds of a tiny odometry solve (its compiled kernel starts once per process)."""
    from bcead.problems import drive_problem
    from bcead.settings import Settings

    prob = drive_problem(n_epochs=10)
    settings = Settings.from_mapping({"model": {"init": "table", "min_system_measurements": 0},
                                      "motion": {"model": "odometry"}})
    t0 = time.perf_counter()
    make("l2", settings).fit(prob.table)
    return time.perf_counter() - t0


def report(recordings: list[str], estimators: list[str], segment_s: float) -> dict:
    with open("config/config.yaml", encoding="utf-8") as handle:
        plan = Plan.from_config(yaml.safe_load(handle), "config/config.yaml")
    out = {"kernel_warm_up_s": warm_up_kernels() + _warm_up_odometry(), "segment_s": segment_s,
           "recordings": {}}
    for name in recordings:
        gnss, odo = (plan.dataset(d) for d in DATASETS[name])
        table = load_table(gnss)
        reference = read_reference(gnss.reference_file(), fmt="smartloc")
        rows = {}
        for est in estimators:
            a = run(gnss, table, reference, est, segment_s)
            b = run(odo, table, reference, est, segment_s)
            ratio = b["cpu_s"] / a["cpu_s"]
            rows[est] = {"gnss": a, "odometry": b, "cpu_ratio": ratio,
                         "within_budget": bool(ratio <= CPU_RATIO and b["cpu_s"] <= CPU_LIMIT_S
                                               and b["epochs"] == b["table_epochs"])}
        out["recordings"][name] = {"datasets": list(DATASETS[name]), "estimators": rows}
    return out


def print_report(result: dict) -> None:
    def cell(r: dict) -> str:
        ci = r["ci95"]
        return (f"{r['median']:.2f} [{ci['median'][0]:.1f}, {ci['median'][1]:.1f}] / "
                f"{r['rmse']:.2f} [{ci['rmse'][0]:.1f}, {ci['rmse'][1]:.1f}] / {r['max']:.1f}")

    for name, rec in result["recordings"].items():
        print(f"\n## {name}: {rec['datasets'][0]} vs {rec['datasets'][1]}\n")
        print("| estimator | GNSS only: median / RMSE / max | GNSS + odometry | CPU s (odo / "
              "rw) | ok |")
        print("|---|---|---|---|---|")
        for est, r in rec["estimators"].items():
            print(f"| {est} | {cell(r['gnss'])} | {cell(r['odometry'])} | "
                  f"{r['odometry']['cpu_s']:.2f} / {r['gnss']['cpu_s']:.2f} | "
                  f"{'yes' if r['within_budget'] else 'NO'} |")
        print(f"\nRMSE per {result['segment_s']:g}-s stretch (m), GNSS only -> GNSS + odometry:\n")
        for est, r in rec["estimators"].items():
            pairs = zip(r["gnss"]["stretch_rmse"], r["odometry"]["stretch_rmse"], strict=True)
            print(f"- {est}: " + ", ".join(f"{a:.0f}->{b:.0f}" for a, b in pairs))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--recordings", nargs="+", choices=list(DATASETS),
                        default=list(DATASETS))
    parser.add_argument("--estimators", nargs="+", choices=list(ESTIMATORS),
                        default=list(ESTIMATORS))
    parser.add_argument("--segment", type=float, default=10.0, help="stretch length, s")
    parser.add_argument("--json", help="also write the figures to this JSON file")
    args = parser.parse_args(argv)
    result = report(args.recordings, args.estimators, args.segment)
    print_report(result)
    if args.json:
        emit(result, args.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
