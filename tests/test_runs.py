"""The run files (bcead.runs): the trajectory CSV (good rows load, bad ones name file, line and
field), and each writer read back by its reader with the same bytes every time."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

from bcead import runs
from bcead.errors import InputError
from bcead.runs import read_trajectory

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
    (HEADER + "2032,1.0,1,2,3,0\n2032,2.0,1,2,3,0\n2032,2.0,1,2,3,0\n", "time repeats", 4),
    (HEADER + "2032,5.0,1,2,3,0\n2031,9.0,1,2,3,0\n", "time goes back to week 2031", 3),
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


def _trajectory() -> pd.DataFrame:
    return pd.DataFrame({"week": [2032, 2032], "tow": [498031.5, 498031.6],
                         "x": [1.23456, 1.5], "y": [2.0, 2.5], "z": [3.0, 3.5],
                         "clock": [4.0, np.float64(4.5)], "lat_deg": [39.5, 39.5],
                         "lon_deg": [-79.25, -79.25], "height_m": [300.0, 300.5],
                         "sd_horizontal_m": [0.25, 0.5]})


def test_the_trajectory_is_written_as_its_spec_says_and_read_back(tmp_path):
    path = tmp_path / "t.csv"
    runs.write_trajectory(_trajectory(), path)
    lines = path.read_text().splitlines()
    assert lines[0] == ",".join(c.name for c in runs.TRAJECTORY) == \
        HEADER.strip() + ",lat_deg,lon_deg,height_m,sd_horizontal_m"
    assert lines[1] == ("2032,498031.500000,1.2346,2.0000,3.0000,4.0000,39.500000000,"
                        "-79.250000000,300.0000,0.2500")
    back = read_trajectory(path)
    assert back["x"].tolist() == [1.2346, 1.5] and back["week"].dtype == "int64"


def test_diagnostics_json_is_sanitised_and_rounded(tmp_path):
    doc = {"history": [{"cost": np.float64(1 / 3), "ok": np.bool_(True), "n": np.int64(3),
                        "bad": float("nan"), "means": np.array([[1.0, 2.0]])}]}
    path = tmp_path / "d.json"
    runs.write_diagnostics(path, doc)
    text = path.read_text()
    assert json.loads(text) == {"history": [{"bad": None, "cost": 0.3333333333, "n": 3,
                                             "means": [[1.0, 2.0]], "ok": True}]}
    assert runs.read_diagnostics(path)["history"][0]["n"] == 3


def test_errors_carry_their_summary_and_measurements_only_their_data(tmp_path):
    errors = pd.DataFrame({"week": [1], "tow": [0.5], "horizontal": [2.0]})
    summary = {"median": 2.0, "variance": float("nan")}
    runs.write_errors(errors, tmp_path / "e.parquet", summary)
    meta = pq.read_schema(tmp_path / "e.parquet").metadata
    assert json.loads(meta[b"bcead.summary"]) == {"median": 2.0, "variance": None}
    assert runs.read_errors(tmp_path / "e.parquet", ("horizontal",))["horizontal"].tolist() == [2.0]
    runs.write_summary(tmp_path / "s.json", summary)
    assert runs.read_summary(tmp_path / "s.json") == {"median": 2.0, "variance": None}
    measurements = pd.DataFrame({c: [1.0] for c in runs.MEASUREMENTS})
    runs.write_measurements(measurements, tmp_path / "m.parquet")
    assert not pq.read_schema(tmp_path / "m.parquet").metadata  # no pandas metadata
    first = (tmp_path / "m.parquet").read_bytes()
    runs.write_measurements(measurements, tmp_path / "m.parquet")
    assert (tmp_path / "m.parquet").read_bytes() == first


def test_every_reader_of_the_measurements_asks_for_columns_the_spec_has():
    from bcead.report.partitions import MEASUREMENT_COLUMNS
    from bcead.report.residual_figures import RESIDUAL_COLUMNS

    assert set(MEASUREMENT_COLUMNS) | set(RESIDUAL_COLUMNS) <= set(runs.MEASUREMENTS)
    with pytest.raises(ValueError, match="columns"):
        runs.write_measurements(pd.DataFrame({"weight": [1.0]}), "never-written.parquet")
