"""Benchmark: the estimation core and every registry estimator on one 30-minute 10 Hz collect.

Default problem: a synthetic drive of that size (:mod:`bcead.problems`: 18 000 epochs x
6 satellites = 1.08e5 code + phase measurements, 12 % faulty satellite-epochs), solved in the
authors' ``paper`` model. ``--table PATH`` runs on an observation table instead (e.g. a replay
table ``resources/observations/replay_drive_3_hq_standard.parquet``) with the settings the
workflow gives it: mode ``paper`` and the ``authors`` preset when the table has a nominal point,
else ``standard`` with the defaults (``--mode``, ``--preset`` and ``--settings FILE`` override).
``--spec resources/specs/<dataset>.yaml`` takes the workflow's dataset: its table (built by
:func:`bcead.ingest.load_table` unless ``--table`` gives it), settings and reference.
``--reference`` (a ``truth/drive_N.xyz``) adds each estimator's horizontal error as the
workflow scores it (:func:`bcead.evaluate.rsos.evaluate_run`).

Reported (medians of ``--repeat`` runs where repeated, seconds, measured on whatever else the
machine is doing):

- ``kernel_warm_up_s``: one solve of a tiny collect first, which starts numba and loads the
  core's compiled kernels (once per process; not in any time below);
- ``setup_s``: layout, normal-matrix pattern and symbolic analysis of the problem;
  ``solve_s``: one l2 solve from the start; ``resolve_s``: a re-weighted re-solve warm-started
  from it (new noise model, same pattern); ``cholesky_floor_s``: one CHOLMOD numeric
  factorisation of the same normal matrix with the symbolic analysis reused (the floor), timed
  alternately with the re-solve (``max(repeat, 15)`` pairs, so both see the same load and cache
  state); ``resolve_over_floor``: the median of the pairs' ratios (target <= 1.5),
  ``resolve_over_floor_min``: fastest re-solve over fastest floor, ``resolve_over_floor_cpu``:
  the median ratio of their process CPU times (less disturbed by the other processes of a
  shared machine than wall time); ``back_substitution_s``:
  one CHOLMOD solve with that factor, which every step also needs, and
  ``resolve_over_factor_and_substitution`` the re-solve over both; ``gtsam_solve_s``: the l2
  solve with the gtsam JacobianFactor backend (skipped by ``--no-core`` / ``--no-gtsam``);
- ``bce_iteration_s`` / ``bce_ad_iteration_s``: one robust iteration split into residuals,
  features (MCFS), clustering (VDP) and solve (median over the run's iterations; target < 10 s;
  ``bcead.learn`` is imported up front, so its one-time import, about 1-2 s, is not in them);
- ``estimator_total_s``: each estimator end to end (target < 180 s), and
  ``total_over_bce_ad`` each total over bce-ad's (target <= 2);
- ``estimators``: per estimator its robust iterations, the linearisations of each solve (l2
  first) and their total, the Aitken extrapolations among them, the stage totals and the
  slowest iteration, cluster counts and free energies per iteration, the selected features and,
  with a truth, the error.

Usage::

    python -m bench.estimators [--json FILE] [--table PATH] [--spec YAML] [--reference XYZ]
        [--mode paper|standard] [--preset authors|none] [--settings YAML] [--repeat 3]
        [--estimators paper,extended] [--no-gtsam] [--no-core]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time

import numpy as np

import bcead.learn.mcfs
import bcead.learn.vdp  # noqa: F401
from bcead.core.assemble import LinearSystem
from bcead.core.noise import NoiseModel
from bcead.core.problem import Problem
from bcead.estimators import expand_estimators, make
from bcead.files.atomic import write_text
from bcead.settings import Settings, load_settings
from bench.timing import median_time, warm_up_kernels

STAGES = ("residuals", "features", "clustering", "solve")


def synthetic_collect(seed: int = 7):
    """The 30-minute 10 Hz synthetic collect (table, truth)."""
    from bcead.problems import Faults, make_problem

    faults = Faults(fraction=0.12, code_bias_m=(10.0, 40.0), code_sigma_m=3.0, phase_sigma_m=0.3,
                    snr_drop_db=8.0, dwell_s=20.0)
    prob = make_problem(n_epochs=18_000, rate_hz=10.0, sats_per_system=6, path_m=500.0,
                        faults=faults, seed=seed)
    return prob.table, prob.truth


def core_timings(table, settings: Settings, repeat: int, with_gtsam: bool) -> dict:
    """solve / re-solve / CHOLMOD floor (and the gtsam backend's solve)."""
    t0 = time.perf_counter()
    problem = Problem(table, settings)
    setup = time.perf_counter() - t0
    x0 = problem.initial_state()
    solve_s, sol = median_time(lambda: problem.solve(x0, problem.apriori), repeat)
    reweighted = NoiseModel(problem.apriori.cov * np.linspace(0.7, 1.4, problem.layout.n_meas)
                            [:, None, None], problem.apriori.shift)
    H, r = problem.model.linearize(sol.x)
    values = problem.normal.matrix(LinearSystem(H, r, reweighted.information(), sol.x))
    rhs = problem.normal.gradient(LinearSystem(H, r, reweighted.information(), sol.x))
    # (wall, cpu) of: re-solve, floor, back-substitution, alternately
    runs = np.array([[_wall_cpu(lambda: problem.solve(sol.x, reweighted, warm=sol)),
                      _wall_cpu(lambda: problem.backend.factorize(values)),
                      _wall_cpu(lambda: problem.backend.back_substitute(rhs))]
                     for _ in range(max(repeat, 15))])
    pairs, cpu = runs[:, :, 0], runs[:, :, 1]
    resolve_s, floor_s, substitute_s = np.median(pairs, axis=0)
    assemble_s, _ = median_time(lambda: problem.normal.matrix(
        LinearSystem(H, r, reweighted.information(), sol.x)), repeat)
    out = {"setup_s": setup, "solve_s": solve_s, "resolve_s": float(resolve_s),
           "cholesky_floor_s": float(floor_s),
           "resolve_over_floor": float(np.median(pairs[:, 0] / pairs[:, 1])),
           "resolve_over_floor_min": float(pairs[:, 0].min() / pairs[:, 1].min()),
           "resolve_over_floor_cpu": float(np.median(cpu[:, 0] / cpu[:, 1])),
           "back_substitution_s": float(substitute_s),
           "resolve_over_factor_and_substitution": float(
               np.median(pairs[:, 0] / (pairs[:, 1] + pairs[:, 2]))),
           "assemble_s": assemble_s, "solve_linearizations": sol.linearizations,
           "n_measurements": problem.layout.n_meas, "n_epochs": problem.layout.n_epochs,
           "n_ambiguities": problem.layout.n_amb, "n_variables": problem.layout.n_vars,
           "nnz_lower": problem.normal.nnz}
    if with_gtsam:
        g = Problem(table, settings.replace(solver={"backend": "gtsam"}))
        gtsam_s, gsol = median_time(lambda: g.solve(g.initial_state(), g.apriori), 1)
        out["gtsam_solve_s"] = gtsam_s
        out["gtsam_max_difference_m"] = float(np.abs(gsol.x - sol.x)[
            : problem.layout.n_epochs * problem.layout.n_state].max())
    return out


def _wall_cpu(fn) -> tuple[float, float]:
    """Wall and process CPU time (s) of one call of ``fn``."""
    t0, c0 = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - t0, time.process_time() - c0


def _error(trajectory, truth, reference) -> dict:
    """The workflow's statistics (bcead.evaluate) against the synthetic truth or a reference."""
    from bcead.evaluate.rsos import evaluate_run

    _, summary = evaluate_run(trajectory, truth if truth is not None else reference)
    return {f"horizontal_{k}_m": float(summary[k]) for k in ("median", "mean", "max")
            if k in summary}


def run_details(history: list[dict]) -> dict:
    """Iterations, stage totals, the slowest iteration and the cluster models of one run."""
    robust = history[1:]
    per_iteration = [sum(h["time_s"][s] for s in STAGES) for h in robust]
    return {
        "robust_iterations": len(robust),
        "stage_total_s": {s: float(sum(h["time_s"][s] for h in robust)) for s in STAGES},
        "slowest_iteration_s": float(max(per_iteration, default=0.0)),
        "clustering_s": [round(h["time_s"]["clustering"], 3) for h in robust],
        "linearizations": [h["linearizations"] for h in history],
        "linearizations_total": int(sum(h["linearizations"] for h in history)),
        "extrapolations": int(sum(h.get("extrapolations", 0) for h in history)),
        "cost": [h["cost"] for h in history],
        "n_clusters": [h["n_clusters"] for h in history],
        "free_energy": [h.get("free_energy") for h in robust],
        "selected": [h["selected"] for h in history],
    }


def estimator_timings(table, truth, reference, settings: Settings, names: list[str]) -> dict:
    """Each estimator end to end, and its per-iteration stage times."""
    totals, iterations, details = {}, {}, {}
    for name in names:
        t0 = time.perf_counter()
        est = make(name, settings).fit(table)
        totals[name] = time.perf_counter() - t0
        robust = est.history_[1:]
        if robust:
            iterations[name] = {s: float(np.median([h["time_s"][s] for h in robust]))
                                for s in STAGES}
        details[name] = run_details(est.history_)
        if truth is not None or reference is not None:
            details[name].update(_error(est.trajectory_, truth, reference))
    return {"estimator_total_s": totals, "iteration_s": iterations, "estimators": details}


def load_problem(spec_path: str | None, table_path: str | None, reference_path: str | None):
    """(spec, table, synthetic truth, reference): a workflow dataset, a table, or the synthetic
    collect."""
    from bcead.io.truth import read_reference

    if spec_path is None and table_path is None:
        return (None, *synthetic_collect(), None)
    from bcead.datasets import load_spec
    from bcead.ingest import load_table
    from bcead.obs import read_table

    spec = load_spec(spec_path) if spec_path else None
    table = read_table(table_path) if table_path else load_table(spec)
    if reference_path is None and spec is not None:
        return spec, table, None, read_reference(spec.reference_file(), spec.reference_format)
    return spec, table, None, read_reference(reference_path) if reference_path else None


def bench_settings(table, mode: str | None, preset: str | None, path: str | None,
                   spec=None) -> tuple[Settings, str, str | None]:
    """The settings the workflow would use for ``table`` (or the spec / file / options given)."""
    if spec is not None and not path:
        return spec.settings, spec.settings.model.mode, None
    if path:
        settings = load_settings(path)
        return settings, settings.model.mode, None
    mode = mode or ("paper" if "nominal" in table.attrs else "standard")
    if preset is None:
        preset = "authors" if mode == "paper" else "none"
    mapping: dict = {"model": {"mode": mode}}
    if preset != "none":
        mapping["preset"] = preset
    return Settings.from_mapping(mapping), mode, None if preset == "none" else preset


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--json", help="write the figures to this JSON file")
    parser.add_argument("--table", help="observation table (Parquet) instead of the synthetic one")
    parser.add_argument("--spec", help="dataset spec (resources/specs/<dataset>.yaml): table, "
                                       "settings and reference of a workflow dataset")
    parser.add_argument("--reference", help="reference trajectory (xyz) of --table")
    parser.add_argument("--mode", choices=("paper", "standard"))
    parser.add_argument("--preset", choices=("authors", "none"),
                        help="settings preset (default: authors in paper mode, none otherwise)")
    parser.add_argument("--settings", help="YAML settings file (overrides --mode / --preset)")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--estimators", default="paper,extended",
                        help="names or groups of the registry (default: every estimator)")
    parser.add_argument("--no-gtsam", action="store_true", help="skip the gtsam backend solve")
    parser.add_argument("--no-core", action="store_true", help="skip the core solve timings")
    args = parser.parse_args(argv)
    spec, table, truth, reference = load_problem(args.spec, args.table, args.reference)
    settings, mode, preset = bench_settings(table, args.mode, args.preset, args.settings, spec)
    figures = {"problem": args.table or args.spec or "synthetic 30 min x 10 Hz", "mode": mode,
               "preset": preset, "settings_file": args.settings,
               "machine": {"cpus": os.cpu_count(), "python": platform.python_version(),
                           "load_average": list(os.getloadavg())}}
    figures["kernel_warm_up_s"] = warm_up_kernels()
    if not args.no_core:
        figures.update(core_timings(table, settings, args.repeat, not args.no_gtsam))
    names = expand_estimators(args.estimators.split(","))
    est = estimator_timings(table, truth, reference, settings, names)
    figures.update(est)
    if "bce-ad" in est["estimator_total_s"]:
        ad = est["estimator_total_s"]["bce-ad"]
        figures["total_over_bce_ad"] = {n: t / ad for n, t in est["estimator_total_s"].items()}
    figures["bce_ad_iteration_s"] = est["iteration_s"].get("bce-ad")
    figures["bce_iteration_s"] = est["iteration_s"].get("bce")
    figures["load_average_after"] = list(os.getloadavg())
    text = json.dumps(figures, indent=1, sort_keys=True) + "\n"
    if args.json:
        write_text(args.json, text)
    print(text, end="")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
