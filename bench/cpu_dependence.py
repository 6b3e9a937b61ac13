"""Which steps make bcead's results depend on the CPU (docs/reproducibility.md).

Runs the embedded demo through both model paths (its RINEX file in the standard model, its
``_w_ss`` file in the paper model with the authors' preset) with each estimator, once plainly and
once per *variant*: environment variables that make one library behave as on another CPU (the
OpenBLAS kernels, numpy's SIMD loops, numba's target CPU, glibc's libm variants, the BLAS thread
count). Every output of each variant (tables, trajectories, diagnostics, per-measurement results,
errors, summaries) is compared with the plain run; the report lists what differs and by how much.

Each variant sets its variables over the pins of ``bcead.cpu`` (a variable the user sets wins).

    python -m bench.cpu_dependence [--variants ...] [--estimators ...] [--json FILE]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from bench.timing import emit

VARIANTS = {
    "repeat": {},
    "threads_2": {"OPENBLAS_NUM_THREADS": "2", "OMP_NUM_THREADS": "2"},
    "blas_haswell": {"OPENBLAS_CORETYPE": "Haswell"},
    "blas_sandybridge": {"OPENBLAS_CORETYPE": "Sandybridge"},
    "blas_nehalem": {"OPENBLAS_CORETYPE": "Nehalem"},
    "numpy_x86_v2": {"NPY_DISABLE_CPU_FEATURES": "X86_V3"},
    "numba_generic": {"NUMBA_CPU_NAME": "generic"},
    "libm_no_fma": {"GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX2,-FMA,-AVX"},
}
"""Variant -> the environment variables it sets (numba_generic also gets its own cache)."""

ESTIMATORS = ("l2", "dcs", "bce", "bce-ad", "stmm", "gnc-tls")


def _bcead(env: dict, *args: str) -> None:
    subprocess.run([sys.executable, "-m", "bcead.cli", *args], env=env, check=True,
                   stdout=subprocess.DEVNULL)


def run_variant(folder: Path, demo: Path, env: dict, estimators) -> None:
    """The demo's two paths and every estimator under ``env``, outputs in ``folder``."""
    folder.mkdir(parents=True)
    paper = folder / "paper.yaml"
    paper.write_text("model: {mode: paper}\n")
    _bcead(env, "observations", "--obs", str(demo / "demo.19O"), "--nav",
           str(demo / "demo.18n"), "--out", str(folder / "std.parquet"))
    _bcead(env, "observations", "--obs", str(demo / "demo_w_ss.gtsam"), "--format", "gtsam",
           "--out", str(folder / "pap.parquet"))
    for path, extra in (("std", []), ("pap", ["--config", str(paper), "--preset", "authors"])):
        for est in estimators:
            stem = folder / f"{path}_{est}"
            _bcead(env, "estimate", str(folder / f"{path}.parquet"), "--estimator", est, *extra,
                   "--out", f"{stem}.csv", "--diagnostics", f"{stem}.json",
                   "--measurements", f"{stem}.parquet")
            _bcead(env, "evaluate", f"{stem}.csv", "--reference", str(demo / "demo.xyz"),
                   "--out", f"{stem}.errors.parquet", "--summary", f"{stem}.summary.json")


def differences(base: Path, other: Path) -> dict[str, float | None]:
    """File -> largest absolute numeric difference (None: differs, not numerically); the runs'
    folder names, which summaries quote, are set aside."""
    out: dict[str, float | None] = {}
    for a in sorted(base.iterdir()):
        b = other / a.name
        if a.read_bytes() == b.read_bytes():
            continue
        if a.suffix != ".parquet" and a.read_text(errors="replace") == \
                b.read_text(errors="replace").replace(str(other), str(base)):
            continue
        if a.suffix == ".parquet":
            x, y = pd.read_parquet(a), pd.read_parquet(b)
            if x.equals(y):
                continue
            cols = x.select_dtypes("number").columns
            out[a.name] = (float(np.nanmax(np.abs(x[cols].to_numpy(float)
                                                  - y[cols].to_numpy(float))))
                           if x.shape == y.shape else None)
        else:
            out[a.name] = None
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    parser.add_argument("--estimators", nargs="+", default=list(ESTIMATORS))
    parser.add_argument("--json", help="write the figures here too")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="bcead-cpu-") as scratch:
        root = Path(scratch)
        demo = root / "demo"
        demo.mkdir()
        env = dict(os.environ)
        _bcead(env, "simulate", "--demo", "--seed", "7", "--out", str(demo / "demo.19O"),
               "--nav-out", str(demo / "demo.18n"), "--reference-out", str(demo / "demo.xyz"),
               "--gtsam-ss", str(demo / "demo_w_ss.gtsam"))
        run_variant(root / "plain", demo, env, args.estimators)
        report = {}
        for name in args.variants:
            variant = {**env, **VARIANTS[name]}
            if name == "numba_generic":
                variant["NUMBA_CACHE_DIR"] = str(root / "numba-generic-cache")
            run_variant(root / name, demo, variant, args.estimators)
            found = differences(root / "plain", root / name)
            report[name] = {"variables": VARIANTS[name], "files_differing": len(found),
                            "differences": found}
    emit({"estimators": list(args.estimators), "variants": report}, args.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
