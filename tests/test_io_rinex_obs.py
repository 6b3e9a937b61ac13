"""read_obs(): real-world samples, hand-made fixtures, compressed inputs, broken files."""

from __future__ import annotations

import bz2
import gzip
import re
import shutil
import warnings
import zipfile
from pathlib import Path

import hatanaka
import ncompress
import numpy as np
import pytest

from bcead.constants import C_LIGHT, GPS_L1_WAVELENGTH
from bcead.errors import InputError
from bcead.io.rinex_obs import RAW_COLUMNS, read_obs
from bcead.io.rinex_obs_signals import GLONASS_G1_HZ, GLONASS_G1_STEP_HZ

DATA = Path(__file__).parent / "data" / "io" / "rinex"
L1 = GPS_L1_WAVELENGTH
B1I = C_LIGHT / 1561.098e6


def _row(raw, sat, tow):
    rows = raw[(raw["sat"] == sat) & (raw["tow"] == tow)]
    assert len(rows) == 1, (sat, tow)
    return rows.iloc[0]


def _check_frame(raw):
    assert tuple(raw.columns) == RAW_COLUMNS
    assert str(raw["week"].dtype) == "int32" and str(raw["prn"].dtype) == "int16"
    assert str(raw["lli"].dtype) == "int8" and str(raw["epoch_flag"].dtype) == "int8"
    key = raw["week"].to_numpy() * 604800.0 + raw["tow"].to_numpy()
    assert np.all(np.diff(key) >= 0)
    assert not raw.duplicated(["week", "tow", "sat"]).any()


def test_georinex_demo_rinex2_values_match_the_file_text(georinex_samples):
    raw = read_obs(georinex_samples / "demo.10o")
    _check_frame(raw)
    assert len(raw) == 14 + 8
    assert raw.attrs["version"] == 2.11 and raw.attrs["receiver"] == "ASHTECH UZ-12"
    assert raw.attrs["approx_position"] == [4789028.4701, 176610.0133, 4195017.031]
    assert raw.attrs["interval"] == 30.0
    # 2010-03-05 00:00:00 GPS is week 1573, day 5
    g13 = _row(raw, "G13", 432000.0)
    assert (g13.week, g13.pseudorange, g13.snr) == (1573, 23095483.463, 42.0)
    assert g13.phase == pytest.approx(121367582.205 * L1, abs=1e-9) and g13.lli == 0
    assert np.isnan(g13.doppler)
    s24 = _row(raw, "S24", 432000.0)
    assert s24.pseudorange == 37199916.954 and s24.snr == 45.0
    r19 = _row(raw, "R19", 432000.0)  # RINEX 2: no frequency channel, so no phase
    assert r19.pseudorange == 23095483.463 and np.isnan(r19.phase) and np.isnan(r19.wavelength)
    assert set(raw.loc[raw["tow"] == 432030.0, "sat"]) == {
        "G13", "R19", "G32", "G07", "R23", "G31", "G20", "R11"}


def test_georinex_demo_rinex3_uses_glonass_channels_and_band_signal_strength(georinex_samples):
    raw = read_obs(georinex_samples / "demo3.10o")
    _check_frame(raw)
    g13 = _row(raw, "G13", 432000.0)
    assert g13.pseudorange == 23095483.463  # C1C, not C1P
    assert g13.snr == 42.0  # no S1C: S1P of the same band
    r19 = _row(raw, "R19", 432000.0)  # GLONASS SLOT / FRQ #: R19 +3
    wavelength = C_LIGHT / (GLONASS_G1_HZ + 3 * GLONASS_G1_STEP_HZ)
    assert r19.wavelength == pytest.approx(wavelength, rel=1e-15)
    assert r19.phase == pytest.approx(134357446.854 * wavelength, abs=1e-9)
    assert (r19.pseudorange, r19.snr) == (23095483.463, 51.0)


