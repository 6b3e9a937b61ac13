"""The constant-velocity motion model: sparse core = gtsam backend, a straight line recovered to
the noise level, the random walk untouched; and the per-system clock offsets' threshold."""

from __future__ import annotations

import logging

import gtsam
import numpy as np
import pytest

from bcead.core.assemble import LinearSystem
from bcead.core.gtsam_backend import GtsamBackend
from bcead.core.keys import ambiguity_key, epoch_key
from bcead.core.linearization import enu_of
from bcead.core.problem import Problem
from bcead.estimators import make
from bcead.problems import make_problem, outlier_problem
from bcead.settings import Settings

CV = {"model": "constant_velocity"}


def _settings(mode: str = "standard", **extra) -> Settings:
    return Settings.from_mapping({"model": {"mode": mode, "init": "table",
                                            "min_system_measurements": 0}, **extra})


def _dense(problem: Problem, values: np.ndarray) -> np.ndarray:
    n = problem.normal.n
    dense = np.zeros((n, n))
    dense[problem.normal.I, problem.normal.J] = values
    return dense + np.tril(dense, -1).T


def _velocity(problem: Problem, x: np.ndarray) -> np.ndarray:
    states, _ = problem.model.split(x)
    return states[:, problem.layout.velocity_cols]


def test_layout_appends_velocity_states() -> None:
    prob = make_problem(n_epochs=10, systems=("G", "R"), seed=1)
    rw = Problem(prob.table, _settings())
    cv = Problem(prob.table, _settings(motion=CV))
    assert cv.layout.state_names == (*rw.layout.state_names, "vx", "vy", "vz")
    assert cv.layout.n_measured == rw.layout.n_state
    assert len(rw.layout.velocity_cols) == 0 and rw.model.priors.motion is None
    traj = cv.trajectory(cv.initial_state())
    assert list(traj.columns) == ["week", "tow", "x", "y", "z", "clock"]


@pytest.mark.parametrize("mode", ["paper", "standard"])
@pytest.mark.parametrize("phase", [True, False])
def test_constant_velocity_normal_equations_equal_gtsam_hessian(mode: str, phase: bool) -> None:
    prob = make_problem(n_epochs=12, sats_per_system=5, systems=("G", "R"), phase=phase, seed=3)
    problem = Problem(prob.table, _settings(mode, motion=CV))
    rng = np.random.default_rng(0)
    x = problem.initial_state() + rng.normal(0, 1.0, problem.normal.n)
    H, r = problem.model.linearize(x)
    system = LinearSystem(H, r + 0.3, problem.apriori.information(), x, lam=1e-3)
    graph = GtsamBackend(problem.normal, None).graph(system)
    lay = problem.layout
    ordering = gtsam.Ordering()
    for k in range(lay.n_epochs):
        ordering.push_back(epoch_key(k))
    for j in range(lay.n_amb):
        ordering.push_back(ambiguity_key(j))
    info, eta = graph.hessian(ordering)
    np.testing.assert_allclose(_dense(problem, problem.normal.matrix(system)), info,
                               rtol=1e-9, atol=1e-9 * np.abs(info).max())
    np.testing.assert_allclose(problem.normal.gradient(system), eta, rtol=1e-9,
                               atol=1e-9 * np.abs(eta).max())
    # the gradient is that of the total cost: check the motion part by finite differences
    step = np.zeros(problem.normal.n)
    j = int(lay.velocity_cols[1]) + lay.n_state * 5
    step[j] = 1e-3
    p = problem.normal
    numeric = (p.prior_cost(x + step) - p.prior_cost(x - step)) / 2e-3
    assert numeric == pytest.approx(p.prior_gradient(x)[j], rel=1e-6)


@pytest.mark.parametrize("name", ["l2", "dcs", "mm", "bce"])
@pytest.mark.parametrize(("mode", "phase"), [("paper", True), ("standard", True),
                                             ("standard", False)])
def test_constant_velocity_backends_give_the_same_solution(name: str, mode: str,
                                                           phase: bool) -> None:
    """Iterated to 1e-8 m: at the default 1e-3 m stop the backends' re-weighted solves
    (chord steps on the sparse one only) end at different points within that tolerance."""
    prob = outlier_problem(n_epochs=30, sats_per_system=7, phase=phase)
    runs = {}
    for backend in ("sparse", "gtsam"):
        solver = {"backend": backend, "step_tol_m": 1e-8}
        settings = _settings(mode, motion=CV, solver=solver, bce={"max_iterations": 3})
        runs[backend] = make(name, settings).fit(prob.table)
    a, b = runs["sparse"], runs["gtsam"]
    np.testing.assert_allclose(a.trajectory_[["x", "y", "z"]], b.trajectory_[["x", "y", "z"]],
                               atol=1e-6, rtol=0)
    np.testing.assert_allclose(_velocity(a.problem_, a.solution_.x),
                               _velocity(b.problem_, b.solution_.x), atol=1e-6, rtol=0)


