"""The work behind each ``bcead report`` sub-command: read inputs, call bcead.report, write."""

from __future__ import annotations

import argparse
from pathlib import Path

from bcead.errors import InputError
from bcead.evaluate.stats import EXTRA_STATISTICS, PAPER_STATISTICS
from bcead.report import features as feature_report
from bcead.report import figures, tables
from bcead.runs import read_diagnostics, read_errors, read_summary


def _unique(pairs: list[tuple[str, Path]], flag: str) -> dict[str, Path]:
    out: dict[str, Path] = {}
    for key, path in pairs:
        if key in out:
            raise InputError(None, f"{flag}: '{key}' is given twice")
        out[key] = path
    return out


def _label(stem: Path) -> str:
    return "tab:" + stem.name.replace("_", "-")


def stats(args: argparse.Namespace) -> None:
    """Paper table (median, variance, max) and extra table of one dataset; bold: the best sets
    of the dataset's bootstrap (``--bootstrap``), nothing without it."""
    summaries = {k: read_summary(p) for k, p in _unique(args.summary, "--summary").items()}
    marks, level, source = _stats_best_sets(args.bootstrap, list(summaries))
    for stem, rows, what in ((args.out_stem, PAPER_STATISTICS, ""),
                             (args.extra_stem, EXTRA_STATISTICS, ", more statistics")):
        table = tables.statistics_table(summaries, rows)
        tables.write_all(table, stem, title=f"{args.title}: horizontal RSOS error{what}",
                         label=_label(stem), csv_decimals=args.csv_decimals,
                         decimals=args.decimals, marks=marks,
                         note=_stats_note(table, marks, level, source))


def _stats_best_sets(stem: Path | None, runs: list[str]) -> tuple[dict, float, str]:
    """The best-set marks ``(statistic, run) -> "best"`` of one dataset's bootstrap stem, its
    level and its ``_ci.csv`` (no marks without a stem); the bootstrap must cover exactly the
    tabulated runs, since a best set depends on every run it is chosen among."""
    from bcead.report import intervals

    if stem is None:
        return {}, 0.0, ""
    ci, level = intervals.read_bootstrap(stem)
    source = f"{stem}_ci.csv"
    datasets = list(dict.fromkeys(ci["dataset"]))
    booted = list(dict.fromkeys(ci["estimator"]))
    if len(datasets) != 1 or set(booted) != set(runs):
        raise InputError(source, f"expected the intervals of one dataset's runs {runs}, got "
                                 f"datasets {datasets} and runs {booted}")
    return intervals.best_set_marks(ci, by_dataset=False), level, source


def _stats_note(table, marks: dict, level: float, source: str) -> str:
    """The sentence under a statistic table: what bold means and which rows it never marks."""
    from bcead.evaluate.bootstrap import CI_STATISTICS
    from bcead.report import intervals

    if not source:
        return "No cell is marked: no bootstrap intervals were given (--bootstrap)."
    unmarked = [tables.ROW_LABELS.get(r, r) for r in table.index if r not in CI_STATISTICS]
    return intervals.dataset_note(level, source, unmarked)


def summary(args: argparse.Namespace) -> None:
    """Paper-style table over several datasets (``dataset/estimator=path`` pairs)."""
    summaries = {}
    for key, path in _unique(args.summary, "--summary").items():
        name, sep, est = key.rpartition("/")
        if not sep:
            raise InputError(None, f"--summary: expected DATASET/ESTIMATOR=PATH, got {key!r}")
        summaries[(name, est)] = read_summary(path)
    table = tables.summary_table(summaries, peers=_peers(args.specs, {d for d, _ in summaries}))
    marks = note = None
    if args.bootstrap:
        marks, note = _summary_intervals(args, {d for d, _ in summaries})
    if args.minima:
        note = " ".join(filter(None, [note, _summary_minima(args)])) or None
    tables.write_all(table, args.out_stem, title=args.title, label=_label(args.out_stem),
                     csv_decimals=args.csv_decimals, decimals=args.decimals, marks=marks,
                     note=note)


