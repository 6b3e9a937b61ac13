"""Timing helpers shared by the benchmarks."""

from __future__ import annotations

import json
import os
import sys
import time
from collections.abc import Callable

import numpy as np

from bcead.io.atomic import write_text


def median_time(fn: Callable[[], object], repeat: int) -> tuple[float, object]:
    """Median wall time (s) of ``repeat`` calls of ``fn`` and the last call's result."""
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times)), out


def emit(figures: dict, path: str | None) -> None:
    """Print ``figures`` as JSON, with the load average now, and write them to ``path`` (atomic)."""
    figures.setdefault("load_average", list(os.getloadavg()))
    text = json.dumps(figures, indent=2) + "\n"
    sys.stdout.write(text)
    if path:
        write_text(path, text)
