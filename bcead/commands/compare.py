"""``bcead compare``: do regenerated results equal the committed ones? (exit 1 if not)

Tables and figure data (CSV, Markdown, LaTeX, JSON) must hold the same text, every number within
one unit of its last printed digit (``--exact``: the same bytes); the numbers that moved are
listed with file, line and field. Figure images need only exist on both sides. Differences are
printed with unified diffs.

Examples
--------
    bcead compare results /tmp/scratch/results --only replay demo summary_replay.md
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from bcead.errors import InputError

HELP = ("compare regenerated results with committed ones (tables and figure data to one unit of "
        "their last digit, or exactly)")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the command's arguments."""
    parser.add_argument("committed", type=Path, help="the committed results folder")
    parser.add_argument("regenerated", type=Path, help="the freshly regenerated results folder")
    parser.add_argument("--only", nargs="+", metavar="SUBPATH",
                        help="compare only these sub-folders / files of both (default: all)")
    parser.add_argument("--max-diff-lines", type=int, default=40,
                        help="longest diff printed per file (default: %(default)s)")
    parser.add_argument("--exact", action="store_true",
                        help="text files must be byte-identical (default: each number may move "
                             "by one unit of its last printed digit, reported)")


def run(args: argparse.Namespace) -> int:
    """Print the comparison; 0 when the trees agree, 1 when they differ."""
    for root in (args.committed, args.regenerated):
        if not root.is_dir():
            raise InputError(root, "not a folder of results")
    from bcead.report.compare import compare_trees, count_files, failures, format_differences

    differences = compare_trees(args.committed, args.regenerated, subdirs=args.only,
                                max_diff_lines=args.max_diff_lines, exact=args.exact)
    compared = count_files(args.committed, args.only)
    if compared == 0 and not differences:
        raise InputError(args.committed, f"nothing to compare under {args.only or 'the folder'}")
    sys.stdout.write(format_differences(differences, compared=compared))
    return 1 if failures(differences) else 0
