"""Benchmark: VDP clustering and MCFS feature selection on 1e5 GNSS-like samples.

The samples imitate the augmented data of BCE-AD: pseudorange and carrier-phase residuals (m)
whose inlier spread grows as 1/sin(elevation), a 15-25 % outlier population concentrated at low
elevation and low signal strength (variances of the HQ drive 1 outlier cluster,
[BCE] examples/test_gnss_bce.cpp), elevation and azimuth (deg) and C/N0 (dB-Hz).

Timed, each ``--repeat`` times (median reported):

- ``fit_vdp`` on the raw 2-D residuals [rho, phi] (what BCE clusters) and on all 5 standardised
  features (the largest space BCE-AD can cluster in): libcluster's search pass for pass (``vdp_s``),
  the kd-tree-accelerated search of the defaults (``cells32``: ``bce.vdp.cell_size`` 32) and, on
  the 5 features, with the BCE-AD truncation M* = 20 (``cells32_m20``);
- ``mcfs`` on the 2-D residuals and on the 5 standardised features, with the default
  20 000-sample graph and (``--full``) on all samples;
- (``--sklearn``, once) ``fit_sklearn`` with 20 components on the 2-D residuals.

Every bcead.learn entry point runs with single-threaded BLAS (see ``_checks.single_blas_thread``).

Usage::

    python -m bench.learn [--json FILE] [--samples 100000] [--repeat 3] [--full] [--sklearn]
"""

from __future__ import annotations

import argparse

import numpy as np

from bcead.learn import fit_sklearn, fit_vdp
from bcead.learn.mcfs import mcfs
from bcead.learn.settings import MCFSSettings
from bench.timing import emit, median_time


def gnss_like(n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """(N, 5) samples [rho m, phi m, elevation deg, azimuth deg, C/N0 dB-Hz] and outlier flags."""
    rng = np.random.default_rng(seed)
    el = np.degrees(np.arcsin(rng.uniform(np.sin(np.radians(10.0)), 1.0, n)))
    az = rng.uniform(0.0, 360.0, n)
    sin_el = np.sin(np.radians(el))
    outlier = rng.random(n) < 0.45 * np.exp(-(el - 10.0) / 20.0)
    cn0 = 32.0 + 16.0 * sin_el + rng.normal(0.0, 1.5, n) - 6.0 * outlier
    rho = np.where(
        outlier, rng.normal(0.0, np.sqrt(23.0), n), rng.normal(0.0, 1.0, n) * np.sqrt(1.6 / sin_el)
    )
    phi = np.where(
        outlier,
        rng.normal(0.0, np.sqrt(7.7e-4), n),
        rng.normal(0.0, 1.0, n) * np.sqrt(1.7e-4 / sin_el),
    )
    return np.column_stack([rho, phi, el, az, cn0]), outlier


def run(samples: int, repeat: int, full: bool, sklearn: bool = False) -> dict:
    """All timings as a JSON-ready dict."""
    x, outlier = gnss_like(samples)
    z = (x - x.mean(axis=0)) / x.std(axis=0)
    tag = f"{samples:.0e}".replace("+0", "").replace("+", "")
    res: dict = {"samples": samples, "outlier_fraction": float(outlier.mean()), "repeat": repeat}
    vdp_s, clusters = {}, {}
    variants = [
        (f"{tag}x2", x[:, :2], {}),
        (f"{tag}x5", z, {}),
        (f"{tag}x2_cells32", x[:, :2], {"cell_size": 32}),
        (f"{tag}x5_cells32", z, {"cell_size": 32}),
        (f"{tag}x5_cells32_m20", z, {"cell_size": 32, "max_clusters": 20}),
    ]
    libcluster = {"tol_mode": "relative", "cell_size": None}  # the search pass for pass
    for name, data, options in variants:
        options = {**libcluster, **options}
        dt, fit = median_time(lambda d=data, o=options: fit_vdp(d, **o), repeat)
        vdp_s[name], clusters[name] = (
            dt,
            {
                "n_components": fit.n_components,
                "weights": np.round(fit.weights_normalized, 4).tolist(),
                "n_iter": fit.n_iter,
                "free_energy_per_sample": fit.free_energy / len(data),
            },
        )
    res["vdp_s"], res["vdp_model"] = vdp_s, clusters
    if sklearn:
        dt, fit = median_time(lambda: fit_sklearn(x[:, :2]), 1)
        res["sklearn_s"] = {f"{tag}x2": dt}
        res["sklearn_model"] = {
            f"{tag}x2": {
                "n_components": fit.n_components,
                "weights": np.round(fit.weights_normalized, 4).tolist(),
                "n_iter": fit.n_iter,
                "converged": fit.converged,
            }
        }
    mcfs_s, selected = {}, {}
    cases = [(f"{tag}x2", x[:, :2], 20000), (f"{tag}x5", z, 20000)]
    if full:
        cases += [(f"{tag}x2_full", x[:, :2], None), (f"{tag}x5_full", z, None)]
    for name, data, cap in cases:
        params = MCFSSettings(n_clusters=3, max_samples=cap)  # K = 3: the bench's own choice
        dt, sel = median_time(lambda d=data, p=params: mcfs(d, p), repeat)
        mcfs_s[name], selected[name] = (
            dt,
            {
                "selected": sel.selected.tolist(),
                "scores": np.round(sel.scores, 4).tolist(),
                "n_samples_used": sel.n_samples_used,
            },
        )
    res["mcfs_s"], res["mcfs_selection"] = mcfs_s, selected
    return res


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", help="write the figures to this JSON file")
    parser.add_argument("--samples", type=int, default=100_000)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--full", action="store_true", help="also time MCFS without subsample")
    parser.add_argument("--sklearn", action="store_true", help="also time fit_sklearn (slow)")
    args = parser.parse_args(argv)
    res = run(args.samples, args.repeat, args.full, args.sklearn)
    emit(res, args.json)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
