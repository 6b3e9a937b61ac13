"""Adding an estimator is one place: a toy registered from a test module (``toy_estimator.py``)
reaches the CLI's choices and help, the settings (reference, YAML keys, presets), the dataset
specs and the workflow's names, and runs through ``bcead estimate`` without any other edit.

Each check runs in a fresh interpreter: the composed settings are built once per process, after
every estimator is registered."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _python(code: str, tmp_path: Path) -> str:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT / "tests"), str(ROOT)])}
    done = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env, text=True,
                          capture_output=True, timeout=600)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_a_registered_estimator_reaches_the_cli_settings_and_workflow(tmp_path) -> None:
    out = _python("""
import contextlib, io, json
import toy_estimator
from bcead.cli import build_parser
from bcead.datasets import Dataset
from bcead.estimators import ESTIMATORS, registry_table
from bcead.settings import Settings, settings_table
help_text = io.StringIO()
with contextlib.redirect_stdout(help_text), contextlib.suppress(SystemExit):
    build_parser().parse_args(["estimate", "--help"])
args = build_parser().parse_args(["estimate", "t.parquet", "--estimator", "TOY"])
spec = Dataset.from_config("demo_x", {"kind": "demo", "estimators": ["extended"],
                                      "settings": {"toy": {"reference_scale": 4}}})
print(json.dumps({
    "help": help_text.getvalue(), "parsed": args.estimator,
    "reference": [l for l in settings_table().splitlines() if l.startswith("| `toy.")],
    "keys": list(Settings().to_dict()), "scale": spec.settings.toy.reference_scale,
    "spec_estimators": list(spec.estimators), "registry": list(ESTIMATORS),
    "table": registry_table().splitlines()[-1]}))
""", tmp_path)
    got = json.loads(out)
    assert "toy" in got["help"].split("one of:")[1] and got["parsed"] == "toy"
    assert got["reference"] == ["| `toy.reference_scale` | `1.0` | - | scale of the a-priori code "
                                "variance the down-weight flag compares with | "
                                "tests/toy_estimator.py |"]
    assert got["keys"][-4:] == ["toy", "diagnostics", "seed", "start"] and got["scale"] == 4.0
    assert got["spec_estimators"][-1] == got["registry"][-1] == "toy"
    assert got["table"] == "| `toy` | extended | test only: l2 with a scaled down-weight " \
                           "reference | tests |"
    workflow = _python("""
import toy_estimator
from bcead.estimators.names import estimator_names
from bcead.plan import Plan
config = {"estimators": ["paper", "toy"], "settings": {}, "targets": {"demo": ["demo_y"]},
          "datasets": {"demo_y": {"kind": "demo"}}}
plan = Plan.from_config(config)
print("|".join(estimator_names()))
print(sorted(plan.run_files("demo_y", "trajectory")))
""", tmp_path)
    wildcard, files = workflow.splitlines()
    assert wildcard.split("|")[-1] == "toy"  # ESTIMATOR_NAMES of workflow/rules/common.smk
    assert "toy" in files


@pytest.mark.slow
def test_a_registered_estimator_runs_through_bcead_estimate(tmp_path) -> None:
    _python("""
import toy_estimator
from bcead.cli import main
from bcead.obs import write_table
from bcead.problems import make_problem
write_table(make_problem(seed=3, n_epochs=30).table, "table.parquet")
assert main(["estimate", "table.parquet", "--estimator", "toy", "--out", "toy.csv",
             "--diagnostics", "toy.json"]) == 0
""", tmp_path)
    diagnostics = json.loads((tmp_path / "toy.json").read_text())
    assert diagnostics["settings"]["toy"] == {"reference_scale": 1.0}
    assert (tmp_path / "toy.csv").read_text().startswith("week,tow,x,y,z,clock")


def test_the_cli_and_the_configuration_accept_the_same_spellings() -> None:
    """Issue 20.6: one canonical spelling everywhere, the same aliases everywhere."""
    from bcead.cli import build_parser
    from bcead.datasets import Dataset
    from bcead.errors import InputError
    from bcead.estimators.names import estimator_names

    parser = build_parser("estimate")
    for name in estimator_names():
        for spelling in (name, name.replace("-", "_"), name.upper()):
            parsed = parser.parse_args(["estimate", "t.parquet", "--estimator", spelling])
            spec = Dataset.from_config("demo_x", {"kind": "demo", "estimators": [spelling]})
            assert parsed.estimator == spec.estimators[0] == name
    with pytest.raises(SystemExit):
        parser.parse_args(["estimate", "t.parquet", "--estimator", "bce__ad"])
    with pytest.raises(InputError, match="unknown estimator 'bce__ad'"):
        Dataset.from_config("demo_x", {"kind": "demo", "estimators": ["bce__ad"]})
