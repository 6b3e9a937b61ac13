"""Reference trajectories: the real WVU truth files and strict `sow X Y Z` rows."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from bcead.errors import InputError
from bcead.io.truth import read_reference

# rows and first/last sow of the three drives ([DATA] truth/drive_1.xyz)
DRIVES = {1: (10711, 498031.49453, 499240.7), 2: (14488, 499423.7052, 501160.0),
          3: (15246, 501199.50344, 502970.8)}


@pytest.mark.parametrize("drive", [1, 2, 3])
def test_real_truth_files(wvu, drive):
    truth = read_reference(wvu / "truth" / f"drive_{drive}.xyz")
    rows, first, last = DRIVES[drive]
    assert truth.columns.tolist() == ["tow", "x", "y", "z"] and len(truth) == rows
    assert truth["tow"].iloc[0] == first and truth["tow"].iloc[-1] == last
    assert np.all(np.diff(truth["tow"]) > 0)


def test_values_match_the_text(wvu):
    truth = read_reference(wvu / "truth" / "drive_1.xyz")
    first = (wvu / "truth" / "drive_1.xyz").read_text().split("\n")[0].split()
    assert truth.iloc[0].tolist() == [float(t) for t in first]


@pytest.mark.parametrize(("text", "line", "message"), [
    ("1 6378137 0 0\n2 6378137 0\n", 2, "expected 4 finite numbers"),
    ("1 6378137 0 0\n2 6378137 0 0 9\n", 2, "expected 4 numbers 'sow X Y Z', found 5"),
    ("1 6378137 0 0 9\n", 1, "expected 4 numbers 'sow X Y Z', found 5"),
    ("1 6378137 0 0\n2 6378137 0 zero\n", 2, "found '2 6378137 0 zero'"),
    ("2 6378137 0 0\n1 6378137 0 0\n", 2, "time does not increase"),
    ("1 0 0 0\n", 1, "ECEF radius outside"),
    ("700000 6378137 0 0\n", 1, "sow must be within [0, 604800)"),
    ("\n\n", None, "no rows"),
    ("", None, "file is empty"),
])
def test_bad_rows(tmp_path, text, line, message):
    path = tmp_path / "t.xyz"
    path.write_text(text)
    with pytest.raises(InputError, match=re.escape(message)) as info:
        read_reference(path)
    assert info.value.line == line


def test_unknown_format(tmp_path):
    with pytest.raises(InputError, match="not 'xyz' or 'smartloc'"):
        read_reference(tmp_path / "x", fmt="csv")


def _cut(text: str, keep_last: int) -> str:
    """``text`` (lines with line ends) with its last line cut to ``keep_last`` characters."""
    lines = text.splitlines()
    return "\n".join([*lines[:-1], lines[-1][:keep_last]])


def test_a_last_line_cut_off_is_rejected_and_a_complete_one_without_line_end_is_not(wvu,
                                                                                     tmp_path):
    real = (wvu / "truth" / "drive_1.xyz").read_text().splitlines()[:50]
    text = "\n".join(real) + "\n"
    path = tmp_path / "t.xyz"
    path.write_text(text.rstrip("\n"))            # complete, only the final line end missing
    assert len(read_reference(path)) == 50
    for keep in (len(real[-1]) - 2, len(real[-1]) - 6, real[-1].rindex(" ")):
        path.write_text(_cut(text, keep))
        with pytest.raises(InputError, match=r"no line end .* the file looks cut off") as info:
            read_reference(path)
        assert info.value.line == 50 and info.value.path == str(path)


def test_a_smartloc_truth_cut_between_fields_is_rejected(tmp_path):
    source = Path(__file__).parent / "data" / "io" / "smartloc" / "berlin_like_GT.txt"
    with open(source, encoding="ascii") as handle:
        text = handle.read().rstrip() + "\n"
    lines = text.splitlines()
    path = tmp_path / "gt.txt"
    path.write_text(_cut(text, lines[-1].index(" 0 ") + 1))
    with pytest.raises(InputError, match="field") as info:
        read_reference(path, fmt="smartloc")
    assert info.value.line == len(lines)


def test_a_truncated_gzip_reference_is_one_error_naming_it(tmp_path):
    import gzip

    rows = "".join(f"{k} 6378137.0 0.0 0.0\n" for k in range(2000))
    data = gzip.compress(rows.encode())
    target = tmp_path / "ref.xyz.gz"
    target.write_bytes(data[:len(data) // 2])
    with pytest.raises(InputError, match="cannot read or decompress") as info:
        read_reference(target)
    assert info.value.path == str(target)


def test_a_utf8_byte_order_mark_is_not_part_of_the_first_row(tmp_path):
    path = tmp_path / "bom.xyz"
    path.write_bytes(b"\xef\xbb\xbf1 6378137.0 0.0 0.0\n2 6378137.0 0.0 0.0\n2 x 0 0\n")
    with pytest.raises(InputError, match="found '2 x 0 0'") as info:
        read_reference(path)  # the bad row is found, not the first one
    assert info.value.line == 3
    path.write_bytes(b"\xef\xbb\xbf1 6378137.0 0.0 0.0\n2 6378137.0 0.0 0.0\n")
    assert read_reference(path)["tow"].tolist() == [1.0, 2.0]
