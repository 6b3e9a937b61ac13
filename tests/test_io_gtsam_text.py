"""The authors' .gtsam rows: layouts, strict rows, writer round trip, mapping to the table."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pymap3d
import pytest

from bcead.constants import GPS_L1_WAVELENGTH
from bcead.errors import InputError
from bcead.io.gtsam_text import (
    AUTHORS_NOMINAL_ECEF,
    BASE_COLUMNS,
    gtsam_to_table,
    read_gtsam_rows,
    write_gtsam,
)
from bcead.obs import COLUMN_NAMES, read_table, write_table

DATA = Path(__file__).parent / "data" / "io" / "gtsam"


def test_base_file_columns_values_and_dtypes():
    rows = read_gtsam_rows(DATA / "drive_base.gtsam")  # ends with a blank line
    assert tuple(rows.columns) == BASE_COLUMNS and len(rows) == 19
    assert rows.attrs["layout"] == [] and rows.attrs["lines"] is None
    first = (DATA / "drive_base.gtsam").read_text().split("\n")[0].split()
    assert rows.iloc[0]["sow"] == float(first[1]) == 498031.5
    assert rows.iloc[0]["satY"] == float(first[16])
    assert rows.iloc[0]["prn"] == 2 and rows.iloc[0]["system"] == "GPS"
    assert str(rows["prn"].dtype) == "int16" and str(rows["count"].dtype) == "int64"
    assert str(rows["week"].dtype) == "int32" and str(rows["break_flag"].dtype) == "int64"
    assert first[1] == "498031.500000000000"  # fixed, 12 decimals, as the authors print it


@pytest.mark.parametrize(("name", "layout"), [
    ("drive_S1.gtsam", ["S1"]), ("drive_SSI1.gtsam", ["SSI1"]),
    ("drive_elevation.gtsam", ["elevation"]), ("drive_S1_elevation.gtsam", ["S1", "elevation"]),
    ("drive_S1_SSI1.gtsam", ["S1", "SSI1"])])
def test_w_ss_layouts_are_detected_by_token_count_and_range(name, layout):
    rows = read_gtsam_rows(DATA / name)
    base = read_gtsam_rows(DATA / "drive_base.gtsam")
    assert rows.attrs["layout"] == layout
    for column in BASE_COLUMNS:
        assert rows[column].equals(base[column]), column
    if "S1" in layout:
        assert rows["S1"].between(30, 46).all()
    if "SSI1" in layout:
        assert rows["SSI1"].between(5, 9).all() and rows["SSI1"].dtype.kind == "i"
    if "elevation" in layout:
        assert rows["elevation"].between(15, 75).all()


def test_reversed_metric_order_is_detected(tmp_path):
    rows = read_gtsam_rows(DATA / "drive_S1_SSI1.gtsam")
    lines = []
    for line in (DATA / "drive_S1_SSI1.gtsam").read_text().splitlines():
        t = line.split()
        lines.append(" ".join([*t[:7], t[8], t[7], *t[9:]]))
    (tmp_path / "r.gtsam").write_text("\n".join(lines) + "\n")
    swapped = read_gtsam_rows(tmp_path / "r.gtsam")
    assert swapped.attrs["layout"] == ["SSI1", "S1"]
    assert swapped["S1"].equals(rows["S1"]) and swapped["SSI1"].equals(rows["SSI1"])


BROKEN = [
    ("partial_last_row.gtsam", 19, "row has 12 tokens, expected 20"),
    ("non_numeric.gtsam", 6, "rel token '1.2.3' is not a number"),
    ("extra_token.gtsam", 8, "row has 21 tokens, expected 20"),
    ("not_gps.gtsam", 4, "system token 4 must be 'GPS', found GLO"),
    ("bad_prn.gtsam", 4, "prn must be 1-32, found 40"),
    ("rho_out_of_range.gtsam", 3, "rho must be within [1.8e+07, 3e+07], found 1234.5"),
    ("neither_layout_21.gtsam", 1, "row of 21 tokens matches no .gtsam layout"),
    ("metric_out_of_range.gtsam", 5, "does not fit the S1 layout detected on line 1: S1 must"),
    ("tokens_23.gtsam", 1, "row has 23 tokens; a .gtsam row has 20, a _w_ss row 21 or 22"),
    ("empty.gtsam", None, "file is empty"),
]


@pytest.mark.parametrize(("name", "line", "message"), BROKEN, ids=[b[0] for b in BROKEN])
def test_broken_rows_name_the_line(name, line, message):
    with pytest.raises(InputError, match=re.escape(message)) as info:
        read_gtsam_rows(DATA / "broken" / name)
    assert info.value.line == line and info.value.path.endswith(name)


@pytest.mark.parametrize(("name", "line", "message"), [
    ("count_gap.gtsam", 15, "count 5 follows 2"),
    ("count_not_zero_based.gtsam", 1, "count must start at 0"),
    ("two_times_in_one_count.gtsam", 2, "rows of one count must share one time"),
])
def test_table_requires_0_based_consecutive_counts(name, line, message):
    rows = read_gtsam_rows(DATA / "broken" / name)
    with pytest.raises(InputError, match=message) as info:
        gtsam_to_table(rows, AUTHORS_NOMINAL_ECEF)
    assert info.value.line == line and info.value.path.endswith(name)


def test_writer_round_trip(tmp_path):
    rows = read_gtsam_rows(DATA / "drive_S1_elevation.gtsam")
    write_gtsam(rows, tmp_path / "again.gtsam")
    expected = (DATA / "drive_S1_elevation.gtsam").read_bytes()
    assert (tmp_path / "again.gtsam").read_bytes() == expected
    again = read_gtsam_rows(tmp_path / "again.gtsam")
    assert again.equals(rows)


def test_blank_lines_inside_keep_line_numbers(tmp_path):
    lines = (DATA / "drive_base.gtsam").read_text().splitlines()
    (tmp_path / "b.gtsam").write_text("\n".join([*lines[:3], "", "   ", *lines[3:]]) + "\n")
    rows = read_gtsam_rows(tmp_path / "b.gtsam")
    assert len(rows) == 19 and rows.attrs["lines"][3] == 6
    lines[10] = lines[10].replace(" GPS ", " GAL ")
    (tmp_path / "c.gtsam").write_text("\n".join([*lines[:3], "", *lines[3:]]) + "\n")
    with pytest.raises(InputError) as info:
        read_gtsam_rows(tmp_path / "c.gtsam")
    assert info.value.line == 12


def test_table_mapping_and_reproduction_formulas():
    rows = read_gtsam_rows(DATA / "drive_S1.gtsam")
    table = gtsam_to_table(rows, AUTHORS_NOMINAL_ECEF)
    assert tuple(table.columns) == COLUMN_NAMES
    assert table.attrs["nominal"] == list(AUTHORS_NOMINAL_ECEF)
    assert table.attrs["layout"] == ["S1"] and table.attrs["time_system"] == "GPS"
    rows = rows.sort_values(["count", "prn"]).reset_index(drop=True)
    pairs = {"epoch": "count", "tow": "sow", "prn": "prn", "pseudorange": "range",
             "phase": "phase", "code_bias": "c1Del", "sat_clock": "cb", "relativity": "rel",
             "shapiro": "grav_delay", "tropo": "trop_slant", "iono": "iono_slant",
             "sat_pco": "satPC", "windup": "windup", "sat_x": "satX", "sat_y": "satY",
             "sat_z": "satZ", "snr": "S1"}
    for column, source in pairs.items():
        np.testing.assert_array_equal(table[column].to_numpy(), rows[source].to_numpy(),
                                      err_msg=column)
    assert (table["wavelength"] == GPS_L1_WAVELENGTH).all() and (table["system"] == "G").all()
    # the authors' reader quantities, rebuilt from table columns only
    sat = table[["sat_x", "sat_y", "sat_z"]].to_numpy()
    rx = table[["rx_x", "rx_y", "rx_z"]].to_numpy()
    rho_c = (np.linalg.norm(sat - rx, axis=1) - table["sat_clock"] + table["relativity"]
             + table["shapiro"] + table["tropo"] - table["iono"] - table["sat_pco"])
    expected = (rows["rho"] - rows["cb"] + rows["rel"] + rows["grav_delay"] + rows["trop_slant"]
                - rows["iono_slant"] - rows["satPC"])
    # |sat - rx| equals the file's rho to its 12 printed decimals (float64 at 2e7 m: ~4e-9 m)
    np.testing.assert_allclose(rho_c, expected, rtol=0, atol=1e-6)
    assert table.attrs["rho_max_discrepancy_m"] < 1e-6
    np.testing.assert_array_equal(table["pseudorange"] - table["code_bias"],
                                  rows["range"] - rows["c1Del"])
    np.testing.assert_array_equal(table["phase"] - 0.017 * table["windup"],
                                  rows["phase"] - 0.017 * rows["windup"])


def test_geometry_arcs_and_signal_strength():
    rows = read_gtsam_rows(DATA / "drive_SSI1.gtsam")
    table = gtsam_to_table(rows, AUTHORS_NOMINAL_ECEF)
    lat, lon, h = pymap3d.ecef2geodetic(*AUTHORS_NOMINAL_ECEF)
    az, el, _ = pymap3d.ecef2aer(table["sat_x"], table["sat_y"], table["sat_z"], lat, lon, h)
    np.testing.assert_allclose(table["elevation"], el, atol=1e-12)
    np.testing.assert_allclose(table["azimuth"], az, atol=1e-12)
    assert table["elevation"].between(10, 80).all()
    ordered = rows.sort_values(["count", "prn"])
    np.testing.assert_array_equal(table["snr"], 6.0 * ordered["SSI1"] + 3.0)
    # one arc per (prn, break_flag), numbered by first appearance; G05 breaks at count 3
    assert table.loc[table["epoch"] == 0, "arc"].tolist() == [0, 1, 2, 3, 4]
    assert table.loc[(table["prn"] == 5) & (table["epoch"] == 3), "arc"].item() == 5
    assert table["arc"].nunique() == 6


def test_wrong_nominal_point_is_flagged(caplog):
    rows = read_gtsam_rows(DATA / "drive_base.gtsam")
    shifted = np.array(AUTHORS_NOMINAL_ECEF) + 100.0
    table = gtsam_to_table(rows, shifted)
    assert table.attrs["rho_max_discrepancy_m"] > 50
    assert "is the nominal point the one the file was made about" in caplog.text


def test_table_survives_parquet(tmp_path):
    table = gtsam_to_table(read_gtsam_rows(DATA / "drive_S1.gtsam"), AUTHORS_NOMINAL_ECEF)
    write_table(table, tmp_path / "t.parquet")
    back = read_table(tmp_path / "t.parquet")
    assert back.equals(table) and back.attrs["nominal"] == list(AUTHORS_NOMINAL_ECEF)


def test_a_truncated_gzip_file_is_one_error_naming_it(tmp_path):
    import gzip

    data = gzip.compress((DATA / "drive_base.gtsam").read_bytes())
    target = tmp_path / "drive.gtsam.gz"
    target.write_bytes(data[:len(data) // 2])
    with pytest.raises(InputError, match="cannot read or decompress") as info:
        read_gtsam_rows(target)
    assert info.value.path == str(target)


def test_a_utf8_byte_order_mark_is_not_part_of_the_first_row(tmp_path):
    from bcead.io.sniff import sniff_format

    target = tmp_path / "bom.gtsam"
    target.write_bytes(b"\xef\xbb\xbf" + (DATA / "drive_base.gtsam").read_bytes())
    assert sniff_format(target) == "gtsam"
    rows = read_gtsam_rows(target)
    assert rows.equals(read_gtsam_rows(DATA / "drive_base.gtsam"))


def test_a_spelled_out_nan_is_named_not_miscounted(tmp_path):
    lines = (DATA / "drive_base.gtsam").read_text().splitlines(keepends=True)
    fields = lines[2].split()
    fields[-1] = "nan"
    lines[2] = " ".join(fields) + "\n"
    target = tmp_path / "nan.gtsam"
    target.write_text("".join(lines))
    with pytest.raises(InputError, match="token 'nan' is not a number") as info:
        read_gtsam_rows(target)
    assert info.value.line == 3
