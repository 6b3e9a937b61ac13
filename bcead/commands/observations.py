"""``bcead observations``: build the observation table (Parquet) from an observation file.

Formats: RINEX (with a broadcast ``--nav`` and/or a precise ``--sp3`` ephemeris, optional CODE
``--dcb`` files), the authors' ``.gtsam`` files (made about a fixed nominal point) and smartLoc
inputs (corrected pseudoranges, relative time).

Examples
--------
    bcead observations --obs drive.19O --nav brdc.18n --out table.parquet
    bcead observations --obs drive.19O --sp3 rapid.sp3 --nav brdc.18n \\
        --dcb p1c1_12.DCB p1p2_12.DCB --out table.parquet
    bcead observations --obs drive_1_hq.gtsam --out table.parquet
    bcead observations --obs Berlin_Potsdamer_Platz_Input.txt --out table.parquet
"""

from __future__ import annotations

import argparse
import logging

from bcead.errors import InputError
from bcead.obs import write_table

HELP = "build the observation table from RINEX + ephemerides, a .gtsam file or smartLoc input"

log = logging.getLogger(__name__)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the options of ``bcead observations``."""
    parser.add_argument("--obs", required=True, help="observation file (RINEX, .gtsam, smartLoc)")
    parser.add_argument("--nav", help="RINEX GPS navigation file (broadcast orbits, Klobuchar)")
    parser.add_argument("--sp3", help="SP3 precise orbits and clocks (used instead of --nav's "
                                      "orbits; --nav still gives the ionosphere)")
    parser.add_argument("--dcb", nargs="+", default=[], metavar="FILE",
                        help="CODE DCB files (P1-C1, P1-P2)")
    parser.add_argument("--format", default="auto", choices=["auto", "rinex", "gtsam",
                                                             "smartloc"],
                        help="observation format (default: sniffed from the content)")
    parser.add_argument("--nominal", metavar="X,Y,Z",
                        help="fixed a-priori ECEF point, m (RINEX: replaces the per-epoch SPP; "
                             ".gtsam: the point the file was made about, default the authors')")
    parser.add_argument("--apriori", choices=["spp", "header", "nominal"],
                        help="RINEX a-priori position (default: nominal if --nominal, else spp)")
    parser.add_argument("--elevation-mask", type=float, metavar="DEG",
                        help="elevation mask, deg (default: 10 for RINEX, 0 for smartLoc)")
    parser.add_argument("--systems", default="G", help="RINEX constellations, e.g. G or GE "
                                                      "(default: %(default)s)")
    parser.add_argument("--iono", default="klobuchar", choices=["klobuchar", "none"])
    parser.add_argument("--tropo", default="secant", choices=["secant", "niell", "none"],
                        help="Saastamoinen mapping (default: %(default)s, as RTKLIB)")
    parser.add_argument("--out", required=True, help="output table (.parquet)")


def run(args: argparse.Namespace) -> int:
    """Build and write the table."""
    from bcead.io.load import resolve_format
    from bcead.io.text import reject_binary

    for path, what in ((args.obs, "an observation file (RINEX, .gtsam, smartLoc)"),
                       (args.nav, "a RINEX navigation file"), (args.sp3, "an SP3 file"),
                       *((dcb, "a CODE DCB file") for dcb in args.dcb)):
        if path is not None:
            reject_binary(path, what)
    fmt = resolve_format(args.obs, args.format)
    nominal = _nominal(args.nominal)
    if fmt == "rinex":
        table = _from_rinex(args, nominal)
    elif fmt == "gtsam":
        from bcead.io.gtsam_text import AUTHORS_NOMINAL_ECEF, gtsam_to_table, read_gtsam_rows

        table = gtsam_to_table(read_gtsam_rows(args.obs), nominal or AUTHORS_NOMINAL_ECEF,
                               source=args.obs)
    else:
        from bcead.io.smartloc import read_smartloc
        from bcead.model.build import complete_smartloc

        mask = 0.0 if args.elevation_mask is None else args.elevation_mask
        table = complete_smartloc(read_smartloc(args.obs), elevation_mask_deg=mask)
    write_table(table, args.out)
    log.info("%s: %d rows, %d epochs -> %s", args.obs, len(table),
             table["epoch"].nunique(), args.out)
    return 0


def _from_rinex(args: argparse.Namespace, nominal):
    from bcead.io.dcb import read_dcb
    from bcead.io.nav import read_nav
    from bcead.io.rinex_obs import read_obs
    from bcead.io.sp3 import read_sp3
    from bcead.model.build import ObservationSettings, build_table
    from bcead.model.ephemeris import BroadcastEphemeris, PreciseEphemeris

    if args.nav is None and args.sp3 is None:
        raise InputError(args.obs, "a RINEX observation file needs --nav and/or --sp3 "
                                   "ephemerides")
    nav = read_nav(args.nav) if args.nav else None
    eph = PreciseEphemeris(read_sp3(args.sp3)) if args.sp3 else BroadcastEphemeris(nav)
    dcb = [read_dcb(path) for path in args.dcb]
    apriori = args.apriori or ("nominal" if nominal else "spp")
    if apriori == "nominal" and nominal is None:
        raise InputError(None, "--apriori nominal needs --nominal X,Y,Z")
    systems = tuple(args.systems.replace(",", ""))
    settings = ObservationSettings(
        elevation_mask_deg=10.0 if args.elevation_mask is None else args.elevation_mask,
        systems=systems, apriori=apriori, nominal=nominal, iono=args.iono,
        tropo_mapping=args.tropo)
    raw = read_obs(args.obs, systems=list(systems))
    return build_table(raw, eph, nav=nav, dcb=dcb, settings=settings)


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
