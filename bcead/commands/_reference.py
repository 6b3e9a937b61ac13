"""The reference options shared by ``bcead evaluate`` and the ``bcead report`` sub-commands
that read a reference: a trajectory file (``--reference``, ``--reference-format``) or one
known position (``--static-reference X,Y,Z``)."""

from __future__ import annotations

import argparse
from pathlib import Path

from bcead.errors import InputError


def add_reference_arguments(parser: argparse.ArgumentParser) -> None:
    """Register ``--reference``, ``--reference-format`` and ``--static-reference``."""
    parser.add_argument("--reference", type=Path, help="reference trajectory file")
    from bcead.datasets import Dataset
    from bcead.fields import add_flag

    add_flag(parser, Dataset, "reference_format", "--reference-format", default="xyz")
    parser.add_argument("--static-reference", metavar="X,Y,Z",
                        help="instead of --reference: the known ECEF position of a static "
                             "receiver, m, against which every epoch is scored")


def load_reference(args: argparse.Namespace):
    """The reference the options name (exactly one of the two must be given)."""
    from bcead.io.truth import read_reference, static_reference

    if (args.reference is None) == (args.static_reference is None):
        raise InputError(None, "give the reference: --reference FILE or --static-reference "
                               "X,Y,Z (one of them)")
    if args.static_reference is not None:
        return static_reference(args.static_reference)
    return read_reference(args.reference, fmt=args.reference_format)


def describe(args: argparse.Namespace) -> dict:
    """The reference's entries of a run summary."""
    if args.static_reference is not None:
        return {"reference": f"static {args.static_reference}", "reference_format": "static"}
    return {"reference": str(args.reference), "reference_format": args.reference_format}
