"""``bcead report``: the benchmark's tables and figures, one sub-command per kind of output.

Per-estimator inputs are given as ``ESTIMATOR=PATH`` pairs, in table / plot order.

Examples
--------
    bcead report stats --summary l2=l2.summary.json bce-ad=bce-ad.summary.json \\
        --title "Replay: drive 1 lq" --out-stem results/replay/x/stats_x \\
        --extra-stem results/replay/x/stats_extra_x \\
        --bootstrap resources/evaluation/x/bootstrap
    bcead report boxplot --errors l2=l2.errors.parquet bce=bce.errors.parquet \\
        --title "Replay: drive 1 lq" --out-stem results/replay/x/boxplot_x
    bcead report trace --reference truth/drive_1.xyz --errors l2=l2.errors.parquet \\
        --title "Collect 1" --out-stem results/wvu/x/trace_x
    bcead report error-time --errors l2=l2.errors.parquet bce-ad=bce-ad.errors.parquet \\
        --measurements bce-ad=bce-ad.measurements.parquet --title T --out-stem x/error_time_x
    bcead report error-cdf --errors l2=l2.errors.parquet bce=bce.errors.parquet --title T \\
        --out-stem x/error_cdf_x
    bcead report residuals --measurements l2=l2.measurements.parquet --title T \\
        --out-stem x/residuals_x
    bcead report errors --observations drive_1_lq.parquet --reference truth/drive_1.xyz \\
        --title "Collect 1" --out-stem results/wvu/x/code_errors_x
    bcead report summary --summary drive_1/l2=a.json drive_1/bce=b.json --title T \\
        --out-stem results/summary_all --bootstrap resources/evaluation/drive_1/bootstrap
    bcead report bootstrap --errors l2=l2.errors.parquet bce=bce.errors.parquet \\
        --dataset drive_1 --out-stem resources/evaluation/drive_1/bootstrap
"""

from __future__ import annotations

import argparse
from pathlib import Path

from bcead.commands._reference import add_reference_arguments

HELP = "write tables (CSV, Markdown, LaTeX) and figures (PNG, PDF, data CSV) of the benchmark"


def parse_pair(text: str) -> tuple[str, Path]:
    """``"bce-ad=path"`` -> ``("bce-ad", Path("path"))`` (argparse type)."""
    key, sep, path = text.partition("=")
    if not sep or not key or not path:
        raise argparse.ArgumentTypeError(f"expected ESTIMATOR=PATH, got {text!r}")
    return key, Path(path)


def _pairs(parser: argparse.ArgumentParser, flag: str, what: str, required: bool = True) -> None:
    parser.add_argument(flag, nargs="+", metavar="EST=PATH", required=required,
                        type=parse_pair, help=f"{what}, as estimator=path pairs")


def _common(parser: argparse.ArgumentParser, *, figure: bool) -> None:
    parser.add_argument("--title", required=True, help="title of the table or figure")
    parser.add_argument("--out-stem", type=Path, required=True,
                        help="output path without extension (.csv/.md/.tex or .png/.pdf/.csv)")
    parser.add_argument("--csv-decimals", type=int, default=3,
                        help="decimal places of CSV values (default: %(default)s)")
    if figure:
        parser.add_argument("--dpi", type=int, default=150, help="PNG resolution")
    else:
        parser.add_argument("--decimals", type=int, default=2,
                            help="decimal places of Markdown / LaTeX values (default: 2)")


