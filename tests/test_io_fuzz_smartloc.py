"""Fuzzed smartLoc records give a valid raw frame or InputError, nothing else."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from hypothesis import given
from io_fuzz_edits import FUZZ, mutated, read_or_reject
from librsf_files import drive, pseudorange_lines

from bcead.io.smartloc import RAW_COLUMNS, read_smartloc, read_smartloc_truth

DATA = Path(__file__).parent / "data" / "io" / "smartloc"
INPUT = (DATA / "berlin_like_Input.txt").read_text().splitlines()
TRUTH = (DATA / "berlin_like_GT.txt").read_text().splitlines()
CHEMNITZ = pseudorange_lines(drive(epochs=2, systems="G"), "range3", cn0=False)
URBANNAV = pseudorange_lines(drive(epochs=1, systems="GREJCS"), other="imu")


def _read_or_reject(lines: list[str], reader) -> None:
    frame = read_or_reject(lines, reader, ".txt")
    if frame is None:
        return
    numeric = frame.drop(columns=[c for c in ("system", "sat", "snr") if c in frame])
    assert np.isfinite(numeric.to_numpy(dtype=float)).all()
    if "snr" in frame:  # NaN: not recorded (0 in the file)
        snr = frame["snr"].to_numpy(dtype=float)
        assert ((snr > 0) & (snr <= 100) | np.isnan(snr)).all()
    assert np.all(np.diff(frame["tow"].to_numpy()) >= 0)
    if reader is read_smartloc:
        assert tuple(frame.columns) == RAW_COLUMNS
        assert not frame.duplicated(["tow", "sat"]).any()


@FUZZ
@given(mutated(INPUT))
def test_fuzzed_pseudoranges(lines):
    _read_or_reject(lines, read_smartloc)


@FUZZ
@given(mutated(TRUTH))
def test_fuzzed_truth(lines):
    _read_or_reject(lines, read_smartloc_truth)


@FUZZ
@given(mutated(CHEMNITZ))
def test_fuzzed_chemnitz_range3(lines):
    _read_or_reject(lines, read_smartloc)


@FUZZ
@given(mutated(URBANNAV))
def test_fuzzed_urbannav_imu_and_six_systems(lines):
    _read_or_reject(lines, read_smartloc)
