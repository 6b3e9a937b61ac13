"""What the command line pins so that results do not depend on the CPU (bcead.cpu): one BLAS
thread and, on AVX2 + FMA machines, the same OpenBLAS kernels; a user's own setting wins."""

from __future__ import annotations

import json
import os
import subprocess
import sys

from bcead.cpu import BLAS_CORE, cpu_flags, pin_environment


def test_pins_follow_the_cpu_and_never_override_the_user(tmp_path):
    modern = tmp_path / "cpuinfo"
    modern.write_text("processor\t: 0\nflags\t\t: fpu sse2 avx fma avx2\n")
    old = tmp_path / "old"
    old.write_text("processor\t: 0\nflags\t\t: fpu sse2 sse4_2\n")
    env: dict[str, str] = {}
    assert pin_environment(env, cpuinfo=modern, machine="x86_64") == {
        "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "OPENBLAS_CORETYPE": BLAS_CORE}
    env = {"OPENBLAS_CORETYPE": "SkylakeX", "OMP_NUM_THREADS": "8"}
    assert pin_environment(env, cpuinfo=modern, machine="x86_64") == {
        "OPENBLAS_NUM_THREADS": "1"}
    assert env["OPENBLAS_CORETYPE"] == "SkylakeX" and env["OMP_NUM_THREADS"] == "8"
    assert "OPENBLAS_CORETYPE" not in pin_environment({}, cpuinfo=old, machine="x86_64")
    assert "OPENBLAS_CORETYPE" not in pin_environment({}, cpuinfo=modern, machine="aarch64")
    assert cpu_flags(tmp_path / "missing") == frozenset()


_PROBE = """
import json, sys
from bcead import cli
sys.argv = ["bcead", "--version"]
try:
    cli.main()
except SystemExit:
    pass
import cvxopt.cholmod, numpy, threadpoolctl
print(json.dumps([[i["prefix"], i["num_threads"], i.get("architecture")]
                  for i in threadpoolctl.threadpool_info() if i["internal_api"] == "openblas"]))
"""


def test_the_command_line_pins_both_openblas_libraries_before_they_load():
    env = {k: v for k, v in os.environ.items()
           if k not in ("OPENBLAS_CORETYPE", "OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")}
    run = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True,
                         env=env, check=True)
    libraries = json.loads(run.stdout.splitlines()[-1])
    prefixes = {prefix for prefix, _, _ in libraries}
    assert {"libscipy_openblas", "libopenblas"} <= prefixes  # numpy's, and CHOLMOD's (cvxopt)
    modern = cpu_flags() >= {"avx2", "fma"}
    for _, threads, architecture in libraries:
        assert threads == 1
        assert architecture == BLAS_CORE or not modern


def test_the_cpu_bench_reports_what_differs(tmp_path):
    import pandas as pd

    from bench.cpu_dependence import VARIANTS, differences

    assert {"blas_sandybridge", "libm_no_fma", "numba_generic"} <= set(VARIANTS)
    base, other = tmp_path / "plain", tmp_path / "variant"
    for folder, value in ((base, 1.0), (other, 1.0 + 1e-9)):
        folder.mkdir()
        pd.DataFrame({"x": [value, 2.0]}).to_parquet(folder / "t.parquet")
        (folder / "s.json").write_text(f'{{"trajectory": "{folder}/t.csv"}}\n')
        (folder / "same.csv").write_text("a\n")
    found = differences(base, other)
    assert list(found) == ["t.parquet"] and abs(found["t.parquet"] - 1e-9) < 1e-12
