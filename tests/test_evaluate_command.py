"""``bcead evaluate`` end to end on the real WVU reference, and its error handling."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pymap3d
import pytest

from bcead.evaluate import match
from bcead.evaluate.enu import origin_from_ecef


def _bcead(*args):
    return subprocess.run([sys.executable, "-m", "bcead.cli", "evaluate", *map(str, args)],
                          capture_output=True, text=True)


@pytest.fixture()
def drive(wvu, tmp_path):
    """The first 2000 rows of drive 1's truth and an estimate 1 m east, 2 m north of it."""
    truth = np.loadtxt(wvu / "truth" / "drive_1.xyz", max_rows=2000)
    ref = tmp_path / "truth.xyz"
    np.savetxt(ref, truth, fmt="%.5f %.4f %.4f %.4f")
    origin = origin_from_ecef(truth[0, 1:])
    e, n, u = pymap3d.ecef2enu(*truth[:, 1:].T, origin.lat, origin.lon, origin.height)
    x, y, z = pymap3d.enu2ecef(e + 1.0, n + 2.0, u, origin.lat, origin.lon, origin.height)
    traj = tmp_path / "traj.csv"
    pd.DataFrame({"week": 2032, "tow": truth[::2, 0] + 0.003, "x": x[::2], "y": y[::2],
                  "z": z[::2], "clock": 0.0}).to_csv(traj, index=False, float_format="%.6f")
    return ref, traj


def test_evaluate_writes_errors_and_summary(drive, tmp_path):
    ref, traj = drive
    out, summary = tmp_path / "e.parquet", tmp_path / "s.json"
    run = _bcead(traj, "--reference", ref, "--out", out, "--summary", summary)
    assert run.returncode == 0, run.stderr
    stats = json.loads(summary.read_text())
    assert stats["n_matched"] == 1000 and stats["n_reference"] == 2000
    assert stats["median"] == pytest.approx(np.sqrt(5.0), abs=1e-5)
    assert stats["tolerance_s"] == 0.01 and stats["time_base"] == "seconds-of-week"
    errors = pq.read_table(out).to_pandas()
    assert len(errors) == 1000 and np.allclose(errors["dt"], 0.003, atol=1e-6)
    assert b"bcead.summary" in pq.read_schema(out).metadata


def test_tolerance_option(drive, tmp_path):
    ref, traj = drive
    run = _bcead(traj, "--reference", ref, "--tolerance", "0.002", "--out", tmp_path / "e.pq",
                 "--summary", tmp_path / "s.json")
    assert run.returncode == 2 and "no estimate epoch lies within 0.002 s" in run.stderr
    assert not (tmp_path / "e.pq").exists() and not (tmp_path / "s.json").exists()


def test_bad_trajectory_is_one_line_error_and_no_output(drive, tmp_path):
    ref, _ = drive
    bad = tmp_path / "bad.csv"
    bad.write_text("week,tow,x,y,z,clock\n2032,498031.5,1,2,nan,0\n")
    run = _bcead(bad, "--reference", ref, "--out", tmp_path / "e.pq", "--summary",
                 tmp_path / "s.json")
    assert run.returncode == 2
    assert run.stderr.strip() == (f"bcead: error: {bad}:2: column 'z' has the non-numeric or "
                                  "non-finite value 'nan'")
    assert not list(tmp_path.glob("e.pq*")) and not (tmp_path / "s.json").exists()


def test_command_modules_stay_light_to_import():
    code = ("import sys; import bcead.commands.evaluate, bcead.commands.report, "
            "bcead.commands.compare; print(sorted(m for m in ('matplotlib', 'pandas', "
            "'pyarrow', 'pymap3d') if m in sys.modules))")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert run.stdout.strip() == "[]"


def test_default_tolerance_is_the_library_one():
    from bcead.commands.evaluate import DEFAULT_TOLERANCE_S

    assert DEFAULT_TOLERANCE_S == match.DEFAULT_TOLERANCE_S


def test_a_static_reference_scores_every_epoch(drive, tmp_path):
    """A receiver at rest about the first truth point, 1 m east and 2 m north of it."""
    ref, _ = drive
    truth = np.loadtxt(ref, max_rows=1)
    origin = origin_from_ecef(truth[1:])
    tow = 498031.0 + np.arange(300.0)
    x, y, z = pymap3d.enu2ecef(np.full(300, 1.0), np.full(300, 2.0), np.zeros(300), origin.lat,
                               origin.lon, origin.height)
    traj = tmp_path / "station.csv"
    pd.DataFrame({"week": 2032, "tow": tow, "x": x, "y": y, "z": z, "clock": 0.0}).to_csv(
        traj, index=False, float_format="%.6f")
    out, summary = tmp_path / "e.parquet", tmp_path / "s.json"
    point = ",".join(f"{v:.4f}" for v in truth[1:])
    run = _bcead(traj, "--static-reference", point, "--out", out, "--summary", summary)
    assert run.returncode == 0 and "WARNING" not in run.stderr, run.stderr
    stats = json.loads(summary.read_text())
    assert (stats["n_matched"], stats["n_reference"], stats["matched_share"]) == (300, 1, 1.0)
    assert stats["time_base"] == "static" and stats["reference_format"] == "static"
    assert stats["median"] == pytest.approx(np.sqrt(5.0), abs=1e-5)
    errors = pq.read_table(out).to_pandas()
    assert np.array_equal(errors["ref_tow"], tow) and np.all(errors["dt"] == 0.0)


def test_a_reference_matching_few_epochs_is_warned_about_with_counts(drive, tmp_path):
    ref, traj = drive
    one = tmp_path / "one.xyz"
    one.write_text(ref.read_text().splitlines()[0] + "\n")
    run = _bcead(traj, "--reference", one, "--out", tmp_path / "e.pq", "--summary",
                 tmp_path / "s.json")
    assert run.returncode == 0, run.stderr
    warning = [line for line in run.stderr.splitlines() if "WARNING" in line]
    assert len(warning) == 1
    assert "matches only 1 of 1000 estimate epochs (0.1 %, under 90 %)" in warning[0]
    assert "--static-reference" in warning[0]
    assert json.loads((tmp_path / "s.json").read_text())["matched_share"] == 0.001


@pytest.mark.parametrize(("args", "message"), [
    (("--static-reference", "1,2"), "--static-reference '1,2': expected three ECEF"),
    (("--static-reference", "1,2,3"), "ECEF radius 4 m is outside"),
    ((), "give the reference: --reference FILE or --static-reference X,Y,Z"),
    (("--reference", "REF", "--static-reference", "1,2,3"), "(one of them)"),
])
def test_bad_static_references_are_one_line_errors(drive, tmp_path, args, message):
    ref, traj = drive
    args = [ref if a == "REF" else a for a in args]
    run = _bcead(traj, *args, "--out", tmp_path / "e.pq", "--summary", tmp_path / "s.json")
    assert run.returncode == 2 and message in run.stderr and len(run.stderr.splitlines()) == 1
    assert not (tmp_path / "s.json").exists()
