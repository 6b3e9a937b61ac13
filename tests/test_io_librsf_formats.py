"""libRSF's urban datasets: smartLoc, smartLoc-RTKLIB, Chemnitz City (range3, no C/N0) and
UrbanNav (a zip of an Input and a GT member, imu records, six systems), on small generated files."""

from __future__ import annotations

import logging
import re
import zipfile

import numpy as np
import pytest
from librsf_files import SATELLITES, drive, pseudorange_lines, truth_lines, write, write_zip

from bcead.cli import main
from bcead.errors import InputError
from bcead.files.compressed import zip_member
from bcead.io.smartloc import RAW_COLUMNS, read_smartloc, read_smartloc_truth
from bcead.io.sniff import sniff_format
from bcead.io.truth import read_reference
from bcead.model.build import complete_smartloc

FORMATS = {  # dataset -> (pseudorange record, C/N0 recorded, other sensor record, systems)
    "smartLoc": ("pseudorange3", True, "odom3", "GR"),
    "smartLoc-RTKLIB": ("pseudorange3", True, "odom3", "GR"),
    "Chemnitz City": ("range3", False, "odom3", "G"),
    "UrbanNav": ("pseudorange3", True, "imu", "GREJCS"),
}


def _files(tmp_path, dataset, speed_m_s=5.0):
    record, cn0, other, systems = FORMATS[dataset]
    d = drive(systems=systems, speed_m_s=speed_m_s)
    lines, truth = pseudorange_lines(d, record, cn0, other), truth_lines(d)
    if dataset == "UrbanNav":
        archive = write_zip(tmp_path / "UrbanNav_HK_Test.zip", {
            "UrbanNav_HK_Test/UrbanNav_HK_Test_Input.txt": lines,
            "UrbanNav_HK_Test/UrbanNav_HK_Test_GT.txt": truth, "UrbanNav_HK_Test/": []})
        return d, archive, archive
    stem = tmp_path / dataset.replace(" ", "_")
    return d, write(stem.with_name(stem.name + "_Input.txt"), lines), write(
        stem.with_name(stem.name + "_GT.txt"), truth)


@pytest.mark.parametrize("dataset", list(FORMATS))
def test_each_format_is_read_and_recovers_the_drive(tmp_path, dataset):
    d, obs, reference = _files(tmp_path, dataset)
    _, cn0, other, systems = FORMATS[dataset]
    raw = read_smartloc(obs)
    sats = [s for s in SATELLITES if s[0] in systems]
    assert tuple(raw.columns) == RAW_COLUMNS and len(raw) == len(d.times) * len(sats)
    assert sorted(raw["system"].unique()) == sorted(systems)
    if other == "odom3":  # kept with the table (bcead.odometry), not skipped
        assert raw.attrs["skipped_records"] == {}
        assert raw.attrs["odometry_records"] == len(d.times)
    else:
        assert raw.attrs["skipped_records"] == {other: len(d.times)}
    if cn0:
        assert raw["snr"].iloc[:len(sats)].tolist() == [s[4] for s in sats]
    else:  # Chemnitz City: "no CNR recorded", 0 in the file
        assert raw["snr"].isna().all()
    assert sniff_format(obs) == "smartloc"
    truth = read_reference(reference, fmt="smartloc")
    assert np.allclose(truth[["x", "y", "z"]].to_numpy(), d.positions, atol=1e-6)
    table = complete_smartloc(raw)
    rx = table.groupby("epoch")[["rx_x", "rx_y", "rx_z"]].first().to_numpy()
    assert np.abs(rx - d.positions).max() < 1e-3


def test_a_zip_serves_as_observations_and_reference_end_to_end(tmp_path):
    # at rest, so that the random walk between epochs cannot shrink the motion
    d, archive, _ = _files(tmp_path, "UrbanNav", speed_m_s=0.0)
    table, trajectory = tmp_path / "t.parquet", tmp_path / "l2.csv"
    summary = tmp_path / "s.json"
    assert main(["observations", "--obs", str(archive), "--out", str(table)]) == 0
    assert main(["estimate", str(table), "--estimator", "l2", "--out", str(trajectory)]) == 0
    assert main(["evaluate", str(trajectory), "--reference", str(archive), "--reference-format",
                 "smartloc", "--out", str(tmp_path / "e.parquet"), "--summary",
                 str(summary)]) == 0
    import json

    stats = json.loads(summary.read_text())
    assert stats["n_matched"] == len(d.times) and stats["max"] < 0.01


