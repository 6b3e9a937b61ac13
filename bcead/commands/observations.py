"""``bcead observations``: build the observation table (Parquet) from an observation file.

Formats: RINEX (with a broadcast ``--nav`` and/or a precise ``--sp3`` ephemeris, optional CODE
``--dcb`` files), the authors' ``.gtsam`` files (made about a fixed nominal point) and smartLoc
inputs (corrected pseudoranges, relative time). ``--spec`` takes every file and setting from a
dataset spec (``resources/specs/<dataset>.yaml`` of the workflow); flags given as well override
it. The table is built by :func:`bcead.ingest.load_table`.

Examples
--------
    bcead observations --obs drive.19O --nav brdc.18n --out table.parquet
    bcead observations --obs station.19O --nav brdc.18n --iono iono_free \\
        --dcb p1c1_12.DCB --out table.parquet
    bcead observations --obs drive.19O --sp3 rapid.sp3 --nav brdc.18n \\
        --dcb p1c1_12.DCB p1p2_12.DCB --out table.parquet
    bcead observations --obs drive_1_hq.gtsam --out table.parquet
    bcead observations --obs Berlin_Potsdamer_Platz_Input.txt --out table.parquet
    bcead observations --spec resources/specs/drive_1_lq_standard.yaml --out table.parquet
"""

from __future__ import annotations

import argparse
import dataclasses
import logging

from bcead.errors import InputError
from bcead.fields import add_flag
from bcead.io.sniff import FORMATS
from bcead.model.settings import ObservationSettings

HELP = "build the observation table from RINEX + ephemerides, a .gtsam file or smartLoc input"

log = logging.getLogger(__name__)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the options of ``bcead observations``."""
    parser.add_argument("--spec", help="dataset spec (YAML): its files and table settings")
    parser.add_argument("--data-dir", default="data",
                        help="folder of the spec's registry files (default: %(default)s)")
    parser.add_argument("--obs", help="observation file (RINEX, .gtsam, smartLoc)")
    parser.add_argument("--nav", help="RINEX GPS navigation file (broadcast orbits, Klobuchar)")
    parser.add_argument("--sp3", help="SP3 precise orbits and clocks (used instead of --nav's "
                                      "orbits; --nav still gives the ionosphere)")
    parser.add_argument("--dcb", nargs="+", metavar="FILE", help="CODE DCB files (P1-C1, P1-P2)")
    parser.add_argument("--format", choices=["auto", *FORMATS],
                        help="observation format (default: the spec's, else sniffed from the "
                             "content)")
    parser.add_argument("--nominal", metavar="X,Y,Z",
                        help="fixed a-priori ECEF point, m (RINEX: replaces the per-epoch SPP; "
                             ".gtsam: the point the file was made about, default the authors')")
    for name, flag, metavar, default in (
            ("apriori", "--apriori", None, "nominal with --nominal, else spp"),
            ("elevation_mask_deg", "--elevation-mask", "DEG", "the format's"),
            ("iono", "--iono", None, None), ("tropo_mapping", "--tropo", None, None)):
        shown = default or getattr(ObservationSettings(), name)
        add_flag(parser, ObservationSettings, name, flag, metavar=metavar,
                 default_text=f"the spec's, else {shown}")
    parser.add_argument("--systems", help="RINEX constellations, e.g. G or GE (default: G)")
    parser.add_argument("--cn0-from-ssi", action="store_true", default=None,
                        help="RINEX without S1: take the signal-strength digit's 6 SSI + 3 dB-Hz "
                             "as the C/N0 (default: unknown, not used for weighting)")
    parser.add_argument("--out", required=True, help="output table (.parquet)")


def run(args: argparse.Namespace) -> int:
    """Build and write the table."""
    from bcead.ingest import load_table
    from bcead.obs import write_table

    source = table_source(args)
    table = load_table(source)
    write_table(table, args.out)
    from bcead.odometry import of

    odometry = of(table)
    log.info("%s: %d rows, %d epochs%s -> %s", source.obs, len(table),
             table["epoch"].nunique(),
             "" if odometry is None else f", {len(odometry)} odometry records", args.out)
    return 0


def table_source(args: argparse.Namespace):
    """The :class:`~bcead.ingest.TableSource` of the spec (if any) with the flags over it."""
    from bcead.ingest import TableSource

    if args.spec:
        from bcead.datasets import load_spec

        base = TableSource.of(load_spec(args.spec), args.data_dir)
    elif args.obs is None:
        raise InputError(None, "give --obs (the observation file) or --spec")
    else:
        base = TableSource("auto", args.obs)
    files = {"obs": args.obs, "nav": args.nav, "sp3": args.sp3, "format": args.format,
             "dcb": None if args.dcb is None else tuple(args.dcb)}
    given = {k: v for k, v in files.items() if v is not None}
    return dataclasses.replace(base, **given, settings=_settings(args, base.settings))


def _settings(args: argparse.Namespace, base):
    flags = {"elevation_mask_deg": args.elevation_mask, "apriori": args.apriori,
             "iono": args.iono, "tropo_mapping": args.tropo, "nominal": _nominal(args.nominal),
             "cn0_from_ssi": args.cn0_from_ssi,
             "systems": None if args.systems is None else tuple(args.systems.replace(",", ""))}
    return dataclasses.replace(base, **{k: v for k, v in flags.items() if v is not None})


def _nominal(text: str | None) -> tuple[float, float, float] | None:
    if text is None:
        return None
    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        values = ()
    if len(values) != 3:
        raise InputError(None, f"--nominal '{text}' must be three comma-separated ECEF "
                               "coordinates in metres, X,Y,Z")
    return values
