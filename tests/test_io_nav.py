"""RINEX navigation reader: real files load, broken ones are rejected with a clear error."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bcead.errors import InputError
from bcead.io.nav import read_nav

DATA = Path(__file__).parent / "data" / "model"


def test_brdc_2018_12_21(wvu):
    nav = read_nav(wvu / "shared_data" / "brdc.18n")
    assert nav.satellites == [f"G{p:02d}" for p in range(1, 33)]
    assert np.allclose(nav.ion_alpha, [0.8382e-8, -0.1490e-7, -0.5960e-7, 0.1192e-6])
    assert np.allclose(nav.ion_beta, [0.9421e5, -0.1311e6, -0.1311e6, 0.8520e6])
    assert nav.leap_seconds == 18


def test_rinex3_gps_nav_with_ionospheric_corr():
    nav = read_nav(DATA / "gps_rinex3.nav")
    assert nav.satellites == ["G01", "G02"]
    assert nav.ion_alpha[0] == pytest.approx(8.3819e-9)
    assert nav.ion_beta[3] == pytest.approx(8.5197e5)
    assert nav.leap_seconds == 18


def test_georinex_samples(georinex_samples):
    samples = georinex_samples
    demo = read_nav(samples / "demo.10n")
    assert demo.satellites == ["G06", "G13"] and demo.leap_seconds == 15
    assert demo.ion_alpha is not None
    minimal = read_nav(samples / "minimal2.10n")  # last record cut short, header bare
    assert minimal.satellites == ["G06"] and minimal.ion_alpha is None
    with pytest.raises(InputError, match="no GPS ephemeris"):
        read_nav(samples / "minimal3.10n")        # SBAS only


@pytest.mark.parametrize("name", ["demo.10o", "demo3.10o", "blank.10o", "minimal.sp3c"])
def test_other_file_types_are_rejected_at_line_1(georinex_samples, name):
    with pytest.raises(InputError, match=":1: ") as info:
        read_nav(georinex_samples / name)
    assert name in str(info.value)


def _brdc_head(wvu, n_records: int) -> list[str]:
    lines = (wvu / "shared_data" / "brdc.18n").read_text().splitlines()
    return lines[:8 + 8 * n_records]


def test_empty_and_header_only(tmp_path, wvu):
    empty = tmp_path / "empty.18n"
    empty.write_text("")
    with pytest.raises(InputError, match=r"empty\.18n"):
        read_nav(empty)
    header = tmp_path / "header.18n"
    header.write_text("\n".join(_brdc_head(wvu, 0)) + "\n")
    with pytest.raises(InputError, match=r"no GPS ephemeris|could not parse|no complete"):
        read_nav(header)
    missing = tmp_path / "nope.18n"
    with pytest.raises(InputError, match="no such"):
        read_nav(missing)


def test_no_end_of_header(tmp_path, wvu):
    path = tmp_path / "noend.18n"
    path.write_text("\n".join(_brdc_head(wvu, 0)[:7]) + "\n")
    with pytest.raises(InputError, match="END OF HEADER"):
        read_nav(path)


def _write(tmp_path, lines, name="x.18n"):
    path = tmp_path / name
    path.write_text("\n".join(lines) + "\n")
    return path


def test_non_numeric_field(tmp_path, wvu):
    lines = _brdc_head(wvu, 2)
    lines[10] = lines[10][:22] + "  not-a-number-here" + lines[10][41:]
    with pytest.raises(InputError, match=r"garbage\.18n:11: field 2 'not-a-number-here'"):
        read_nav(_write(tmp_path, lines, "garbage.18n"))


def test_bad_record_start_and_truncation(tmp_path, wvu):
    lines = _brdc_head(wvu, 2)
    bad = lines.copy()
    bad[16] = bad[16][:3] + "18 13 21" + bad[16][11:]          # month 13
    with pytest.raises(InputError, match=r":17: record must start"):
        read_nav(_write(tmp_path, bad))
    with pytest.raises(InputError, match=r":17: record of G02 has 5 of 8 lines"):
        read_nav(_write(tmp_path, lines[:-3]))


def test_a_last_line_cut_inside_a_field_is_rejected(tmp_path, wvu):
    lines = _brdc_head(wvu, 2)
    complete = tmp_path / "complete.18n"
    complete.write_text("\n".join(lines))  # no line end after a whole last field: accepted
    assert read_nav(complete).satellites == ["G01", "G02"]
    cut = tmp_path / "cut.18n"
    cut.write_text("\n".join(lines)[:-7])  # the last field cut to 0.00000000000
    with pytest.raises(InputError, match=r"cut\.18n:24: the last line has no line end and "
                                         r"stops inside one of its 19-column"):
        read_nav(cut)


def test_repeated_records_are_dropped_not_the_satellite(tmp_path, wvu, caplog):
    lines = _brdc_head(wvu, 2)
    doubled = lines + lines[8:16]                               # G01's record twice
    nav = read_nav(_write(tmp_path, doubled))
    assert nav.satellites == ["G01", "G02"]
    assert "1 repeated GPS records" in caplog.text


def test_rinex3_mixed_file_keeps_gps(tmp_path):
    text = (DATA / "gps_rinex3.nav").read_text().splitlines()
    glonass = ["R05 2018 12 21 00 15 00 1.234567890123D-05 0.000000000000D+00 8.640000000000D+04",
               *["     1.000000000000D+04 0.000000000000D+00 0.000000000000D+00 0.000000000000D+00"]
               * 3]
    mixed = text[:6] + glonass + text[6:]
    nav = read_nav(_write(tmp_path, mixed, "mixed.rnx"))
    assert nav.satellites == ["G01", "G02"]


def test_impossible_orbit_element(tmp_path, wvu):
    lines = _brdc_head(wvu, 2)
    lines[10] = lines[10][:60] + " 0.915366587830D+04"  # sqrt(A) of 9153 m^0.5: not GPS
    path = tmp_path / "sqrta.18n"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError, match="sqrtA"):
        read_nav(path)


def test_bad_ion_header(tmp_path, wvu):
    lines = _brdc_head(wvu, 1)
    lines[3] = "    0.8382D-08 -0.1490D-07 -0.5960D-07         xyz".ljust(60) + "ION ALPHA"
    path = tmp_path / "ion.18n"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError, match="ION ALPHA"):
        read_nav(path)


def test_gzip_compressed(tmp_path, wvu):
    import gzip

    packed = tmp_path / "brdc3550.18n.gz"
    packed.write_bytes(gzip.compress((wvu / "shared_data" / "brdc.18n").read_bytes()))
    nav = read_nav(packed)
    assert len(nav.satellites) == 32 and nav.leap_seconds == 18


@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(index=st.integers(min_value=0, max_value=23), column=st.integers(0, 79),
       char=st.sampled_from(list("0123456789 .-+DEx*G\t")))
def test_fuzzed_character_gives_data_or_input_error(tmp_path, wvu, index, column, char):
    lines = _brdc_head(wvu, 2)
    line = lines[index].ljust(column + 1)
    lines[index] = line[:column] + char + line[column + 1:]
    path = tmp_path / "fuzz.18n"
    path.write_text("\n".join(lines) + "\n")
    try:
        nav = read_nav(path)
    except InputError as exc:
        assert "fuzz.18n" in str(exc)
    else:
        assert nav.satellites and np.isfinite(nav.dataset["sqrtA"].to_numpy()).any()
