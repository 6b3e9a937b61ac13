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
