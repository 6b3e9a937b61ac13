"""The per-epoch figures: error over time with the satellites, the error CDF, residuals vs
elevation / C/N0; on generated series and on the real embedded smartLoc part 1."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from bcead.cli import main
from bcead.data.embedded import embedded_path
from bcead.report import error_figures, figures, residual_figures

PART1 = "smartloc-part1/Berlin_Potsdamer_Platz_part1_{}.txt.gz"


def _errors(n=600, dt=0.2, seed=0, gap_at=None):
    rng = np.random.default_rng(seed)
    tow = 1000.0 + dt * np.arange(n)
    if gap_at is not None:
        tow[gap_at:] += 60.0
    return pd.DataFrame({"week": 2000, "tow": tow, "horizontal": np.abs(rng.normal(3, 1, n))})


def test_decimation_keeps_every_extreme_and_at_most_max_points():
    rng = np.random.default_rng(1)
    y = rng.normal(size=10_000)
    y[1234], y[8765] = 50.0, -50.0
    keep = error_figures.decimate(y, 400)
    assert keep.size <= 400 and np.all(np.diff(keep) > 0)
    assert {1234, 8765} <= set(keep.tolist())
    np.testing.assert_array_equal(error_figures.decimate(y[:300], 400), np.arange(300))


def test_satellites_per_epoch_counts_the_fit_and_the_kept():
    frame = pd.DataFrame({"week": 1, "tow": [0.0, 0.0, 0.0, 1.0, 1.0],
                          "sat": ["G01", "G02", "G03", "G01", "G02"],
                          "downweighted": [False, True, False, True, True]})
    out = error_figures.satellites_per_epoch(frame)
    assert out["satellites"].tolist() == [3, 2] and out["kept"].tolist() == [2, 0]


def test_error_time_data_are_the_binned_series_and_gaps_break_the_lines():
    errors = {"l2": _errors(gap_at=300), "bce-ad": _errors(seed=1, gap_at=300)}
    fig, data = error_figures.error_time(errors, title="t", bins=10)
    assert list(data.columns[:4]) == ["t_start_s", "t_end_s", "l2_median", "l2_max"]
    assert data["t_start_s"].iloc[0] == 0.0
    assert data["t_end_s"].iloc[-1] == pytest.approx(0.2 * 599 + 60.0)
    first = errors["l2"]["tow"] - 1000.0 < data["t_end_s"].iloc[0]
    assert data["l2_median"].iloc[0] == pytest.approx(errors["l2"]["horizontal"][first].median())
    assert data["l2_max"].max() == pytest.approx(errors["l2"]["horizontal"].max())
    line = fig.axes[0].lines[0].get_xydata()
    assert np.isnan(line).any(axis=1).sum() == 1      # one break, at the 60-s gap
    assert len(fig.axes) == 1                         # no satellites given: one panel


def test_error_time_with_satellites_adds_the_count_panel():
    errors = {"dcs": _errors(n=4)}
    meas = pd.DataFrame({"week": 2000, "tow": np.repeat(errors["dcs"]["tow"].to_numpy(), 2),
                         "sat": ["G01", "G02"] * 4, "downweighted": [False, True] * 4})
    sats = {"dcs": error_figures.satellites_per_epoch(meas)}
    fig, data = error_figures.error_time(errors, title="t", satellites=sats, bins=2)
    assert len(fig.axes) == 2
    assert data["satellites_max"].tolist() == [2.0, 2.0]
    assert data["dcs_kept_min"].tolist() == [1.0, 1.0]
    assert [t.get_text() for t in fig.axes[1].get_legend().get_texts()] == ["in the fit",
                                                                            "kept by DCS"]


def test_error_cdf_draws_the_empirical_quantiles():
    rng = np.random.default_rng(3)
    errors = {"l2": rng.lognormal(1, 0.3, 999), "dcs": rng.lognormal(0.5, 0.3, 999)}
    fig, data = error_figures.error_cdf(errors, title="t")
    assert list(data.columns) == ["probability", "l2", "dcs"]
    p = data["probability"].to_numpy()
    assert p[0] == 0.0 and p[-1] == 1.0 and np.all(np.diff(p) > 0)
    assert data["l2"].iloc[-1] == errors["l2"].max() and data["dcs"].iloc[0] == errors["dcs"].min()
    half = int(np.flatnonzero(p == 0.5)[0])
    assert data["l2"].iloc[half] == np.sort(errors["l2"])[499]
    np.testing.assert_array_equal(fig.axes[0].lines[0].get_xdata(), data["l2"])
    assert fig.axes[0].get_xscale() == "linear"
    errors["l2"] = np.r_[errors["l2"], 500.0]
    fig, _ = error_figures.error_cdf(errors, title="t")
    assert fig.axes[0].get_xscale() == "log"


def _measurements(n=3000, snr=True, seed=2):
    rng = np.random.default_rng(seed)
    el = rng.uniform(5, 90, n)
    return pd.DataFrame({"week": 1, "tow": np.arange(n) // 10 * 1.0,
                         "sat": [f"G{i % 10 + 1:02d}" for i in range(n)],
                         "code_residual_final": rng.normal(0, 30 / el, n),
                         "elevation": el, "snr": rng.uniform(25, 50, n) if snr else np.nan,
                         "downweighted": rng.random(n) < 0.2})


def test_residual_bins_hold_every_measurement():
    frame = _measurements()
    fig, data = residual_figures.residuals_vs_signal({"l2": frame, "dcs": frame}, title="t",
                                                     max_points=500)
    assert list(data.columns[:4]) == ["estimator", "axis", "bin_low", "bin_high"]
    for (est, axis), group in data.groupby(["estimator", "axis"]):
        assert group["n"].sum() == len(frame), (est, axis)
        assert group["n_downweighted"].sum() == frame["downweighted"].sum()
    low = data[(data.axis == "elevation") & (data.bin_low == 5.0)].iloc[0]
    sel = frame["elevation"] < 10.0
    assert low["median"] == pytest.approx(frame.loc[sel, "code_residual_final"].median())
    assert len(fig.axes) == 4
    drawn = sum(len(c.get_offsets()) for c in fig.axes[0].collections[:2])
    assert drawn == 500                                  # the fixed-seed subsample


def test_a_file_without_cn0_gets_the_elevation_panels_only():
    fig, data = residual_figures.residuals_vs_signal({"l2": _measurements(snr=False)},
                                                     title="t")
    assert len(fig.axes) == 1 and set(data["axis"]) == {"elevation"}


def test_ground_trace_of_a_30_s_station_file_is_drawn_and_measured():
    t = 30.0 * np.arange(120)
    en = np.column_stack([np.cos(t / 600.0), np.sin(t / 600.0)]) * 100.0
    fig, data = figures.ground_trace(en, title="t", reference_t=t)
    steps = np.hypot(*np.diff(en, axis=0).T).sum()
    assert data.loc[0, "path_length"] == pytest.approx(steps)
    assert not np.isnan(fig.axes[0].lines[0].get_xydata()).any()
    assert fig.axes[0].get_legend().get_texts()[0].get_text() == "reference"
    gap = np.r_[t[:60], t[60:] + 3600.0]
    _, data = figures.ground_trace(en, title="t", reference_t=gap)
    assert data.loc[0, "path_length"] == pytest.approx(steps - np.hypot(*(en[60] - en[59])))


def test_gap_threshold_follows_the_sampling_interval():
    assert figures.gap_threshold(np.arange(10) * 0.1) == pytest.approx(0.5)
    assert figures.gap_threshold(np.arange(10) * 30.0) == pytest.approx(150.0)
    assert figures.gap_threshold(np.array([5.0])) == np.inf


@pytest.fixture(scope="module")
def part1_run(tmp_path_factory):
    """DCS on the real embedded smartLoc part 1, evaluated, and every new figure of it."""
    d = tmp_path_factory.mktemp("part1")
    gt = str(embedded_path(PART1.format("GT")))
    steps = [
        ["observations", "--obs", str(embedded_path(PART1.format("Input"))), "--format",
         "smartloc", "--out", str(d / "t.parquet")],
        ["estimate", str(d / "t.parquet"), "--estimator", "dcs", "--out", str(d / "dcs.csv"),
         "--measurements", str(d / "dcs.m.parquet")],
        ["evaluate", str(d / "dcs.csv"), "--reference", gt, "--reference-format", "smartloc",
         "--out", str(d / "dcs.e.parquet"), "--summary", str(d / "dcs.s.json")],
        ["report", "error-time", "--errors", f"dcs={d / 'dcs.e.parquet'}", "--measurements",
         f"dcs={d / 'dcs.m.parquet'}", "--title", "Real", "--out-stem", str(d / "error_time")],
        ["report", "error-cdf", "--errors", f"dcs={d / 'dcs.e.parquet'}", "--title", "Real",
         "--out-stem", str(d / "error_cdf")],
        ["report", "residuals", "--measurements", f"dcs={d / 'dcs.m.parquet'}", "--title",
         "Real", "--out-stem", str(d / "residuals"), "--max-points", "2000"],
    ]
    for argv in steps:
        assert main(argv) == 0, argv
    return d


def test_the_real_part1_figures(part1_run):
    d = part1_run
    for stem in ("error_time", "error_cdf", "residuals"):
        for suffix in figures.FIGURE_SUFFIXES:
            assert (d / f"{stem}{suffix}").stat().st_size > 0, (stem, suffix)
    summary = json.loads((d / "dcs.s.json").read_text())
    cdf = pd.read_csv(d / "error_cdf.csv")
    assert cdf["dcs"].iloc[-1] == pytest.approx(summary["max"], abs=5e-4)
    timeline = pd.read_csv(d / "error_time.csv")
    assert timeline["dcs_max"].max() == pytest.approx(summary["max"], abs=5e-4)
    table = pd.read_parquet(d / "t.parquet")
    per_epoch = table.groupby("epoch")["sat"].nunique()
    assert timeline["satellites_max"].max() == per_epoch.max()
    assert (timeline["dcs_kept_min"] <= timeline["satellites_min"]).all()
    residuals = pd.read_csv(d / "residuals.csv")
    assert set(residuals["axis"]) == {"elevation", "snr"}   # smartLoc has C/N0
    assert residuals.groupby("axis")["n"].sum().tolist() == [len(table)] * 2
