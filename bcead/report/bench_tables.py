"""The README's benchmark tables, made from the committed measurements in ``bench/results/``.

Each ``python -m bench.<name> --json bench/results/<name>.json`` run writes one file (see the
README's Benchmarks section); this module only formats them, so every figure the README quotes
is one a benchmark measured. A missing or malformed file is an error naming it.
"""

from __future__ import annotations

from pathlib import Path

from bcead.errors import InputError
from bcead.estimators.names import table_order
from bcead.files.text import read_json
from bcead.report.tables import display_name

BENCH_FILES = ("estimators", "scaling", "read_build", "learn", "startup")
"""The committed benchmark outputs, ``bench/results/<name>.json`` (``stages.json`` too, where
committed)."""
RESOLVE_TARGET = 1.5
LINEARITY_TARGET = 1.3


def load(root: Path, name: str) -> dict:
    """``bench/results/<name>.json`` under ``root`` (:func:`bcead.files.text.read_json`)."""
    path = root / "bench" / "results" / f"{name}.json"
    remedy = f"python -m bench.{name} --json bench/results/{name}.json"
    if not path.is_file():
        raise InputError(path, f"no benchmark result; run {remedy}")
    return read_json(path, f"the benchmark result that {remedy} writes")


def _ms(seconds: float) -> str:
    return f"{1e3 * seconds:.1f} ms"


def _load(figures: dict) -> str:
    return ", ".join(f"{v:.2f}" for v in figures)


def core_table(fig: dict) -> str:
    """Setup, solve, re-solve and the CHOLMOD floor of one problem."""
    rows = [
        ("setup: layout, normal-matrix pattern, symbolic analysis", f"{fig['setup_s']:.2f} s"),
        (f"l2 solve from the start ({fig['solve_linearizations']} linearisations)",
         f"{fig['solve_s']:.3f} s"),
        ("re-weighted re-solve, warm-started", _ms(fig["resolve_s"])),
        ("CHOLMOD numeric factorisation of the same matrix (the floor)",
         _ms(fig["cholesky_floor_s"])),
        ("back substitution", _ms(fig["back_substitution_s"])),
        ("normal-matrix assembly", _ms(fig["assemble_s"])),
        (f"re-solve / floor (target {RESOLVE_TARGET})", f"{fig['resolve_over_floor']:.2f}"),
        ("re-solve / (floor + back substitution)",
         f"{fig['resolve_over_factor_and_substitution']:.2f}"),
    ]
    if "kernel_warm_up_s" in fig:
        rows.insert(0, ("start of the compiled kernels (numba, once per process; not in the "
                        "times below)", f"{fig['kernel_warm_up_s']:.2f} s"))
    if "gtsam_solve_s" in fig:
        rows.append(("gtsam backend: the same l2 solve (max position difference "
                     f"{fig['gtsam_max_difference_m']:.1e} m)", f"{fig['gtsam_solve_s']:.2f} s"))
    lines = ["| step | time |", "|---|---:|"] + [f"| {a} | {b} |" for a, b in rows]
    return "\n".join(lines)


def estimator_table(fig: dict) -> str:
    """Each estimator's total time, robust iterations and linearisations (every solve's,
    l2 included), and its ratio to bce-ad's."""
    totals = fig["estimator_total_s"]
    ref = totals.get("bce-ad")
    lines = ["| estimator | total (s) | robust iterations | linearisations | / bce-ad |",
             "|---|---:|---:|---:|---:|"]
    for name in table_order(totals):
        seconds = totals[name]
        details = fig["estimators"].get(name, {})
        iterations = details.get("robust_iterations", "-")
        per_solve = details.get("linearizations")
        linearisations = sum(per_solve) if per_solve else "-"
        ratio = f"{seconds / ref:.2f}" if ref else "-"
        lines.append(f"| {display_name(name)} | {seconds:.2f} | {iterations} | "
                     f"{linearisations} | {ratio} |")
    return "\n".join(lines)