def _bootstrap_flags(parser: argparse.ArgumentParser) -> None:
    for flag, kind, what in (("--resamples", int, "bootstrap resamples"),
                             ("--level", float, "interval level"), ("--seed", int, "random seed"),
                             ("--block", int, "block length, epochs; default: the Politis-White "
                                              "rule")):
        parser.add_argument(flag, type=kind, help=f"{what} (default: bcead.evaluate.bootstrap."
                                                  "BootstrapSettings)")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the sub-commands and their arguments."""
    sub = parser.add_subparsers(dest="what", metavar="WHAT", required=True)

    p = sub.add_parser("stats", help="statistic tables of one dataset (paper's + extra)")
    _pairs(p, "--summary", "run summaries of bcead evaluate (JSON)")
    _common(p, figure=False)
    p.add_argument("--extra-stem", type=Path, required=True,
                   help="output stem of the second table (mean, std, RMSE, p95, min, count)")
    p.add_argument("--bootstrap", type=Path, metavar="STEM",
                   help="stem of the dataset's bcead report bootstrap outputs: bold marks each "
                        "row's best set (without it no cell is marked)")
    p.set_defaults(_do="stats")

    p = sub.add_parser("summary", help="paper-style table over several datasets")
    _pairs(p, "--summary", "run summaries, as dataset/estimator=path")
    p.add_argument("--specs", type=Path, nargs="+", default=[], metavar="SPEC",
                   help="dataset specs (resources/specs/<dataset>.yaml) whose peers' results "
                        "are shown beside the estimators'")
    p.add_argument("--minima", action="store_true",
                   help="write <out-stem>/minima.csv: the final costs of every start variant "
                        "and its plain run (bcead.report.minima), from --diagnostics")
    p.add_argument("--diagnostics", nargs="+", default=[], metavar="DATASET/RUN=PATH",
                   type=parse_pair, help="diagnostics of bcead estimate, for --minima")
    p.add_argument("--bootstrap", type=Path, nargs="+", default=[], metavar="STEM",
                   help="stems of bcead report bootstrap outputs, one per dataset: writes "
                        "<out-stem>_ci.csv, <out-stem>_diff.csv and the figure "
                        "<out-stem>/intervals.*, and marks the best sets in the tables")
    _common(p, figure=False)
    p.add_argument("--dpi", type=int, default=150, help="PNG resolution of the figure")
    p.set_defaults(_do="summary")

    p = sub.add_parser("protocol", help="dev/test protocol: choose on each split's dev dataset, "
                                        "report on its test dataset (bcead.protocols)")
    _pairs(p, "--errors", "per-epoch errors of every candidate on every dataset, as "
                          "dataset/run=path")
    p.add_argument("--split", nargs="+", required=True, metavar="DEV:TEST",
                   help="the (dev, test) dataset pairs, in table order")
    p.add_argument("--criterion", choices=("median", "rmse"), default="median",
                   help="statistic the choice minimises (default: median)")
    p.add_argument("--specs", type=Path, nargs="+", default=[], metavar="SPEC",
                   help="dataset specs: their titles label the splits")
    _common(p, figure=False)
    _bootstrap_flags(p)
    p.set_defaults(_do="protocol")

    p = sub.add_parser("bootstrap", help="moving-block bootstrap intervals, paired differences "
                                         "and best sets of one dataset's runs")
    _pairs(p, "--errors", "per-epoch errors of bcead evaluate (Parquet)")
    p.add_argument("--dataset", required=True, help="the dataset's name (first CSV column)")
    p.add_argument("--out-stem", type=Path, required=True,
                   help="writes <stem>_ci.csv, <stem>_diff.csv and <stem>.json (block length, "
                        "paired epochs)")
    _bootstrap_flags(p)
    p.add_argument("--csv-decimals", type=int, default=3,
                   help="decimal places of CSV values (default: %(default)s)")
    p.set_defaults(_do="bootstrap")

    p = sub.add_parser("boxplot", help="box plot of the horizontal errors, one box per estimator")
    _pairs(p, "--errors", "per-epoch errors of bcead evaluate (Parquet)")
    _common(p, figure=True)
    p.set_defaults(_do="boxplot")

    p = sub.add_parser("trace", help="ground trace of the reference (and the estimators)")
    add_reference_arguments(p)
    _pairs(p, "--errors", "per-epoch errors whose estimates are drawn", required=False)
    _common(p, figure=True)
    p.add_argument("--reference-label", default="reference",
                   help="legend entry of the reference (default: %(default)s)")
    p.set_defaults(_do="trace")

    p = sub.add_parser("error-time", help="horizontal error against time, with the satellites "
                                          "in the fit per epoch")
    _pairs(p, "--errors", "per-epoch errors of bcead evaluate (Parquet)")
    _pairs(p, "--measurements", "per-measurement results of bcead estimate (Parquet): the "
           "satellites in the fit (the first) and kept (each)", required=False)
    _common(p, figure=True)
    p.add_argument("--max-points", type=int, default=4000, help="points drawn per line")
    p.set_defaults(_do="error_time")

    p = sub.add_parser("error-cdf", help="CDF of the horizontal error, one line per estimator")
    _pairs(p, "--errors", "per-epoch errors of bcead evaluate (Parquet)")
    _common(p, figure=True)
    p.set_defaults(_do="error_cdf")

    p = sub.add_parser("residuals", help="final code residuals against elevation and C/N0")
    _pairs(p, "--measurements", "per-measurement results of bcead estimate (Parquet)")
    _common(p, figure=True)
    p.add_argument("--max-points", type=int, default=20000, help="points drawn per panel")
    p.set_defaults(_do="residuals")

    p = sub.add_parser("features", help="features BCE-AD selected per iteration (table + figure)")
    p.add_argument("--diagnostics", type=Path, required=True, help="bce-ad diagnostics (JSON)")
    _common(p, figure=False)
    p.add_argument("--figure-stem", type=Path, required=True, help="output stem of the figure")
    p.add_argument("--dpi", type=int, default=150, help="PNG resolution")
    p.set_defaults(_do="features")

    p = sub.add_parser("partitions", help="residual domain by cluster at the final iteration")
    _pairs(p, "--measurements", "per-measurement results of bcead estimate (Parquet)")
    _common(p, figure=True)
    p.add_argument("--max-points", type=int, default=20000, help="points drawn per panel")
    p.set_defaults(_do="partitions")

    p = sub.add_parser("domains", help="residual vs augmented domain, first robust iteration")
    p.add_argument("--measurements", type=Path, required=True,
                   help="bce-ad per-measurement results (Parquet)")
    p.add_argument("--labels", type=Path, help="replay labels (Parquet): colour by fault")
    _common(p, figure=True)
    p.add_argument("--max-points", type=int, default=20000, help="points drawn per panel")
    p.set_defaults(_do="domains")

    p = sub.add_parser("faults", help="precision / recall of down-weighting vs replay labels")
    p.add_argument("--labels", type=Path, required=True, help="replay labels (Parquet)")
    _pairs(p, "--measurements", "per-measurement results of bcead estimate (Parquet)")
    _common(p, figure=False)
    p.set_defaults(_do="faults")

    p = sub.add_parser("errors", help="code errors at the reference trajectory, by C/N0 and "
                                      "elevation (bcead.evaluate.code_errors)")
    p.add_argument("--observations", type=Path, required=True,
                   help="observation table of bcead observations (Parquet)")
    add_reference_arguments(p)
    p.add_argument("--tolerance", type=float, default=0.01,
                   help="epoch-matching tolerance, s (default: 0.01)")
    _common(p, figure=False)
    p.set_defaults(_do="errors")


def run(args: argparse.Namespace) -> int:
    """Dispatch to the chosen sub-command (heavy imports only now, not at ``bcead --help``)."""
    from bcead.commands import _report_runs

    getattr(_report_runs, args._do)(args)
    return 0
