"""Reading the estimators' trajectory CSV: good rows load, bad ones name file, line and field."""

from __future__ import annotations

import pytest

from bcead.errors import InputError
from bcead.evaluate.trajectory import read_trajectory

HEADER = "week,tow,x,y,z,clock\n"


def test_reads_rows(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text(HEADER + "2032,498031.5,1.0,2.0,3.0,4.0\n2032,498031.6,1.5,2.5,3.5,4.5\n")
    frame = read_trajectory(path)
    assert frame["week"].dtype == "int64" and len(frame) == 2
    assert frame["x"].tolist() == [1.0, 1.5]


@pytest.mark.parametrize(("text", "match", "line"), [
    ("", "empty file", None),
    (HEADER, "no trajectory rows", None),
    ("week,tow,x,y\n1,2,3,4\n", "no column 'z'", 1),
    (HEADER + "2032,1.0,1,2,3,0\n2032,abc,1,2,3,0\n", "'tow'", 3),
    (HEADER + "2032,1.0,1,2,inf,0\n", "'z'", 2),
    (HEADER + "2032.5,1.0,1,2,3,0\n", "integers", 2),
])
def test_bad_files_are_rejected(tmp_path, text, match, line):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(InputError, match=match) as info:
        read_trajectory(path)
    assert info.value.path == str(path) and info.value.line == line


def test_a_last_row_cut_off_is_rejected(tmp_path):
    rows = HEADER + "2032,498031.500000,1.0000,2.0000,3.0000,4.0000\n" \
        "2032,498031.600000,1.5000,2.5000,3.5000,4.5000\n"
    path = tmp_path / "t.csv"
    path.write_text(rows.rstrip("\n"))
    assert len(read_trajectory(path)) == 2        # only the final line end missing: complete
    path.write_text(rows[:-3])
    with pytest.raises(InputError, match="field 6 has 2 decimal") as info:
        read_trajectory(path)
    assert info.value.line == 3
