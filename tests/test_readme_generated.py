"""The README's generated parts (registry and results tables) match the code and results/."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from bcead.report import readme

REPO = Path(__file__).resolve().parents[1]


def test_the_committed_readme_is_up_to_date():
    current = (REPO / "README.md").read_text(encoding="utf-8")
    assert readme.readme_text(current, REPO) == current, \
        "README.md is out of date: run python -m bcead.report.readme --write"


def _summary(tmp_path: Path, target: str, rows: list[tuple]) -> None:
    (tmp_path / "results").mkdir(exist_ok=True)
    frame = pd.DataFrame(rows, columns=["dataset", "statistic", "l2", "dcs", "peer:libRSF stmm"])
    frame.to_csv(tmp_path / "results" / f"summary_{target}.csv", index=False)


def test_the_real_table_bolds_our_best_and_never_a_peer(tmp_path):
    d = "smartloc_berlin_pp_part1"
    _summary(tmp_path, "real", [(d, "median", 12.0, 10.0, 5.0), (d, "rmse", 20.0, 25.0, 18.0),
                                (d, "max", 50.0, 60.0, None)])
    lines = readme.real_table(tmp_path).splitlines()
    assert lines[0] == "| estimator | receiver, random walk |"
    assert lines[2] == "| L2 | 12.00 / **20.00** / **50.0** |"
    assert lines[3] == "| DCS | **10.00** / 25.00 / 60.0 |"
    assert lines[4] == "| libRSF stmm (peer) | 5.00 / 18.00 / - |"


def test_the_replay_table_has_one_row_per_drive_and_model(tmp_path):
    rows = [(f"replay_drive_{n}_lq_{m}", "median", 1.0 + n, 0.5 + n, None)
            for n in (1, 2) for m in ("paper", "standard")]
    rows += [("replay_drive_1_hq_paper", "median", 9.0, 9.0, None)]
    _summary(tmp_path, "replay", rows)
    lines = readme.replay_table(tmp_path).splitlines()
    assert len(lines) == 2 + 4
    assert lines[2] == "| drive 1 | paper | 2.00 | **1.50** |"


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
