"""What persistent per-satellite code errors do to L2 and to its residuals (a diagnostic).

Adds a constant code error N(0, sigma_b^2) per satellite (seeded) to an observation table of
the workflow, then runs L2 (the table's model: ``standard`` defaults, or the ``authors`` preset
for ``paper``) and reports the horizontal error as the workflow scores it (median, variance,
max, m / m^2; :func:`bcead.evaluate.rsos.evaluate_run`) and the robust standard deviation
(1.4826 MAD) of the L2 code residuals: how visible such errors are in the residual
statistics the replay is calibrated to (docs/replay.md, "Persistent code errors").

    python -m bench.persistent_bias resources/observations/replay_drive_1_lq_standard.parquet \\
        --reference ../shared/data/wvu-gnssdata/truth/drive_1.xyz --mode standard --sigmas 0 2 4 6

The tables come from ``snakemake --cores 2 replay --config mirror=../shared/data``.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from bcead.estimators import make
from bcead.evaluate.code_errors import robust_std
from bcead.io.truth import read_reference
from bcead.obs import read_table
from bcead.settings import Settings
from bench.replay import scores


def with_satellite_biases(table, sigma_m: float, seed: int):
    """The table with a constant code error N(0, sigma_m^2) added to each satellite."""
    sats = sorted(table["sat"].unique())
    bias = dict(zip(sats, np.random.default_rng(seed).normal(0.0, sigma_m, len(sats)),
                    strict=True))
    biased = table.assign(pseudorange=table["pseudorange"] + table["sat"].map(bias).to_numpy())
    biased.attrs = table.attrs
    return biased


def run(table, truth, mode: str) -> dict:
    """L2 on ``table``: horizontal error statistics and the robust sigma of its code residuals."""
    settings = Settings.from_mapping({"preset": "authors"}) if mode == "paper" else None
    est = make("l2", settings).fit(table)
    robust = robust_std(est.measurements_["code_residual_first"].to_numpy(float))
    return {**scores(est.trajectory_, truth), "residual_robust_std": robust}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("table", help="observation table (Parquet) of bcead observations")
    parser.add_argument("--reference", required=True, help="reference 'sow X Y Z' file")
    parser.add_argument("--mode", choices=("standard", "paper"), default="standard")
    parser.add_argument("--sigmas", type=float, nargs="+", default=[0.0, 2.0, 4.0, 6.0])
    parser.add_argument("--seed", type=int, default=7)
    args = parser.parse_args(argv)
    table, truth = read_table(args.table), read_reference(args.reference)
    for sigma in args.sigmas:
        r = run(with_satellite_biases(table, sigma, args.seed), truth, args.mode)
        print(f"sigma_b {sigma:4.1f} m: L2 median {r['median']:.2f} m, var {r['variance']:.2f} m2, "
              f"max {r['max']:.1f} m; L2 code residuals robust sigma "
              f"{r['residual_robust_std']:.2f} m", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
