"""Wall and CPU time per named stage, recorded where the work happens.

``with stage("knn"):`` adds the wall time (``time.perf_counter``) and the process CPU time
(``time.process_time``) of its block to the :class:`Profile` that ``with recording() as p:``
made active in the same thread or task, and does nothing else when none is active (one context
variable read). Stages may nest; a stage's time then also counts in the one around it. The
robust-estimation loop records one profile per iteration (history key ``profile_s``), which
``bench.stages`` reports; CPU time is the figure to compare on a shared machine, where the
other processes inflate the wall time.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar

__all__ = ["Profile", "recording", "stage"]


class Profile:
    """Seconds of wall and of CPU time per stage name, summed over the stage's blocks."""

    def __init__(self) -> None:
        self.wall: dict[str, float] = {}
        self.cpu: dict[str, float] = {}

    def add(self, name: str, wall: float, cpu: float) -> None:
        self.wall[name] = self.wall.get(name, 0.0) + wall
        self.cpu[name] = self.cpu.get(name, 0.0) + cpu

    def as_dict(self) -> dict[str, dict[str, float]]:
        """``{"wall": {stage: s}, "cpu": {stage: s}}`` (JSON-ready)."""
        return {"wall": dict(self.wall), "cpu": dict(self.cpu)}


_ACTIVE: ContextVar[Profile | None] = ContextVar("bcead_profile", default=None)


@contextmanager
def recording() -> Iterator[Profile]:
    """Make a new :class:`Profile` the active one for the block (the previous one after it)."""
    profile = Profile()
    token = _ACTIVE.set(profile)
    try:
        yield profile
    finally:
        _ACTIVE.reset(token)


@contextmanager
def stage(name: str) -> Iterator[None]:
    """Add the block's wall and CPU time to the active profile's stage ``name``, if any."""
    profile = _ACTIVE.get()
    if profile is None:
        yield
        return
    wall, cpu = time.perf_counter(), time.process_time()
    try:
        yield
    finally:
        profile.add(name, time.perf_counter() - wall, time.process_time() - cpu)
