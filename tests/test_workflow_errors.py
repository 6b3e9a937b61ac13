"""Workflow errors a user sees in the terminal: a bad key of an overlay names the overlay in a
few lines; a failed job shows its `bcead: error:` line (profiles/default: show-failed-logs)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
SNAKEMAKE = str(BIN / "snakemake") if (BIN / "snakemake").exists() else "snakemake"


def _snakemake(workdir: Path, *args: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PATH": f"{BIN}{os.pathsep}{os.environ.get('PATH', '')}",
           "MPLBACKEND": "Agg"}
    return subprocess.run([SNAKEMAKE, *args, "-s", str(REPO / "Snakefile"), "--directory",
                           str(workdir)], capture_output=True, text=True, env=env, cwd=workdir)


def _user_dir(tmp_path: Path, dataset: dict) -> Path:
    shutil.copytree(REPO / "config", tmp_path / "config")
    (tmp_path / "my.yaml").write_text(yaml.safe_dump({"datasets": {"mine": dataset}}))
    return tmp_path


def test_a_bad_key_of_an_overlay_is_named_in_a_few_lines(tmp_path):
    workdir = _user_dir(tmp_path, {"kind": "rinex", "colour": "red", "files": {
        "obs": "a.obs", "nav": "b.nav", "reference": "c.xyz"}})
    run = _snakemake(workdir, "-n", "mine", "--configfile", "config/config.yaml", "my.yaml")
    assert run.returncode != 0
    lines = (run.stdout + run.stderr).strip().splitlines()
    assert len(lines) <= 5, lines
    assert any(line.startswith("my.yaml: datasets.mine.colour: unknown key 'colour'")
               for line in lines), lines


@pytest.mark.slow
def test_a_failed_job_shows_its_one_line_error_in_the_terminal(tmp_path):
    workdir = _user_dir(tmp_path, {"kind": "rinex", "estimators": ["l2"], "files": {
        "obs": "a.obs", "nav": "b.nav", "reference": "c.xyz"}})
    shutil.copy(REPO / "tests" / "data" / "georinex" / "demo.10o", workdir / "a.obs")
    (workdir / "b.nav").write_text("not a navigation file\n")
    (workdir / "c.xyz").write_text("0 1 2 3\n")
    run = _snakemake(workdir, "mine", "--cores", "1", "--configfile", "config/config.yaml",
                     "my.yaml")
    assert run.returncode != 0
    out = run.stdout + run.stderr
    assert "bcead: error: b.nav: cannot read the navigation file" in out, out[-3000:]
