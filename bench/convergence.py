"""Convergence check: every estimator at the shipped tolerances and at tolerances ``--factor``
(default 1000) times tighter, and how far the tighter stop moves each epoch.

For each estimator the run is repeated with every stopping tolerance of the settings divided by
the factor (:func:`tightened`: every key named ``tol`` or ending in ``_tol`` / ``_tol_m`` /
``tolerance_m``, in every section, and every iteration cap times ``--cap-factor``) from the same
start. Reported per estimator: the largest horizontal (ENU about the first epoch) and 3-D
movement of any epoch between the two runs, the final costs (the last solve's total cost:
robust loss or Gaussian error plus priors; ``nll`` adds the log-determinants) of both runs,
linearisations (total over the run's solves) and robust iterations of both, and ``converged``:
the movement is at most ``--limit-m`` (1 cm). ``--starts`` also runs each estimator from the
other start (``start: l2`` and ``start: wls``) at the shipped tolerances and reports its final
cost and its largest movement from the default start's answer.

    python -m bench.convergence (--dataset NAME | --spec YAML | --table PARQUET)
        [--estimators paper,extended] [--factor 1000] [--starts] [--settings YAML] [--json FILE]

``--dataset`` takes a dataset of ``config/config.yaml`` (``--config``) with the settings the
workflow gives it, ``--spec`` a written spec (``resources/specs/<dataset>.yaml``), ``--table`` an
observation table with the defaults (``--settings`` merged over any of them).
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
import pandas as pd

from bcead.estimators import expand_estimators, make
from bcead.evaluate.enu import ecef_to_enu, origin_from_ecef
from bcead.fields import merge
from bcead.files.atomic import write_text
from bcead.settings import Settings
from bench.timing import warm_up_kernels

TOLERANCE_SUFFIXES = ("_tol", "_tol_m", "tolerance_m")
"""A settings key that is ``tol`` or ends in one of these is a stopping tolerance."""
CAPS = ("max_iterations", "em_max_iterations")
"""Iteration caps, raised with the tolerances so that the tighter run is not cut short."""


def _is_tolerance(key: str) -> bool:
    return key == "tol" or key.endswith(TOLERANCE_SUFFIXES)


def tightened(settings: Settings, factor: float, cap_factor: int = 10) -> Settings:
    """``settings`` with every stopping tolerance divided by ``factor`` and every iteration cap
    times ``cap_factor``."""
    def walk(mapping: dict) -> dict:
        out = {}
        for key, value in mapping.items():
            if isinstance(value, dict):
                out[key] = walk(value)
            elif _is_tolerance(key) and isinstance(value, float):
                out[key] = value / factor
            elif key in CAPS and isinstance(value, int):
                out[key] = value * cap_factor
            else:
                out[key] = value
        return out

    return Settings.from_mapping(walk(settings.to_dict()))


def movement(a: pd.DataFrame, b: pd.DataFrame) -> dict:
    """Largest horizontal and 3-D distance between two trajectories of the same epochs, m."""
    xa, xb = a[["x", "y", "z"]].to_numpy(), b[["x", "y", "z"]].to_numpy()
    origin = origin_from_ecef(xa[0])
    d = ecef_to_enu(xb, origin) - ecef_to_enu(xa, origin)
    horizontal = np.hypot(d[:, 0], d[:, 1])
    return {"max_horizontal_m": float(horizontal.max()),
            "max_3d_m": float(np.linalg.norm(d, axis=1).max()),
            "worst_epoch": int(np.argmax(horizontal))}


MORE = {"bce": "bce", "bce-ad": "bce_ad"}
"""Estimators whose robust iterations stop on their own rule alone (no fixed point is known to
exist): the fixed-point check runs them ``--more`` iterations on (their ``stopping: never``)."""


def more_iterations(name: str, table: pd.DataFrame, settings: Settings, shipped, n: int
                    ) -> dict:
    """The fixed-point check of an estimator of :data:`MORE`: ``n`` robust iterations beyond
    where it stopped; each one's largest epoch position step and the movement of the answer."""
    done = len(shipped.history_) - 1
    overlay = {MORE[name]: {"stopping": "never"}, "bce": {"max_iterations": done + n}}
    if name == "bce":
        overlay["bce"]["stopping"] = "never"
    est, seconds = fit(name, settings.replace(**overlay), table)
    steps = [h.get("step_m") for h in est.history_[done + 1:]]
    return {"iterations": n, "steps_m": steps, "time_s": seconds,
            **movement(shipped.trajectory_, est.trajectory_)}


PER_EPOCH = ("wls", "raim-fde")
"""Estimators without a robust start (every epoch solved alone)."""


def run_summary(est, seconds: float, reference: pd.DataFrame | None = None) -> dict:
    """Final cost, linearisations and iterations of one fitted estimator (and its horizontal
    error statistics against ``reference``, as the workflow scores them)."""
    history = est.history_
    errors = {}
    if reference is not None:
        from bcead.evaluate.rsos import evaluate_run

        _, summary = evaluate_run(est.trajectory_, reference)
        errors = {f"{k}_m": float(summary[k]) for k in ("median", "rmse", "max")}
    return {**errors, "cost": float(history[-1]["cost"]), "nll": float(history[-1]["nll"]),
            "start_cost": history[0].get("start_cost"),
            "linearizations": int(sum(h["linearizations"] for h in history)),
            "robust_iterations": len(history) - 1,
            "converged": bool(getattr(est, "converged_", True)), "time_s": seconds}


def fit(name: str, settings: Settings, table: pd.DataFrame):
    t0 = time.perf_counter()
    est = make(name, settings).fit(table)
    return est, time.perf_counter() - t0


