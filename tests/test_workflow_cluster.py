"""The scale-out path: a dataset through Snakemake's generic cluster executor.

profiles/local-cluster submits every job separately (a detached process per job, as a batch
system would run it on a node) into the shared working directory; this is the path
profiles/slurm takes on a real cluster, with the same rules, resources and outputs. The dataset
is a small demo with the paper's estimators, so that every kind of rule runs (tables, figures,
the BCE-AD feature tables, the partitions, the fault table) in a few minutes.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
SNAKEMAKE = str(BIN / "snakemake") if (BIN / "snakemake").exists() else "snakemake"
DATASET = "demo_cluster"


@pytest.fixture(scope="module")
def cluster_run(tmp_path_factory):
    pytest.importorskip("snakemake_executor_plugin_cluster_generic")
    workdir = tmp_path_factory.mktemp("cluster")
    shutil.copytree(REPO / "config", workdir / "config")
    overlay = {"datasets": {DATASET: {"kind": "demo", "seed": 3, "simulation": DATASET,
                                      "estimators": ["paper"]}}}
    (workdir / "cluster.yaml").write_text(yaml.safe_dump(overlay))
    env = {**os.environ, "PATH": f"{BIN}{os.pathsep}{os.environ.get('PATH', '')}",
           "MPLBACKEND": "Agg"}
    run = subprocess.run([SNAKEMAKE, DATASET, "--profile", str(REPO / "profiles" / "local-cluster"),
                          "-s", str(REPO / "Snakefile"), "--directory", str(workdir),
                          "--configfile", str(workdir / "config" / "config.yaml"),
                          str(workdir / "config" / "test" / "config.yaml"),
                          str(workdir / "cluster.yaml")],
                         capture_output=True, text=True, env=env, cwd=workdir)
    assert run.returncode == 0, (run.stdout + run.stderr)[-6000:]
    return workdir, run.stdout + run.stderr


def test_every_job_is_a_separate_submission(cluster_run):
    workdir, out = cluster_run
    submitted = [int(m) for m in re.findall(r"with external jobid '(\d+)'", out)]
    logs = sorted((workdir / "logs" / "cluster").glob("*.sh.log"))
    assert len(submitted) == len(set(submitted)) == len(logs) >= 15
    for rule in ("estimate", "evaluate", "stats_table", "partitions", "feature_table", "faults"):
        assert rule in out


def test_the_outputs_land_in_the_shared_working_directory(cluster_run):
    workdir, _ = cluster_run
    folder = workdir / "results" / "demo" / DATASET
    for stem, exts in (("stats", ("csv", "md", "tex")), ("features", ("csv", "md", "tex")),
                       ("faults", ("csv", "md", "tex")), ("boxplot", ("png", "pdf", "csv")),
                       ("partitions", ("png", "pdf", "csv")), ("trace", ("png", "pdf", "csv"))):
        for ext in exts:
            assert (folder / f"{stem}_{DATASET}.{ext}").is_file(), (stem, ext)
    header = (folder / f"stats_{DATASET}.csv").read_text().splitlines()[0]
    assert header == "statistic,l2,dcs,mm,bce,bce-ad"
    again = subprocess.run([SNAKEMAKE, DATASET, "-n", "-s", str(REPO / "Snakefile"),
                            "--directory", str(workdir), "--configfile",
                            str(workdir / "config" / "config.yaml"),
                            str(workdir / "config" / "test" / "config.yaml"),
                            str(workdir / "cluster.yaml")],
                           capture_output=True, text=True, cwd=workdir)
    assert "Nothing to be done" in again.stdout + again.stderr
