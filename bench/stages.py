"""Benchmark: where BCE-AD's and BCE's time goes, stage by stage and iteration by iteration.

Runs each estimator (default ``bce,bce-ad``) on one problem in this one process, after the
compiled kernels of the core and of ``bcead.learn`` have loaded (``kernel_warm_up_s``,
``learn_warm_up_s``), so their one-time costs are in no figure. Every robust iteration's
:func:`bcead.timing.stage` profile (history key ``profile_s``) is reported in wall and in
process CPU seconds: ``residuals``, ``scaling`` (augmented features, standardisation, MCFS's
subsample), ``knn`` (the p-NN query and its components), ``mst`` (the connecting edges),
``graph_weights``, ``eigensolver``, ``lars``, ``vdp_design`` (centring, quadratic features,
kd-tree cells), ``vdp_search`` (the split search), ``vdp_refine`` (the VBEM over every sample),
``reweight`` (residual statistics and the noise model), ``solve``; iteration 0 holds ``setup``
and the l2 ``solve``.

Reported per estimator: ``total_wall_s`` / ``total_cpu_s`` (its ``fit``, fastest of
``--repeat`` runs), ``robust_iterations``, ``stage_total`` (``{"wall": {...}, "cpu": {...}}``
over all iterations), ``iterations`` (the profile of each), and the share of each stage in
the CPU total. ``ratio_to`` (default ``bce``) divides every total by that estimator's, in wall
and in CPU time: ratios of runs in the same process are what a loaded machine still measures
well. The problem is chosen as in :mod:`bench.estimators` (``--table``, ``--spec``, the
synthetic collect by default; ``--settings`` / ``--mode`` / ``--preset``).

Usage::

    python -m bench.stages [--json FILE] [--table PATH | --spec YAML] [--settings YAML]
        [--estimators bce,bce-ad] [--ratio-to bce] [--repeat 1]
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import bcead.learn.mcfs
import bcead.learn.vdp  # noqa: F401  (imported by the first clustering otherwise)
from bcead.estimators import expand_estimators, make
from bench.estimators import bench_settings, load_problem
from bench.timing import emit, warm_up_kernels, warm_up_learn


def profile_run(table, settings, name: str) -> dict:
    """One fit of estimator ``name``: totals and the stage profile of every iteration."""
    wall, cpu = time.perf_counter(), time.process_time()
    est = make(name, settings).fit(table)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    iterations = [h.get("profile_s", {"wall": {}, "cpu": {}}) for h in est.history_]
    totals: dict[str, dict[str, float]] = {"wall": {}, "cpu": {}}
    for profile in iterations:
        for clock in ("wall", "cpu"):
            for stage, seconds in profile[clock].items():
                totals[clock][stage] = totals[clock].get(stage, 0.0) + seconds
    return {"total_wall_s": wall, "total_cpu_s": cpu,
            "robust_iterations": len(est.history_) - 1,
            "n_measurements": int(est.problem_.layout.n_meas),
            "stage_total": totals,
            "cpu_share": {s: t / cpu for s, t in sorted(totals["cpu"].items())} if cpu else {},
            "iterations": iterations,
            "n_clusters": [h.get("n_clusters") for h in est.history_[1:]],
            "selected": [h.get("selected") for h in est.history_[1:]]}


def run(table, settings, names: list[str], repeat: int, ratio_to: str | None) -> dict:
    """Every estimator's fastest (by CPU time) of ``repeat`` profiled runs, and the ratios."""
    out: dict = {"estimators": {}}
    for name in names:
        runs = [profile_run(table, settings, name) for _ in range(max(repeat, 1))]
        best = min(runs, key=lambda r: r["total_cpu_s"])
        best["runs_cpu_s"] = [r["total_cpu_s"] for r in runs]
        best["runs_wall_s"] = [r["total_wall_s"] for r in runs]
        out["estimators"][name] = best
    base = out["estimators"].get(ratio_to or "")
    if base:
        out["ratio_to"] = ratio_to
        out["ratio_cpu"] = {n: r["total_cpu_s"] / base["total_cpu_s"]
                            for n, r in out["estimators"].items()}
        out["ratio_wall"] = {n: r["total_wall_s"] / base["total_wall_s"]
                             for n, r in out["estimators"].items()}
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--json", help="write the figures to this JSON file")
    parser.add_argument("--table", help="observation table (Parquet) instead of the synthetic one")
    parser.add_argument("--spec", help="dataset spec (resources/specs/<dataset>.yaml)")
    parser.add_argument("--mode", choices=("paper", "standard"))
    parser.add_argument("--preset", choices=("authors", "none"))
    parser.add_argument("--settings", help="YAML settings file (overrides --mode / --preset)")
    parser.add_argument("--estimators", default="bce,bce-ad")
    parser.add_argument("--ratio-to", default="bce", help="estimator the totals are divided by")
    parser.add_argument("--repeat", type=int, default=1, help="runs per estimator (fastest "
                                                              "by CPU time reported)")
    args = parser.parse_args(argv)
    spec, table, _, _ = load_problem(args.spec, args.table, None)
    settings, mode, preset = bench_settings(table, args.mode, args.preset, args.settings, spec)
    figures = {"problem": args.table or args.spec or "synthetic 30 min x 10 Hz", "mode": mode,
               "preset": preset, "settings_file": args.settings,
               "machine": {"cpus": os.cpu_count(), "python": platform.python_version(),
                           "load_average_before": list(os.getloadavg())},
               "kernel_warm_up_s": warm_up_kernels(), "learn_warm_up_s": warm_up_learn()}
    figures.update(run(table, settings, expand_estimators(args.estimators.split(",")),
                       args.repeat, args.ratio_to))
    emit(figures, args.json)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
