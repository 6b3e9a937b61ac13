"""``bcead estimate``: outputs, byte-identical reruns, bad configuration."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from bcead.cli import main
from bcead.estimators import ESTIMATORS
from bcead.obs import write_table
from bcead.problems import outlier_problem


@pytest.fixture(scope="module")
def table_path(tmp_path_factory):
    path = tmp_path_factory.mktemp("estimate") / "table.parquet"
    write_table(outlier_problem(n_epochs=25, sats_per_system=7).table, path)
    return path


def _run(table_path, out, estimator, *extra) -> int:
    return main(["estimate", str(table_path), "--estimator", estimator,
                 "--out", str(out / "traj.csv"), "--diagnostics", str(out / "diag.json"),
                 "--measurements", str(out / "meas.parquet"), *extra])


@pytest.mark.parametrize("estimator", list(ESTIMATORS))
def test_outputs_are_byte_identical_across_runs(table_path, tmp_path, estimator) -> None:
    config = tmp_path / "settings.yaml"
    config.write_text("bce:\n  max_iterations: 3\nseed: 7\n")
    a, b = tmp_path / "a", tmp_path / "b"
    for out in (a, b):
        out.mkdir()
        assert _run(table_path, out, estimator, "--config", str(config),
                    "--timings", str(out / "times.json")) == 0
    for name in ("traj.csv", "diag.json", "meas.parquet"):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name
    traj = pd.read_csv(a / "traj.csv")
    assert list(traj.columns) == ["week", "tow", "x", "y", "z", "clock", "lat_deg", "lon_deg",
                                  "height_m", "sd_horizontal_m"]
    assert (a / "traj.csv").read_text().splitlines()[1].count(".") == 9
    diag = json.loads((a / "diag.json").read_text())
    assert diag["estimator"] == estimator and diag["settings"]["seed"] == 7
    assert diag["history"][0]["iteration"] == 0 and "time_s" not in diag["history"][0]
    times = json.loads((a / "times.json").read_text())
    assert {"residuals", "features", "clustering", "solve"} <= set(times["iterations"][0])
    meas = pd.read_parquet(a / "meas.parquet")
    assert len(meas) == diag["layout"]["n_measurements"]


def test_bad_config_is_an_input_error(table_path, tmp_path, capsys) -> None:
    config = tmp_path / "bad.yaml"
    config.write_text("bce:\n  mean_sign: backwards\n")
    assert _run(table_path, tmp_path, "bce", "--config", str(config)) == 2
    err = capsys.readouterr().err
    assert "bad.yaml" in err and "bce.mean_sign" in err and "backwards" in err
    config.write_text("mm:\n  null_hypothesis: correct\n  nul_weight: 0.1\n")
    assert _run(table_path, tmp_path, "mm", "--config", str(config)) == 2
    assert "unknown setting 'mm.nul_weight'" in capsys.readouterr().err
    assert not (tmp_path / "traj.csv").exists()


def test_preset_and_show_config(table_path, tmp_path, capsys) -> None:
    assert main(["estimate", str(table_path), "--estimator", "bce", "--preset", "authors",
                 "--show-config"]) == 0
    shown = capsys.readouterr().out
    assert "mean_sign: authors" in shown and "mode: paper" in shown
    assert main(["estimate", str(table_path), "--estimator", "l2", "--settings-reference"]) == 0
    assert '| `bce.mean_sign` | `"correct"` |' in capsys.readouterr().out
    assert main(["estimate", str(table_path), "--estimator", "mm", "--preset", "nobody",
                 "--out", str(tmp_path / "x.csv")]) == 2
    assert "unknown 'nobody'" in capsys.readouterr().err


def test_overlays_merge_over_the_config_in_order(table_path, tmp_path, capsys) -> None:
    import yaml

    config = tmp_path / "base.yaml"
    config.write_text("bce:\n  max_iterations: 3\nseed: 7\n")
    first, second = tmp_path / "one.yaml", tmp_path / "two.yaml"
    first.write_text("bce_ad:\n  mcfs:\n    graph: residuals\n    n_clusters: 4\n")
    second.write_text("bce_ad:\n  mcfs:\n    n_clusters: 6\n")
    assert main(["estimate", "--config", str(config), "--overlay", str(first),
                "--overlay", str(second), "--show-config"]) == 0
    shown = yaml.safe_load(capsys.readouterr().out)
    assert shown["seed"] == 7 and shown["bce"]["max_iterations"] == 3
    assert shown["bce_ad"]["mcfs"]["graph"] == "residuals"
    assert shown["bce_ad"]["mcfs"]["n_clusters"] == 6
    second.write_text("bce_ad:\n  mcfs:\n    graph: tracks\n")
    assert _run(table_path, tmp_path, "bce-ad", "--overlay", str(second)) == 2
    err = capsys.readouterr().err
    assert "two.yaml" in err and "bce_ad.mcfs.graph" in err
    second.write_text("preset: authors\n")
    assert _run(table_path, tmp_path, "bce-ad", "--overlay", str(second)) == 2
    assert "cannot set 'preset'" in capsys.readouterr().err


def test_paper_mode_without_nominal_point_is_an_input_error(tmp_path, capsys) -> None:
    table = outlier_problem(n_epochs=10, nominal=False).table
    path = tmp_path / "no_nominal.parquet"
    write_table(table, path)
    assert main(["estimate", str(path), "--estimator", "l2", "--preset", "authors",
                 "--out", str(tmp_path / "t.csv")]) == 2
    assert "nominal" in capsys.readouterr().err


def test_list_estimators_prints_the_registry_table(capsys) -> None:
    assert main(["estimate", "--list-estimators"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "| estimator | family | what it does | source |"
    assert [line.split("`")[1] for line in lines[2:]] == list(ESTIMATORS)


def test_missing_table_or_estimator_is_an_input_error(table_path, tmp_path, capsys) -> None:
    assert main(["estimate", "--estimator", "l2", "--out", str(tmp_path / "t.csv")]) == 2
    assert "the observation table (first argument) is required" in capsys.readouterr().err
    assert main(["estimate", str(table_path), "--out", str(tmp_path / "t.csv")]) == 2
    assert "--estimator is required" in capsys.readouterr().err
