"""bench.real_runs: whole bcead estimate runs on an embedded real recording."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from bench.real_runs import ROOT, time_runs


@pytest.mark.slow  # three bcead processes
def test_a_timed_run_writes_the_recordings_trajectory(tmp_path: Path) -> None:
    figures = time_runs("smartloc_berlin_pp_part1", ["l2"], 1, tmp_path,
                        ROOT / "config" / "config.yaml")
    assert figures["seconds"]["l2"] > 0 and figures["ratio_to_l2"] == {"l2": 1.0}
    trajectory = pd.read_csv(tmp_path / "smartloc_berlin_pp_part1_l2.csv")
    assert len(trajectory) == 686  # every epoch of part 1