def _summary_minima(args: argparse.Namespace) -> str:
    """``<out-stem>/minima.csv``: the final costs of each start variant and its plain run;
    returns the sentence saying which minimum each figure is."""
    from bcead.datasets import load_spec
    from bcead.report import intervals, minima

    costs = {}
    for key, path in _unique(args.diagnostics, "--diagnostics").items():
        name, sep, run = key.rpartition("/")
        if not sep:
            raise InputError(None, f"--diagnostics: expected DATASET/RUN=PATH, got {key!r}")
        summary = read_diagnostics(path).get("summary")
        if not isinstance(summary, dict) or summary.get("final_cost") is None:
            raise InputError(path, "no summary.final_cost in these diagnostics")
        costs[(name, run)] = float(summary["final_cost"])
    overlays = {(spec.name, v.name): v.overlay for spec in map(load_spec, args.specs)
                for v in spec.variants.items}
    frame = minima.minima_frame(costs, overlays)
    intervals.write_csv(frame, f"{args.out_stem}/minima.csv", args.csv_decimals)
    return minima.sentence(frame)


def _summary_intervals(args: argparse.Namespace, datasets: set[str]):
    """Write the target's ``_ci`` / ``_diff`` tables and interval figure; return the marks
    and note of its summary tables."""
    from bcead.report import intervals

    ci, diff, levels = [], [], set()
    for stem in args.bootstrap:
        frame, level = intervals.read_bootstrap(stem)
        ci.append(frame)
        diff.append(intervals.read_intervals(f"{stem}_diff.csv", intervals.DIFF_COLUMNS))
        levels.add(level)
    named = [d for frame in ci for d in dict.fromkeys(frame["dataset"])]
    wrong = sorted({d for d in named if d not in datasets or named.count(d) > 1})
    if wrong:
        raise InputError(None, f"--bootstrap: datasets without runs in --summary, or given "
                               f"twice: {wrong}")
    ci_all = intervals.concat(ci, intervals.CI_COLUMNS)
    stem = args.out_stem
    intervals.write_csv(ci_all, f"{stem}_ci.csv", args.csv_decimals)
    intervals.write_csv(intervals.concat(diff, intervals.DIFF_COLUMNS), f"{stem}_diff.csv",
                        args.csv_decimals)
    fig, data = intervals.interval_figure(ci_all, title=f"{args.title}: bootstrap intervals")
    figures.save_figure(fig, f"{stem}/intervals", data, decimals=args.csv_decimals,
                        dpi=args.dpi)
    level = levels.pop() if len(levels) == 1 else 0.95
    return intervals.best_set_marks(ci_all), intervals.note(level, stem.name)


def _bootstrap_settings(args: argparse.Namespace):
    from bcead.evaluate.bootstrap import BootstrapSettings

    given = {k: getattr(args, k) for k in ("resamples", "level", "seed", "block")}
    return BootstrapSettings(**{k: v for k, v in given.items() if v is not None})


def protocol(args: argparse.Namespace) -> None:
    """Choose on each split's dev dataset, report on its test dataset."""
    from bcead.datasets import load_spec
    from bcead.evaluate.protocol import run_split
    from bcead.report import protocol as protocol_report

    frames: dict[str, dict] = {}
    for key, path in _unique(args.errors, "--errors").items():
        name, sep, run = key.rpartition("/")
        if not sep:
            raise InputError(None, f"--errors: expected DATASET/RUN=PATH, got {key!r}")
        frames.setdefault(name, {})[run] = read_errors(path, ("week", "tow", "ref_tow",
                                                              "horizontal"))
    settings = _bootstrap_settings(args)
    outcomes = []
    for text in args.split:
        dev, sep, test = text.partition(":")
        if not sep or dev not in frames or test not in frames:
            raise InputError(None, f"--split: expected DEV:TEST of datasets given in --errors, "
                                   f"got {text!r}")
        outcomes.append(run_split((dev, frames[dev]), (test, frames[test]), args.criterion,
                                  settings))
    labels = {s.name: s.title for s in map(load_spec, args.specs)}
    protocol_report.write_all(protocol_report.outcome_frame(outcomes), args.out_stem,
                              title=args.title, label=_label(args.out_stem), labels=labels,
                              csv_decimals=args.csv_decimals, decimals=args.decimals)


