"""write_rinex2_obs(): exact round trip through read_obs, header, SSI, errors, atomicity."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from bcead.constants import GPS_L1_WAVELENGTH
from bcead.io.rinex_obs import read_obs, write_rinex2_obs


def _drive(epochs: int = 40, sats: int = 14, seed: int = 3) -> pd.DataFrame:
    """GPS L1 rows on the file's grids: 0.1 s epochs (7 decimals), mm and 0.001 cycle values."""
    rng = np.random.default_rng(seed)
    tow = np.round(604799.0 - 2.0 + 0.1 * np.arange(epochs) + 0.0054530, 7)  # crosses the week
    week = np.where(tow >= 604800.0, 2033, 2032)
    tow = np.round(np.where(tow >= 604800.0, tow - 604800.0, tow), 7)
    prn = np.sort(rng.choice(np.arange(1, 33), sats, replace=False))
    t, p = np.meshgrid(np.arange(epochs), prn, indexing="ij")
    keep = rng.random(t.size) > 0.1
    t, p = t.ravel()[keep], p.ravel()[keep]
    n = t.size
    cycles = np.round(rng.uniform(-3e7, 1.3e8, n), 3)
    frame = pd.DataFrame({
        "week": week[t], "tow": tow[t], "prn": p,
        "pseudorange": np.round(rng.uniform(2.0e7, 2.6e7, n), 3),
        "phase": cycles * GPS_L1_WAVELENGTH,
        "doppler": np.round(rng.uniform(-4500, 4500, n), 3),
        "snr": np.round(rng.uniform(15, 55, n), 0),
        "lli": (rng.random(n) < 0.05).astype(int),
        "epoch_flag": (t == 7).astype(int)})
    frame.loc[rng.random(n) < 0.05, "phase"] = np.nan
    frame.loc[rng.random(n) < 0.05, "doppler"] = np.nan
    return frame


def test_round_trip_is_exact(tmp_path):
    frame = _drive()
    path = tmp_path / "drive.obs"
    write_rinex2_obs(frame, path, header={"marker_name": "ROVE", "interval": 0.1})
    raw = read_obs(path)
    expected = frame.sort_values(["week", "tow", "prn"]).reset_index(drop=True)
    assert len(raw) == len(expected)
    for column in ("week", "tow", "prn", "pseudorange", "phase", "doppler", "snr", "lli",
                   "epoch_flag"):
        np.testing.assert_array_equal(raw[column].to_numpy(), expected[column].to_numpy(),
                                      err_msg=column)
    assert set(raw["sat"]) == {f"G{p:02d}" for p in expected["prn"]}
    assert (raw["wavelength"] == GPS_L1_WAVELENGTH).all()
    again = tmp_path / "again.obs"
    write_rinex2_obs(raw, again, header={"marker_name": "ROVE", "interval": 0.1})
    assert again.read_bytes() == path.read_bytes()


def test_header_and_epoch_lines(tmp_path):
    frame = _drive(epochs=3)
    path = tmp_path / "h.obs"
    header = {"marker_name": "ROVE", "approx_position": (856514.1467, -4843013.0689, 4047939.8237),
              "receiver_type": "TEST L1", "comments": ["SIMULATED"], "interval": 0.1}
    write_rinex2_obs(frame, path, header=header)
    lines = path.read_text().splitlines()
    labels = [ln[60:] for ln in lines[:lines.index(" " * 60 + "END OF HEADER") + 1]]
    assert labels[0] == "RINEX VERSION / TYPE" and lines[0].startswith("     2.11")
    assert "COMMENT" in labels and "SIMULATED" in lines[labels.index("COMMENT")]
    assert lines[labels.index("APPROX POSITION XYZ")].startswith(
        "   856514.1467 -4843013.0689  4047939.8237")
    assert lines[labels.index("# / TYPES OF OBSERV")][:30] == "     4    C1    L1    D1    S1"
    assert lines[labels.index("TIME OF FIRST OBS")][:43] == \
        "  2018    12    22    23    59   57.0054530"
    epoch = lines[len(labels)]
    assert epoch.startswith(" 18 12 22 23 59 57.0054530  0") and epoch[29:32].strip().isdigit()
    assert max(len(ln) for ln in lines) <= 80
    assert all(60 < len(ln) <= 80 for ln in lines[:len(labels)])


def test_more_than_12_satellites_use_continuation_lines(tmp_path):
    frame = _drive(epochs=2, sats=20)
    frame = frame[frame["tow"] == frame["tow"].iloc[0]]
    path = tmp_path / "many.obs"
    write_rinex2_obs(frame, path)
    lines = path.read_text().splitlines()
    head = next(i for i, ln in enumerate(lines) if ln.endswith("END OF HEADER"))
    assert lines[head + 2].startswith(" " * 32 + "G")
    assert len(read_obs(path)) == len(frame)


def test_ssi_digits_follow_the_rinex3_table(tmp_path):
    frame = _drive(epochs=2, sats=4)
    frame["snr"] = [5.0, 12.0, 47.9, 60.0, np.nan, 30.0, 31.0, 32.0][:len(frame)]
    path = tmp_path / "ssi.obs"
    write_rinex2_obs(frame, path, ssi=True)
    lines = path.read_text().splitlines()
    body = lines[next(i for i, ln in enumerate(lines) if ln.endswith("END OF HEADER")) + 1:]
    records = [ln for ln in body if not ln.startswith(" 18 ")]
    digits = [r[15] for r in records]
    expected = [" " if np.isnan(s) else str(int(min(9, max(1, s // 6)))) for s in frame["snr"]]
    assert digits == expected and [r[31] for r in records] == expected


def test_write_is_deterministic(tmp_path):
    frame = _drive()
    write_rinex2_obs(frame, tmp_path / "a.obs")
    write_rinex2_obs(frame.sample(frac=1.0, random_state=1), tmp_path / "b.obs")
    assert (tmp_path / "a.obs").read_bytes() == (tmp_path / "b.obs").read_bytes()


@pytest.mark.parametrize(("change", "message"), [
    (lambda f: f.assign(system="R"), "only GPS rows"),
    (lambda f: pd.concat([f, f.iloc[:1]]), "appears twice in one epoch"),
    (lambda f: f.assign(pseudorange=1e12), "does not fit in 14 characters"),
    (lambda f: f.drop(columns="snr"), "lacks columns"),
    (lambda f: f.assign(lli=12), "lli must be a digit"),
])
def test_bad_frames_raise_and_leave_no_file(tmp_path, change, message):
    path = tmp_path / "bad.obs"
    with pytest.raises(ValueError, match=message):
        write_rinex2_obs(change(_drive(epochs=3)), path)
    assert list(tmp_path.iterdir()) == []


def test_unknown_header_field(tmp_path):
    with pytest.raises(ValueError, match="unknown RINEX header fields"):
        write_rinex2_obs(_drive(epochs=2), tmp_path / "x.obs", header={"marker": "X"})
