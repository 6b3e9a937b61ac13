"""The CPU-dependent part of bcead's floating-point results, and what the command line pins.

The same inputs give the same bytes on one machine (every step is deterministic). Between
machines, what a CPU changes was measured by running the demo's two model paths (six
estimators each) under variables that emulate another CPU (docs/reproducibility.md):

- **the BLAS kernels** (OpenBLAS, in numpy's wheel and in cvxopt's, under CHOLMOD): OpenBLAS picks
  its kernels for the CPU it finds (Haswell, Zen, SkylakeX, ...), and kernels with and without
  FMA or AVX-512 round differently. Every table and trajectory moved, by up to 1e-4 m in the
  errors. Pinned: :func:`pin_environment` sets ``OPENBLAS_CORETYPE=Haswell`` on x86-64 CPUs with
  AVX2 and FMA (Intel since Haswell, AMD since Zen), so they all run the same kernels;
  older CPUs and other architectures keep their own.
- **BLAS threads**: a threaded reduction sums in an order that depends on the thread count.
  One thread or two gave identical results on the demo, but a many-core node would use more;
  pinned to one (``OPENBLAS_NUM_THREADS``, ``OMP_NUM_THREADS``), which costs nothing here: jobs
  are single-threaded and cvxopt's OpenBLAS has no threads.
- **libm** (glibc selects FMA variants of ``exp``, ``log``, ``sin``, ... when the CPU has FMA):
  every result moved with them masked. Not pinned: the selection happens when the process
  starts (``GLIBC_TUNABLES``). It also differs between glibc versions.
- numpy's own SIMD dispatch (x86-64-v2 against v3) and numba's target CPU (``generic`` against
  the host's) changed nothing: the compiled kernels use no fast-math. numpy's AVX-512 paths
  could not be measured here.

The variables are set only where the user has not set them, before numpy or cvxopt load
(OpenBLAS reads them when it loads), so the ``bcead`` command and every workflow job get them;
a Python program importing bcead sets its own.
"""

from __future__ import annotations

import os
import platform
from collections.abc import MutableMapping
from pathlib import Path

__all__ = ["BLAS_CORE", "REQUIRED_FLAGS", "pin_environment"]

BLAS_CORE = "Haswell"
"""OpenBLAS kernels every x86-64 CPU with AVX2 and FMA runs."""

REQUIRED_FLAGS = frozenset({"avx2", "fma"})
"""CPU flags (``/proc/cpuinfo``) the :data:`BLAS_CORE` kernels need."""

THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")


def cpu_flags(cpuinfo: str | os.PathLike = "/proc/cpuinfo") -> frozenset[str]:
    """The flags of the first CPU listed in ``cpuinfo`` (empty where there is none)."""
    try:
        text = Path(cpuinfo).read_text(errors="replace")
    except OSError:
        return frozenset()
    for line in text.splitlines():
        key, sep, value = line.partition(":")
        if sep and key.strip() == "flags":
            return frozenset(value.split())
    return frozenset()


def pin_environment(environ: MutableMapping[str, str] | None = None, *,
                    cpuinfo: str | os.PathLike = "/proc/cpuinfo",
                    machine: str | None = None) -> dict[str, str]:
    """Set the pinned variables in ``environ`` (default: ``os.environ``) where unset; return
    those set. Call it before numpy, scipy or cvxopt are imported."""
    environ = os.environ if environ is None else environ
    wanted = dict.fromkeys(THREAD_VARIABLES, "1")
    machine = platform.machine() if machine is None else machine
    if machine.lower() in ("x86_64", "amd64") and cpu_flags(cpuinfo) >= REQUIRED_FLAGS:
        wanted["OPENBLAS_CORETYPE"] = BLAS_CORE
    set_now = {k: v for k, v in wanted.items() if k not in environ}
    environ.update(set_now)
    return set_now