@pytest.mark.parametrize("name", ["minimal2.10o", "minimal3.10o"])
def test_georinex_minimal_files_load(georinex_samples, name):
    raw = read_obs(georinex_samples / name)
    _check_frame(raw)
    assert set(raw["tow"]) == {432030.0} and len(raw) == 8
    g07 = _row(raw, "G07", 432030.0)
    assert g07.pseudorange == 25342359.37 and g07.phase == pytest.approx(133174968.818 * L1)


def test_georinex_one_satellite_file(georinex_samples):
    raw = read_obs(georinex_samples / "rinex2onesat.10o")
    assert raw["sat"].tolist() == ["G13", "G13"]
    assert raw["pseudorange"].tolist() == [23095483.463, 24799318.768]


def test_georinex_blank_body_is_rejected(georinex_samples):
    with pytest.raises(InputError, match=r"blank\.10o: the file has a header but no observation"):
        read_obs(georinex_samples / "blank.10o")


def test_gps_fixture_lli_ssi_blanks_events_and_continuation():
    raw = read_obs(DATA / "gps_v2.obs")
    _check_frame(raw)
    assert len(raw) == 13 + 5 + 5  # the epoch-flag 4 event and its records are skipped
    first = raw[raw["tow"] == 498031.49453]
    assert first["sat"].tolist()[-1] == "G22"  # listed on the continuation line
    g03 = _row(raw, "G03", 498031.59453)
    assert g03.lli == 1 and g03.phase == pytest.approx(105751334.567 * L1)
    g05 = _row(raw, "G05", 498031.59453)  # only C1 with SSI 7 -> 6*7+3 dB-Hz
    assert g05.pseudorange == 20000000.123 and np.isnan(g05.phase) and g05.snr == 45.0
    assert set(raw.loc[raw["tow"] == 498031.69453, "epoch_flag"]) == {1}
    assert raw.loc[raw["tow"] < 498031.6, "epoch_flag"].eq(0).all()
    assert _row(raw, "G01", 498031.49453).doppler == -1234.567


def test_glonass_only_file_is_converted_from_glonass_time_to_gps_time():
    raw = read_obs(DATA / "glonass_v2.obs")
    assert raw.attrs["time_system"] == "GLO"
    # 2018-12-21 21:20:13 GLONASS = 18:20:13 UTC = 18:20:31 GPS (18 leap seconds)
    assert raw["tow"].tolist() == [498031.0, 498031.0] and raw["week"].tolist() == [2032, 2032]
    assert raw["sat"].tolist() == ["R05", "R12"]
    assert np.isnan(raw["snr"].iloc[1])


def test_rinex3_mixed_signals_scale_factors_and_systems():
    raw = read_obs(DATA / "mixed_v3.rnx")
    _check_frame(raw)
    assert raw.attrs["signals"] == {"G": "1C", "R": "1C", "E": "1X", "C": "2I"}
    g01 = _row(raw, "G01", 498031.0)  # SYS / SCALE FACTOR 10 on C1C L1C D1C
    assert (g01.pseudorange, g01.doppler, g01.snr) == (21000000.0, -500.5, 45.0)
    assert g01.phase == pytest.approx(110000000.0 * L1)
    assert _row(raw, "G01", 498032.0).lli == 1
    r12 = _row(raw, "R12", 498031.0)  # channel -4
    assert r12.wavelength == pytest.approx(C_LIGHT / (GLONASS_G1_HZ - 4 * GLONASS_G1_STEP_HZ))
    c06 = _row(raw, "C06", 498031.0)
    assert c06.wavelength == pytest.approx(B1I) and c06.phase == pytest.approx(124e6 * B1I)
    assert np.isnan(_row(raw, "E11", 498031.0).phase)
    gps = read_obs(DATA / "mixed_v3.rnx", systems="G")
    assert set(gps["system"]) == {"G"} and len(gps) == 3
    assert len(read_obs(DATA / "mixed_v3.rnx", systems=["R", "E"])) == 5


