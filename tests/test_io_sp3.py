"""SP3 reader: real files, the georinex samples, broken cases, and fuzzed lines."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bcead.errors import InputError
from bcead.io.sp3 import PreciseOrbitData, parse_sp3_lines, read_sp3

SMALL = """#cP2017  2 14  0  0  0.00000000       2 ORBIT IGS14 HLM  IGS
## 1936 172800.00000000   900.00000000 57798 0.0000000000000
+    3   G01G02R03  0  0  0  0  0  0  0  0  0  0  0  0  0  0
++         7  7  7  0  0  0  0  0  0  0  0  0  0  0  0  0  0
%c G  cc GPS ccc cccc cccc cccc cccc ccccc ccccc ccccc ccccc
%f  1.2500000  1.025000000  0.00000000000  0.000000000000000
/* a comment
*  2017  2 14  0  0  0.00000000
PG01   9950.635414 -20205.485937 -13973.830231     49.177035  7  6  8 122
VG01  -2000.000000  10000.000000 -20000.000000      1.000000
PG02 -21716.776296  13624.376066  -5710.906483 999999.999999
PR03      0.000000      0.000000      0.000000     10.000000
*  2017  2 14  0 15  0.00000000
PG01  10950.635414 -20205.485937 -13973.830231     49.277035
PG02 -21716.776296  13624.376066  -5710.906483    476.234805
EOF
"""


def lines(text: str = SMALL) -> list[str]:
    return text.splitlines()


def test_rapid_sp3(wvu):
    sp3 = read_sp3(wvu / "shared_data" / "rapid.sp3")
    assert len(sp3.sats) == 29 and sp3.pos.shape == (96, 29, 3)
    assert sp3.interval == 900.0 and sp3.time_system == "GPS" and sp3.agency == "JPL"
    assert sp3.t[0] == 2032 * 604800 + 432000.0
    assert sp3.vel is None
    assert sp3.pos[0, 0] == pytest.approx([-5597673.185, -14133067.172, -21970110.760])
    assert sp3.clock[0, 0] == pytest.approx(-132.322485e-6)
    assert np.isfinite(sp3.pos).all()


def test_georinex_minimal_and_truncated(georinex_samples):
    minimal = read_sp3(georinex_samples / "minimal.sp3c")
    g04 = minimal.sats.index("G04")
    assert np.isnan(minimal.clock[0, g04])          # 999999.999999 marker
    assert np.isfinite(minimal.pos[0, g04]).all()
    with pytest.raises(InputError, match=r"truncated\.sp3: last epoch has no position"):
        read_sp3(georinex_samples / "truncated.sp3")


def test_small_file_units_and_markers():
    sp3 = parse_sp3_lines(lines())
    assert sp3.sats == ("G01", "G02", "R03")
    assert sp3.vel is not None
    assert sp3.vel[0, 0] == pytest.approx([-200.0, 1000.0, -2000.0])   # dm/s -> m/s
    assert sp3.clock_rate[0, 0] == pytest.approx(1e-10)
    assert np.isnan(sp3.clock[0, 1]) and np.isnan(sp3.pos[0, 2]).all()  # bad clock, zero pos
    assert np.isnan(sp3.pos[1, 2]).all()                                 # absent record
    assert sp3.pos[1, 0, 0] == pytest.approx(10950635.414)


def _replace(index: int, new: str | None) -> list[str]:
    out = lines()
    if new is None:
        del out[index]
    else:
        out[index] = new
    return out


@pytest.mark.parametrize(("content", "match"), [
    ([], "empty file"),
    (_replace(0, "#xP2017  2 14"), "first line"),
    (_replace(8, "PG01   9950.635414 -20205.4859xx -13973.830231     49.177035"),
     ":9: coordinate '-20205.4859xx'"),
    (_replace(12, "*  2017  2 13  0 15  0.00000000"), ":13: epochs must increase"),
    (_replace(12, "*  2017 13 14  0 15  0.00000000"), ":13: bad epoch"),
    (_replace(13, "PG09  10950.635414 -20205.485937 -13973.830231     49.277035"),
     ":14: satellite 'G09' is not in the header"),
    (_replace(14, "PG01  10950.635414 -20205.485937 -13973.830231     49.277035"),
     ":15: satellite 'G01' appears twice"),
    (_replace(0, "#cP2017  2 14  0  0  0.00000000       3 ORBIT IGS14 HLM  IGS"),
     "declares 3 epochs but the file holds 2"),
    (_replace(2, "+    4   G01G02R03  0  0  0  0  0  0  0  0  0  0  0  0  0  0"),
     "declares 4 satellites but lists 3"),
    (_replace(4, "%c G  cc UTC ccc cccc cccc cccc cccc ccccc ccccc ccccc ccccc"),
     "time system 'UTC'"),
    (_replace(8, "PG01   9950.635414"), ":9: record must hold"),
    (_replace(7, None), ":8: unexpected line starting .PG0. in the header"),
    (["PG01   9950.635414 -20205.485937 -13973.830231     49.177035"], ":1: first line"),
    (_replace(15, "XYZ junk"), ":16: unexpected line"),
    (_replace(14, "PG02 -21716.776296  13624.376066  -5710.906483    476.23")[:-1],
     ":15: clock '476.23' does not end in column 60"),  # cut off inside the clock, no EOF
])
def test_broken_content(content, match):
    with pytest.raises(InputError, match=match):
        parse_sp3_lines(content, source="x.sp3")


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="no such"):
        read_sp3(tmp_path / "none.sp3")


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(index=st.integers(min_value=0, max_value=15), text=st.text(max_size=90))
def test_fuzzed_line_gives_data_or_input_error(index, text):
    try:
        result = parse_sp3_lines(_replace(index, text), source="fuzz.sp3")
    except InputError as exc:
        assert str(exc).startswith("fuzz.sp3")
    else:
        assert isinstance(result, PreciseOrbitData)
        assert result.pos.shape == (len(result.t), len(result.sats), 3)


@settings(max_examples=300, deadline=None)
@given(index=st.integers(min_value=7, max_value=15), column=st.integers(0, 70),
       char=st.sampled_from(list("0123456789 .-+eEDx*PV\t")))
def test_fuzzed_character_gives_data_or_input_error(index, column, char):
    content = lines()
    line = content[index].ljust(column + 1)
    content[index] = line[:column] + char + line[column + 1:]
    try:
        result = parse_sp3_lines(content, source="fuzz.sp3")
    except InputError:
        return
    assert np.all(np.isfinite(result.t))
    finite = np.isfinite(result.pos)
    assert np.all(np.abs(result.pos[finite]) < 1e12)


def test_gzip_compressed(tmp_path, wvu):
    import gzip

    packed = tmp_path / "rapid.sp3.gz"
    packed.write_bytes(gzip.compress((wvu / "shared_data" / "rapid.sp3").read_bytes()))
    assert read_sp3(packed).pos.shape == (96, 29, 3)
