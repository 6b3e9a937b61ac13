"""``bcead evaluate``: horizontal errors of one estimated trajectory against its reference.

Examples
--------
    bcead evaluate bce-ad.csv --reference data/wvu-gnssdata/truth/drive_1.xyz \\
        --out errors.parquet --summary summary.json
    bcead evaluate traj.csv --reference gt.txt --reference-format smartloc --tolerance 0.05 \\
        --out errors.parquet --summary summary.json
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from bcead.errors import InputError

DEFAULT_TOLERANCE_S = 0.01  # = bcead.evaluate.match.DEFAULT_TOLERANCE_S (not imported: startup)

HELP = "compare a trajectory with its RTK reference: per-epoch ENU errors and statistics"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the command's arguments."""
    parser.add_argument("trajectory", type=Path, help="estimate CSV: week,tow,x,y,z,clock (ECEF m)")
    parser.add_argument("--reference", type=Path, required=True, help="reference trajectory file")
    parser.add_argument("--reference-format", choices=("xyz", "smartloc"), default="xyz",
                        help="xyz: 'sow X Y Z' rows (WVU truth); smartloc: libRSF ground truth")
    parser.add_argument("--tolerance", type=float, default=DEFAULT_TOLERANCE_S,
                        help="time-matching tolerance in s; every pair closer than this is kept "
                             "(default: 0.01, as the authors)")
    parser.add_argument("--out", type=Path, required=True, help="per-epoch errors (Parquet)")
    parser.add_argument("--summary", type=Path, required=True, help="run statistics (JSON)")


def run(args: argparse.Namespace) -> int:
    """Evaluate one run; write the per-epoch errors and the summary atomically."""
    from bcead import runs
    from bcead.evaluate.rsos import evaluate_run
    from bcead.io.truth import read_reference  # the foundation's reader of reference files

    if not math.isfinite(args.tolerance) or args.tolerance <= 0:
        raise InputError(None, f"--tolerance must be a positive number of seconds, "
                               f"got {args.tolerance}")
    trajectory = runs.read_trajectory(args.trajectory)
    reference = read_reference(args.reference, fmt=args.reference_format)
    errors, summary = evaluate_run(trajectory, reference, tolerance=args.tolerance,
                                   source=str(args.trajectory))
    summary = {"trajectory": str(args.trajectory), "reference": str(args.reference),
               "reference_format": args.reference_format, **summary}
    runs.write_errors(errors, args.out, summary)
    runs.write_summary(args.summary, summary)
    return 0