def check(name: str, table: pd.DataFrame, settings: Settings, factor: float, cap_factor: int,
          limit_m: float, starts: bool, more: int = 0,
          reference: pd.DataFrame | None = None) -> dict:
    """The shipped and tightened runs of one estimator (and the other start's)."""
    shipped, t_shipped = fit(name, settings, table)
    tight, t_tight = fit(name, tightened(settings, factor, cap_factor), table)
    out = {"shipped": run_summary(shipped, t_shipped, reference),
           "tight": run_summary(tight, t_tight, reference),
           **movement(shipped.trajectory_, tight.trajectory_)}
    out["converged"] = out["max_horizontal_m"] <= limit_m and out["max_3d_m"] <= limit_m
    if more and name in MORE:
        out["more"] = more_iterations(name, table, settings, shipped, more)
        out["converged"] = out["converged"] and out["more"]["max_3d_m"] <= limit_m
    if starts and name not in PER_EPOCH and name != "l2":
        other = "wls" if settings.start == "l2" else "l2"
        est, t_other = fit(name, Settings.from_mapping({**settings.to_dict(), "start": other}),
                           table)
        out["other_start"] = {"start": other, **run_summary(est, t_other, reference),
                              **movement(shipped.trajectory_, est.trajectory_)}
    return out


def load_problem(args) -> tuple[pd.DataFrame, Settings, str, pd.DataFrame | None]:
    """(table, settings, label, reference or None) of the dataset, spec or table given."""
    from bcead.ingest import load_table
    from bcead.io.truth import read_reference

    if args.dataset:
        import yaml

        from bcead.plan import Plan

        with open(args.config, encoding="utf-8") as handle:
            plan = Plan.from_config(yaml.safe_load(handle), args.config)
        spec = plan.dataset(args.dataset)
        label = args.dataset
    elif args.spec:
        from bcead.datasets import load_spec

        spec, label = load_spec(args.spec), args.spec
    else:
        from bcead.obs import read_table

        spec, label = None, args.table
        table, settings, reference = read_table(args.table), Settings(), None
    if spec is not None:
        table, settings = load_table(spec), spec.settings
        reference = read_reference(spec.reference_file(), spec.reference_format)
    if args.settings:
        import yaml

        with open(args.settings, encoding="utf-8") as handle:
            overlay = yaml.safe_load(handle) or {}
        settings = Settings.from_mapping(merge(settings.to_dict(), overlay), args.settings)
    return table, settings, label, reference


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--dataset", help="a dataset of --config")
    source.add_argument("--spec", help="a dataset spec (resources/specs/<dataset>.yaml)")
    source.add_argument("--table", help="an observation table (Parquet), default settings")
    parser.add_argument("--config", default="config/config.yaml")
    parser.add_argument("--settings", help="YAML settings merged over the dataset's")
    parser.add_argument("--estimators", default="paper,extended")
    parser.add_argument("--factor", type=float, default=1000.0)
    parser.add_argument("--cap-factor", type=int, default=10)
    parser.add_argument("--limit-m", type=float, default=0.01)
    parser.add_argument("--starts", action="store_true",
                        help="also run from the other start (l2 / wls)")
    parser.add_argument("--more", type=int, default=10,
                        help="robust iterations beyond the stop of bce / bce-ad (0: none)")
    parser.add_argument("--json", help="write the figures to this JSON file")
    args = parser.parse_args(argv)
    table, settings, label, reference = load_problem(args)
    warm_up_kernels()
    names = expand_estimators(args.estimators.split(","))
    figures = {"problem": label, "factor": args.factor, "limit_m": args.limit_m,
               "estimators": {}}
    for name in names:
        figures["estimators"][name] = check(name, table, settings, args.factor,
                                            args.cap_factor, args.limit_m, args.starts,
                                            args.more, reference)
        if args.json:   # after every estimator: a long run keeps what it measured
            write_text(args.json, json.dumps(figures, indent=1, sort_keys=True) + "\n")
    print(markdown(figures), end="")
    return 0


def markdown(figures: dict) -> str:
    """The figures as Markdown tables: convergence, and the other start where run."""
    lines = [f"Convergence on {figures['problem']}: shipped tolerances vs {figures['factor']:g}x "
             "tighter (and, for bce / bce-ad, more iterations)", "",
             "| estimator | max horizontal (m) | max 3-D (m) | more iterations, 3-D (m) | "
             "cost shipped | cost tighter | linearisations | robust iterations | converged |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---|"]
    for name, row in figures["estimators"].items():
        a, b = row["shipped"], row["tight"]
        more = f"{row['more']['max_3d_m']:.4f}" if "more" in row else "-"
        lines.append(f"| {name} | {row['max_horizontal_m']:.4f} | {row['max_3d_m']:.4f} | "
                     f"{more} | {a['cost']:.8g} | {b['cost']:.8g} | "
                     f"{a['linearizations']} / {b['linearizations']} | "
                     f"{a['robust_iterations']} / {b['robust_iterations']} | "
                     f"{'yes' if row['converged'] else 'NO'} |")
    starts = {n: r for n, r in figures["estimators"].items() if "other_start" in r}
    if starts:
        lines += ["", "| estimator | start | median (m) | RMSE (m) | final cost | "
                      "max 3-D apart (m) |", "|---|---|---:|---:|---:|---:|"]
        for name, row in starts.items():
            other = row["other_start"]
            first = "wls" if other["start"] == "l2" else "l2"
            for run, start in ((row["shipped"], first), (other, other["start"])):
                apart = "" if run is row["shipped"] else f"{other['max_3d_m']:.2f}"
                stats = " | ".join(f"{run[k]:.2f}" if k in run else "-"
                                   for k in ("median_m", "rmse_m"))
                lines.append(f"| {name} | {start} | {stats} | {run['cost']:.8g} | {apart} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    raise SystemExit(main())
