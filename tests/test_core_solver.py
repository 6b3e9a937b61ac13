"""The shared solve: l2 within its covariance, one factorisation for the linear paper model,
falling costs, weights in [0, 1], and the limits DCS(c -> inf) = MM(null weight 0) = l2."""

from __future__ import annotations

import numpy as np
import pytest

from bcead.core.problem import Problem
from bcead.estimators import make
from bcead.problems import make_problem, outlier_problem
from bcead.settings import Settings

STANDARD = {"model": {"mode": "standard", "init": "table"}}


def _normalised_errors(problem: Problem, sol, truth) -> np.ndarray:
    lay = problem.layout
    idx = (np.arange(lay.n_epochs)[:, None] * lay.n_state + np.arange(3)).ravel()
    cov = problem.covariance(sol.x, problem.apriori, idx)
    d = problem.trajectory(sol.x)[["x", "y", "z"]].to_numpy() - \
        truth[["x", "y", "z"]].to_numpy()
    return np.array([d[k] @ np.linalg.solve(cov[3 * k:3 * k + 3, 3 * k:3 * k + 3], d[k])
                     for k in range(lay.n_epochs)])


def test_l2_recovers_the_truth_within_its_covariance() -> None:
    chi2 = []
    for seed in range(6):
        prob = make_problem(n_epochs=40, seed=100 + seed, phase=seed % 2 == 0)
        problem = Problem(prob.table, Settings.from_mapping(STANDARD))
        sol = problem.solve(problem.initial_state(), problem.apriori)
        assert sol.converged
        chi2.append(_normalised_errors(problem, sol, prob.truth))
    chi2 = np.concatenate(chi2)
    assert 1.5 < chi2.mean() < 4.5           # E = 3 for a 3-D Gaussian error
    assert np.quantile(chi2, 0.99) < 16.3    # chi2(3) 99.9 % quantile


def test_paper_model_is_solved_by_one_factorisation() -> None:
    prob = make_problem(n_epochs=30, seed=4)
    problem = Problem(prob.table, Settings.from_mapping({"model": {"mode": "paper"}}))
    sol = problem.solve(problem.initial_state(), problem.apriori)
    assert sol.converged and sol.linearizations == 2 and len(sol.costs) == 2
    again = problem.solve(sol.x, problem.apriori)
    np.testing.assert_allclose(again.x, sol.x, atol=1e-7)


def test_standard_model_converges_from_a_far_start() -> None:
    prob = make_problem(n_epochs=20, seed=5)
    table = prob.table.copy()
    table[["rx_x", "rx_y", "rx_z"]] += 5e3   # 8.7 km off
    problem = Problem(table, Settings.from_mapping({"model": {"init": "table"}}))
    sol = problem.solve(problem.initial_state(), problem.apriori)
    near = Problem(prob.table, Settings.from_mapping({"model": {"init": "table"}}))
    ref = near.solve(near.initial_state(), near.apriori)
    assert sol.converged and sol.linearizations > 2
    np.testing.assert_allclose(problem.trajectory(sol.x)[["x", "y", "z"]],
                               near.trajectory(ref.x)[["x", "y", "z"]], atol=1e-4)


@pytest.mark.parametrize("name", ["dcs", "mm"])
def test_robust_costs_fall_and_weights_lie_in_unit_interval(name: str) -> None:
    prob = outlier_problem(n_epochs=40)
    est = make(name, Settings.from_mapping(STANDARD)).fit(prob.table)
    costs = np.array(est.solution_.costs)
    assert len(costs) > 2 and np.all(np.diff(costs) <= 1e-9 * costs[:-1])
    weight = est.measurements_["weight"].to_numpy()
    assert np.all((weight > 0) & (weight <= 1 + 1e-12))
    assert (weight < 0.5).any()


def test_dcs_with_a_huge_kernel_equals_l2() -> None:
    prob = outlier_problem(n_epochs=30)
    l2 = make("l2", Settings.from_mapping(STANDARD)).fit(prob.table)
    dcs = make("dcs", Settings.from_mapping({**STANDARD, "dcs": {"c": 1e12}})).fit(prob.table)
    np.testing.assert_allclose(dcs.trajectory_[["x", "y", "z"]], l2.trajectory_[["x", "y", "z"]],
                               atol=1e-6)
    np.testing.assert_allclose(dcs.measurements_["weight"], 1.0, rtol=1e-12)


def test_max_mixture_with_zero_null_weight_equals_l2() -> None:
    prob = outlier_problem(n_epochs=30)
    l2 = make("l2", Settings.from_mapping(STANDARD)).fit(prob.table)
    mm = make("mm", Settings.from_mapping({**STANDARD, "mm": {"null_weight": 0.0}})
              ).fit(prob.table)
    np.testing.assert_allclose(mm.trajectory_[["x", "y", "z"]], l2.trajectory_[["x", "y", "z"]],
                               atol=1e-6)
    assert (mm.measurements_["label_final"] == 0).all()
    default = make("mm", Settings.from_mapping(STANDARD)).fit(prob.table)
    assert (default.measurements_["label_final"] == 1).any()


@pytest.mark.parametrize("phase", [True, False])
def test_fused_assembly_equals_matrix_and_gradient(phase: bool) -> None:
    from bcead.core.assemble import LinearSystem

    prob = make_problem(n_epochs=25, seed=7, phase=phase)
    problem = Problem(prob.table, Settings.from_mapping(STANDARD))
    x = problem.initial_state()
    H, r = problem.model.linearize(x)
    info = problem.apriori.information() * np.linspace(0.5, 2.0, len(r))[:, None, None]
    system = LinearSystem(H, r, info, x, lam=1e-3)
    values, g = problem.normal.assemble(system)
    np.testing.assert_array_equal(values, problem.normal.matrix(system))   # same sums, same order
    np.testing.assert_array_equal(g, problem.normal.gradient(system))
    assert np.abs(g).max() > 0
