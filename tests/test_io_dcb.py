"""CODE DCB reader."""

from __future__ import annotations

import pytest

from bcead.errors import InputError
from bcead.io.dcb import read_dcb, read_dcb_files


def test_december_2018_files(wvu):
    p1c1 = read_dcb(wvu / "shared_data" / "p1c1_12.DCB")
    p1p2 = read_dcb(wvu / "shared_data" / "p1p2_12.DCB")
    assert p1c1.kind == "P1-C1" and p1p2.kind == "P1-P2"
    assert len(p1c1) == 32 and len(p1p2) == 32
    assert p1c1["G01"] == pytest.approx(1.196) and p1p2["G01"] == pytest.approx(-7.692)
    assert p1c1.receivers == {}


HEADER = """CODE'S MONTHLY GPS P1-C1 DCB SOLUTION, YEAR 2018, MONTH 12      04-JAN-19 06:46
--------------------------------------------------------------------------------

DIFFERENTIAL (P1-C1) CODE BIASES FOR SATELLITES AND RECEIVERS:

PRN / STATION NAME        VALUE (NS)  RMS (NS)
***   ****************    *****.***   *****.***
"""


def _write(tmp_path, body, header=HEADER):
    path = tmp_path / "x.DCB"
    path.write_text(header + body)
    return path


def test_station_records_are_kept_apart(tmp_path):
    body = ("G01                           1.196       0.003\n"
            "R05                          -0.300       0.010\n"
            "G    ALGO 40104M001          -1.500       0.020\n")
    dcb = read_dcb(_write(tmp_path, body))
    assert dict(dcb) == {"G01": 1.196, "R05": -0.3}
    assert dcb.receivers == {"G ALGO 40104M001": -1.5}


@pytest.mark.parametrize(("body", "header", "match"), [
    ("", HEADER, "no satellite records"),
    ("G01                           abc         0.003\n", HEADER, r"x\.DCB:8: value 'abc'"),
    ("G01                           1.0  0.0\nG01                           2.0  0.0\n", HEADER,
     "twice"),
    ("G01                           1.0  0.0\n", "SOMETHING ELSE\n***\n", "bias kind"),
    ("G01                           1.0  0.0\n", HEADER.replace("***", "###"), "ruler"),
    ("G01\n", HEADER, "record must be"),
    ("G01                           1.196       0.003\nG02                          -1.2",
     HEADER, r"x\.DCB:9: record must be"),  # cut off inside the value: -1.2 for -1.251
    ("GXX                           1.196       0.003\n", HEADER,
     r"x\.DCB:8: 'GXX' is not a satellite id"),
])
def test_broken_files(tmp_path, body, header, match):
    with pytest.raises(InputError, match=match):
        read_dcb(_write(tmp_path, body, header))


def test_empty_file(tmp_path):
    path = tmp_path / "e.DCB"
    path.write_text("")
    with pytest.raises(InputError, match="empty"):
        read_dcb(path)


def test_compressed_and_missing(tmp_path, wvu):
    import gzip

    packed = tmp_path / "P1C11812.DCB.gz"
    packed.write_bytes(gzip.compress((wvu / "shared_data" / "p1c1_12.DCB").read_bytes()))
    assert read_dcb(packed)["G32"] == pytest.approx(1.521)
    with pytest.raises(InputError, match="no such"):
        read_dcb(tmp_path / "none.DCB")
    binary = tmp_path / "bin.DCB"
    binary.write_bytes(bytes(range(256)))
    with pytest.raises(InputError):
        read_dcb(binary)


def test_two_files_of_one_kind_are_rejected(tmp_path):
    first = _write(tmp_path, "G01                           1.196       0.003\n")
    second = tmp_path / "y.DCB"
    second.write_text(first.read_text())
    assert [t.kind for t in read_dcb_files([first])] == ["P1-C1"]
    with pytest.raises(InputError, match=f"a second P1-C1 DCB file .the first is {first}") as info:
        read_dcb_files([first, second])
    assert info.value.path == str(second)
