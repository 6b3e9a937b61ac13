"""The README's commands as written: the hand-run blocks, parsed from README.md and run in a
scratch folder, give the numbers of the workflow's committed tables; .gitignore hides no
committed file."""

from __future__ import annotations

import csv
import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
README = REPO / "README.md"


def readme_block(after: str) -> str:
    """The first ```bash block of the README after the text ``after``."""
    text = README.read_text(encoding="utf-8")
    start = text.index(after)
    begin = text.index("```bash\n", start) + len("```bash\n")
    return text[begin:text.index("```", begin)]


def committed_statistics(group: str, dataset: str, estimator: str) -> dict[str, str]:
    """The estimator's column of a committed statistic table (CSV, 3 decimals)."""
    path = REPO / "results" / group / dataset / f"stats_{dataset}.csv"
    with path.open(encoding="utf-8") as stream:
        return {row["statistic"]: row[estimator] for row in csv.DictReader(stream)}


def run_block(block: str, folder: Path) -> None:
    env = {**os.environ, "PATH": f"{Path(shutil.which('bcead')).parent}:{os.environ['PATH']}"}
    run = subprocess.run(["bash", "-euo", "pipefail", "-c", block], cwd=folder, env=env,
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr


def assert_same_statistics(summary: Path, committed: dict[str, str]) -> None:
    found = json.loads(summary.read_text(encoding="utf-8"))
    for statistic in ("median", "variance", "max"):
        assert f"{found[statistic]:.3f}" == committed[statistic], statistic


@pytest.mark.slow  # four bcead processes
def test_hand_run_on_the_demo_gives_the_workflow_table(tmp_path):
    block = readme_block("Run one estimator by hand")
    assert block.count("bcead ") == 4 and "--estimator bce-ad" in block
    run_block(block, tmp_path)
    assert_same_statistics(tmp_path / "summary.json",
                           committed_statistics("demo", "demo_standard", "bce-ad"))


@pytest.mark.slow
def test_hand_run_on_a_replayed_drive_gives_the_workflow_table(tmp_path, mirror):
    block = readme_block("On a replayed (or real) WVU drive")
    assert "--sp3" in block and "--dcb" in block
    run_block(block.replace("../shared/data", str(mirror)), tmp_path)
    assert_same_statistics(tmp_path / "l2.summary.json",
                           committed_statistics("replay", "replay_drive_1_lq_standard", "l2"))


def test_gitignore_hides_no_committed_file():
    if not (REPO / ".git").exists() or shutil.which("git") is None:
        pytest.skip("not a git checkout")
    run = subprocess.run(["git", "ls-files", "--cached", "--ignored", "--exclude-standard"],
                         cwd=REPO, capture_output=True, text=True, check=True)
    assert run.stdout == ""
