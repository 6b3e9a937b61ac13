"""Statistic tables: fixed formats, the paper's row colouring, ties, escaping, summaries."""

from __future__ import annotations

import numpy as np

from bcead.report import tables

SUMMARIES = {
    "l2": {"median": 9.84, "variance": 0.33, "max": 14.84, "n_matched": 10711, "mean": 9.9},
    "dcs": {"median": 10.82, "variance": 0.21, "max": 16.10, "n_matched": 10711},
    "bce": {"median": 3.58, "variance": 393.32, "max": 103.64, "n_matched": 10700},
    "bce-ad": {"median": 3.58, "variance": 393.32, "max": 103.64, "n_matched": 10700},
}


def test_table_layout_and_csv_formats():
    table = tables.statistics_table(SUMMARIES)
    assert list(table.index) == ["median", "variance", "max"]
    assert list(table.columns) == ["l2", "dcs", "bce", "bce-ad"]
    csv = tables.to_csv(table, decimals=3)
    assert csv.splitlines()[0] == "statistic,l2,dcs,bce,bce-ad"
    assert csv.splitlines()[1] == "median,9.840,10.820,3.580,3.580"


def test_counts_are_integers_and_missing_values_empty():
    table = tables.statistics_table(SUMMARIES, ["mean", "n_matched"])
    lines = tables.to_csv(table).splitlines()
    assert lines[1] == "mean,9.900,,,"
    assert lines[2] == "n_matched,10711,10711,10700,10700"


def test_latex_colours_row_minimum_green_and_maximum_red_with_ties():
    tex = tables.to_latex(tables.statistics_table(SUMMARIES), caption="Collect 2", label="t")
    median = next(line for line in tex.splitlines() if line.startswith("median"))
    assert median.count(r"\cellcolor{green!25}3.58") == 2  # BCE and BCE-AD tie
    assert r"\cellcolor{red!25}10.82" in median
    assert r"\cellcolor" not in median.split("&")[1]  # L2 is neither
    assert r"\usepackage[table]{xcolor}" in tex and r"\toprule" in tex


def test_markdown_marks_and_display_names():
    md = tables.to_markdown(tables.statistics_table(SUMMARIES), title="Replay: drive 1")
    assert md.startswith("# Replay: drive 1\n")
    assert "| statistic | L2 | DCS | BCE | BCE-AD |" in md
    assert "| variance (m^2) | 0.33 | **0.21** | *393.32* | *393.32* |" in md


def test_rows_with_equal_printed_values_are_not_marked():
    same = {"a": {"median": 1.0001}, "b": {"median": 1.0004}}
    tex = tables.to_latex(tables.statistics_table(same, ["median"]), caption="c", label="l")
    assert r"\cellcolor" not in tex  # both print as 1.00


def test_latex_escapes_special_characters():
    assert tables.latex_escape("drive_1 50% & #2") == r"drive\_1 50\% \& \#2"


def test_nan_variance_is_dash_in_readable_tables():
    table = tables.statistics_table({"l2": {"median": 1.0, "variance": None, "max": 2.0}})
    assert np.isnan(table.at["variance", "l2"])
    assert "| variance (m^2) | - |" in tables.to_markdown(table, title="t")


def test_summary_table_over_datasets():
    runs = {("d1", "l2"): SUMMARIES["l2"], ("d1", "bce"): SUMMARIES["bce"],
            ("d2", "l2"): SUMMARIES["dcs"]}
    table = tables.summary_table(runs, rows=("median", "variance", "max"))
    assert list(table.index) == [("d1", "median"), ("d1", "variance"), ("d1", "max"),
                                 ("d2", "median"), ("d2", "variance"), ("d2", "max")]
    csv = tables.to_csv(table).splitlines()
    assert csv[0] == "dataset,statistic,l2,bce"
    assert csv[4] == "d2,median,10.820,"
    assert "d1 median (m)" in tables.to_markdown(table, title="s")
    rows = [r for _, r in tables.summary_table(runs).index[:5]]
    assert rows == ["median", "variance", "max", "rmse", "p95"]


def test_summary_peers_are_columns_beside_the_estimators_never_highlighted():
    runs = {("d1", "l2"): {"median": 2.0, "max": 9.0}, ("d1", "dcs"): {"median": 3.0, "max": 8.0},
            ("d2", "l2"): {"median": 5.0, "max": 7.0}}
    peers = {"d1": [("libRSF stmm", {"median": 1.0, "max": 50.0})]}
    table = tables.summary_table(runs, rows=("median", "max"), peers=peers)
    assert list(table.columns) == ["l2", "dcs", "peer:libRSF stmm"]
    assert tables.to_csv(table).splitlines()[0] == "dataset,statistic,l2,dcs,peer:libRSF stmm"
    assert np.isnan(table.at[("d2", "median"), "peer:libRSF stmm"])
    md = tables.to_markdown(table, title="s")
    assert "| libRSF stmm (peer) |" in md
    assert "| d1 median (m) | *2.00* | *3.00* | 1.00 |" not in md  # the peer's 1.00 is no best
    assert "| d1 median (m) | **2.00** | *3.00* | 1.00 |" in md
    assert "| d2 median (m) | 5.00 | - | - |" in md
    assert "not run by bcead" in md


def test_write_all_is_deterministic(tmp_path):
    table = tables.statistics_table(SUMMARIES)
    first = tables.write_all(table, tmp_path / "a" / "stats_x", title="T", label="tab:x")
    texts = [p.read_bytes() for p in first]
    second = tables.write_all(table, tmp_path / "a" / "stats_x", title="T", label="tab:x")
    assert [p.name for p in first] == ["stats_x.csv", "stats_x.md", "stats_x.tex"]
    assert [p.read_bytes() for p in second] == texts


def test_markdown_and_latex_round_the_csv_number_not_the_unrounded_one(tmp_path):
    summaries = {"l2": {"median": 21.4049, "variance": 1.0, "max": 9.0},
                 "dcs": {"median": 3.0, "variance": 2.0, "max": 5.0}}
    table = tables.statistics_table(summaries)
    csv, md, tex = (p.read_text() for p in tables.write_all(
        table, tmp_path / "s", title="T", label="tab:s", csv_decimals=3, decimals=2))
    assert "median,21.405,3.000" in csv
    assert "*21.41*" in md and "21.40" not in md  # what a reader rounding the CSV gets
    assert "21.41" in tex
    shown = tables.as_written(table, 3)
    assert shown.at["median", "l2"] == 21.405 and table.at["median", "l2"] == 21.4049


def test_sixteen_estimator_columns_keep_registry_names_and_fit_the_page():
    from bcead.estimators import ESTIMATORS

    names = list(ESTIMATORS)
    summaries = {n: {"median": 1.0 + i / 10, "variance": 0.1, "max": 9.0 - i / 10}
                 for i, n in enumerate(names)}
    table = tables.statistics_table(summaries)
    md = tables.to_markdown(table, title="t")
    header = md.splitlines()[2]
    assert header.count("|") == len(names) + 2 and "RAIM-FDE" in header and "GNC-TLS" in header
    assert "**1.00**" in md and "*2.50*" in md
    wide = tables.to_latex(table, caption="c", label="l")
    assert r"\resizebox{\textwidth}{!}{%" in wide and r"\end{tabular}}" in wide
    narrow = tables.to_latex(tables.statistics_table(SUMMARIES), caption="c", label="l")
    assert "resizebox" not in narrow and "graphicx" not in narrow
