"""``bcead evaluate``: horizontal errors of one estimated trajectory against its reference.

Examples
--------
    bcead evaluate bce-ad.csv --reference data/wvu-gnssdata/truth/drive_1.xyz \\
        --out errors.parquet --summary summary.json
    bcead evaluate traj.csv --reference gt.txt --reference-format smartloc --tolerance 0.05 \\
        --out errors.parquet --summary summary.json
    bcead evaluate station.csv --static-reference 4789028.4701,176610.0133,4195017.0310 \\
        --out errors.parquet --summary summary.json

A reference that matches fewer than 90 % of the estimate's epochs is warned about, with the
counts (a static station needs ``--static-reference``, not a one-row reference file).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from bcead.commands._reference import add_reference_arguments, describe, load_reference
from bcead.errors import InputError

DEFAULT_TOLERANCE_S = 0.01  # = bcead.evaluate.match.DEFAULT_TOLERANCE_S (not imported: startup)

HELP = "compare a trajectory with its reference (a trajectory or a static position): per-epoch " \
       "ENU errors and statistics"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the command's arguments."""
    parser.add_argument("trajectory", type=Path, help="estimate CSV: week,tow,x,y,z,clock (ECEF m)")
    add_reference_arguments(parser)
    parser.add_argument("--tolerance", type=float, default=DEFAULT_TOLERANCE_S,
                        help="time-matching tolerance in s; every pair closer than this is kept "
                             "(default: 0.01, as the authors)")
    parser.add_argument("--out", type=Path, required=True, help="per-epoch errors (Parquet)")
    parser.add_argument("--summary", type=Path, required=True, help="run statistics (JSON)")


def run(args: argparse.Namespace) -> int:
    """Evaluate one run; write the per-epoch errors and the summary atomically."""
    from bcead import runs
    from bcead.evaluate.rsos import evaluate_run

    if not math.isfinite(args.tolerance) or args.tolerance <= 0:
        raise InputError(None, f"--tolerance must be a positive number of seconds, "
                               f"got {args.tolerance}")
    trajectory = runs.read_trajectory(args.trajectory)
    reference = load_reference(args)
    errors, summary = evaluate_run(trajectory, reference, tolerance=args.tolerance,
                                   source=str(args.trajectory))
    summary = {"trajectory": str(args.trajectory), **describe(args), **summary}
    runs.write_errors(errors, args.out, summary)
    runs.write_summary(args.summary, summary)
    return 0
