"""build_table and complete_smartloc: every column, masks, biases, arcs, a-priori modes."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from test_model_spp import STATION, WEEK, synthesize

from bcead.constants import C_LIGHT
from bcead.errors import InputError
from bcead.io.dcb import read_dcb
from bcead.io.sp3 import read_sp3
from bcead.model.build import ObservationSettings, build_table, complete_smartloc
from bcead.model.ephemeris import BETA_P1P2, PreciseEphemeris
from bcead.model.geometry import elevation_azimuth, transmit_geometry
from bcead.model.spp import solve_spp
from bcead.obs import COLUMN_NAMES, code_correction, validate

TOW = 498000.0 + np.arange(0.0, 300.0, 30.0)
CLOCK = np.full(len(TOW), 5e-5)


@pytest.fixture(scope="module")
def raw(eph, nav):
    return synthesize(eph, nav, TOW, STATION, CLOCK)


@pytest.fixture(scope="module")
def table(raw, eph, nav):
    return build_table(raw, eph, nav=nav)


def test_every_column_and_the_sign_convention(table):
    validate(table)
    assert list(table.columns) == list(COLUMN_NAMES)
    assert table["epoch"].max() == len(TOW) - 1
    for name in ("sat_clock", "relativity", "code_bias", "iono", "tropo", "shapiro"):
        assert (table[name] != 0).any(), name
    assert table["iono"].between(0.5, 30).all() and table["tropo"].between(2.0, 15).all()
    # noise-free: pseudorange - modelled terms - range = receiver clock, the same for all rows
    sat = table[["sat_x", "sat_y", "sat_z"]].to_numpy()
    rx = table[["rx_x", "rx_y", "rx_z"]].to_numpy()
    clock = table["pseudorange"] - code_correction(table) - np.linalg.norm(sat - rx, axis=1)
    assert np.abs(clock - C_LIGHT * CLOCK[0]).max() < 0.01
    assert table.attrs["format"] == "rinex" and table.attrs["elevation_mask_deg"] == 10.0


def test_elevation_mask_and_minimum_satellites(raw, eph, nav, table):
    assert table["elevation"].min() >= 10.0
    high = build_table(raw, eph, nav=nav, settings=ObservationSettings(elevation_mask_deg=30.0))
    assert high["elevation"].min() >= 30.0 and len(high) < len(table)
    # an epoch left with two satellites is dropped and the epochs stay consecutive
    extra = raw[raw["tow"] == raw["tow"].iloc[0]].iloc[:2].assign(tow=raw["tow"].iloc[0] + 15.0)
    thin = build_table(pd.concat([raw, extra]).reset_index(drop=True), eph, nav=nav)
    assert thin["epoch"].nunique() == len(TOW)
    validate(thin)


def test_rows_without_ephemeris_are_dropped(raw, eph, nav, table):
    ghost = raw.iloc[:3].assign(sat="G40", prn=40)
    out = build_table(pd.concat([raw, ghost]).reset_index(drop=True), eph, nav=nav)
    assert "G40" not in set(out["sat"]) and len(out) == len(table)
    late = raw.assign(tow=raw["tow"] + 3 * 86400.0)
    with pytest.raises(InputError, match="no observation is covered"):
        build_table(late, eph, nav=nav)


def test_code_biases_broadcast_and_precise(raw, eph, nav, wvu):
    p1c1 = read_dcb(wvu / "shared_data" / "p1c1_12.DCB")
    p1p2 = read_dcb(wvu / "shared_data" / "p1p2_12.DCB")
    tgd_only = build_table(raw, eph, nav=nav)
    with_dcb = build_table(raw, eph, nav=nav, dcb=[p1c1, p1p2])
    sats = with_dcb["sat"]
    expected = tgd_only["code_bias"] - 1e-9 * C_LIGHT * sats.map(p1c1)
    assert np.allclose(with_dcb["code_bias"], expected)
    precise = PreciseEphemeris(read_sp3(wvu / "shared_data" / "rapid.sp3"))
    sp3_raw = raw[raw["sat"].isin(precise.satellites)].reset_index(drop=True)
    sp3_table = build_table(sp3_raw, precise, nav=nav, dcb=[p1c1, p1p2])
    s = sp3_table["sat"]
    assert np.allclose(sp3_table["code_bias"],
                       -1e-9 * C_LIGHT * (BETA_P1P2 * s.map(p1p2) + s.map(p1c1)))
    assert (sp3_table["relativity"] != 0).all()
    # c TGD and -c beta DCB(P1-P2) describe the same bias up to the datum of the DCBs (zero
    # mean over the constellation): a common offset (about 1.9 m here) for every satellite
    both = tgd_only.merge(sp3_table, on=["epoch", "sat"], suffixes=("_b", "_p"))
    offset = both["code_bias_b"] + 1e-9 * C_LIGHT * BETA_P1P2 * both["sat"].map(p1p2)
    assert offset.max() - offset.min() < 0.5


def test_precise_round_trip(nav, wvu):
    precise = PreciseEphemeris(read_sp3(wvu / "shared_data" / "rapid.sp3"))
    raw = synthesize(precise, nav, TOW[:4], STATION, CLOCK[:4])
    solution = solve_spp(build_table(raw, precise, nav=nav))
    assert np.abs(solution[["x", "y", "z"]].to_numpy() - STATION).max() < 0.01


def test_iono_switch_and_missing_coefficients(raw, eph, nav):
    none = build_table(raw, eph, settings=ObservationSettings(iono="none"))
    assert (none["iono"] == 0).all()
    with pytest.raises(InputError, match="Klobuchar"):
        build_table(raw, eph)
    niell = build_table(raw, eph, nav=nav, settings=ObservationSettings(tropo_mapping="niell"))
    assert niell.attrs["tropo_model"] == "saastamoinen/niell"


def test_arcs_follow_phase_jumps_and_loss_of_lock(raw, eph, nav, table):
    assert table.groupby("sat")["arc"].nunique().max() == 1   # 30-s data, gap rule from interval
    jumped = raw.copy()
    name = jumped["sat"].value_counts().index[0]
    g = jumped.index[jumped["sat"] == name]
    jumped.loc[g[5:], "phase"] += 200.0
    jumped.loc[g[7], "lli"] = 1
    out = build_table(jumped, eph, nav=nav)
    arcs = out.loc[out["sat"] == name, "arc"].to_numpy()
    assert len(np.unique(arcs)) == 3 and np.all(np.diff(arcs) >= 0)


def test_apriori_header_and_errors(raw, eph, nav):
    with_header = raw.copy()
    with_header.attrs = {**raw.attrs, "approx_position": tuple(STATION + 100.0)}
    out = build_table(with_header, eph, nav=nav, settings=ObservationSettings(apriori="header"))
    assert np.allclose(out[["rx_x", "rx_y", "rx_z"]].to_numpy(), STATION + 100.0)
    with pytest.raises(InputError, match="APPROX POSITION"):
        build_table(raw, eph, nav=nav, settings=ObservationSettings(apriori="header"))
    with pytest.raises(InputError, match="nominal"):
        build_table(raw, eph, nav=nav, settings=ObservationSettings(apriori="nominal"))
    with pytest.raises(InputError, match="lack the columns"):
        build_table(raw.drop(columns=["pseudorange"]), eph, nav=nav)
    with pytest.raises(InputError, match="no pseudorange"):
        build_table(raw.assign(pseudorange=1e5), eph, nav=nav)


def test_complete_smartloc_multi_system(eph):
    """Corrected pseudoranges, transmit-frame satellites, a Galileo-like group with an offset."""
    tow = np.arange(0.0, 50.0, 10.0)
    sats = np.asarray(eph.satellites, dtype=object)
    t = np.repeat(WEEK * 604800.0 + 498000.0 + tow, len(sats))
    sat = np.tile(sats, len(tow))
    geo = transmit_geometry(eph, sat, t, STATION)
    el, _ = elevation_azimuth(STATION, geo.sat_pos)
    keep = geo.valid & (el > 10)
    state = eph.sat_state(sat, geo.t_tx)           # transmit-time frame, as smartLoc gives it
    system = np.where(np.isin(sat, sats[::3]), "E", "G")
    pr = geo.range_m + 120.0 + np.where(system == "E", 35.0, 0.0)
    prn = np.array([int(s[1:]) for s in sat])
    frame = pd.DataFrame({"week": 0, "tow": np.repeat(tow, len(sats)), "system": system,
                          "prn": prn, "sat": [f"{a}{b:02d}" for a, b in zip(system, prn,
                                                                               strict=True)],
                          "pseudorange": pr, "pr_variance": 4.0, "sat_x": state.pos[:, 0],
                          "sat_y": state.pos[:, 1], "sat_z": state.pos[:, 2], "elevation": el,
                          "snr": 40.0})
    frame = frame[keep].reset_index(drop=True)
    frame.attrs = {"source": "smartloc-test"}
    table = complete_smartloc(frame)
    validate(table)
    assert table.attrs["time_system"] == "relative" and (table["week"] == 0).all()
    assert np.allclose(table[["rx_x", "rx_y", "rx_z"]].to_numpy(), STATION, atol=0.01)
    # satellites rotated into the receive-time frame about the solved position
    expected = pd.DataFrame({"tow": frame["tow"], "sat": frame["sat"],
                             "x": geo.sat_pos[keep][:, 0]})
    merged = table.merge(expected, on=["tow", "sat"])
    assert len(merged) == len(table)
    assert np.abs(merged["sat_x"] - merged["x"]).max() < 1e-3
    assert np.abs(state.pos[keep][:, 0] - geo.sat_pos[keep][:, 0]).max() > 10.0  # it mattered
    assert (table["pr_variance"] == 4.0).all() and (table["iono"] == 0).all()
    solution = solve_spp(table)
    assert np.abs(solution[["x", "y", "z"]].to_numpy() - STATION).max() < 0.01
    assert np.allclose(solution["clock"], 120.0, atol=0.01)