def test_imu_and_other_sensor_records_are_counted_in_the_log(tmp_path, caplog):
    d = drive(systems="GE")
    lines = pseudorange_lines(d, other="imu")
    lines.insert(3, "pressure 0.1 1013.2 0.5")
    path = write(tmp_path / "x_Input.txt", lines)
    with caplog.at_level(logging.INFO, logger="bcead.io.smartloc"):
        raw = read_smartloc(path)
    assert raw.attrs["skipped_records"] == {"imu": len(d.times), "pressure": 1}
    assert f"skipped {len(d.times)} imu, 1 pressure non-GNSS records" in caplog.text


def _zip(tmp_path, names):
    return write_zip(tmp_path / "a.zip", {name: ["point3 0 1 2 3 0 0 0 0 0 0 0 0 0"]
                                          for name in names})


@pytest.mark.parametrize(("names", "hint", "message"), [
    (["a/readme.txt", "a/LICENSE.txt"], "Input",
     "holds 0 files whose name contains 'Input' among its members ['a/readme.txt', "
     "'a/LICENSE.txt']"),
    (["x_Input.txt", "y_Input.txt", "x_GT.txt"], "Input",
     "holds 2 files whose name contains 'Input' among its members"),
    (["x_Input.txt", "x_GT.txt"], None, "holds 2 files ['x_Input.txt', 'x_GT.txt'], expected one"),
    (["dir/"], "GT", "zip archive holds no file"),
])
def test_zip_member_discovery_errors_name_the_members(tmp_path, names, hint, message):
    archive = _zip(tmp_path, names)
    with pytest.raises(InputError, match=re.escape(message)) as info:
        zip_member(archive, hint)
    assert str(info.value).startswith(str(archive))


def test_zip_members_chosen_by_role_and_single_member_zips(tmp_path):
    archive = _zip(tmp_path, ["d/x_Input.txt", "d/x_GT.txt", "__MACOSX/d/._x_GT.txt"])
    assert zip_member(archive, "Input") == "d/x_Input.txt"
    assert zip_member(archive, "GT") == "d/x_GT.txt"
    single = _zip(tmp_path, ["anything.txt"])
    assert zip_member(single, "Input") == "anything.txt"
    assert len(read_smartloc_truth(single)) == 1
    with pytest.raises(InputError, match="no pseudorange3"):
        read_smartloc(single)


def test_a_zip_without_an_input_member_fails_in_the_cli(tmp_path, capsys):
    archive = _zip(tmp_path, ["x_GT.txt", "readme.txt"])
    assert main(["observations", "--obs", str(archive), "--format", "smartloc",
                 "--out", str(tmp_path / "t.parquet")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "'Input' among its members ['x_GT.txt', 'readme.txt']" in err
    broken = tmp_path / "b.zip"
    broken.write_bytes(b"PK\x03\x04 truncated")
    with pytest.raises(InputError, match="cannot read the zip archive"):
        read_smartloc(broken)
    assert not zipfile.is_zipfile(broken)


@pytest.mark.parametrize(("line", "message"), [
    ("range3 0 2.1e7 4 1e7 1e7 1e7 5 30", "range3 record has 9 tokens, expected 11 (the 2018 "
                                          "Chemnitz City layout"),
    ("range3 0 2.1e7 4 1e7 1e7 1e7 5 1 30", "range3 record has 10 tokens, expected 11"),
    ("range3 0 2.1e7 4 1e7 1e7 1e7 5 3 30 0", "satellite system code must be one of"),
    ("imu 0 1 2 3 4 5 6 7 8 9 10 11 12 13 14", "record has 16 tokens, at most 14 expected"),
    ("gt3 0 3785108 899901 5037234", "unknown record 'gt3'"),
])
def test_malformed_chemnitz_and_urbannav_lines_name_their_line(tmp_path, line, message):
    lines = pseudorange_lines(drive(epochs=2, systems="G"), "range3", cn0=False)
    lines.insert(4, line)
    path = write(tmp_path / "Chemnitz_Input.txt", lines)
    with pytest.raises(InputError, match=re.escape(message)) as info:
        read_smartloc(path)
    assert info.value.line == 5


def test_malformed_line_inside_a_zip_names_the_archive_and_line(tmp_path):
    lines = pseudorange_lines(drive(epochs=2, systems="GC"), other="imu")
    lines[6] = lines[6].replace(" 32 ", " 64 ")  # BeiDou C06
    archive = write_zip(tmp_path / "u.zip", {"u_Input.txt": lines, "u_GT.txt": ["x"]})
    with pytest.raises(InputError, match="satellite system code must be one of") as info:
        read_smartloc(archive)
    assert info.value.line == 7 and str(info.value).startswith(str(archive))
