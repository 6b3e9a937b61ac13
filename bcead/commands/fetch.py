"""``bcead fetch``: obtain one registered public file, or check which ones cannot be obtained.

Examples
--------
    bcead fetch --registry config/datasets.tsv --repository wvu-gnssdata \\
        --path truth/drive_1.xyz --out data/wvu-gnssdata/truth/drive_1.xyz --mirror ../shared/data
    bcead fetch --check --repository wvu-gnssdata --data-dir data
"""

from __future__ import annotations

import argparse
import sys

from bcead.errors import DataUnavailableError, InputError

HELP = "download (or copy from a mirror) one registered public data file, verified by checksum"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the options of ``bcead fetch``."""
    parser.add_argument("--registry", default="config/datasets.tsv",
                        help="dataset registry TSV (default: %(default)s)")
    parser.add_argument("--repository", help="registry repository, e.g. wvu-gnssdata")
    parser.add_argument("--path", help="file path inside the repository, e.g. truth/drive_1.xyz")
    parser.add_argument("--out", help="destination file (default: <data-dir>/<repository>/<path>)")
    parser.add_argument("--data-dir", default="data",
                        help="download folder for --check and the default --out "
                             "(default: %(default)s)")
    parser.add_argument("--mirror", help="local mirror laid out like upstream "
                                         "(default: $BCEAD_DATA_MIRROR)")
    parser.add_argument("--timeout", type=float, default=60.0,
                        help="network timeout per operation, s (default: %(default)s)")
    parser.add_argument("--retries", type=int, default=3,
                        help="download attempts (default: %(default)s)")
    parser.add_argument("--check", action="store_true",
                        help="only list the files (all, or of --repository / --path) that can be "
                             "obtained neither from --data-dir, the mirror nor the network")
    parser.add_argument("--no-probe", action="store_true",
                        help="with --check: do not probe the network, count it as unreachable")


def run(args: argparse.Namespace) -> int:
    """Fetch one file, or with ``--check`` report the unobtainable ones (exit 2 if any)."""
    from bcead.data.availability import destination, missing_files
    from bcead.data.fetch import fetch
    from bcead.data.registry import load_registry

    registry = load_registry(args.registry)
    if args.check:
        entries = [e for e in registry.values()
                   if args.repository in (None, e.repository) and args.path in (None, e.path)]
        if not entries:
            raise InputError(args.registry, f"no entry matches repository={args.repository} "
                                            f"path={args.path}")
        missing = missing_files(entries, args.data_dir, args.mirror,
                                probe_network=not args.no_probe)
        for item in missing:
            print(f"{item.entry.name}\t{item.dest}\t{'; '.join(item.looked)}")
        if missing:
            raise DataUnavailableError(f"{len(missing)} of {len(entries)} files cannot be "
                                       f"obtained (listed on stdout); first: {missing[0].message}")
        return 0
    if not args.repository or not args.path:
        raise InputError(None, "--repository and --path are required (or use --check)")
    entry = registry[(args.repository, args.path)]
    out = args.out or destination(entry, args.data_dir)
    path = fetch(entry, out, mirror=args.mirror, timeout=args.timeout, retries=args.retries)
    print(path, file=sys.stdout)
    return 0
