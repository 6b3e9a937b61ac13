"""The DAG: offline dry runs show everything; offline real runs stop before any job, clearly."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from bcead.estimators import ESTIMATORS

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
SNAKEMAKE = str(BIN / "snakemake") if (BIN / "snakemake").exists() else "snakemake"


@pytest.fixture()
def workdir(tmp_path):
    """A scratch working directory with a copy of config/ (and nothing else)."""
    shutil.copytree(REPO / "config", tmp_path / "config")
    (tmp_path / "offline.yaml").write_text("fetch: {probe_network: false}\n")
    return tmp_path


def _snakemake(workdir: Path, *args: str, extra_config: bool = False):
    env = {k: v for k, v in os.environ.items() if k != "BCEAD_DATA_MIRROR"}
    env["PATH"] = f"{BIN}{os.pathsep}{env.get('PATH', '')}"
    files = ["--configfile", str(workdir / "config" / "config.yaml"),
             str(workdir / "offline.yaml")] if extra_config else []
    return subprocess.run([SNAKEMAKE, "-s", str(REPO / "Snakefile"), "--directory",
                           str(workdir), *files, *args], capture_output=True, text=True, env=env,
                          cwd=workdir)


def _job_counts(output: str) -> dict[str, int]:
    block = output.split("Job stats:", 1)[1].split("total", 1)[0]
    return {m[1]: int(m[2]) for m in re.finditer(r"^(\w[\w-]*)\s+(\d+)\s*$", block, re.M)}


def test_dry_run_of_all_shows_the_full_dag_offline(workdir):
    run = _snakemake(workdir, "-n", "all", "--quiet", "rules")
    assert run.returncode == 0, run.stderr[-3000:]
    counts = _job_counts(run.stdout + run.stderr)
    n_datasets, n_estimators = 6, 5
    assert counts["fetch"] == 13  # 3 _w_ss + 3 RINEX + 3 truth + brdc + sp3 + 2 DCB
    assert counts["observations"] == n_datasets
    assert counts["estimate"] == counts["evaluate"] == n_datasets * n_estimators
    for rule in ("stats_table", "box_plot", "ground_trace", "error_time", "error_cdf",
                 "residuals", "feature_table", "partitions", "domains", "code_errors"):
        assert counts[rule] == n_datasets, rule
    assert counts["summary"] == 1 and counts["all"] == 1
    assert not (workdir / "data").exists() and not (workdir / "results").exists()


def test_dry_run_of_replay(workdir):
    run = _snakemake(workdir, "-n", "replay", "--quiet", "rules")
    assert run.returncode == 0, run.stderr[-3000:]
    counts = _job_counts(run.stdout + run.stderr)
    assert counts["simulate_replay"] == 6 and counts["faults"] == counts["code_errors"] == 12
    assert counts["fetch"] == 7  # 3 truth + brdc + sp3 + 2 DCB
    assert counts["estimate"] == 12 * len(ESTIMATORS)  # the replays run every estimator


def test_offline_run_fails_fast_with_the_missing_files_and_remedies(workdir):
    start = time.monotonic()
    run = _snakemake(workdir, "--cores", "2", extra_config=True)
    elapsed = time.monotonic() - start
    out = run.stdout + run.stderr
    assert run.returncode != 0
    assert "13 of the 13 public files this run needs cannot be obtained (nothing was run)" in out
    assert "wvu-gnssdata/gtsam/drive_1_lq_w_ss.gtsam" in out
    assert "--config mirror=DIR" in out and "BCEAD_DATA_MIRROR" in out and "real demo" in out
    for folder in ("data", "resources", "results", "logs"):
        assert not (workdir / folder).exists(), folder
    assert elapsed < 60


def test_with_the_mirror_only_the_observation_files_are_missing(workdir, mirror):
    run = _snakemake(workdir, "--cores", "2", "--config", f"mirror={mirror}",
                     extra_config=True)
    out = run.stdout + run.stderr
    assert run.returncode != 0
    assert "6 of the 13 public files" in out
    listed = re.findall(r"^\s+- (wvu-gnssdata/\S+)", out, re.M)
    assert sorted(listed) == sorted(
        [f"wvu-gnssdata/gtsam/drive_{d}_lq_w_ss.gtsam" for d in (1, 2, 3)]
        + [f"wvu-gnssdata/rinex/drive_{d}_lq.19O" for d in (1, 2, 3)])
    assert not (workdir / "data").exists()


def test_config_errors_name_the_key(workdir):
    config = yaml.safe_load((workdir / "config" / "config.yaml").read_text())
    config["targets"]["demo"].append("no_such_dataset")
    (workdir / "config" / "config.yaml").write_text(yaml.safe_dump(config))
    run = _snakemake(workdir, "-n", "demo")
    assert run.returncode != 0
    assert "targets.demo: unknown datasets ['no_such_dataset']" in run.stdout + run.stderr


@pytest.mark.slow  # runs snakemake jobs, not only a dry run
def test_a_fetched_file_is_not_fetched_again_when_the_mirror_changes(workdir, mirror):
    target = "data/wvu-gnssdata/shared_data/p1c1_12.DCB"
    run = _snakemake(workdir, "--cores", "1", target, "--config", f"mirror={mirror}",
                     extra_config=True)
    assert run.returncode == 0, run.stderr[-3000:]
    assert (workdir / target).stat().st_size > 0
    for config in (["--config", "mirror=/nonexistent/elsewhere"], []):
        again = _snakemake(workdir, "-n", target, *config, extra_config=True)
        assert again.returncode == 0, again.stderr[-3000:]
        assert "Nothing to be done" in again.stdout + again.stderr


@pytest.mark.slow  # runs snakemake jobs, not only a dry run
def test_a_replay_option_is_set_by_configuration(workdir):
    config = yaml.safe_load((workdir / "config" / "config.yaml").read_text())
    biased = {**config["datasets"]["demo_standard"], "simulation": "demo_biased",
              "replay": {"persistent_code_bias_m": 4.0}, "title": "Demo: biased receiver"}
    config["datasets"]["demo_biased"] = biased
    config["targets"]["biased"] = ["demo_biased"]
    (workdir / "config" / "config.yaml").write_text(yaml.safe_dump(config))
    run = _snakemake(workdir, "-n", "-p", "biased")
    assert run.returncode == 0, run.stderr[-3000:]
    assert "bcead simulate --spec resources/specs/demo_biased.yaml" in run.stdout + run.stderr
    spec = "resources/specs/demo_biased.yaml"
    assert _snakemake(workdir, "--cores", "1", spec).returncode == 0
    from bcead.datasets import load_spec

    assert load_spec(workdir / spec).replay.persistent_code_bias_m == 4.0
    # datasets that share a simulation must agree on it
    config["datasets"]["demo_paper"]["replay"] = {"persistent_code_bias_m": 4.0}
    (workdir / "config" / "config.yaml").write_text(yaml.safe_dump(config))
    run = _snakemake(workdir, "-n", "demo")
    assert run.returncode != 0
    assert "share simulation 'demo'" in run.stdout + run.stderr