def bootstrap(args: argparse.Namespace) -> None:
    """Moving-block bootstrap of one dataset's runs: intervals, differences, best sets."""
    import json

    from bcead.evaluate.bootstrap import bootstrap_runs, paired_epochs
    from bcead.files.atomic import write_text
    from bcead.report import intervals

    settings = _bootstrap_settings(args)
    frames = {k: read_errors(p, ("week", "tow", "ref_tow", "horizontal"))
              for k, p in _unique(args.errors, "--errors").items()}
    result = bootstrap_runs(paired_epochs(frames),
                            own={k: f["horizontal"].to_numpy(float) for k, f in frames.items()},
                            settings=settings)
    ci, diff = intervals.interval_frames(args.dataset, result)
    stem = args.out_stem
    intervals.write_csv(ci, f"{stem}_ci.csv", args.csv_decimals)
    intervals.write_csv(diff, f"{stem}_diff.csv", args.csv_decimals)
    meta = {"dataset": args.dataset, "block": result.block, "n_paired": result.n_paired,
            "resamples": settings.resamples, "level": settings.level, "seed": settings.seed,
            "block_rule": "given" if settings.block else "politis-white"}
    write_text(f"{stem}.json", json.dumps(meta, indent=1, sort_keys=True) + "\n")


def _peers(specs: list[Path], datasets: set[str]) -> dict[str, list]:
    """``dataset -> [(peer name, {statistic: value})]`` of the specs of ``datasets``."""
    from bcead.datasets import load_spec

    out = {}
    for path in specs:
        spec = load_spec(path)
        if spec.name not in datasets:
            raise InputError(path, f"dataset '{spec.name}' has no run in --summary")
        out[spec.name] = [(p.name, dict(p.values)) for p in spec.peers]
    return out


def boxplot(args: argparse.Namespace) -> None:
    """Box plot of the horizontal errors per estimator."""
    errors = {k: read_errors(p, ("horizontal",))["horizontal"].to_numpy()
              for k, p in _unique(args.errors, "--errors").items()}
    fig, data = figures.box_plot(errors, title=f"{args.title}: horizontal RSOS error")
    figures.save_figure(fig, args.out_stem, data, decimals=args.csv_decimals, dpi=args.dpi)


def trace(args: argparse.Namespace) -> None:
    """Ground trace of the reference about its first point, with the estimates if given."""
    from bcead.commands._reference import load_reference
    from bcead.evaluate.enu import ecef_to_enu, origin_from_ecef
    from bcead.io.truth import is_static

    reference = load_reference(args)
    if reference.empty:
        raise InputError(args.reference, "the reference trajectory has no rows")
    xyz = reference[["x", "y", "z"]].to_numpy(float)
    reference_en = ecef_to_enu(xyz, origin_from_ecef(xyz[0]))[:, :2]
    errors = {k: read_errors(p, ("tow", "est_e", "est_n"))
              for k, p in _unique(args.errors or [], "--errors").items()}
    fig, data = figures.ground_trace(
        reference_en, {k: e[["est_e", "est_n"]].to_numpy() for k, e in errors.items()},
        reference_t=None if is_static(reference) else reference["tow"].to_numpy(float),
        estimates_t={k: e["tow"].to_numpy(float) for k, e in errors.items()},
        title=f"{args.title}: ground trace", reference_label=args.reference_label)
    figures.save_figure(fig, args.out_stem, data, decimals=args.csv_decimals, dpi=args.dpi)


def _errors(args: argparse.Namespace) -> dict:
    return {k: read_errors(p, ("week", "tow", "horizontal"))
            for k, p in _unique(args.errors, "--errors").items()}


def error_time(args: argparse.Namespace) -> None:
    """Horizontal error against time, with the satellites in the fit per epoch."""
    from bcead.report import error_figures
    from bcead.report.residual_figures import read_residuals

    satellites = {k: error_figures.satellites_per_epoch(read_residuals(p))
                  for k, p in _unique(args.measurements or [], "--measurements").items()}
    fig, data = error_figures.error_time(_errors(args), satellites=satellites,
                                         title=f"{args.title}: horizontal error over time",
                                         max_points=args.max_points)
    figures.save_figure(fig, args.out_stem, data, decimals=args.csv_decimals, dpi=args.dpi)


