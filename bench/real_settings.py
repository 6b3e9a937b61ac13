"""Settings-only experiments on real urban data: weighting models, C/N0 and elevation masks.

Runs each estimator with each variant on the embedded smartLoc Berlin Potsdamer Platz part-1
recordings (``receiver`` and ``rtk`` preprocessings, standard model) and, to check that a change
is not fitted to one file, on any further observation table given with ``--table`` (a replay or
the demo, with its reference). Reports the horizontal median / RMSE / max (m), the matched epochs
and the run time (s).

Variants (``bcead.settings`` keys, or an observation policy applied to the table):

- ``default``: the authors' ``1/sin(e)`` elevation weighting;
- ``inverse_sin2``: ``1/sin^2(e)`` (RTKLIB's elevation model);
- ``cn0``: variance ``base x 10^((45 - C/N0)/10)`` (the inverse-C/N0 form of a delay-lock loop's
  thermal noise and of the C/N0 models of Hartinger and Brunner 1999, with the project's 2.5 m /
  45 dB-Hz anchors, not fitted), ``noise.weighting: cn0``;
- ``source``: the file's own ``pr_variance`` (``noise.weighting: source``);
- ``cn0_mask_30`` / ``cn0_mask_35``: drop pseudoranges below 30 / 35 dB-Hz (rows without C/N0
  kept), the C/N0 masks of receivers and of urban-GNSS studies;
- ``cn0+mask_35``: both; ``gps_only``: ``model.systems: [G]``; ``elevation_15``:
  ``model.min_elevation_deg: 15``.

    python -m bench.real_settings [--variants ...] [--estimators ...] [--recordings receiver rtk]
        [--table NAME=TABLE.parquet:REFERENCE[:FORMAT] ...] [--json FILE]

The replay check, e.g. ``--table replay_drive_1_lq=resources/observations/
replay_drive_1_lq_standard.parquet:../shared/data/wvu-gnssdata/truth/drive_1.xyz``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np
import pandas as pd

from bcead.estimators import make
from bcead.evaluate.rsos import evaluate_run
from bcead.files.atomic import write_text
from bcead.io.truth import read_reference
from bcead.obs import read_table
from bcead.settings import Settings
from bench.real_errors import ESTIMATORS, RECORDINGS, load

VARIANTS: dict[str, tuple[dict, float | None]] = {
    "default": ({}, None),
    "inverse_sin2": ({"noise": {"weighting": "inverse_sin2"}}, None),
    "cn0": ({"noise": {"weighting": "cn0"}}, None),
    "source": ({"noise": {"weighting": "source"}}, None),
    "cn0_mask_30": ({}, 30.0),
    "cn0_mask_35": ({}, 35.0),
    "cn0+mask_35": ({"noise": {"weighting": "cn0"}}, 35.0),
    "gps_only": ({"model": {"systems": ["G"]}}, None),
    "elevation_15": ({"model": {"min_elevation_deg": 15.0}}, None),
}
"""Variant -> (settings mapping, C/N0 mask in dB-Hz or None)."""


def with_cn0_mask(table: pd.DataFrame, min_cn0: float) -> pd.DataFrame:
    """The rows at or above ``min_cn0`` dB-Hz (and those without C/N0), epochs renumbered."""
    snr = table["snr"].to_numpy(float)
    kept = table[(snr >= min_cn0) | np.isnan(snr)].copy()
    kept["epoch"] = pd.factorize(kept["epoch"])[0]
    kept.attrs = table.attrs
    return kept


def run(table: pd.DataFrame, reference: pd.DataFrame, estimator: str, variant: str) -> dict:
    """One estimator with one variant: horizontal error statistics, matched epochs, time."""
    mapping, mask = VARIANTS[variant]
    data = table if mask is None else with_cn0_mask(table, mask)
    t0 = time.perf_counter()
    est = make(estimator, Settings.from_mapping(mapping)).fit(data)
    seconds = time.perf_counter() - t0
    _, s = evaluate_run(est.trajectory_, reference)
    return {"median": s["median"], "rmse": s["rmse"], "max": s["max"], "p95": s["p95"],
            "n_matched": s["n_matched"], "n_reference": s["n_reference"],
            "measurements": len(data), "seconds": seconds}


def _extra_table(spec: str) -> tuple[str, pd.DataFrame, pd.DataFrame]:
    name, rest = spec.split("=", 1)
    table, reference, *fmt = rest.split(":")
    return name, read_table(table), read_reference(reference, fmt=fmt[0] if fmt else "xyz")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--variants", nargs="+", choices=list(VARIANTS), default=list(VARIANTS))
    parser.add_argument("--estimators", nargs="+", default=list(ESTIMATORS))
    parser.add_argument("--recordings", nargs="*", choices=list(RECORDINGS),
                        default=list(RECORDINGS))
    parser.add_argument("--table", action="append", default=[],
                        metavar="NAME=TABLE:REFERENCE[:FORMAT]",
                        help="a further observation table and its reference (xyz or smartloc)")
    parser.add_argument("--json", help="also write the figures to this JSON file")
    args = parser.parse_args(argv)
    data = [(r.name, r.table, r.reference) for r in map(load, args.recordings)]
    data += [_extra_table(spec) for spec in args.table]
    result: dict = {}
    print("| data | variant | epochs | " + " | ".join(args.estimators) + " |")
    print("|---|---|---:|" + "---:|" * len(args.estimators))
    for name, table, reference in data:
        for variant in args.variants:
            cells = {e: run(table, reference, e, variant) for e in args.estimators}
            result.setdefault(name, {})[variant] = cells
            first = next(iter(cells.values()))
            print(f"| {name} | {variant} | {first['n_matched']}/{first['n_reference']} | "
                  + " | ".join(f"{c['median']:.2f} / {c['rmse']:.2f} / {c['max']:.1f} "
                               f"({c['seconds']:.1f} s)" for c in cells.values()) + " |",
                  flush=True)
    if args.json:
        write_text(args.json, json.dumps(result, indent=1, sort_keys=True) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
