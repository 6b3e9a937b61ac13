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
import json
import math
from pathlib import Path

from bcead.errors import InputError
from bcead.files.atomic import atomic_path, write_text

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
    from bcead.evaluate.rsos import evaluate_run
    from bcead.evaluate.trajectory import read_trajectory
    from bcead.io.truth import read_reference  # the foundation's reader of reference files

    if not math.isfinite(args.tolerance) or args.tolerance <= 0:
        raise InputError(None, f"--tolerance must be a positive number of seconds, "
                               f"got {args.tolerance}")
    trajectory = read_trajectory(args.trajectory)
    reference = read_reference(args.reference, fmt=args.reference_format)
    errors, summary = evaluate_run(trajectory, reference, tolerance=args.tolerance,
                                   source=str(args.trajectory))
    summary = {"trajectory": str(args.trajectory), "reference": str(args.reference),
               "reference_format": args.reference_format, **summary}
    write_errors(errors, args.out, summary)
    write_text(args.summary, json.dumps(_json_ready(summary), indent=2, sort_keys=True) + "\n")
    return 0


def write_errors(errors, path: Path, summary: dict) -> None:
    """Write the per-epoch error table to Parquet with the run summary in its metadata."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.Table.from_pandas(errors, preserve_index=False)
    meta = dict(table.schema.metadata or {})
    meta[b"bcead.summary"] = json.dumps(_json_ready(summary), sort_keys=True).encode()
    with atomic_path(path) as tmp:
        pq.write_table(table.replace_schema_metadata(meta), tmp, compression="zstd")


def _json_ready(value):
    """NaN -> None (JSON has no NaN), recursively."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _json_ready(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_json_ready(v) for v in value]
    return value
