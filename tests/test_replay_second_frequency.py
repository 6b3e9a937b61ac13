"""The replay's second GPS frequency (ReplayOptions.dual_frequency) and its C/N0 layout
(ReplayOptions.signal_strength): what they add, and that L1 stays bit for bit the same."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from bcead.io.rinex_obs import read_obs
from bcead.model.combination import A1, A2
from bcead.replay.drive import replay_demo
from bcead.replay.observables import true_code_bias
from bcead.replay.scenario import ReplayOptions
from bcead.replay.second_frequency import GAMMA, satellite_biases


def _demo(folder, **options):
    folder.mkdir()
    out = folder / "demo.19O"
    replay_demo(out=out, nav_out=folder / "demo.18n", reference_out=folder / "demo.xyz",
                labels=folder / "labels.parquet", seed=6, options=ReplayOptions(**options))
    return out, pd.read_parquet(folder / "labels.parquet")


@pytest.fixture(scope="module")
def replays(tmp_path_factory):
    root = tmp_path_factory.mktemp("second")
    return {"l1": _demo(root / "l1"), "dual": _demo(root / "dual", dual_frequency=True),
            "ssi": _demo(root / "ssi", dual_frequency=True, signal_strength="ssi")}


def test_l1_is_unchanged_by_the_second_frequency(replays):
    (l1, labels), (dual, labels_dual) = replays["l1"], replays["dual"]
    pd.testing.assert_frame_equal(labels, labels_dual)
    plain, both = read_obs(l1), read_obs(dual, second_frequency=True)
    pd.testing.assert_frame_equal(both[list(plain.columns)], plain)
    header = dual.read_text().splitlines()
    assert any(line.startswith("     7    C1    L1    D1    S1    P1    P2    L2") for line in
               header)
    assert both[["pseudorange_p1", "pseudorange_2", "phase_2"]].notna().all().all()
    assert not both["l2_civil"].any() and both.attrs["second_signals"]["P2"] == "P2"


def test_the_satellite_biases_cancel_in_the_combination():
    sats = np.array(["G01", "G02", "G03"], dtype=object)
    tgd = np.array([3.0, -1.0, 0.5])                              # c TGD, m
    dcb = {"P1-P2": {"G01": -5.0, "G02": 2.0}, "P1-C1": {"G01": 1.0, "G02": -0.5}}
    for table in (None, dcb):
        b_p1, b_p2 = satellite_biases(sats, tgd, table)
        np.testing.assert_allclose(A1 * b_p1 - A2 * b_p2, 0.0, atol=1e-12)
    b_p1, b_p2 = satellite_biases(sats, tgd, dcb)
    c1 = true_code_bias(sats, tgd, dcb)
    np.testing.assert_allclose((b_p1 - c1)[:2], [0.299792458, -0.5 * 0.299792458])  # c DCB
    np.testing.assert_allclose((b_p2 - b_p1)[:2], [5.0 * 0.299792458, -2.0 * 0.299792458])
    assert b_p1[2] == 0.5 and b_p2[2] == pytest.approx(GAMMA * 0.5)  # no DCB: c TGD, gamma


def test_signal_strength_ssi_writes_no_s1(replays):
    (dual, _), (ssi, _) = replays["dual"], replays["ssi"]
    assert "S1" not in next(line for line in ssi.read_text().splitlines()
                            if "TYPES OF OBSERV" in line)
    raw, measured = read_obs(ssi), read_obs(dual)
    assert raw["snr_from_ssi"].all() and raw.attrs["snr_from_ssi"] == len(raw)
    digit = np.clip(np.floor(measured["snr"] / 6.0), 1, 9)
    np.testing.assert_array_equal(raw["snr"], 6.0 * digit + 3.0)
    assert not measured["snr_from_ssi"].any()
