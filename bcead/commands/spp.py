"""``bcead spp``: epoch-by-epoch single point positioning of an observation table.

Writes ``week,tow,x,y,z,clock`` (ECEF m, receiver clock in m) for every epoch whose solution
converges and passes RTKLIB's chi-square and GDOP checks.

Examples
--------
    bcead spp table.parquet --out spp.csv
    bcead spp table.parquet --outlier-sigma 4 --out spp.csv
"""

from __future__ import annotations

import argparse
import logging

HELP = "single point positioning (weighted least squares per epoch) of an observation table"

log = logging.getLogger(__name__)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the options of ``bcead spp``."""
    parser.add_argument("table", help="observation table (.parquet) from `bcead observations`")
    parser.add_argument("--out", required=True, help="output CSV: week,tow,x,y,z,clock")
    parser.add_argument("--outlier-sigma", type=float, metavar="K",
                        help="remove the worst code residual above K sigma and re-solve "
                             "(up to 3 per epoch; default: no screening)")
    parser.add_argument("--no-chi2", action="store_true",
                        help="keep solutions that fail the chi-square test")


def run(args: argparse.Namespace) -> int:
    """Solve and write the CSV atomically."""
    from bcead.files.atomic import atomic_path
    from bcead.model.spp import SppSettings, solve_spp
    from bcead.obs import read_table

    table = read_table(args.table)
    settings = SppSettings(outlier_sigma=args.outlier_sigma,
                           chi2_alpha=None if args.no_chi2 else 1e-3)
    solution = solve_spp(table, settings)
    with atomic_path(args.out) as tmp:
        solution.to_csv(tmp, index=False, float_format="%.6f")
    log.info("%s: %d of %d epochs solved -> %s", args.table, len(solution),
             table["epoch"].nunique(), args.out)
    return 0
