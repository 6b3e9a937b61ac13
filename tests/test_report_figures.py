"""Figures: box statistics and trace data as plotted, byte-stable PNG/PDF, no run metadata."""

from __future__ import annotations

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
import sys, numpy as np
from bcead.report import figures
rng = np.random.default_rng(1)
fig, data = figures.box_plot({"l2": rng.random(50), "bce": rng.random(50)}, title="t")
figures.save_figure(fig, sys.argv[1], data)
"""


def test_saved_bytes_are_identical_across_processes(tmp_path):
    for name in ("a", "b"):
        subprocess.run([sys.executable, "-c", _SCRIPT, str(tmp_path / name)], check=True)
    for suffix in figures.FIGURE_SUFFIXES:
        a = (tmp_path / f"a{suffix}").read_bytes()
        assert a == (tmp_path / f"b{suffix}").read_bytes(), suffix
    pdf = (tmp_path / "a.pdf").read_bytes()
    assert b"CreationDate" not in pdf and b"Matplotlib" not in pdf
    assert b"matplotlib" not in (tmp_path / "a.png").read_bytes().lower()
    assert (tmp_path / "a.csv").read_text().splitlines()[0].startswith("estimator,n,")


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
