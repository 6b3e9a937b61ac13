"""Benchmark: the cost curve of every estimator over the length of a collect (10 to 120 min).

One drive's observation table (default: the replayed drive 2 lq in the standard model, built by
``snakemake --cores 1 resources/observations/replay_drive_2_lq_standard.parquet``) is cut or
extended to each length by one documented rule, :func:`extend_table`: the drive is driven in
**laps**, forward in time on even laps and backward (time-mirrored) on odd laps, each lap
following the previous one after one epoch interval, with epochs and carrier-phase arcs
renumbered per lap (an arc never spans two laps), and the result is cut at ``minutes`` after the
first epoch. Mirrored laps keep the trajectory continuous at every joint; the satellite geometry,
fault and arc statistics repeat per lap, so the per-epoch structure of the problem (and with it
the cost per measurement of a linear-time core) is that of the real drive at every length.

Each (estimator, length) point runs in its own subprocess (``--worker``), so its peak resident
memory is its own (``ru_maxrss``); ``--repeat N`` runs it N times and keeps the fastest.
Reported per point: ``estimator, minutes, measurements, epochs, wall_s`` (the estimator's
``fit``; the table read and the process's start of the compiled kernels of the core and of
:mod:`bcead.learn`, ``warm_up_s``, excluded) and ``cpu_s`` (its process CPU time, which the
other processes of a shared machine disturb less), ``us_per_measurement`` /
``cpu_us_per_measurement``,
``peak_rss_mb``, ``robust_iterations``, the linearisations per solve, the time in each stage
(residuals, features, clustering, solve; ``bcead.core.base.STAGES``) and the clustering time and
cluster count of every robust iteration. ``load_average`` is recorded before and after.

Usage::

    python -m bench.scaling [--json FILE] [--plot FILE.png] [--table PATH]
        [--minutes 10,30,60,120] [--estimators all | l2,dcs,...]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from bcead.constants import SECONDS_PER_WEEK
from bcead.files.atomic import atomic_path, write_text
from bcead.obs import conform

DEFAULT_TABLE = "resources/observations/replay_drive_2_lq_standard.parquet"
MINUTES = (10, 30, 60, 120)
WEEK_S = SECONDS_PER_WEEK


def extend_table(table: pd.DataFrame, minutes: float) -> pd.DataFrame:
    """The first ``minutes`` of ``table`` driven in mirrored laps (module docstring)."""
    t = table["week"].to_numpy(np.float64) * WEEK_S + table["tow"].to_numpy()
    t0, t1 = float(t.min()), float(t.max())
    epoch_t = np.unique(t)
    dt = float(np.median(np.diff(epoch_t))) if len(epoch_t) > 1 else 1.0
    lap_s = t1 - t0 + dt
    n_laps = int(np.ceil(minutes * 60.0 / lap_s))
    n_epochs = int(table["epoch"].max()) + 1
    n_arcs = int(table["arc"].max()) + 1
    laps = []
    for lap in range(n_laps):
        part = table.copy()
        rel = t - t0
        if lap % 2:
            rel = (t1 - t0) - rel
            part["epoch"] = n_epochs - 1 - part["epoch"]
        new_t = t0 + lap * lap_s + rel
        part["week"] = (new_t // WEEK_S).astype(np.int64)
        part["tow"] = new_t - part["week"].to_numpy() * WEEK_S
        part["epoch"] += lap * n_epochs
        part["arc"] = np.where(part["arc"] >= 0, part["arc"] + lap * n_arcs, -1)
        laps.append(part[new_t - t0 < minutes * 60.0])
    out = conform(pd.concat(laps, ignore_index=True))
    out["epoch"] = np.unique(out["epoch"].to_numpy(), return_inverse=True)[1]
    out.attrs = dict(table.attrs, extended=f"{minutes:g} min in mirrored laps of {lap_s:.1f} s")
    return out


def worker(table_path: str, estimator: str) -> dict:
    """Fit one estimator on one table in this process; its timings and peak memory."""
    from bcead.core.base import STAGES
    from bcead.estimators import make
    from bcead.obs import read_table
    from bench.estimators import bench_settings
    from bench.timing import warm_up_kernels, warm_up_learn

    table = read_table(table_path)
    settings, _, _ = bench_settings(table, None, None, None)
    warm_up_s = warm_up_kernels() + warm_up_learn()
    t0, c0 = time.perf_counter(), time.process_time()
    est = make(estimator, settings).fit(table)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    lay = est.problem_.layout
    history = est.history_
    return {"wall_s": wall, "cpu_s": cpu, "warm_up_s": warm_up_s, "measurements": int(lay.n_meas),
            "epochs": int(lay.n_epochs), "linearizations": [h["linearizations"] for h in history],
            "robust_iterations": len(history) - 1,
            "stage_s": {s: float(sum(h["time_s"][s] for h in history)) for s in STAGES},
            "clustering_s": [round(h["time_s"]["clustering"], 3) for h in history[1:]],
            "n_clusters": [h["n_clusters"] for h in history[1:]],
            "setup_s": float(history[0]["time_s"].get("setup", 0.0)),
            "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}


def run_point(table_path: Path, estimator: str, minutes: float, repeat: int = 1) -> dict:
    """One point, ``repeat`` times, each in a fresh interpreter (so its peak RSS is its own);
    the fastest run's figures (the least disturbed by the rest of the machine), all wall times
    in ``wall_s_runs``."""
    runs = []
    for _ in range(repeat):
        cmd = [sys.executable, "-m", "bench.scaling", "--worker", str(table_path), estimator]
        done = subprocess.run(cmd, capture_output=True, text=True, check=False)
        if done.returncode != 0:
            raise RuntimeError(f"{estimator} at {minutes} min failed:\n{done.stderr[-2000:]}")
        runs.append(json.loads(done.stdout.strip().splitlines()[-1]))
    best = min(runs, key=lambda run: run["wall_s"])
    point = {"estimator": estimator, "minutes": minutes, **best,
             "wall_s_runs": [run["wall_s"] for run in runs]}
    point["us_per_measurement"] = 1e6 * point["wall_s"] / point["measurements"]
    point["cpu_us_per_measurement"] = 1e6 * point["cpu_s"] / point["measurements"]
    return point


def linearity(points: list[dict], key: str) -> dict:
    """Per estimator: ``key`` (a time per measurement) at the longest length over the shortest."""
    out = {}
    for name in dict.fromkeys(p["estimator"] for p in points):
        mine = sorted((p for p in points if p["estimator"] == name), key=lambda p: p["minutes"])
        if len(mine) > 1:
            out[name] = mine[-1][key] / mine[0][key]
    return out


def plot(points: list[dict], path: str) -> None:
    """Time per measurement and peak RSS over the collect length, one line per estimator."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(8.0, 3.2), constrained_layout=True)
    for name in dict.fromkeys(p["estimator"] for p in points):
        mine = sorted((p for p in points if p["estimator"] == name), key=lambda p: p["minutes"])
        minutes = [p["minutes"] for p in mine]
        axes[0].plot(minutes, [p["us_per_measurement"] for p in mine], "o-", label=name)
        axes[1].plot(minutes, [p["peak_rss_mb"] for p in mine], "o-", label=name)
    axes[0].set(xlabel="collect length (min)", ylabel="wall time per measurement (us)",
                title="time per measurement", yscale="log")
    axes[1].set(xlabel="collect length (min)", ylabel="peak RSS (MB)", title="peak memory",
                ylim=(0, None))
    axes[0].legend(fontsize=7, ncol=3, loc="lower right")
    for ax in axes:
        ax.set_xticks(sorted({p["minutes"] for p in points}))
        ax.grid(alpha=0.3)
    fig.suptitle("bench.scaling: replayed drive 2 lq (standard) in mirrored laps", fontsize=9)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110, metadata={"Software": None})
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--json", help="write the points to this JSON file")
    parser.add_argument("--plot", help="draw the cost curve into this PNG")
    parser.add_argument("--table", default=DEFAULT_TABLE, help="the drive's observation table")
    parser.add_argument("--minutes", default=",".join(str(m) for m in MINUTES))
    parser.add_argument("--estimators", default="all",
                        help="comma-separated names or groups of bcead.estimators; 'all' (the "
                             "default): every registered estimator, in table order")
    parser.add_argument("--repeat", type=int, default=1,
                        help="runs per point (the fastest is reported)")
    parser.add_argument("--worker", nargs=2, metavar=("TABLE", "ESTIMATOR"),
                        help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.worker:
        print(json.dumps(worker(*args.worker)))
        return 0
    from bcead.estimators import ESTIMATORS, expand_estimators
    from bcead.obs import read_table, write_table

    names = list(ESTIMATORS) if args.estimators == "all" else \
        expand_estimators(args.estimators.split(","))
    minutes = [float(m) for m in args.minutes.split(",")]
    table = read_table(args.table)
    figures = {"table": args.table, "rule": "mirrored laps (bench/scaling.py extend_table)",
               "machine": {"cpus": os.cpu_count(), "python": platform.python_version()},
               "load_average_before": list(os.getloadavg()), "points": []}
    with tempfile.TemporaryDirectory(prefix="bcead-scaling-") as tmp:
        for length in minutes:
            path = Path(tmp) / f"table_{length:g}min.parquet"
            write_table(extend_table(table, length), path)
            for name in names:
                point = run_point(path, name, length, args.repeat)
                figures["points"].append(point)
                print(f"{name:8s} {length:5g} min  {point['measurements']:8d} meas  "
                      f"{point['wall_s']:8.2f} s  {point['us_per_measurement']:7.2f} us/meas  "
                      f"{point['peak_rss_mb']:7.0f} MB", file=sys.stderr, flush=True)
    figures["load_average_after"] = list(os.getloadavg())
    figures["time_per_measurement_longest_over_shortest"] = linearity(figures["points"],
                                                                      "us_per_measurement")
    figures["cpu_time_per_measurement_longest_over_shortest"] = linearity(
        figures["points"], "cpu_us_per_measurement")
    text = json.dumps(figures, indent=1, sort_keys=True) + "\n"
    if args.json:
        write_text(args.json, text)
    if args.plot:
        plot(figures["points"], args.plot)
    print(text, end="")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
