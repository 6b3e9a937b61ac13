"""Figures: box statistics and trace data as plotted, byte-stable PNG/PDF (every kind of
figure, across processes), no run metadata."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from bcead.report import figures


def _errors():
    rng = np.random.default_rng(4)
    return {"l2": np.abs(rng.normal(8, 2, 500)), "bce-ad": np.abs(rng.normal(2, 1, 500))}


def test_box_plot_data_are_the_drawn_statistics():
    errors = _errors()
    fig, data = figures.box_plot(errors, title="Replay: x")
    assert list(data["estimator"]) == ["l2", "bce-ad"]
    for row, name in zip(data.itertuples(), errors, strict=True):
        q1, med, q3 = np.percentile(errors[name], [25, 50, 75])
        assert row.q1 == pytest.approx(q1) and row.median == pytest.approx(med)
        assert row.q3 == pytest.approx(q3) and row.n == 500
    ax = fig.axes[0]
    assert ax.get_title() == "Replay: x"
    assert [t.get_text() for t in ax.get_xticklabels()] == ["L2", "BCE-AD"]


def test_ground_trace_summaries():
    t = np.linspace(0, 2 * np.pi, 401)
    ref = np.column_stack([100 * np.cos(t), 100 * np.sin(t)])
    fig, data = figures.ground_trace(ref, {"l2": ref + 1.0}, title="trace")
    assert list(data["series"]) == ["reference", "l2"]
    assert data.loc[0, "path_length"] == pytest.approx(2 * np.pi * 100, rel=1e-4)
    assert data.loc[1, "east_min"] == pytest.approx(-99.0)
    assert len(fig.axes[0].lines) == 3  # reference, l2, start marker


_SCRIPT = """
import sys, numpy as np, pandas as pd
from bcead.report import error_figures, figures, partitions, residual_figures
rng = np.random.default_rng(1)
n = 600
tow = np.repeat(np.arange(60) * 1.0, 10)
meas = pd.DataFrame({
    "week": 2000, "tow": tow, "sat": [f"G{i % 10 + 1:02d}" for i in range(n)],
    "code_residual_first": rng.normal(0, 3, n), "phase_residual_first": rng.normal(0, .01, n),
    "code_residual_final": rng.normal(0, 3, n), "phase_residual_final": rng.normal(0, .01, n),
    "elevation": rng.uniform(10, 90, n), "azimuth": rng.uniform(0, 360, n),
    "snr": rng.uniform(25, 50, n), "label_first": rng.integers(0, 4, n),
    "label_final": rng.integers(0, 4, n), "downweighted": rng.random(n) < 0.2})
errors = {e: pd.DataFrame({"week": 2000, "tow": np.arange(300) * 0.2,
                           "horizontal": rng.lognormal(0, 0.5, 300)}) for e in ("l2", "bce-ad")}
en = np.cumsum(rng.normal(size=(300, 2)), axis=0)
drawn = {
    "box": figures.box_plot({k: e["horizontal"].to_numpy() for k, e in errors.items()},
                            title="t"),
    "trace": figures.ground_trace(en, {"l2": en + 1}, title="t",
                                  reference_t=np.arange(300) * 0.2),
    "time": error_figures.error_time(errors, title="t", satellites={
        "bce-ad": error_figures.satellites_per_epoch(meas)}),
    "cdf": error_figures.error_cdf({k: e["horizontal"] for k, e in errors.items()}, title="t"),
    "residuals": residual_figures.residuals_vs_signal({"bce-ad": meas}, title="t",
                                                      max_points=400),
    "partitions": partitions.final_partitions({"bce": meas, "bce-ad": meas}, title="t",
                                              max_points=400),
    "domains": partitions.domain_scatter(meas, title="t", max_points=400),
}
for name, (fig, data) in drawn.items():
    figures.save_figure(fig, f"{sys.argv[1]}_{name}", data, dpi=50)
"""
KINDS = ("box", "trace", "time", "cdf", "residuals", "partitions", "domains")


def test_saved_bytes_are_identical_across_processes(tmp_path):
    """Every kind of figure, drawn in two processes that differ in hash seed, time zone and
    SOURCE_DATE_EPOCH: the same bytes, and no date or software version inside."""
    for name, seed, zone, epoch in (("a", "1", "UTC", None), ("b", "2", "Asia/Tokyo", "1")):
        env = {**os.environ, "PYTHONHASHSEED": seed, "TZ": zone}
        env.pop("SOURCE_DATE_EPOCH", None)
        if epoch:
            env["SOURCE_DATE_EPOCH"] = epoch
        subprocess.run([sys.executable, "-c", _SCRIPT, str(tmp_path / name)], check=True,
                       env=env)
    for kind in KINDS:
        for suffix in figures.FIGURE_SUFFIXES:
            a = (tmp_path / f"a_{kind}{suffix}").read_bytes()
            assert a == (tmp_path / f"b_{kind}{suffix}").read_bytes(), (kind, suffix)
        pdf = (tmp_path / f"a_{kind}.pdf").read_bytes()
        assert b"CreationDate" not in pdf and b"Matplotlib" not in pdf, kind
        assert b"matplotlib" not in (tmp_path / f"a_{kind}.png").read_bytes().lower(), kind
    assert (tmp_path / "a_box.csv").read_text().splitlines()[0].startswith("estimator,n,")


def test_lines_are_broken_at_data_gaps():
    t = np.array([0.0, 0.1, 0.2, 5.0, 5.1])
    xy = np.arange(10.0).reshape(5, 2)
    out = figures.break_gaps(t, xy, max_gap_s=1.0)
    assert out.shape == (6, 2) and np.isnan(out[3]).all()
    np.testing.assert_array_equal(out[[0, 1, 2, 4, 5]], xy)
    _, data = figures.ground_trace(xy, title="t", reference_t=t)
    assert data.loc[0, "path_length"] == pytest.approx(2 * np.hypot(2, 2) + np.hypot(2, 2))


def test_long_titles_are_wrapped_to_the_figure():
    fig, _ = figures.box_plot(_errors(), title="Replay: " + "a very long dataset title " * 4)
    title = fig.axes[0].get_title()
    assert "\n" in title and max(len(line) for line in title.splitlines()) <= 40


def test_heavy_tails_switch_the_box_plot_to_log_scale():
    errors = _errors()
    fig, _ = figures.box_plot(errors, title="t")
    assert fig.axes[0].get_yscale() == "linear"
    errors["l2"] = np.r_[errors["l2"], 900.0]
    fig, data = figures.box_plot(errors, title="t")
    assert fig.axes[0].get_yscale() == "log" and data.loc[0, "max"] == 900.0


def test_box_plot_of_sixteen_estimators_slants_its_labels():
    from bcead.estimators import ESTIMATORS

    rng = np.random.default_rng(1)
    errors = {n: rng.lognormal(0, 0.5, 50) for n in ESTIMATORS}
    fig, data = figures.box_plot(errors, title="all estimators")
    assert list(data["estimator"]) == list(ESTIMATORS)
    labels = fig.axes[0].get_xticklabels()
    assert [t.get_text() for t in labels][-1] == "RAIM-FDE" and labels[0].get_rotation() == 40
    assert fig.get_figwidth() < 12.0