def error_cdf(args: argparse.Namespace) -> None:
    """CDF of the horizontal error per estimator."""
    from bcead.report import error_figures

    errors = {k: e["horizontal"].to_numpy() for k, e in _errors(args).items()}
    fig, data = error_figures.error_cdf(errors, title=f"{args.title}: CDF of the horizontal "
                                                      "error")
    figures.save_figure(fig, args.out_stem, data, decimals=args.csv_decimals, dpi=args.dpi)


def residuals(args: argparse.Namespace) -> None:
    """Final code residuals against elevation and C/N0 per estimator."""
    from bcead.report import residual_figures

    frames = {k: residual_figures.read_residuals(p)
              for k, p in _unique(args.measurements, "--measurements").items()}
    fig, data = residual_figures.residuals_vs_signal(
        frames, title=f"{args.title}: residuals vs elevation and C/N0",
        max_points=args.max_points)
    figures.save_figure(fig, args.out_stem, data, decimals=args.csv_decimals, dpi=args.dpi)


def features(args: argparse.Namespace) -> None:
    """The features BCE-AD selected per robust iteration: table and figure."""
    diagnostics = read_diagnostics(args.diagnostics)
    rep = feature_report.report_from_diagnostics(diagnostics, source=args.diagnostics)
    title = f"{args.title}: features selected by BCE-AD"
    feature_report.write_all(rep.states, args.out_stem, title=title, label=_label(args.out_stem),
                             scores=rep.scores, note=rep.note)
    fig, data = feature_report.feature_figure(rep.states, title=title, scores=rep.scores)
    figures.save_figure(fig, args.figure_stem, data, dpi=args.dpi)


def partitions(args: argparse.Namespace) -> None:
    """Residual domain coloured by cluster at the final iteration, one panel per estimator."""
    from bcead.report import partitions as part

    frames = {k: part.read_measurements(p) for k, p in _unique(args.measurements,
                                                               "--measurements").items()}
    fig, data = part.final_partitions(frames, title=f"{args.title}: final partition",
                                      max_points=args.max_points)
    figures.save_figure(fig, args.out_stem, data, decimals=args.csv_decimals, dpi=args.dpi)


def domains(args: argparse.Namespace) -> None:
    """Residual domain vs augmented domain at the first robust iteration."""
    from bcead.report import partitions as part

    frame = part.read_measurements(args.measurements)
    labels = None
    if args.labels is not None:
        from bcead.report.faults import read_labels

        labels = read_labels(args.labels)
    fig, data = part.domain_scatter(frame, labels=labels, max_points=args.max_points,
                                    title=f"{args.title}: residual vs augmented domain")
    figures.save_figure(fig, args.out_stem, data, decimals=args.csv_decimals, dpi=args.dpi)


def faults(args: argparse.Namespace) -> None:
    """Precision / recall of each estimator's down-weighted measurements vs the labels."""
    from bcead.report import faults as fault_report
    from bcead.report.partitions import read_measurements

    labels = fault_report.read_labels(args.labels)
    frames = {k: read_measurements(p) for k, p in _unique(args.measurements,
                                                          "--measurements").items()}
    table = fault_report.detection_table(labels, frames)
    fault_report.write_all(table, args.out_stem, title=f"{args.title}: fault detection",
                           label=_label(args.out_stem), csv_decimals=args.csv_decimals,
                           decimals=args.decimals)


def errors(args: argparse.Namespace) -> None:
    """Code errors of every measurement at the reference trajectory, by C/N0 and elevation."""
    from bcead.commands._reference import load_reference
    from bcead.evaluate.code_errors import code_error_table, reference_code_errors
    from bcead.obs import read_table

    table = read_table(args.observations)
    reference = load_reference(args)
    statistics = code_error_table(reference_code_errors(
        table, reference, args.tolerance, source=str(args.observations)))
    tables.write_all(statistics, args.out_stem, title=f"{args.title}: code errors at the reference",
                     label=_label(args.out_stem), csv_decimals=args.csv_decimals,
                     decimals=args.decimals, highlight=False)