def test_unknown_system_letter_is_rejected():
    with pytest.raises(InputError, match="expected letters of GRESJCI"):
        read_obs(DATA / "mixed_v3.rnx", systems="GX")


@pytest.mark.parametrize("kind", ["gz", "bz2", "Z", "zip", "crx", "crx.gz"])
def test_compressed_inputs_give_the_same_frame(tmp_path, kind):
    source = (DATA / "gps_v2.obs").read_bytes()
    target = tmp_path / f"gps.{kind}"
    if kind == "gz":
        target.write_bytes(gzip.compress(source))
    elif kind == "bz2":
        target.write_bytes(bz2.compress(source))
    elif kind == "Z":
        target.write_bytes(ncompress.compress(source))
    elif kind == "zip":
        with zipfile.ZipFile(target, "w") as archive:
            archive.writestr("gps_v2.obs", source)
    else:  # rnx2crx refuses the fixture's trailing blank line
        crx = hatanaka.rnx2crx(source.rstrip() + b"\n")
        target.write_bytes(gzip.compress(crx) if kind.endswith("gz") else crx)
    expected = read_obs(DATA / "gps_v2.obs")
    assert read_obs(target).equals(expected)


def test_no_library_warning_escapes(georinex_samples):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        read_obs(georinex_samples / "demo.10o")
        read_obs(georinex_samples / "minimal2.10o")  # one epoch: numpy mean-of-empty warnings
        read_obs(DATA / "mixed_v3.rnx")


def test_blank_system_letter_means_gps(tmp_path):
    lines = (DATA / "gps_v2.obs").read_text().splitlines()
    lines[0] = lines[0][:40] + " " + lines[0][41:]
    path = tmp_path / "blank_system.obs"
    path.write_text("\n".join(lines) + "\n")
    assert len(read_obs(path)) == 23


def test_missing_file_raises_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError):
        read_obs(tmp_path / "nope.obs")


BROKEN = [
    ("empty.obs", None, "file is empty"),
    ("header_only.obs", None, "header but no observation epochs"),
    ("no_end_of_header.obs", None, "no 'END OF HEADER' line"),
    ("version_4.obs", 1, "unsupported RINEX version 4.00; expected 2.xx or 3.xx"),
    ("navigation_type.obs", 1, "this is not a RINEX observation file"),
    ("types_miscounted.obs", None, "declares 7 types but lists 6"),
    ("truncated_epoch_line.obs", 43, "truncated epoch line"),
    ("truncated_file.obs", 43, "file ends inside the epoch at line 43"),
    ("fewer_records.obs", 43, "the epoch at line 15 declares a number of satellites that "
                              "does not match"),
    ("extra_observations.obs", 45, "more observations than the header declares"),
    ("non_numeric.obs", 19, "field 1 (columns 1-16) ' 20x23456.789 7' is not a value in F14.3"),
    ("misaligned.obs", 44, "is not a value in F14.3 format"),
    ("out_of_order.obs", 57, "epoch is earlier than the epoch at line 43"),
    ("repeated_epoch.obs", 57, "epoch repeats the epoch at line 43"),
    ("bad_satellite.obs", 43, "satellite 3, 'X05', is not a satellite id"),
    ("duplicate_satellite.obs", 43, "satellite(s) ['G05'] appear twice"),
    ("bad_date.obs", 43, "invalid date/time 18 13 21"),
    ("bad_flag.obs", 43, "epoch flag '9' (0-6)"),
    ("corrupt.obs.gz", None, "cannot read or decompress the file"),
    ("v3_undeclared_system.rnx", 17, "system J is not declared"),
    ("v3_fewer_records.rnx", 22, "the epoch at line 15 declares a number of satellites"),
    ("v3_non_numeric.rnx", 18, "' 22000?02.000 ' is not a value in F14.3"),
    ("v3_extra_observations.rnx", 19, "holds at most 3 observations here"),
    ("v3_epoch_without_marker.rnx", 15, "expected an epoch line '> yyyy"),
]


