"""A user's own files, by configuration only, through the same kinds as the paper's collects.

The `all` and `smartloc` targets read the public files of kinds `wvu-rinex`, `wvu-gtsam` and
`smartloc`, which cannot be downloaded here. This test writes the embedded demo scenario as such
files (RINEX + navigation + reference, read as kind `rinex`, a user's own RINEX; the authors'
`_w_ss.gtsam` layout; and a smartLoc input / ground-truth pair made from the demo's observation
table), declares them in a copy of the config
as local paths, exactly as config/README.md tells a user to, and runs every rule on them; with
them the test overlay's dataset `smartloc_part1_embedded` (target `embedded`), whose files are
the real recording embedded in the package: no download, no mirror.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from bcead.cli import main
from bcead.constants import C_LIGHT
from bcead.model.geometry import sagnac_rotate
from bcead.obs import code_correction, read_table
from bcead.replay.scenario import NOMINAL

pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
SNAKEMAKE = str(BIN / "snakemake") if (BIN / "snakemake").exists() else "snakemake"
ESTIMATORS = ("l2", "dcs", "mm", "bce", "bce-ad")
SMARTLOC_SYSTEM = {"G": 1, "R": 4, "E": 8}
EMBEDDED = "smartloc_part1_embedded"
EMBEDDED_RTK = "smartloc_rtk_part1_embedded"  # RTKLIB preprocessing, constant velocity


def write_smartloc(table, truth: np.ndarray, input_path: Path, truth_path: Path) -> None:
    """smartLoc ``pseudorange3`` / ``point3`` files of an observation table (relative time)."""
    t0 = truth[0, 0]
    rx = table[["rx_x", "rx_y", "rx_z"]].to_numpy()
    sat = table[["sat_x", "sat_y", "sat_z"]].to_numpy()
    tau = np.linalg.norm(sat - rx, axis=1) / C_LIGHT
    sat_tx = sagnac_rotate(sat, -tau)            # smartLoc: satellites in the transmit-time frame
    corrected = table["pseudorange"].to_numpy() - code_correction(table)
    lines = [f"pseudorange3 {t - t0:.3f} {rho:.4f} 25.0 {x:.4f} {y:.4f} {z:.4f} {prn} "
             f"{SMARTLOC_SYSTEM[system]} {el:.3f} {cn0:.2f}"
             for t, rho, (x, y, z), prn, system, el, cn0 in zip(
                 table["tow"], corrected, sat_tx, table["prn"], table["system"],
                 table["elevation"], table["snr"], strict=True)]
    input_path.write_text("\n".join(lines) + "\n")
    zeros = " ".join(["0"] * 9)
    truth_path.write_text("".join(f"point3 {t - t0:.3f} {x:.4f} {y:.4f} {z:.4f} {zeros}\n"
                                  for t, x, y, z in truth))


def write_static_station(folder: Path) -> list[float]:
    """10 minutes at 1 s of a dual-frequency receiver at rest at the demo's first point
    (``bcead simulate --dual-frequency`` over a constant reference, C1 P1 P2 L1 L2 and no S1,
    as many station files), written as ``station.19O``; its position."""
    first = np.loadtxt(folder / "demo.xyz", max_rows=1)
    rows = "".join(f"{first[0] + k:.5f} {first[1]:.4f} {first[2]:.4f} {first[3]:.4f}\n"
                   for k in range(600))
    (folder / "station_truth.xyz").write_text(rows)
    assert main(["simulate", "--reference", str(folder / "station_truth.xyz"), "--nav",
                 str(folder / "demo.18n"), "--seed", "4", "--variant", "hq", "--dual-frequency",
                 "--signal-strength", "ssi", "--out", str(folder / "station.19O")]) == 0
    (folder / "station_truth.xyz").unlink()           # scored by its position alone
    return [float(v) for v in first[1:]]


@pytest.fixture(scope="module")
def user_run(tmp_path_factory):
    """Write the demo as user files, declare three datasets, run their target once."""
    workdir = tmp_path_factory.mktemp("user-datasets")
    shutil.copytree(REPO / "config", workdir / "config")
    mine = workdir / "mydata"
    mine.mkdir()
    assert main(["simulate", "--demo", "--seed", "5", "--out", str(mine / "demo.19O"),
                 "--nav-out", str(mine / "demo.18n"), "--reference-out", str(mine / "demo.xyz"),
                 "--gtsam-ss", str(mine / "demo_w_ss.gtsam")]) == 0
    assert main(["observations", "--obs", str(mine / "demo.19O"), "--nav",
                 str(mine / "demo.18n"), "--out", str(mine / "table.parquet")]) == 0
    write_smartloc(read_table(mine / "table.parquet"), np.loadtxt(mine / "demo.xyz"),
                   mine / "demo_smartloc_Input.txt", mine / "demo_smartloc_GT.txt")
    station = write_static_station(mine)
    datasets = {
        "demo_as_rinex": {"kind": "rinex", "title": "Demo written as a user's RINEX",
                          "files": {"obs": "mydata/demo.19O", "nav": "mydata/demo.18n",
                                    "reference": "mydata/demo.xyz"},
                          "mode": "standard"},
        "demo_as_gtsam": {"kind": "wvu-gtsam", "title": "Demo in the authors' _w_ss layout",
                          "files": {"obs": "mydata/demo_w_ss.gtsam",
                                    "reference": "mydata/demo.xyz"},
                          "nominal": [float(v) for v in NOMINAL], "mode": "paper",
                          "settings": {"preset": "authors"}},
        "demo_as_smartloc": {"kind": "smartloc", "title": "Demo written as smartLoc files",
                             "files": {"obs": "mydata/demo_smartloc_Input.txt",
                                       "reference": "mydata/demo_smartloc_GT.txt"},
                             "reference_format": "smartloc", "mode": "standard"},
        "station_static": {"kind": "rinex", "title": "A dual-frequency static station",
                           "files": {"obs": "mydata/station.19O", "nav": "mydata/demo.18n"},
                           "static_reference": station, "table": {"iono": "iono_free"},
                           "mode": "standard"},
    }
    for entry in datasets.values():
        entry["estimators"] = ["paper"]  # the paper's five: every rule, in less time
    path = workdir / "config" / "config.yaml"
    config = yaml.safe_load(path.read_text())
    config["datasets"].update(datasets)
    config["targets"]["mine"] = list(datasets)
    path.write_text(yaml.safe_dump(config, sort_keys=False))
    env = {**os.environ, "PATH": f"{BIN}{os.pathsep}{os.environ.get('PATH', '')}",
           "MPLBACKEND": "Agg"}
    run = subprocess.run([SNAKEMAKE, "mine", "embedded", "--cores", "2", "-s",
                          str(REPO / "Snakefile"),
                          "--directory", str(workdir), "--configfile", str(path),
                          str(workdir / "config" / "test" / "config.yaml")],
                         capture_output=True, text=True, env=env, cwd=workdir)
    assert run.returncode == 0, (run.stdout + run.stderr)[-6000:]
    return workdir, {**datasets, EMBEDDED: {"kind": "smartloc"},
                     EMBEDDED_RTK: {"kind": "smartloc-rtk"}}


def test_every_kind_runs_every_rule_from_local_files(user_run):
    workdir, datasets = user_run
    assert not (workdir / "data").exists()       # local files are used as they are
    for name in datasets:
        for est in ESTIMATORS:
            assert (workdir / f"resources/estimates/{name}/{est}.csv").is_file(), (name, est)
        folder = next((workdir / "results").glob(f"*/{name}"))
        for stem in ("stats", "stats_extra", "features"):
            assert (folder / f"{stem}_{name}.md").is_file(), (name, stem)
        for figure in ("boxplot", "trace", "partitions", "domains", "error_time", "error_cdf",
                       "residuals"):
            assert (folder / f"{figure}_{name}.png").is_file(), (name, figure)


def test_a_users_rinex_lands_in_its_own_group_with_neutral_labels(user_run):
    workdir, _ = user_run
    folder = workdir / "results" / "rinex" / "demo_as_rinex"
    assert (folder / "trace_demo_as_rinex.csv").is_file()
    assert not (workdir / "results" / "wvu" / "demo_as_rinex").exists()
    trace = (folder / "trace_demo_as_rinex.csv").read_text().splitlines()
    assert trace[1].startswith("reference,") and float(trace[1].split(",")[-1]) > 100.0
    codes = (folder / "code_errors_demo_as_rinex.md").read_text()
    assert "std. dev., 10-s mean" in codes           # the demo's 10 Hz: a 10-s window


@pytest.mark.parametrize(("name", "limit_m", "epochs"), [
    ("demo_as_rinex", 5.0, 1000), ("demo_as_gtsam", 5.0, 1000), ("demo_as_smartloc", 10.0, 1000),
    ("station_static", 5.0, 599),
    (EMBEDDED, 50.0, 500), (EMBEDDED_RTK, 50.0, 500)])
def test_each_kind_locates_its_receiver(user_run, name, limit_m, epochs):
    workdir, _ = user_run
    summary = json.loads((workdir / f"resources/evaluation/{name}/l2.summary.json").read_text())
    assert summary["n_matched"] > epochs
    assert summary["median"] < limit_m


def test_a_dual_frequency_static_station_runs_by_config_alone(user_run):
    workdir, _ = user_run
    table = read_table(workdir / "resources/observations/station_static.parquet")
    assert table.attrs["iono_model"] == "iono_free" and (table["iono"] == 0).all()
    assert table.attrs["cn0_from_ssi"] == {"rows": len(table), "of": len(table), "kept": False}
    summary = json.loads((workdir / "resources/evaluation/station_static/l2.summary.json")
                         .read_text())
    assert summary["time_base"] == "static" and summary["matched_share"] == 1.0
    assert (workdir / "results/rinex/station_static/trace_station_static.png").is_file()
