"""docs/real_data.md: every result in it is generated from the committed real target."""

from __future__ import annotations

import re
from pathlib import Path

import pandas as pd

from bcead.docs import generated, real_data
from bcead.evaluate.code_errors import ERROR_STATISTICS

REPO = Path(__file__).resolve().parents[1]
RECEIVER, RTK = real_data.RECORDINGS


def test_the_committed_real_data_doc_is_up_to_date():
    current = (REPO / "docs" / "real_data.md").read_text(encoding="utf-8")
    assert real_data.real_data_text(current, REPO) == current, \
        "docs/real_data.md is out of date: run python -m bcead.docs --write"


def test_no_number_outside_the_generated_parts_is_a_result():
    """Outside its markers the doc holds no decimal figure (a result is generated, never typed)."""
    text = (REPO / "docs" / "real_data.md").read_text(encoding="utf-8")
    prose = re.sub(r"<!-- BEGIN generated: (\S+).*?<!-- END generated: \1 -->", "", text,
                   flags=re.S)
    assert re.findall(r"\d+\.\d+", prose) == ["5.6"]  # Kaplan and Hegarty's section


def _code_errors(root: Path, dataset: str, offset: float) -> None:
    groups = ["ALL", "C/N0 >=45", "C/N0 <30", "EL >=45", "EL <10"]
    rows = [{"statistic": s, **{g: (offset + i + 0.5 * j if s not in ("satellite_bias_std",
                                                                   "auc_cn0", "auc_elevation")
                                    or g == "ALL" else None)
                                for j, g in enumerate(groups)}}
            for i, s in enumerate(ERROR_STATISTICS)]
    folder = root / "results" / "real" / dataset
    folder.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(rows).to_csv(folder / f"code_errors_{dataset}.csv", index=False)
    pd.DataFrame([{"statistic": "n_matched", "l2": 600 + offset, "dcs": 600 + offset}]).to_csv(
        folder / f"stats_extra_{dataset}.csv", index=False)


def test_the_code_error_parts_come_from_the_committed_files_or_say_they_are_missing(tmp_path):
    assert real_data.code_error_table(tmp_path).startswith("Not generated yet: `results/real/")
    assert "snakemake --cores 2 real" in real_data.recordings_sentence(tmp_path)
    _code_errors(tmp_path, RECEIVER, 0.0)
    assert RTK in real_data.code_error_table(tmp_path)  # the second file is still missing
    _code_errors(tmp_path, RTK, 100.0)
    lines = real_data.code_error_table(tmp_path).splitlines()
    assert lines[0] == "| group | statistic | receiver | rtk |"
    assert lines[2] == "| ALL | measurements | 0 | 100 |"
    assert lines[3] == "| ALL | mean (bias) (m) | 2.00 | 102.00 |"
    assert "| C/N0 <30 | robust std. dev. (m) | 5.00 | 105.00 |" in lines
    assert real_data.recordings_sentence(tmp_path).endswith(
        "receiver: 600 epochs, 0 code measurements; rtk: 700 epochs, 100 code measurements.")


def test_the_settings_table_comes_from_the_variant_runs(tmp_path):
    runs = [f"{e}{v}" for v in ("", "@elevation", "@cn0_mask_35") for e in ("l2", "dcs", "bce-ad")]
    (tmp_path / "results").mkdir()
    rows = [{"dataset": d, "statistic": s, **{r: 10.0 + i for i, r in enumerate(runs)}}
            for d in (RECEIVER, RTK) for s in ("median", "rmse", "max")]
    pd.DataFrame(rows).to_csv(tmp_path / "results" / "summary_real.csv", index=False)
    lines = real_data.settings_table(tmp_path).splitlines()
    assert lines[0] == "| variant | data | L2 | DCS | BCE-AD |"
    assert lines[2] == ("| C/N0 weighting (the datasets') | receiver | 10.00 / 10.00 / 10.0 | "
                        "11.00 / 11.00 / 11.0 | 12.00 / 12.00 / 12.0 |")
    assert lines[5].startswith("| elevation weighting 1/sin(e) (`@elevation`) | rtk | 13.00")
    pd.DataFrame(rows).drop(columns=["dcs@elevation"]).to_csv(
        tmp_path / "results" / "summary_real.csv", index=False)
    assert real_data.settings_table(tmp_path).startswith("Not generated yet")


def test_the_doc_regenerates_before_and_after_the_bootstrap_tables(tmp_path):
    """Before ``_ci.csv`` exists the findings say how to make them; after, who is resolved
    better comes from the intervals, and writing twice changes nothing (``--check`` passes)."""
    (tmp_path / "docs").mkdir()
    doc = tmp_path / "docs" / "real_data.md"
    doc.write_text((REPO / "docs" / "real_data.md").read_text(encoding="utf-8"),
                   encoding="utf-8")
    (tmp_path / "results").mkdir()
    pd.DataFrame([(RECEIVER, s, 12.0, 10.0) for s in ("median", "rmse", "max")],
                 columns=["dataset", "statistic", "l2", "dcs"]).to_csv(
        tmp_path / "results" / "summary_real.csv", index=False)
    for d, offset in ((RECEIVER, 0.0), (RTK, 1.0)):
        _code_errors(tmp_path, d, offset)
    files = {real_data.REAL_DATA: lambda text: real_data.real_data_text(text, tmp_path)}
    generated.write(tmp_path, files)
    assert generated.outdated(tmp_path, files) == []
    assert "`results/summary_real_ci.csv`, `_diff.csv`) are not generated yet" in \
        doc.read_text(encoding="utf-8")
    pd.DataFrame([(RECEIVER, "l2", s, 12.0, 11.0, 13.0, "false") for s in ("median", "rmse")]
                 + [(RECEIVER, "dcs", s, 10.0, 9.0, 11.0, "true") for s in ("median", "rmse")],
                 columns=["dataset", "estimator", "statistic", "value", "ci_low", "ci_high",
                          "best_set"]).to_csv(tmp_path / "results" / "summary_real_ci.csv",
                                              index=False)
    pd.DataFrame([(RECEIVER, "dcs", "l2", s, -2.0, -3.0, -1.0) for s in ("median", "rmse")],
                 columns=["dataset", "estimator", "baseline", "statistic", "difference",
                          "ci_low", "ci_high"]).to_csv(
        tmp_path / "results" / "summary_real_diff.csv", index=False)
    assert generated.outdated(tmp_path, files) == [real_data.REAL_DATA]  # stale now ...
    generated.write(tmp_path, files)
    assert generated.outdated(tmp_path, files) == []  # ... and fresh once rewritten
    text = doc.read_text(encoding="utf-8")
    assert "| receiver, random walk | median | 1 of 2: DCS | 1: DCS | 0: none |" in text
    assert "| DCS | **10.00** / **10.00** / 10.0 |" in text