@pytest.mark.parametrize(("name", "line", "message"), BROKEN, ids=[b[0] for b in BROKEN])
def test_broken_files_are_rejected_with_file_line_and_expectation(name, line, message):
    path = DATA / "broken" / name
    with pytest.raises(InputError, match=re.escape(message)) as info:
        read_obs(path)
    assert info.value.path == str(path) and info.value.line == line
    assert "\n" not in str(info.value)


def test_event_records_that_change_observation_types_are_rejected(tmp_path):
    lines = (DATA / "gps_v2.obs").read_text().splitlines()
    lines[55] = f"{'     4    C1    L1    D1    S1':60s}# / TYPES OF OBSERV"
    path = tmp_path / "types_change.obs"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError, match="observation types change inside the file") as info:
        read_obs(path)
    assert info.value.line == 56


def test_cycle_slip_records_are_skipped(tmp_path):
    lines = (DATA / "gps_v2.obs").read_text().splitlines()
    slip = [" 18 12 21 18 20 31.5945300  6  1G01", lines[43], lines[44]]
    path = tmp_path / "slip.obs"
    path.write_text("\n".join(lines[:53] + slip + lines[53:]) + "\n")
    assert read_obs(path).equals(read_obs(DATA / "gps_v2.obs"))


def test_copied_sample_keeps_its_source_name(tmp_path, georinex_samples):
    target = tmp_path / "copy.10o"
    shutil.copyfile(georinex_samples / "demo.10o", target)
    assert read_obs(target).attrs["source"] == "copy.10o"


def test_more_than_36_satellites_of_one_system_and_high_prns(tmp_path):
    def rec(content, label):
        return f"{content:60s}{label}"

    lines = [rec(f"{3.04:9.2f}{'':11s}{'OBSERVATION DATA':20s}{'C (BDS)':20s}",
                 "RINEX VERSION / TYPE"),
             rec("C    2 C2I L2I", "SYS / # / OBS TYPES"),
             rec("  2018    12    21    18    20   31.0000000     BDT", "TIME OF FIRST OBS"),
             rec("", "END OF HEADER")]
    for k in range(2):
        lines.append(f"> 2018 12 21 18 20 {31 + k:10.7f}  0 45")
        lines += [f"C{p:02d}{20000000.0 + 1000 * p + k:14.3f}  {1e8 + p:14.3f}  "
                  for p in range(16, 61)]
    path = tmp_path / "bds.rnx"
    path.write_text("\n".join(lines) + "\n")
    raw = read_obs(path)
    assert len(raw) == 90 and raw["prn"].max() == 60
    # BeiDou time is 14 s behind GPS time
    assert raw["tow"].unique().tolist() == [498045.0, 498046.0]
    c60 = _row(raw, "C60", 498046.0)
    assert c60.pseudorange == 20060001.0 and c60.phase == pytest.approx((1e8 + 60) * B1I)


def test_non_ascii_byte_is_reported_not_dropped(tmp_path):
    data = bytearray((DATA / "gps_v2.obs").read_bytes())
    line19 = data.split(b"\n")[18]
    offset = data.index(line19) + 8
    data[offset:offset + 1] = b"\xff"
    path = tmp_path / "binary.obs"
    path.write_bytes(bytes(data))
    with pytest.raises(InputError, match=r"is not a value in F14\.3") as info:
        read_obs(path)
    assert info.value.line == 19


def test_a_utf8_byte_order_mark_is_not_part_of_the_header(tmp_path):
    source = DATA / "mixed_v3.rnx"
    marked = tmp_path / "bom.rnx"
    marked.write_bytes(b"\xef\xbb\xbf" + source.read_bytes())
    assert read_obs(marked).equals(read_obs(source))