def test_straight_line_at_constant_speed_is_recovered_to_the_noise_level() -> None:
    speed = 15.0
    prob = make_problem(n_epochs=60, sats_per_system=8, phase=False, line_speed=speed,
                        nominal=False, seed=11)
    settings = _settings(motion={**CV, "acceleration_psd": 1e-4})
    problem = Problem(prob.table, settings)
    sol = problem.solve(problem.initial_state(), problem.apriori)
    assert sol.converged
    lay = problem.layout
    truth = prob.truth[["x", "y", "z"]].to_numpy()
    est = problem.trajectory(sol.x)[["x", "y", "z"]].to_numpy()
    # errors consistent with the posterior covariance (chi2 with 3 dof per epoch)
    idx = (np.arange(lay.n_epochs)[:, None] * lay.n_state + np.arange(3)).ravel()
    cov = problem.covariance(sol.x, problem.apriori, idx)
    d = est - truth
    chi2 = np.array([d[k] @ np.linalg.solve(cov[3 * k:3 * k + 3, 3 * k:3 * k + 3], d[k])
                     for k in range(lay.n_epochs)])
    assert 0.3 < chi2.mean() < 9.0 and chi2.max() < 30.0   # one correlated line: few dof
    # velocity: east-north at the true speed, to the noise level of a 60 s line fit
    v = enu_of(truth[:1] + _velocity(problem, sol.x), truth[:1])
    np.testing.assert_allclose(v[:, :2], np.broadcast_to([0.6 * speed, 0.8 * speed],
                                                         (lay.n_epochs, 2)), atol=0.15)
    assert np.abs(v[:, 2]).max() < 0.15
    # far below the random walk's error on the same data
    rw = Problem(prob.table, _settings())
    rw_sol = rw.solve(rw.initial_state(), rw.apriori)
    rw_err = np.linalg.norm(rw.trajectory(rw_sol.x)[["x", "y", "z"]].to_numpy() - truth, axis=1)
    assert np.sqrt(np.mean(np.sum(d**2, axis=1))) < 0.5 * np.sqrt(np.mean(rw_err**2))


def test_random_walk_is_the_default_and_unchanged_by_the_motion_section() -> None:
    prob = make_problem(n_epochs=20, seed=2)
    base = Problem(prob.table, _settings())
    other = Problem(prob.table, _settings(motion={"acceleration_psd": 3.0}))
    assert Settings().motion.model == "random_walk"
    np.testing.assert_array_equal(base.solve(base.initial_state(), base.apriori).x,
                                  other.solve(other.initial_state(), other.apriori).x)


def test_systems_below_the_threshold_are_dropped_with_a_warning(caplog) -> None:
    prob = make_problem(n_epochs=30, sats_per_system=6, systems=("G", "R"), seed=4)
    table = prob.table
    few = table[(table["system"] == "G") | (table["prn"] == 1)]   # one GLONASS satellite: 30
    few.attrs = table.attrs
    with caplog.at_level(logging.WARNING, logger="bcead.core.layout"):
        lay = Problem(few, Settings.from_mapping({"model": {"init": "table",
                                                            "min_system_measurements": 31}})
                      ).layout
    assert lay.systems == ("G",) and "isb_R" not in lay.state_names
    assert "system R dropped: 30 measurements" in caplog.text
    kept = Problem(few, Settings.from_mapping({"model": {"init": "table",
                                                         "min_system_measurements": 30}}))
    assert kept.layout.systems == ("G", "R") and kept.layout.state_names[-1] == "isb_R"


def test_the_cn0_mask_drops_weak_measurements_and_keeps_rows_without_cn0() -> None:
    table = make_problem(n_epochs=20, sats_per_system=8, seed=5, phase=False).table.copy()
    table.loc[table.index[::5], "snr"] = np.nan
    threshold = float(np.nanmedian(table["snr"]))
    lay = Problem(table, _settings(model={"init": "table", "min_system_measurements": 0,
                                          "min_cn0_dbhz": threshold})).layout
    snr = table["snr"].to_numpy()
    expected = np.flatnonzero(~(snr < threshold))
    assert np.array_equal(lay.rows, expected)
    assert np.isnan(snr[lay.rows]).sum() == np.isnan(snr).sum()
    assert 0 < len(lay.rows) < len(table)
