"""smartLoc (libRSF) records: pseudoranges, ground truth, odometry, strict lines."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from bcead.errors import InputError
from bcead.io.smartloc import (
    RAW_COLUMNS,
    read_smartloc,
    read_smartloc_odometry,
    read_smartloc_truth,
)
from bcead.io.truth import read_reference

DATA = Path(__file__).parent / "data" / "io" / "smartloc"


def test_pseudoranges_values_systems_and_relative_time():
    raw = read_smartloc(DATA / "berlin_like_Input.txt")
    assert tuple(raw.columns) == RAW_COLUMNS and len(raw) == 24
    assert (raw["week"] == 0).all() and raw.attrs["time_system"] == "relative"
    assert raw.attrs["odometry_records"] == 4
    assert raw["sat"].iloc[:6].tolist() == ["G05", "G12", "R03", "E11", "C06", "S120"]
    tokens = (DATA / "berlin_like_Input.txt").read_text().splitlines()[1].split()
    first = raw.iloc[0]
    assert first.tow == float(tokens[1]) and first.pseudorange == float(tokens[2])
    assert first.pr_variance == float(tokens[3]) and first.sat_z == float(tokens[6])
    assert first.elevation == float(tokens[9]) and first.snr == float(tokens[10])
    # epochs are the groups of identical time stamps, in file order
    assert raw["tow"].unique().tolist() == [0.0, 0.20000004768372, 0.39999985694885,
                                            0.60000002384186]
    assert raw.groupby("tow").size().eq(6).all()


def test_truth_and_odometry():
    truth = read_smartloc_truth(DATA / "berlin_like_GT.txt")
    assert truth.columns.tolist() == ["week", "tow", "x", "y", "z"] and len(truth) == 4
    assert truth["x"].iloc[0] == 3785108.1107158
    assert read_reference(DATA / "berlin_like_GT.txt", fmt="smartloc").equals(truth)
    odometry = read_smartloc_odometry(DATA / "berlin_like_Input.txt")
    assert len(odometry) == 4 and odometry.records["var_vx"].eq(0.0025).all()
    with pytest.raises(InputError, match="no point3"):
        read_smartloc_truth(DATA / "berlin_like_Input.txt")


BROKEN = [
    ("unknown_record.txt", 4, "unknown record 'pseudorange4'"),
    ("old_layout_10_tokens.txt", 3, "has 10 tokens, expected 11 (the pre-2022 smartLoc layout"),
    ("non_numeric.txt", 5, "pseudorange3 pseudorange '2.1e7x' is not a finite number"),
    ("unknown_system.txt", 6, "satellite system code must be one of [1, 2, 4, 8, 16, 32], "
                              "found 3"),
    ("time_backwards.txt", 10, "pseudorange3 time stamps go backwards, found 0.1"),
    ("duplicate_satellite.txt", 4, "satellite G12 appears twice at time 0.0"),
    ("elevation_out_of_range.txt", 7, "elevation must be within [-90, 90] deg, found 95"),
    ("too_many_tokens.txt", 8, "record has 19 tokens, at most 14 expected"),
    ("odometry_only.txt", None, "no pseudorange3 (or range3) records"),
    ("empty.txt", None, "file is empty"),
]


@pytest.mark.parametrize(("name", "line", "message"), BROKEN, ids=[b[0] for b in BROKEN])
def test_broken_records_name_the_line(name, line, message):
    with pytest.raises(InputError, match=re.escape(message)) as info:
        read_smartloc(DATA / "broken" / name)
    assert info.value.line == line


def test_truth_time_must_not_go_backwards():
    with pytest.raises(InputError, match="point3 time stamps go backwards") as info:
        read_smartloc_truth(DATA / "broken" / "truth_time_backwards.txt")
    assert info.value.line == 3


def test_compressed_input(tmp_path):
    import gzip

    target = tmp_path / "in.txt.gz"
    target.write_bytes(gzip.compress((DATA / "berlin_like_Input.txt").read_bytes()))
    assert np.array_equal(read_smartloc(target)["pseudorange"],
                          read_smartloc(DATA / "berlin_like_Input.txt")["pseudorange"])


@pytest.mark.parametrize("reader", [read_smartloc, read_smartloc_truth])
def test_a_truncated_gzip_file_is_one_error_naming_it(tmp_path, reader):
    import gzip

    data = gzip.compress((DATA / "berlin_like_Input.txt").read_bytes() * 20)
    target = tmp_path / "in_Input.txt.gz"
    target.write_bytes(data[:len(data) // 2])
    with pytest.raises(InputError, match="cannot read or decompress") as info:
        reader(target)
    assert info.value.path == str(target)


def test_a_utf8_byte_order_mark_is_not_part_of_the_first_record(tmp_path):
    from bcead.io.sniff import sniff_format

    for name in ("berlin_like_Input.txt", "berlin_like_GT.txt"):
        target = tmp_path / name
        target.write_bytes(b"\xef\xbb\xbf" + (DATA / name).read_bytes())
    assert sniff_format(tmp_path / "berlin_like_Input.txt") == "smartloc"
    assert read_smartloc(tmp_path / "berlin_like_Input.txt").equals(
        read_smartloc(DATA / "berlin_like_Input.txt"))
    assert read_smartloc_truth(tmp_path / "berlin_like_GT.txt").equals(
        read_smartloc_truth(DATA / "berlin_like_GT.txt"))


def test_a_repeated_truth_time_is_rejected(tmp_path):
    lines = (DATA / "berlin_like_GT.txt").read_text().splitlines(keepends=True)
    first = next(k for k, line in enumerate(lines) if line.startswith("point3"))
    target = tmp_path / "gt.txt"
    target.write_text("".join([*lines[:first + 1], lines[first], *lines[first + 1:]]))
    with pytest.raises(InputError, match="point3 time stamps repeat") as info:
        read_smartloc_truth(target)
    assert info.value.line == first + 2


@pytest.mark.parametrize("token", ["nan", "NaN", "NA", "null"])
def test_a_spelled_out_missing_value_is_named_not_miscounted(tmp_path, token):
    lines = (DATA / "berlin_like_Input.txt").read_text().splitlines(keepends=True)
    k = next(k for k, line in enumerate(lines) if line.startswith("pseudorange3"))
    fields = lines[k].split()
    fields[2] = token
    lines[k] = " ".join(fields) + "\n"
    target = tmp_path / "input.txt"
    target.write_text("".join(lines))
    with pytest.raises(InputError, match=re.escape(f"pseudorange '{token}' is not a finite")) \
            as info:
        read_smartloc(target)
    assert info.value.line == k + 1


def test_a_record_named_like_a_missing_value_is_an_unknown_record(tmp_path):
    target = tmp_path / "input.txt"
    target.write_text((DATA / "berlin_like_Input.txt").read_text() + "NA 1 2 3\n")
    with pytest.raises(InputError, match="unknown record 'NA'"):
        read_smartloc(target)