def scaling_table(fig: dict) -> str:
    """Wall time per collect length, peak memory and the time-per-measurement growth."""
    points = fig["points"]
    minutes = sorted({p["minutes"] for p in points})
    names = table_order(dict.fromkeys(p["estimator"] for p in points))
    by = {(p["estimator"], p["minutes"]): p for p in points}
    head = " | ".join(f"{m:g} min (s)" for m in minutes)
    lines = [f"| estimator | {head} | peak RSS at {minutes[-1]:g} min (MB) | "
             f"us / measurement, {minutes[-1]:g} over {minutes[0]:g} min (wall / CPU) |",
             "|---|" + "---:|" * (len(minutes) + 2)]
    wall = fig["time_per_measurement_longest_over_shortest"]
    cpu = fig["cpu_time_per_measurement_longest_over_shortest"]
    for name in names:
        cells = [f"{by[(name, m)]['wall_s']:.2f}" if (name, m) in by else "-" for m in minutes]
        last = by.get((name, minutes[-1]))
        rss = f"{last['peak_rss_mb']:.0f}" if last else "-"
        growth = f"{wall[name]:.2f} / {cpu[name]:.2f}" if name in wall else "-"
        lines.append(f"| {display_name(name)} | " + " | ".join(cells) + f" | {rss} | {growth} |")
    n = {m: max(p["measurements"] for p in points if p["minutes"] == m) for m in minutes}
    lines.append("")
    lines.append("Measurements per length: " + ", ".join(f"{m:g} min {n[m]:,}" for m in minutes)
                 + f" (l2 linearity target: at most {LINEARITY_TARGET}).")
    return "\n".join(lines)


STAGE_ORDER = ("setup", "residuals", "scaling", "knn", "mst", "graph_weights", "eigensolver",
               "lars", "vdp_design", "vdp_search", "vdp_refine", "vdp_assign", "reweight",
               "redundancy", "solve")
"""The stages of ``bench.stages`` in the order of one robust iteration."""


