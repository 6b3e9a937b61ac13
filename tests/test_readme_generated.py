"""The README's generated parts (registry and results tables) match the code and results/."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from bcead.docs import readme

REPO = Path(__file__).resolve().parents[1]


def test_the_committed_readme_is_up_to_date():
    current = (REPO / "README.md").read_text(encoding="utf-8")
    assert readme.readme_text(current, REPO) == current, \
        "README.md is out of date: run python -m bcead.docs.readme --write"


def _summary(tmp_path: Path, target: str, rows: list[tuple]) -> None:
    (tmp_path / "results").mkdir(exist_ok=True)
    frame = pd.DataFrame(rows, columns=["dataset", "statistic", "l2", "dcs", "peer:libRSF stmm"])
    frame.to_csv(tmp_path / "results" / f"summary_{target}.csv", index=False)


def _intervals(tmp_path: Path, target: str, rows: list[tuple], diff: list[tuple] = ()) -> None:
    pd.DataFrame(rows, columns=["dataset", "estimator", "statistic", "value", "ci_low", "ci_high",
                                "best_set"]).to_csv(
        tmp_path / "results" / f"summary_{target}_ci.csv", index=False)
    pd.DataFrame(list(diff), columns=["dataset", "estimator", "baseline", "statistic",
                                      "difference", "ci_low", "ci_high"]).to_csv(
        tmp_path / "results" / f"summary_{target}_diff.csv", index=False)


def test_the_real_table_bolds_the_best_sets_never_a_maximum_or_a_peer(tmp_path):
    d = "smartloc_berlin_pp_part1"
    _summary(tmp_path, "real", [(d, "median", 12.0, 10.0, 5.0), (d, "rmse", 20.0, 25.0, 18.0),
                                (d, "max", 50.0, 60.0, None)])
    lines = readme.real_table(tmp_path).splitlines()
    assert lines[2] == "| L2 | 12.00 / 20.00 / 50.0 |"  # no intervals yet: nothing bold ...
    assert "not generated yet" in lines[-1]  # ... and the table says why
    _intervals(tmp_path, "real", [(d, "l2", "median", 12.0, 9.0, 14.0, "true"),
                                  (d, "dcs", "median", 10.0, 8.0, 13.0, "true"),
                                  (d, "l2", "rmse", 20.0, 18.0, 22.0, "true"),
                                  (d, "dcs", "rmse", 25.0, 23.0, 27.0, "false"),
                                  (d, "l2", "max", 50.0, None, None, "false")])
    lines = readme.real_table(tmp_path).splitlines()
    assert lines[0] == "| estimator | receiver, random walk |"
    assert lines[2] == "| L2 | **12.00** / **20.00** / 50.0 |"
    assert lines[3] == "| DCS | **10.00** / 25.00 / 60.0 |"
    assert lines[4] == "| libRSF stmm (peer) | 5.00 / 18.00 / - |"
    assert len(lines) == 5


def test_the_findings_say_only_what_the_intervals_resolve(tmp_path):
    d = "smartloc_berlin_pp_part1"
    _summary(tmp_path, "real", [(d, "median", 12.0, 10.0, 5.0)])
    ci = [(d, e, s, v, v - 1, v + 1, b) for s in ("median", "rmse")
          for e, v, b in (("l2", 12.0, "false"), ("dcs", 10.0, "true"), ("tukey", 10.5, "true"),
                          ("tukey@elevation", 11.0, "true"))]
    diff = [(d, "dcs", "l2", "median", -2.0, -3.0, -1.0),
            (d, "tukey", "l2", "median", -1.5, -2.5, 0.1),
            (d, "tukey@elevation", "tukey", "median", 0.5, -0.2, 1.2),
            (d, "tukey@elevation", "tukey", "rmse", 0.5, 0.2, 1.2)]
    _intervals(tmp_path, "real", ci, diff)
    text = readme.real_findings(tmp_path)
    assert ("| receiver, random walk | median | 3 of 4: DCS, Tukey and Tukey (elevation) | "
            "1: DCS | 0: none |") in text
    assert "| receiver, random walk | Tukey (elevation) | +0.50 [-0.20, +1.20] | " \
           "+0.50 [+0.20, +1.20] (resolved) |" in text


def test_the_replay_table_has_one_row_per_drive_and_model(tmp_path):
    rows = [(f"replay_drive_{n}_lq_{m}", "median", 1.0 + n, 0.5 + n, None)
            for n in (1, 2) for m in ("paper", "standard")]
    rows += [("replay_drive_1_hq_paper", "median", 9.0, 9.0, None)]
    _summary(tmp_path, "replay", rows)
    _intervals(tmp_path, "replay", [("replay_drive_1_lq_paper", e, "median", v, 0, 9, b)
                                    for e, v, b in (("l2", 2.0, "true"), ("dcs", 1.5, "true"))])
    lines = readme.replay_table(tmp_path).splitlines()
    assert len(lines) == 2 + 4
    assert lines[2] == "| drive 1 | paper | **2.00** | **1.50** |"
    assert lines[3] == "| drive 1 | standard | 2.00 | 1.50 |"


def test_the_real_table_puts_gnss_only_beside_gnss_with_odometry(tmp_path):
    rows = []
    for d, l2, peer, odo_peer in (("smartloc_berlin_pp_part1", 20.0, 18.0, None),
                                  ("smartloc_berlin_pp_part1_odo", 15.0, None, 12.0)):
        rows += [(d, s, l2, l2 + 1.0, peer, odo_peer) for s in ("median", "rmse", "max")]
    frame = pd.DataFrame(rows, columns=["dataset", "statistic", "l2", "dcs", "peer:libRSF stmm",
                                        "peer:libRSF stmm VBI + odometry"])
    (tmp_path / "results").mkdir()
    frame.to_csv(tmp_path / "results" / "summary_real.csv", index=False)
    lines = readme.real_table(tmp_path).splitlines()
    assert lines[0] == "| estimator | receiver, random walk | receiver, GNSS + odometry |"
    # each peer stands beside the rows of its own setting, '-' beside the other
    assert lines[4] == "| libRSF stmm (peer) | 18.00 / 18.00 / 18.0 | - / - / - |"
    assert lines[5] == "| libRSF stmm VBI + odometry (peer) | - / - / - | 12.00 / 12.00 / 12.0 |"


def test_the_quick_start_figures_come_from_the_bench_or_say_they_are_missing(tmp_path):
    import json

    from bcead.report.bench_tables import quickstart_paragraph, regeneration_sentence

    assert quickstart_paragraph(tmp_path).startswith("Not measured for this version")
    assert "not measured" in regeneration_sentence(tmp_path)
    (tmp_path / "bench" / "results").mkdir(parents=True)
    figures = {"commit": "abc1234", "cores": 2, "load_average": [0.5, 0.6, 0.7],
               "install": {"seconds": 37.2}, "workflow": {"seconds": 288.0, "jobs": 227},
               "git_status": {"clean": True, "changed": []}, "report": {"seconds": 5.4},
               "quick_tests": {"seconds": 93.0, "counts": {"passed": 1000, "skipped": 60}},
               "full_tests": {"seconds": 445.0, "counts": {"passed": 1030, "skipped": 60}},
               "regenerate": {"seconds": 1314.0, "jobs": 826, "slowest_estimate": {
                   "dataset": "replay_drive_1_lq_standard", "estimator": "bce-ad",
                   "seconds": 86.0, "robust_iterations": 17}}}
    (tmp_path / "bench" / "results" / "quickstart.json").write_text(json.dumps(figures))
    assert quickstart_paragraph(tmp_path) == (
        "Measured in a fresh clone (commit abc1234) with no `../shared` beside it, on 2 cores "
        "(load average 0.50, 0.60, 0.70 at the end): step 1 37 s, step 2 4 min 48 s (227 jobs), "
        "step 3 5 s, step 4 1 min 33 s (1000 tests, 60 skipped); `git status --porcelain` was "
        "empty after step 2. The slow tests, `pytest -q -m slow` (1030 tests, 60 skipped), took "
        "7 min 25 s.")
    assert regeneration_sentence(tmp_path) == (
        "Regenerating `real` + `replay` + `demo` (826 jobs) took 21 min 54 s on 2 cores; the "
        "slowest estimator job, BCE-AD on `replay_drive_1_lq_standard` (17 robust iterations), "
        "1 min 26 s.")


def test_the_quickstart_bench_reads_snakemake_and_pytest_summaries():
    from bench.quickstart import jobs_of, tests_of

    stats = "Job stats:\njob        count\n---------  -----\nestimate      32\ntotal        227\n"
    assert jobs_of(stats) == 227 and jobs_of("nothing") is None
    assert tests_of("....\n1000 passed, 60 skipped, 15 deselected in 93.01s\n") == {
        "passed": 1000, "skipped": 60, "deselected": 15}


def test_the_protocol_block_says_where_the_choice_did_not_transfer(tmp_path):
    (tmp_path / "results").mkdir()
    assert "not generated yet" in readme.protocol_block(tmp_path)
    a, b = "smartloc_berlin_pp_part1_first", "smartloc_berlin_pp_part1_second"
    rows = [(a, b, "median", "tukey", 8.0, 9.0, 8.0, 10.0, "tukey", 9.0, 8.0, 10.0, 0.0, 0.0,
             0.0, "true", 3, 16),
            (b, a, "median", "dcs", 7.0, 12.0, 11.0, 13.0, "tukey", 9.0, 8.0, 10.0, 3.0, 1.0,
             4.0, "false", 2, 16)]
    from bcead.report.protocol import COLUMNS

    pd.DataFrame(rows, columns=list(COLUMNS)).to_csv(tmp_path / "results" / "protocol.csv",
                                                     index=False)
    text = readme.protocol_block(tmp_path)
    assert "| receiver, 1st half -> receiver, 2nd half | median | Tukey (8.00) |" in text
    assert text.endswith("The choice transferred on 1 of 2 splits; it did not on receiver, 2nd "
                         "half -> receiver, 1st half (DCS chosen, Tukey best on test).")


def test_a_start_variant_row_says_which_run_reached_the_lower_cost(tmp_path):
    d = "smartloc_berlin_pp_part1"
    _summary(tmp_path, "real", [(d, "median", 12.0, 10.0, 5.0)])
    ci = [(d, e, s, 10.0, 9.0, 11.0, "true") for s in ("median", "rmse")
          for e in ("tukey", "tukey@wls_start", "tukey@elevation")]
    diff = [(d, r, "tukey", s, 1.0, 0.5, 1.5) for s in ("median", "rmse")
            for r in ("tukey@wls_start", "tukey@elevation")]
    _intervals(tmp_path, "real", ci, diff)
    (tmp_path / "results" / "summary_real").mkdir()
    pd.DataFrame([(d, "tukey", "tukey@wls_start", 5.0, 4.0, "tukey@wls_start")],
                 columns=["dataset", "estimator", "variant", "estimator_cost", "variant_cost",
                          "lower"]).to_csv(tmp_path / "results" / "summary_real" / "minima.csv",
                                           index=False)
    text = readme.real_findings(tmp_path)
    assert "lower final cost (start variants: the same cost function) |" in text
    assert "| Tukey (wls start) | +1.00 [+0.50, +1.50] (resolved) | +1.00 [+0.50, +1.50] " \
           "(resolved) | Tukey (wls start) |" in text
    assert "| Tukey (elevation) | +1.00 [+0.50, +1.50] (resolved) | +1.00 [+0.50, +1.50] " \
           "(resolved) | - |" in text


def test_the_convergence_tables_come_from_the_committed_check(tmp_path) -> None:
    import json

    from bcead.report.bench_tables import _convergence_block

    def run(median, cost, linearizations, start=None, moved=0.0):
        out = {"median_m": median, "rmse_m": median + 1, "cost": cost,
               "linearizations": linearizations, "max_3d_m": moved}
        return out | ({"start": start} if start else {})

    rows = {"tukey": {"converged": True, "max_3d_m": 2e-4, "shipped": run(9.6, 100.0, 140),
                      "tight": run(9.6, 100.0, 160), "other_start": run(13.9, 99.0, 150, "wls",
                                                                       118.3)},
            "bce": {"converged": False, "max_3d_m": 26.6, "shipped": run(12.9, 50.0, 14),
                    "tight": run(12.0, 48.0, 26)}}
    folder = tmp_path / "bench" / "results"
    folder.mkdir(parents=True)
    (folder / "convergence_d.json").write_text(json.dumps(
        {"factor": 1000.0, "limit_m": 0.01, "problem": "d", "estimators": rows}))
    text = "\n".join(_convergence_block(tmp_path))
    assert "| BCE | 26.6000 (not converged), 14 / 26 |" in text
    assert "| Tukey | 0.0002, 140 / 160 |" in text
    assert "| `d` | Tukey | 9.60 / 10.60, 100.0 | 13.90 / 14.90, 99.0 | WLS | 118.3 |" in text
    assert _convergence_block(tmp_path / "none") == []
