"""The README's benchmark tables are made from bench/results/*.json, and say which file is bad."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from bcead.errors import InputError
from bcead.report import bench_tables


def _write(root: Path, name: str, figures: dict) -> None:
    folder = root / "bench" / "results"
    folder.mkdir(parents=True, exist_ok=True)
    (folder / f"{name}.json").write_text(json.dumps(figures), encoding="utf-8")


ESTIMATORS = {
    "setup_s": 0.5, "solve_s": 0.125, "solve_linearizations": 3, "resolve_s": 0.05,
    "cholesky_floor_s": 0.03, "back_substitution_s": 0.006, "assemble_s": 0.005,
    "resolve_over_floor": 1.9, "resolve_over_factor_and_substitution": 1.6,
    "estimator_total_s": {"bce-ad": 20.0, "l2": 0.5, "dcs": 2.0},
    "estimators": {"bce-ad": {"robust_iterations": 9}, "l2": {"robust_iterations": 0},
                   "dcs": {"robust_iterations": 1, "linearizations": [3, 42]}},
    "n_measurements": 1000, "n_epochs": 100, "n_variables": 500, "nnz_lower": 4000,
    "problem": "t.parquet", "machine": {"cpus": 2, "python": "3.11", "load_average": [0.5]},
}


def _point(name: str, minutes: float, wall: float) -> dict:
    return {"estimator": name, "minutes": minutes, "measurements": int(100 * minutes),
            "wall_s": wall, "peak_rss_mb": 300.0 + minutes}


def test_the_estimator_table_is_in_registry_order_with_the_ratio_to_bce_ad():
    lines = bench_tables.estimator_table(ESTIMATORS).splitlines()
    assert [line.split(" | ")[0] for line in lines[2:]] == ["| L2", "| DCS", "| BCE-AD"]
    assert lines[3] == "| DCS | 2.00 | 1 | 45 | 0.10 |"
    assert lines[2] == "| L2 | 0.50 | 0 | - | 0.03 |"


def test_the_scaling_table_gives_wall_times_memory_and_growth():
    figures = {"points": [_point("l2", 10, 1.0), _point("l2", 120, 12.5)],
               "time_per_measurement_longest_over_shortest": {"l2": 1.04},
               "cpu_time_per_measurement_longest_over_shortest": {"l2": 1.01}}
    lines = bench_tables.scaling_table(figures).splitlines()
    assert lines[2] == "| L2 | 1.00 | 12.50 | 420 | 1.04 / 1.01 |"
    assert "120 min 12,000" in lines[-1]


def test_the_block_names_a_missing_benchmark_file(tmp_path):
    _write(tmp_path, "estimators", ESTIMATORS)
    with pytest.raises(InputError, match=r"scaling\.json.*python -m bench\.scaling"):
        bench_tables.benchmarks_block(tmp_path)


def test_a_malformed_benchmark_file_is_an_input_error(tmp_path):
    folder = tmp_path / "bench" / "results"
    folder.mkdir(parents=True)
    (folder / "learn.json").write_text("{not json", encoding="utf-8")
    with pytest.raises(InputError, match=r"learn\.json"):
        bench_tables.load(tmp_path, "learn")


def test_the_stage_table_sums_cpu_time_per_stage_with_the_totals_and_ratios():
    run = {"robust_iterations": 2, "total_cpu_s": 3.0, "total_wall_s": 6.0,
           "stage_total": {"cpu": {"solve": 0.5, "vdp_search": 1.25, "knn": 0.75}}}
    base = {"robust_iterations": 3, "total_cpu_s": 1.5, "total_wall_s": 2.0,
            "stage_total": {"cpu": {"solve": 0.75, "vdp_search": 0.5}}}
    figures = {"estimators": {"bce-ad": run, "bce": base}, "ratio_to": "bce",
               "ratio_cpu": {"bce": 1.0, "bce-ad": 2.0}, "ratio_wall": {"bce": 1.0, "bce-ad": 3.0},
               "problem": "t.parquet"}
    lines = bench_tables.stages_table(figures).splitlines()
    assert lines[0] == "| stage (CPU s, all iterations) | BCE | BCE-AD |"
    assert lines[2:5] == ["| knn | 0.00 | 0.75 |", "| vdp_search | 0.50 | 1.25 |",
                          "| solve | 0.75 | 0.50 |"]
    assert "| total, cpu (s) | 1.50 | 3.00 |" in lines and "| / BCE, wall | 1.00 | 3.00 |" in lines


def test_the_bce_ad_scaling_line_says_its_settings_and_compares_per_iteration():
    def point(name: str, minutes: float, wall: float, iterations: int) -> dict:
        return {**_point(name, minutes, wall), "robust_iterations": iterations}

    figures = {"points": [point("bce", 10, 1.0, 4), point("bce-ad", 10, 2.0, 4),
                          point("bce", 120, 10.0, 10), point("bce-ad", 120, 30.0, 5)],
               "time_per_measurement_longest_over_shortest": {"bce-ad": 1.25}}
    line = bench_tables.scaling_bce_ad_line(figures, "scaling_bce_ad_paper")
    assert "paper model (.gtsam route), the authors preset" in line
    assert "BCE-AD 30.0 s in 5 robust iterations (6.00 s each), BCE 10.0 s in 10 (1.00 s" in line
    assert "3.0x in total, 6.0x per iteration" in line and "1.25x its 10-min value" in line