def stages_table(fig: dict) -> str:
    """CPU seconds per stage, summed over each estimator's iterations (``bench.stages``), with
    the totals in CPU and wall time and their ratios to the reference estimator."""
    runs = fig["estimators"]
    names = table_order(runs)
    used = {s for r in runs.values() for s in r["stage_total"]["cpu"]}
    stages = [s for s in STAGE_ORDER if s in used] + sorted(used - set(STAGE_ORDER))
    lines = ["| stage (CPU s, all iterations) | " + " | ".join(display_name(n) for n in names)
             + " |", "|---|" + "---:|" * len(names)]
    for stage in stages:
        cells = [f"{runs[n]['stage_total']['cpu'].get(stage, 0.0):.2f}" for n in names]
        lines.append(f"| {stage} | " + " | ".join(cells) + " |")
    lines.append("| robust iterations | " + " | ".join(
        str(runs[n]["robust_iterations"]) for n in names) + " |")
    for clock in ("cpu", "wall"):
        cells = [f"{runs[n][f'total_{clock}_s']:.2f}" for n in names]
        lines.append(f"| total, {clock} (s) | " + " | ".join(cells) + " |")
    ref = fig.get("ratio_to")
    if ref:
        for clock in ("cpu", "wall"):
            cells = [f"{fig[f'ratio_{clock}'][n]:.2f}" for n in names]
            lines.append(f"| / {display_name(ref)}, {clock} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def read_learn_line(read: dict, learn: dict) -> str:
    """Reading and clustering figures in two bullet points."""
    vdp, mcfs = learn["vdp_s"], learn["mcfs_s"]
    vdp_text = ", ".join(f"`{k}` {v:.2f} s" for k, v in vdp.items())
    mcfs_text = ", ".join(f"`{k}` {v:.2f} s" for k, v in mcfs.items())
    return "\n".join([
        f"- `bench.read_build`: a {read['epochs']:,}-epoch 10 Hz RINEX file ({read['file_mb']} MB, "
        f"{read['raw_rows']:,} records) read in {read['read_s']:.2f} s and built into its "
        f"{read['table_rows']:,}-row table in {read['build_s']:.2f} s more "
        f"({read['read_build_s']:.2f} s in all; limit {read['limit_s']:g} s).",
        f"- `bench.learn` on 1e5 GNSS-like samples: VDP {vdp_text}; MCFS {mcfs_text}.",
    ])


def startup_line(fig: dict) -> str:
    """Start-up times against ``import numpy`` (bench.startup)."""
    s, r = fig["seconds"], fig["ratio_to_numpy"]
    limited = [k for k in s if k not in ("import numpy", "snakemake -n")]
    shown = ", ".join(f"`{k}` {s[k]:.2f} s ({r[k]:.1f}x)" for k in limited)
    load = ", ".join(f"{v:.1f}" for v in fig.get("load_average", []))
    return (f"- `bench.startup` (median of {fig['repeat']} fresh interpreters, load average "
            f"{load}): {shown} against `import numpy` {s['import numpy']:.2f} s; the limit is "
            f"{fig['limit_ratio']:g}x"
            + (f"; `snakemake -n` on the shipped config {s['snakemake -n']:.2f} s."
               if "snakemake -n" in s else "."))


def benchmarks_block(root: Path) -> str:
    """The README's Benchmarks tables, from the committed ``bench/results/*.json``."""
    est, scale = load(root, "estimators"), load(root, "scaling")
    read, learn = load(root, "read_build"), load(root, "learn")
    machine = est.get("machine", {})
    problem = (f"{est['n_measurements']:,} measurements, {est['n_epochs']:,} epochs, "
               f"{est['n_variables']:,} variables, {est['nnz_lower']:,} non-zeros in the lower "
               "triangle of the normal matrix")
    return "\n\n".join([
        f"Measured on {machine.get('cpus', '?')} cores, Python {machine.get('python', '?')} "
        f"(load average {_load(machine.get('load_average', []))} at the start of "
        "`bench.estimators`), committed in `bench/results/`.",
        f"**The estimation core** on `{est['problem']}` ({problem}):",
        core_table(est),
        "**Every estimator** on the same table (`bench.estimators`; none may take more than "
        "twice bce-ad's time):",
        estimator_table(est),
        f"**The cost curve** (`bench.scaling`, `{scale['table']}` in mirrored laps; each point "
        "the fastest of its runs, in its own process):",
        scaling_table(scale),
        "![cost curve: time per measurement and peak memory over the collect length]"
        "(bench/results/scaling.png)",
        *_stages_block(root),
        *_convergence_block(root),
        *_real_runs_block(root),
        *_scaling_bce_ad_block(root),
        read_learn_line(read, learn),
        startup_line(load(root, "startup")),
    ])


QUICKSTART = "quickstart"
"""``bench/results/quickstart.json``: the quick start timed in a fresh clone (bench.quickstart)."""
QUICKSTART_COMMAND = "python -m bench.quickstart --install --full --regenerate ../shared/data " \
                     "--json bench/results/quickstart.json"


def _duration(seconds: float) -> str:
    minutes, rest = divmod(round(seconds), 60)
    return f"{minutes} min {rest} s" if minutes else f"{rest} s"


def _tests(step: dict) -> str:
    counts = step.get("counts", {})
    done = counts.get("passed", 0) + counts.get("failed", 0)
    skipped = f", {counts['skipped']} skipped" if counts.get("skipped") else ""
    return f"{done} tests{skipped}"


def _quickstart(root: Path) -> dict | None:
    path = root / "bench" / "results" / f"{QUICKSTART}.json"
    if not path.is_file():
        return None
    return read_json(path, f"the quick-start timing that {QUICKSTART_COMMAND} writes")


def quickstart_paragraph(root: Path) -> str:
    """The README's quick-start timings, or what to run when they were not measured."""
    fig = _quickstart(root)
    if fig is None:
        return (f"Not measured for this version: `{QUICKSTART_COMMAND}` times these steps in a "
                "fresh clone with no `../shared` beside it, on a quiet machine, and "
                "`python -m bcead.docs.readme --write` puts the figures here.")
    steps = []
    if "install" in fig:
        steps.append(f"step 1 {_duration(fig['install']['seconds'])}")
    flow = fig["workflow"]
    steps.append(f"step 2 {_duration(flow['seconds'])} ({flow.get('jobs', '?')} jobs)")
    steps.append(f"step 3 {_duration(fig['report']['seconds'])}")
    if "quick_tests" in fig:
        steps.append(f"step 4 {_duration(fig['quick_tests']['seconds'])} "
                     f"({_tests(fig['quick_tests'])})")
    status = fig.get("git_status", {})
    clean = ("`git status --porcelain` was empty after step 2" if status.get("clean") else
             f"{len(status.get('changed', []))} committed files changed in step 2")
    text = (f"Measured in a fresh clone (commit {fig.get('commit', '?')}) with no `../shared` "
            f"beside it, on {fig.get('cores', '?')} cores (load average "
            f"{_load(fig.get('load_average', []))} at the end): " + ", ".join(steps)
            + f"; {clean}.")
    if "full_tests" in fig:
        full = fig["full_tests"]
        text += (f" The slow tests, `pytest -q -m slow` ({_tests(full)}), took "
                 f"{_duration(full['seconds'])}.")
    return text


def regeneration_sentence(root: Path) -> str:
    """How long regenerating the committed results took, and the slowest estimator job."""
    fig = _quickstart(root)
    if fig is None or "regenerate" not in fig:
        return (f"The regeneration of `real` + `replay` + `demo` is timed by `{QUICKSTART_COMMAND}`"
                " (not measured for this version).")
    regen = fig["regenerate"]
    slow = regen.get("slowest_estimate") or {}
    text = (f"Regenerating `real` + `replay` + `demo` ({regen.get('jobs', '?')} jobs) took "
            f"{_duration(regen['seconds'])} on {fig.get('cores', '?')} cores")
    if slow:
        iterations = slow.get("robust_iterations")
        text += (f"; the slowest estimator job, {display_name(slow['estimator'])} on "
                 f"`{slow['dataset']}`"
                 + (f" ({iterations} robust iterations)" if iterations is not None else "")
                 + f", {_duration(slow['seconds'])}")
    return text + "."
def _stages_block(root: Path) -> list[str]:
    """The stage profile (``bench/results/stages.json``) where it has been committed."""
    if not (root / "bench" / "results" / "stages.json").is_file():
        return []
    fig = load(root, "stages")
    return [f"**Where the time goes** (`bench.stages` on `{fig['problem']}`, one process, "
            "compiled kernels loaded first; CPU time per stage summed over the robust "
            "iterations, iteration 0 holding setup and the l2 solve):", stages_table(fig)]


CONVERGENCE_PREFIX = "convergence_"
"""``bench/results/convergence_<dataset>.json``: ``python -m bench.convergence --dataset
<dataset> --starts --json ...``, one file per dataset."""


def _convergence_files(root: Path) -> dict[str, dict]:
    folder = root / "bench" / "results"
    return {path.stem[len(CONVERGENCE_PREFIX):]: load(root, path.stem)
            for path in sorted(folder.glob(f"{CONVERGENCE_PREFIX}*.json"))}


def convergence_table(figures: dict[str, dict]) -> str:
    """Per estimator and dataset: the largest 3-D movement of an epoch when every stopping
    tolerance is ``factor`` times tighter, and the linearisations of both runs."""
    datasets = list(figures)
    names = table_order({n for f in figures.values() for n in f["estimators"]})
    head = "| estimator | " + " | ".join(f"`{d}`: moved (m), linearisations" for d in datasets)
    lines = [head + " |", "|---|" + "---:|" * len(datasets)]
    for name in names:
        cells = []
        for d in datasets:
            row = figures[d]["estimators"].get(name)
            if row is None:
                cells.append("-")
                continue
            mark = "" if row["converged"] else " (not converged)"
            cells.append(f"{row['max_3d_m']:.4f}{mark}, {row['shipped']['linearizations']} / "
                         f"{row['tight']['linearizations']}")
        lines.append(f"| {display_name(name)} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def starts_table(figures: dict[str, dict]) -> str:
    """Per estimator run from both starts: each start's median, RMSE and final cost."""
    lines = ["| dataset | estimator | l2 start: median / RMSE (m), cost | WLS start: median / "
             "RMSE (m), cost | lower cost | epochs apart, max (m) |", "|---|---|---|---|---|---:|"]
    for d, fig in figures.items():
        for name in table_order(fig["estimators"]):
            row = fig["estimators"][name]
            other = row.get("other_start")
            if other is None or other.get("start") != "wls":
                continue
            own = row["shipped"]
            same = (other["max_3d_m"] <= 0.01
                    or abs(own["cost"] - other["cost"]) <= 1e-9 * abs(own["cost"]))
            lower = "same" if same else "l2" if own["cost"] < other["cost"] else "WLS"
            lines.append(f"| `{d}` | {display_name(name)} | {own['median_m']:.2f} / "
                         f"{own['rmse_m']:.2f}, {own['cost']:.1f} | {other['median_m']:.2f} / "
                         f"{other['rmse_m']:.2f}, {other['cost']:.1f} | {lower} | "
                         f"{other['max_3d_m']:.1f} |")
    return "\n".join(lines)


def _convergence_block(root: Path) -> list[str]:
    """The convergence check (``bench.convergence``) where committed."""
    figures = _convergence_files(root)
    if not figures:
        return []
    factor = {f["factor"] for f in figures.values()}
    limit = {f["limit_m"] for f in figures.values()}
    parts = [f"**Converged?** (`bench.convergence`: every stopping tolerance {_one(factor):g}x "
             f"tighter and every iteration cap 10x higher, from the same start; converged: no "
             f"epoch moves more than {_one(limit):g} m):", convergence_table(figures)]
    with_starts = starts_table(figures)
    if with_starts.count("\n") > 1:
        parts += ["**Which minimum** (`bench.convergence --starts`: the same estimators from the "
                  "per-epoch WLS positions instead of the l2 solution, shipped tolerances; the "
                  "committed results are the l2 start's):", with_starts]
    return parts


def _one(values: set) -> float:
    if len(values) != 1:
        raise InputError(None, f"bench/results/{CONVERGENCE_PREFIX}*.json were run with different "
                               f"settings: {sorted(values)}")
    return next(iter(values))


def real_runs_line(fig: dict) -> str:
    """Whole ``bcead estimate`` runs on the real recordings (bench.real_runs)."""
    parts = []
    for dataset, rec in fig["recordings"].items():
        s, r = rec["seconds"], rec["ratio_to_l2"]
        shown = ", ".join(f"{display_name(k)} {s[k]:.2f} s" + (f" ({r[k]:.1f}x l2)" if k in r
                                                                 and k != "l2" else "")
                          for k in s)
        parts.append(f"`{dataset}` {shown}")
    load = ", ".join(f"{v:.1f}" for v in fig.get("load_average", []))
    return (f"- `bench.real_runs` (whole `bcead estimate` runs, interpreter start included, "
            f"median of {fig['repeat']} fresh processes, load average {load} at the end): "
            + "; ".join(parts) + f"; the limit for bce-ad is {fig['limit_s']:g} s.")


def _real_runs_block(root: Path) -> list[str]:
    if not (root / "bench" / "results" / "real_runs.json").is_file():
        return []
    return [real_runs_line(load(root, "real_runs"))]


SCALING_BCE_AD = {"scaling_bce_ad": "standard model, the project's defaults",
                  "scaling_bce_ad_paper": "paper model (.gtsam route), the authors preset"}
"""``bench/results/<stem>.json`` -> its settings: l2, bce and bce-ad at the shortest and longest
length (bench.scaling on the current code, on replayed drive 2 lq in that model)."""


def scaling_bce_ad_line(fig: dict, stem: str = "scaling_bce_ad") -> str:
    """BCE-AD against BCE at the longest length, in total and per robust iteration, and its
    time per measurement longest / shortest (bench.scaling's ``bench/results/<stem>.json``)."""
    points = {(p["estimator"], p["minutes"]): p for p in fig["points"]}
    longest = max(m for _, m in points)
    ad, bce = points[("bce-ad", longest)], points[("bce", longest)]

    def per_iteration(p: dict) -> float:
        return p["wall_s"] / max(p["robust_iterations"], 1)

    ratio = fig["time_per_measurement_longest_over_shortest"]["bce-ad"]
    return (f"- `bench.scaling` at {min(m for _, m in points):g} and {longest:g} min, "
            f"{SCALING_BCE_AD.get(stem, stem)} (`bench/results/{stem}.json`): at {longest:g} min "
            f"({ad['measurements']:,} measurements) BCE-AD {ad['wall_s']:.1f} s in "
            f"{ad['robust_iterations']} robust iterations ({per_iteration(ad):.2f} s each), "
            f"BCE {bce['wall_s']:.1f} s in {bce['robust_iterations']} ({per_iteration(bce):.2f} s "
            f"each): {ad['wall_s'] / bce['wall_s']:.1f}x in total, "
            f"{per_iteration(ad) / per_iteration(bce):.1f}x per iteration; BCE-AD's time per "
            f"measurement at {longest:g} min is {ratio:.2f}x its {min(m for _, m in points):g}-min "
            "value.")


def _scaling_bce_ad_block(root: Path) -> list[str]:
    return [scaling_bce_ad_line(load(root, stem), stem) for stem in SCALING_BCE_AD
            if (root / "bench" / "results" / f"{stem}.json").is_file()]
