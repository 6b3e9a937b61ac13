"""docs/odometry.md: its table and findings are generated from the committed real target."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from bcead.docs import generated, odometry

REPO = Path(__file__).resolve().parents[1]
DATASETS = [d for pair in odometry.RECORDINGS.values() for d in pair]
STATISTICS = ("median", "rmse", "max")


def test_the_committed_odometry_doc_is_up_to_date():
    current = (REPO / "docs" / "odometry.md").read_text(encoding="utf-8")
    assert odometry.odometry_text(current, REPO) == current, \
        "docs/odometry.md is out of date: run python -m bcead.docs --write"


def _summary(root: Path, odo_dcs: float, odo_l2: float) -> None:
    """A summary where the odometry scales DCS's and L2's figures by the given factors."""
    rows = []
    for d in DATASETS:
        odo = d.endswith("_odo")
        for s in STATISTICS:
            rows.append({"dataset": d, "statistic": s,
                         "l2": 20.0 * (odo_l2 if odo else 1.0),
                         "dcs": 10.0 * (odo_dcs if odo else 1.0),
                         "wls": 30.0, "dcs@elevation": 1.0 if not odo else None})
    (root / "results").mkdir(exist_ok=True)
    pd.DataFrame(rows).to_csv(root / "results" / "summary_real.csv", index=False)


def _intervals(root: Path, half_width: float) -> None:
    summary = pd.read_csv(root / "results" / "summary_real.csv")
    rows = [(r.dataset, e, r.statistic, v, v - half_width, v + half_width, e == "dcs")
            for r in summary.itertuples() if r.statistic in ("median", "rmse")
            for e, v in (("l2", r.l2), ("dcs", r.dcs), ("wls", r.wls))]
    pd.DataFrame(rows, columns=["dataset", "estimator", "statistic", "value", "ci_low",
                                "ci_high", "best_set"]).to_csv(
        root / "results" / "summary_real_ci.csv", index=False)
    pd.DataFrame(columns=["dataset", "estimator", "baseline", "statistic", "difference",
                          "ci_low", "ci_high"]).to_csv(root / "results" / "summary_real_diff.csv",
                                                       index=False)


def test_the_table_shows_plain_runs_of_all_four_datasets_with_best_sets_bold(tmp_path):
    _summary(tmp_path, odo_dcs=0.5, odo_l2=1.1)
    lines = odometry.odometry_table(tmp_path).splitlines()
    assert lines[0].startswith("| estimator | receiver, GNSS only | receiver, GNSS + odometry")
    assert [line.split(" |")[0] for line in lines[2:5]] == ["| L2", "| DCS", "| WLS"]  # no @
    assert lines[3] == ("| DCS | 10.00 / 10.00 / 10.0 | 5.00 / 5.00 / 5.0 | 10.00 / 10.00 / "
                        "10.0 | 5.00 / 5.00 / 5.0 |")
    _intervals(tmp_path, half_width=1.0)
    assert "| DCS | **10.00** / **10.00** / 10.0 | **5.00** / **5.00** / 5.0 |" in \
        odometry.odometry_table(tmp_path)


def test_findings_count_falls_and_call_resolved_only_intervals_apart(tmp_path):
    _summary(tmp_path, odo_dcs=0.5, odo_l2=1.1)
    text = odometry.odometry_findings(tmp_path)
    assert "fall with the odometry for 1 of 2 batch runs (DCS); the median rises for L2." in text
    assert "No fall is called resolved" in text
    _intervals(tmp_path, half_width=3.0)  # DCS 10 [7, 13] -> 5 [2, 8]: the intervals overlap
    assert "Resolved fall of the RMSE (intervals apart): none." in \
        odometry.odometry_findings(tmp_path)
    _intervals(tmp_path, half_width=2.0)  # 10 [8, 12] -> 5 [3, 7]: apart
    assert "Resolved fall of the RMSE (intervals apart): DCS." in \
        odometry.odometry_findings(tmp_path)


def test_a_missing_dataset_names_the_command(tmp_path):
    _summary(tmp_path, 0.5, 1.1)
    path = tmp_path / "results" / "summary_real.csv"
    frame = pd.read_csv(path)
    frame[frame["dataset"] != DATASETS[-1]].to_csv(path, index=False)
    for text in (odometry.odometry_table(tmp_path), odometry.odometry_findings(tmp_path)):
        assert text.startswith("Not generated yet") and "snakemake --cores 2 real" in text


def test_writing_twice_changes_nothing(tmp_path):
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "odometry.md").write_text(
        (REPO / "docs" / "odometry.md").read_text(encoding="utf-8"), encoding="utf-8")
    _summary(tmp_path, 0.5, 0.9)
    _intervals(tmp_path, 1.0)
    files = {odometry.ODOMETRY: lambda text: odometry.odometry_text(text, tmp_path)}
    generated.write(tmp_path, files)
    assert generated.outdated(tmp_path, files) == []
    assert "for 2 of 2 batch runs (every one)" in (tmp_path / "docs" / "odometry.md").read_text(
        encoding="utf-8")
