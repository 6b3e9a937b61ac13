"""The replay simulator: the WVU drives as a degraded GPS L1 software receiver would observe them.

Models and parameter values, with their sources, are in ``docs/replay.md`` and in the docstring of
each module. The public entry points:

- :func:`bcead.replay.scenario.simulate` -- replay a :class:`~bcead.replay.scenario.Trajectory`;
- :func:`bcead.replay.drive.replay_drive` -- read the inputs, replay, write every output file;
- :func:`bcead.replay.demo.make_demo` -- the embedded demo scenario (no input file at all).

The names below are imported on first use, so :mod:`bcead.replay.options` (the dataset's
``replay:`` keys) loads without the simulator.
"""

from __future__ import annotations

import importlib
from typing import Any

__all__ = ["NOMINAL", "VARIANTS", "Replay", "ReplayOptions", "Trajectory", "simulate"]

_HOMES = {"NOMINAL": "scenario", "Replay": "scenario", "ReplayOptions": "scenario",
          "Trajectory": "scenario", "simulate": "scenario", "VARIANTS": "tracking"}


def __getattr__(name: str) -> Any:
    if name not in _HOMES:
        raise AttributeError(f"module 'bcead.replay' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"bcead.replay.{_HOMES[name]}"), name)
    globals()[name] = value
    return value
