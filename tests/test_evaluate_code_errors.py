"""Code errors at the reference: the clock-free check of every pseudorange against the RTK truth."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from demo_files import demo_table, run_demo

from bcead.cli import main
from bcead.evaluate.code_errors import (
    ERROR_STATISTICS,
    code_error_table,
    deviation_from_others,
    persistent_part,
    persistent_window,
    reference_code_errors,
    sampling_interval,
)
from bcead.io.truth import read_reference
from bcead.obs import write_table


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    paths = run_demo(tmp_path_factory.mktemp("code_errors"))
    table = demo_table(paths)
    paths["table"] = paths["out"].with_suffix(".parquet")
    write_table(table, paths["table"])
    return paths, table


def test_deviation_from_others_is_the_leave_one_out_median():
    rng = np.random.default_rng(3)
    groups = np.repeat(np.arange(40), rng.integers(1, 9, 40))
    values = np.round(rng.normal(size=groups.size), 1)  # ties included
    got = deviation_from_others(values, groups)
    for i in range(values.size):
        others = values[(groups == groups[i]) & (np.arange(values.size) != i)]
        want = values[i] - np.median(others) if others.size else np.nan
        assert got[i] == pytest.approx(want, nan_ok=True)


def test_persistent_part_stays_within_each_track():
    tow = np.concatenate([np.arange(0, 30, 0.1), np.arange(0, 30, 0.1)])
    sat = ["G01"] * 300 + ["G02"] * 300
    error = np.concatenate([np.full(300, 2.0), np.full(300, -1.0)])
    error[150:] = np.where(np.arange(150, 600) < 300, 7.0, error[150:])  # G01 steps after 15 s
    tow[200:300] += 5.0  # a 5-s gap: G01 has a third track
    frame = pd.DataFrame({"sat": sat, "tow": tow, "error": error})
    persistent = persistent_part(frame)
    assert np.allclose(persistent[300:], -1.0)  # never mixes G01 into G02
    assert np.allclose(persistent[:100], 2.0) and np.allclose(persistent[200:300], 7.0)
    assert 2.0 < persistent[150] < 7.0  # the window straddles G01's step


def test_errors_at_the_reference_are_the_injected_errors(demo):
    """On a replay the reference residuals equal the labels' errors treated the same way."""
    paths, table = demo
    errors = reference_code_errors(table, read_reference(paths["ref"]))
    labels = pd.read_parquet(paths["labels"])
    merged = errors.merge(labels[["tow", "sat", "code_error", "iono_residual",
                                  "tropo_residual"]], on=["tow", "sat"], validate="1:1")
    assert len(merged) == len(errors) > 0.95 * labels["tracked"].sum()
    injected = merged["code_error"] + merged["iono_residual"] + merged["tropo_residual"]
    expected = deviation_from_others(injected.to_numpy(), merged["epoch"].to_numpy())
    difference = np.abs(merged["error"] - expected)
    # what remains: the table's troposphere model and a-priori position vs the replay's truth
    assert np.median(difference) < 0.05 and np.percentile(difference, 99) < 0.5
    assert np.corrcoef(merged["error"], expected)[0, 1] > 0.99


def test_error_table_rows_and_groups(demo):
    paths, table = demo
    errors = reference_code_errors(table, read_reference(paths["ref"]))
    result = code_error_table(errors)
    assert list(result.index) == list(ERROR_STATISTICS)
    assert result.at["n_measurements", "ALL"] == len(errors)
    cn0 = [c for c in result.columns if c.startswith("C/N0")]
    assert result.loc["n_measurements", cn0].sum() == len(errors)
    assert 0.0 < result.at["auc_cn0", "ALL"] < 1.0
    assert result.at["persistent_std", "ALL"] < result.at["fast_std", "ALL"]  # lq thermal noise
    without_snr = code_error_table(errors.assign(snr=np.nan))
    assert not any(c.startswith("C/N0") for c in without_snr.columns)
    assert np.isnan(without_snr.at["auc_cn0", "ALL"])


def test_report_errors_command_writes_the_three_tables(demo, tmp_path):
    paths, _ = demo
    stem = tmp_path / "code_errors_demo"
    code = main(["report", "errors", "--observations", str(paths["table"]), "--reference",
                 str(paths["ref"]), "--title", "Demo: lq", "--out-stem", str(stem)])
    assert code == 0
    markdown = stem.with_suffix(".md").read_text()
    assert markdown.startswith("# Demo: lq: code errors at the reference")
    assert stem.with_suffix(".csv").read_text().splitlines()[0].startswith("statistic,ALL,")
    assert "\\begin{table}" in stem.with_suffix(".tex").read_text()


def test_report_errors_names_the_file_when_nothing_matches(demo, tmp_path, capsys):
    paths, _ = demo
    shifted = tmp_path / "shifted.xyz"
    truth = np.loadtxt(paths["ref"])
    truth[:, 0] += 1000.0
    np.savetxt(shifted, truth, fmt="%.4f")
    code = main(["report", "errors", "--observations", str(paths["table"]), "--reference",
                 str(shifted), "--title", "T", "--out-stem", str(tmp_path / "x")])
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"bcead: error: {paths['table']}") and "reference" in err
    assert not list(tmp_path.glob("x*"))


def test_each_constellation_has_its_own_clock(demo):
    """An inter-system clock offset (GLONASS vs GPS) does not leak into the errors."""
    paths, table = demo
    reference = read_reference(paths["ref"])
    split = table.assign(system=np.where(table["prn"] % 2 == 0, "R", "G"))
    offset = split.assign(pseudorange=split["pseudorange"]
                          + np.where(split["system"] == "R", 300.0, 0.0))
    base = reference_code_errors(split, reference)
    shifted = reference_code_errors(offset, reference)
    assert len(base) == len(shifted) > 0 and set(base["sat"]) == set(shifted["sat"])
    assert np.allclose(base["error"], shifted["error"], atol=1e-6)


def test_the_persistent_window_follows_the_sampling_interval(demo):
    """10 s at 10 Hz (the demo); a 30-s station file gets a 300-s mean, named so in the table,
    and its satellites keep their tracks (each epoch is not a track of its own)."""
    paths, table = demo
    errors = reference_code_errors(table, read_reference(paths["ref"]))
    assert sampling_interval(errors) == pytest.approx(0.1)
    assert code_error_table(errors).attrs["row_labels"] == {
        "persistent_std": "std. dev., 10-s mean"}
    rng = np.random.default_rng(5)
    tow = np.tile(30.0 * np.arange(240), 2)
    slow = 3.0 * np.sin(2 * np.pi * tow / 7200.0)   # a 2-h multipath-like error
    frame = pd.DataFrame({"epoch": np.tile(np.arange(240), 2), "tow": tow,
                          "sat": np.repeat(["G01", "G02"], 240),
                          "elevation": 45.0, "snr": 45.0,
                          "error": slow + rng.normal(0, 0.1, 480)})
    assert sampling_interval(frame) == 30.0 and persistent_window(30.0) == 300.0
    result = code_error_table(frame)
    assert result.attrs["row_labels"] == {"persistent_std": "std. dev., 300-s mean"}
    # the noise is the fast part (had every 30-s epoch been a track, it would be zero)
    assert 0.05 < result.at["fast_std", "ALL"] < 0.3 < 2.0 < result.at["persistent_std", "ALL"]
    from bcead.report.tables import to_markdown

    text = to_markdown(result, title="t", highlight=False)
    assert "std. dev., 300-s mean" in text and "10-s" not in text
