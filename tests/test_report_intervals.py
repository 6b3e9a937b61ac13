"""The bootstrap tables (_ci, _diff), best-set marks in the summary tables and the figure."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from bcead.cli import main
from bcead.evaluate.bootstrap import BootstrapSettings, bootstrap_runs
from bcead.report import intervals, tables


def _result(seed: int = 0):
    rng = np.random.default_rng(seed)
    x = 10.0 + np.abs(np.cumsum(rng.standard_normal(400)) * 0.1)
    runs = {"l2": x + 2.0, "dcs": x, "tukey": x + 0.01 * rng.standard_normal(400)}
    return bootstrap_runs(runs, settings=BootstrapSettings(resamples=300, seed=seed))


def test_ci_rows_cover_every_run_and_statistic_and_the_max_has_no_interval():
    ci, diff = intervals.interval_frames("d", _result())
    assert tuple(ci.columns) == intervals.CI_COLUMNS
    assert tuple(diff.columns) == intervals.DIFF_COLUMNS
    assert list(dict.fromkeys(ci["statistic"])) == ["median", "variance", "max", "rmse", "p95"]
    top = ci[ci["statistic"] == "max"]
    assert top["ci_low"].isna().all() and not top["best_set"].any()
    median = ci[ci["statistic"] == "median"].set_index("estimator")
    assert not median.at["l2", "best_set"] and median.at["dcs", "best_set"]


def test_differences_are_to_l2_and_to_the_best_never_to_itself():
    result = _result()
    _, diff = intervals.interval_frames("d", result)
    median = diff[diff["statistic"] == "median"]
    best = result.best("median")
    assert set(median["baseline"]) == {"l2", best}
    assert not (median["estimator"] == median["baseline"]).any()
    row = median[(median["estimator"] == "l2") & (median["baseline"] == best)].iloc[0]
    assert row["ci_low"] > 0  # L2 is resolved as worse


def test_a_best_that_is_l2_is_listed_once():
    e = np.linspace(1, 3, 100)
    result = bootstrap_runs({"l2": e, "dcs": e + 1}, settings=BootstrapSettings(resamples=100))
    _, diff = intervals.interval_frames("d", result)
    assert len(diff[diff["statistic"] == "median"]) == 1


def test_csv_text_is_fixed_format_and_read_back(tmp_path):
    ci, _ = intervals.interval_frames("d", _result())
    path = intervals.write_csv(ci, tmp_path / "x_ci.csv", decimals=3)
    text = path.read_text()
    assert text.splitlines()[0] == ",".join(intervals.CI_COLUMNS)
    assert ",true" in text and ",false" in text and ",,," in text  # the max: no interval
    back = intervals.read_intervals(path)
    assert back["best_set"].dtype == bool and len(back) == len(ci)
    assert intervals.write_csv(ci, tmp_path / "y.csv").read_text() == text


def test_the_summary_bolds_exactly_the_best_sets_and_never_a_peer():
    ci, _ = intervals.interval_frames("d", _result())
    summaries = {("d", r): {s: float(v) for s, v in
                            ci[ci["estimator"] == r].set_index("statistic")["value"].items()}
                 for r in ("l2", "dcs", "tukey")}
    table = tables.summary_table(summaries, peers={"d": [("libRSF", {"median": 1.0})]})
    marks = intervals.best_set_marks(ci)
    text = tables.to_markdown(table, title="T", marks=marks, note="N")
    bold = {(line.split(" | ")[0].lstrip("| "), k) for line in text.splitlines()
            for k, cell in enumerate(line.split(" | ")) if cell.startswith("**")}
    expected = {(f"d {tables.ROW_LABELS[s]} ({tables.STATISTIC_UNITS[s]})",
                 1 + ["l2", "dcs", "tukey"].index(e)) for (_, s), e in marks}
    assert bold == expected and bold
    assert "*" not in text.split("| d median")[1].split("|")[-2]  # the peer
    assert "\n\nN\n" in text
    latex = tables.to_latex(table, caption="T", label="t", marks=marks)
    assert latex.count("green!25") == len(marks) and "red!25" not in latex


def test_interval_figure_data_are_the_plotted_rows():
    ci, _ = intervals.interval_frames("d", _result())
    fig, data = intervals.interval_figure(ci, title="T")
    assert set(data["statistic"]) == set(intervals.PLOTTED)
    assert len(fig.axes) == len(intervals.PLOTTED)


def _errors_file(path, values):
    n = len(values)
    frame = pd.DataFrame({"week": np.full(n, 2000, "int64"), "tow": np.arange(n) * 0.2,
                          "ref_tow": np.arange(n) * 0.2, "horizontal": values})
    frame.to_parquet(path)
    return path


def test_bootstrap_and_summary_commands_write_the_target_tables(tmp_path):
    rng = np.random.default_rng(9)
    x = 5.0 + np.abs(np.cumsum(rng.standard_normal(300))) * 0.05
    stems = []
    summaries = []
    for d in ("a", "b"):
        files = {r: _errors_file(tmp_path / f"{d}_{r}.parquet", v)
                 for r, v in (("l2", x + 1.0), ("dcs", x))}
        stem = tmp_path / f"{d}_bootstrap"
        argv = ["report", "bootstrap", "--errors", *[f"{r}={p}" for r, p in files.items()],
                "--dataset", d, "--out-stem", str(stem), "--resamples", "200"]
        assert main(argv) == 0
        assert json.loads((tmp_path / f"{d}_bootstrap.json").read_text())["resamples"] == 200
        stems.append(str(stem))
        for r, p in files.items():
            values = pd.read_parquet(p)["horizontal"].to_numpy()
            summary = tmp_path / f"{d}_{r}.summary.json"
            summary.write_text(json.dumps({"median": float(np.median(values)),
                                           "variance": float(np.var(values, ddof=1)),
                                           "max": float(values.max()),
                                           "rmse": float(np.sqrt(np.mean(values ** 2))),
                                           "p95": float(np.percentile(values, 95))}))
            summaries.append(f"{d}/{r}={summary}")
    out = tmp_path / "summary_t"
    assert main(["report", "summary", "--summary", *summaries, "--title", "T",
                 "--out-stem", str(out), "--bootstrap", *stems]) == 0
    ci = intervals.read_intervals(f"{out}_ci.csv")
    summary = pd.read_csv(f"{out}.csv").set_index(["dataset", "statistic"])
    for row in ci.itertuples():
        assert row.value == pytest.approx(summary.at[(row.dataset, row.statistic),
                                                     row.estimator], abs=5e-4)
    assert set(ci["dataset"]) == {"a", "b"}
    assert (tmp_path / "summary_t_diff.csv").exists()
    assert (tmp_path / "summary_t" / "intervals.png").exists()
    assert "best set" in (tmp_path / "summary_t.md").read_text()
    first = (tmp_path / "summary_t_ci.csv").read_text()
    assert main(["report", "summary", "--summary", *summaries, "--title", "T",
                 "--out-stem", str(out), "--bootstrap", *stems]) == 0
    assert (tmp_path / "summary_t_ci.csv").read_text() == first


def test_a_variant_is_also_compared_with_its_plain_estimator():
    rng = np.random.default_rng(3)
    x = 5.0 + np.abs(rng.standard_normal(200))
    result = bootstrap_runs({"l2": x + 1, "tukey": x, "tukey@wls_start": x + 0.5},
                            settings=BootstrapSettings(resamples=100))
    _, diff = intervals.interval_frames("d", result)
    rows = diff[(diff["estimator"] == "tukey@wls_start") & (diff["statistic"] == "median")]
    assert sorted(rows["baseline"]) == ["l2", "tukey"]
    assert rows.set_index("baseline").at["tukey", "difference"] == pytest.approx(0.5)


def _dataset_runs(tmp_path, runs: dict, resamples: int = 300):
    """Errors, summaries (bcead.evaluate.stats.summarize) and the bootstrap of one dataset's
    runs; returns the ``--summary`` pairs and the bootstrap stem."""
    from bcead.evaluate.stats import summarize

    files = {r: _errors_file(tmp_path / f"{r}.errors.parquet", v) for r, v in runs.items()}
    stem = tmp_path / "bootstrap"
    assert main(["report", "bootstrap", "--errors", *[f"{r}={p}" for r, p in files.items()],
                 "--dataset", "d", "--out-stem", str(stem), "--resamples", str(resamples)]) == 0
    pairs = []
    for r, v in runs.items():
        path = tmp_path / f"{r}.summary.json"
        path.write_text(json.dumps(summarize(v)))
        pairs.append(f"{r}={path}")
    return pairs, stem


def _stats(tmp_path, pairs, *extra):
    argv = ["report", "stats", "--summary", *pairs, "--title", "T",
            "--out-stem", str(tmp_path / "stats_d"), "--extra-stem",
            str(tmp_path / "stats_extra_d"), *extra]
    return main(argv)


def _bold(md: str, runs: list[str]) -> dict[str, set[str]]:
    """Row label -> the runs whose cell is bold."""
    out = {}
    for line in md.splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if len(cells) == len(runs) + 1 and cells[0] not in ("statistic", "---"):
            out[cells[0]] = {r for r, c in zip(runs, cells[1:], strict=True)
                             if c.startswith("**")}
    return out


def test_stats_tables_bold_the_best_set_of_the_datasets_bootstrap(tmp_path):
    rng = np.random.default_rng(5)
    walk = 6.0 + np.abs(np.cumsum(rng.standard_normal(500))) * 0.1
    runs = {"l2": walk + 3.0 + np.abs(rng.standard_normal(500)),  # clearly worse
            "dcs": walk + np.abs(rng.standard_normal(500)),
            "tukey": walk + np.abs(rng.standard_normal(500))}  # dcs and tukey: within noise
    pairs, stem = _dataset_runs(tmp_path, runs)
    assert _stats(tmp_path, pairs, "--bootstrap", str(stem)) == 0
    ci = intervals.read_intervals(f"{stem}_ci.csv")
    paper = (tmp_path / "stats_d.md").read_text()
    extra = (tmp_path / "stats_extra_d.md").read_text()
    bold = _bold(paper, list(runs)) | _bold(extra, list(runs))
    assert bold["median (m)"] == {"dcs", "tukey"} and bold["RMSE (m)"] == {"dcs", "tukey"}
    for row in ("max (m)", "mean (m)", "std. dev. (m)", "min (m)", "matched epochs"):
        assert bold[row] == set(), row  # no interval: never marked as resolved
    expected = {(tables.ROW_LABELS[s], e) for s, e in
                zip(ci["statistic"], ci["estimator"], strict=True)
                if ci.loc[(ci["statistic"] == s) & (ci["estimator"] == e), "best_set"].item()}
    shown = {(label.rsplit(" (", 1)[0], r) for label, rs in bold.items() for r in rs}
    assert shown == expected  # exactly the bootstrap's best sets, the same file as the summary's
    assert "best set" in paper and "paired 95% moving-block bootstrap" in paper
    assert "Rows without an interval (max) are never marked." in paper
    assert "(mean, std. dev., min, matched epochs)" in extra
    assert "*" not in paper.replace("**", "") and "italic" not in paper  # no single worst
    tex = (tmp_path / "stats_d.tex").read_text()
    assert tex.count("green!25") == sum(len(bold[k]) for k in _bold(paper, list(runs)))
    assert "red!25" not in tex
    again = (tmp_path / "stats_d.md").read_bytes()
    assert _stats(tmp_path, pairs, "--bootstrap", str(stem)) == 0
    assert (tmp_path / "stats_d.md").read_bytes() == again


def test_one_clearly_better_run_is_bold_alone(tmp_path):
    rng = np.random.default_rng(6)
    walk = 6.0 + np.abs(np.cumsum(rng.standard_normal(500))) * 0.1
    runs = {"l2": walk + 2.0 + np.abs(rng.standard_normal(500)),
            "dcs": walk + np.abs(rng.standard_normal(500))}
    pairs, stem = _dataset_runs(tmp_path, runs)
    assert _stats(tmp_path, pairs, "--bootstrap", str(stem)) == 0
    bold = _bold((tmp_path / "stats_d.md").read_text(), list(runs))
    assert bold["median (m)"] == {"dcs"} and bold["max (m)"] == set()


def test_stats_without_a_bootstrap_mark_nothing_and_a_foreign_bootstrap_is_refused(tmp_path):
    e = np.linspace(1.0, 3.0, 120)
    pairs, stem = _dataset_runs(tmp_path, {"l2": e + 1.0, "dcs": e}, resamples=100)
    assert _stats(tmp_path, pairs) == 0
    md = (tmp_path / "stats_d.md").read_text()
    assert "**" not in md and "No cell is marked" in md
    assert r"\cellcolor" not in (tmp_path / "stats_d.tex").read_text()
    assert _stats(tmp_path, pairs[:1], "--bootstrap", str(stem)) != 0  # runs differ
