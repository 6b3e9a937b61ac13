"""Broadcast and precise ephemerides: agreement on 2018-12-21, derivatives, selection rules."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from bcead.constants import C_LIGHT
from bcead.io.sp3 import read_sp3
from bcead.model.ephemeris import BroadcastEphemeris, PreciseEphemeris

WEEK0 = 2032 * 604800.0
DRIVE_TOW = np.arange(498000.0, 503000.1, 30.0)  # the drives' hours (18:20-19:50 GPS, day 5)


@pytest.fixture(scope="module")
def precise(wvu):
    return PreciseEphemeris(read_sp3(wvu / "shared_data" / "rapid.sp3"))


def _grid(sats, tow):
    s, t = np.meshgrid(np.asarray(sats, dtype=object), WEEK0 + tow)
    return s.ravel(), t.ravel(), t.shape


def test_broadcast_and_precise_positions_agree_per_satellite(eph, precise):
    sats, t, shape = _grid(precise.satellites, DRIVE_TOW)
    b, p = eph.sat_state(sats, t), precise.sat_state(sats, t)
    ok = (b.valid & p.valid).reshape(shape)
    assert ok.all(), "every satellite of rapid.sp3 has both ephemerides over the drives"
    diff = (b.pos - p.pos).reshape(*shape, 3)
    rms = np.sqrt((diff**2).sum(axis=2).mean(axis=0))
    assert rms.max() < 3.0, dict(zip(precise.satellites, rms.round(2), strict=True))
    # Broadcast orbits refer to the antenna phase centre, IGS orbits to the centre of mass: the
    # phase centre lies towards the Earth, so the radial difference is negative (0 to -2 m).
    radial = np.einsum("ijk,ijk->ij", diff, p.pos.reshape(*shape, 3)) / np.linalg.norm(
        p.pos.reshape(*shape, 3), axis=2)
    assert np.all(radial.mean(axis=0) < 0.5) and np.all(radial.mean(axis=0) > -2.5)


def test_broadcast_and_precise_clocks_agree_after_common_offset(eph, precise):
    sats, t, shape = _grid(precise.satellites, DRIVE_TOW)
    b, p = eph.sat_state(sats, t), precise.sat_state(sats, t)
    diff = ((b.clock - p.clock) * 1e9).reshape(shape)
    diff -= diff.mean(axis=1, keepdims=True)  # IGS time scale vs GPS time, one offset per epoch
    assert np.sqrt((diff**2).mean(axis=0)).max() < 10.0
    assert np.abs(diff).max() < 15.0


def test_relativity_forms_agree(eph):
    """F e sqrt(A) sin E (IS-GPS-200) equals -2 r.v / c^2 from the computed state.

    They agree exactly for a Keplerian orbit; the harmonic corrections leave a few cm.
    """
    sats, t, _ = _grid(eph.satellites, DRIVE_TOW[::10])
    state = eph.sat_state(sats, t)
    from_state = -2.0 * np.einsum("ij,ij->i", state.pos, state.vel) / C_LIGHT**2
    ok = state.valid
    assert ok.sum() > 100
    assert np.abs(state.relativity[ok] - from_state[ok]).max() < 1e-10  # 3 cm


@pytest.mark.parametrize("which", ["eph", "precise"])
def test_velocity_is_the_derivative_of_position(which, request):
    eph = request.getfixturevalue(which)
    # 7 s off the grid: away from the instants where the closest toe (the record) changes
    sats, t, _ = _grid(eph.satellites[:8], DRIVE_TOW[::20] + 7.0)
    h = 0.5
    state = eph.sat_state(sats, t)
    ahead, behind = eph.sat_state(sats, t + h), eph.sat_state(sats, t - h)
    numeric = (ahead.pos - behind.pos) / (2 * h)
    assert np.abs(state.vel - numeric).max() < 1e-3


def test_precise_interpolation_reproduces_tabulated_epochs(precise):
    sp3 = precise.sp3
    e = 40
    state = precise.sat_state(np.asarray(sp3.sats, dtype=object), np.full(len(sp3.sats),
                                                                           sp3.t[e]))
    assert np.allclose(state.pos, sp3.pos[e], atol=1e-6, equal_nan=True)
    assert np.allclose(state.clock, sp3.clock[e], atol=1e-15, equal_nan=True)


def test_precise_midpoints_match_a_higher_order_fit(precise):
    """Between epochs, 10- and 12-point fits agree to 2 mm (the interpolation has converged)."""
    twelve = PreciseEphemeris(precise.sp3, n_points=12)
    sats, t, _ = _grid(precise.satellites, DRIVE_TOW[::7] + 450.0)
    a, b = precise.sat_state(sats, t), twelve.sat_state(sats, t)
    assert np.abs(a.pos - b.pos).max() < 0.002


def test_outside_coverage_and_unknown_satellites_are_invalid(eph, precise):
    t = np.array([WEEK0 + 498000.0, WEEK0 + 498000.0, WEEK0 + 900000.0])
    sats = np.array(["G01", "G99", "G01"], dtype=object)
    for model in (eph, precise):
        state = model.sat_state(sats, t)
        assert state.valid.tolist() == [True, False, False]
        assert np.isnan(state.pos[1:]).all()


def test_unhealthy_records_are_skipped_unless_asked(nav):
    health = nav.dataset["health"].to_numpy()
    t_idx, s_idx = np.argwhere(np.nan_to_num(health) > 0)[0]
    only = dataclasses.replace(nav, dataset=nav.dataset.isel(time=[t_idx], sv=[s_idx]))
    sat = np.array([str(only.dataset["sv"].to_numpy()[0])], dtype=object)
    t = np.array([WEEK0 + float(only.dataset["Toe"].to_numpy()[0, 0])])
    assert not BroadcastEphemeris(only).sat_state(sat, t).valid[0]
    assert BroadcastEphemeris(only, include_unhealthy=True).sat_state(sat, t).valid[0]


def test_week_crossover(nav):
    """A record whose toe falls in the week after its toc is evaluated across the boundary."""
    ds = nav.dataset.isel(time=[0], sv=[0])
    shifted = ds.assign_coords(time=ds["time"] + np.timedelta64(172000, "s"))  # Sat 23:46:40
    shifted["Toe"] = (("time", "sv"), np.zeros((1, 1)))                        # next week's 0
    original = BroadcastEphemeris(dataclasses.replace(nav, dataset=ds))
    crossing = BroadcastEphemeris(dataclasses.replace(nav, dataset=shifted))
    sat = np.array([str(ds["sv"].to_numpy()[0])], dtype=object)
    toe = float(ds["Toe"].to_numpy()[0, 0])
    a = original.sat_state(sat, np.array([WEEK0 + toe + 600.0]))
    b = crossing.sat_state(sat, np.array([WEEK0 + 604800.0 + 600.0]))
    assert b.valid[0]
    # Same elements, same time since toe: same orbit up to a rotation about z.
    assert np.linalg.norm(a.pos) == pytest.approx(np.linalg.norm(b.pos), abs=1e-6)
    assert a.pos[0, 2] == pytest.approx(b.pos[0, 2], abs=1e-6)


def test_closest_toe_is_chosen(eph, nav):
    """Queries exactly at a toe use that record: clock equals its af0."""
    ds = nav.dataset
    j = list(ds["sv"].to_numpy()).index("G05")
    rows = np.flatnonzero(np.isfinite(ds["sqrtA"].to_numpy()[:, j]))
    toc = ((ds["time"].to_numpy()[rows] - np.datetime64("1980-01-06", "ns"))
           / np.timedelta64(1, "s"))
    state = eph.sat_state(np.array(["G05"] * len(rows), object), toc.astype(float))
    assert np.allclose(state.clock, ds["SVclockBias"].to_numpy()[rows, j], rtol=0, atol=1e-15)


def test_precise_gap_invalidates_only_nearby_queries(precise):
    sp3 = precise.sp3
    pos = sp3.pos.copy()
    pos[40, 0] = np.nan                                 # one missing epoch of the first satellite
    gapped = PreciseEphemeris(dataclasses.replace(sp3, pos=pos))
    sat = np.array([sp3.sats[0]] * 3, dtype=object)
    t = sp3.t[[40, 42, 60]] + 100.0
    assert gapped.sat_state(sat, t).valid.tolist() == [False, False, True]


def test_code_bias_rules(eph, precise, wvu, caplog):
    from bcead.io.dcb import read_dcb
    from bcead.model.ephemeris import BETA_P1P2, code_bias_m

    p1c1 = read_dcb(wvu / "shared_data" / "p1c1_12.DCB")
    p1p2 = read_dcb(wvu / "shared_data" / "p1p2_12.DCB")
    sats = np.array(["G01", "G02"], dtype=object)
    tgd = np.array([5.6e-9, -2.0e-8])
    assert np.allclose(code_bias_m(sats, eph, tgd), C_LIGHT * tgd)
    ns = 1e-9 * C_LIGHT
    assert np.allclose(code_bias_m(sats, eph, tgd, [p1c1]),
                       C_LIGHT * tgd - ns * np.array([1.196, -1.251]))
    assert np.allclose(code_bias_m(sats, eph, tgd, [p1c1], code="P"), C_LIGHT * tgd)
    assert np.allclose(code_bias_m(sats, precise, tgd, [p1c1, p1p2]),
                       -ns * (BETA_P1P2 * np.array([-7.692, 9.379]) + np.array([1.196, -1.251])))
    assert np.all(code_bias_m(sats, precise, tgd) == 0.0)
    assert "without a P1-P2 DCB" in caplog.text
    assert abs(BETA_P1P2 - 1.5457) < 1e-4
