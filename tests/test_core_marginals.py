"""Marginal position covariances by selected inversion of the CHOLMOD factor (issue 20.3),
against gtsam's own marginals of the same linearisation (its Bayes tree) and a dense inverse."""

from __future__ import annotations

import gtsam
import numpy as np
import pytest

from bcead.core.assemble import LinearSystem
from bcead.core.gtsam_backend import GtsamBackend
from bcead.core.keys import ambiguity_key, epoch_key
from bcead.core.marginals import epoch_position_covariance, selected_inverse
from bcead.core.problem import Problem
from bcead.problems import make_problem
from bcead.settings import Settings


def test_the_selected_inverse_is_the_inverse_on_the_factors_pattern():
    rng = np.random.default_rng(1)
    n = 30
    A = np.where(rng.random((n, n)) < 0.15, rng.normal(size=(n, n)), 0.0)
    A = A @ A.T + n * np.eye(n)
    L = np.linalg.cholesky(A)
    pattern = np.abs(L) > 0
    rows, cols = np.nonzero(pattern.T)                  # column-major order: CSC
    colptr = np.r_[0, np.cumsum(pattern.sum(axis=0))]
    values = selected_inverse(colptr, cols, L[cols, rows])
    np.testing.assert_allclose(values, np.linalg.inv(A)[cols, rows], rtol=1e-10, atol=1e-14)


@pytest.mark.parametrize(("mode", "phase", "motion"), [("standard", True, "random_walk"),
                                                       ("paper", True, "random_walk"),
                                                       ("standard", False, "constant_velocity")])
def test_epoch_covariances_equal_gtsams_marginals(mode, phase, motion):
    prob = make_problem(n_epochs=25, sats_per_system=6, systems=("G", "R"), phase=phase, seed=4)
    problem = Problem(prob.table, Settings.from_mapping({
        "model": {"mode": mode, "init": "table", "min_system_measurements": 0},
        "motion": {"model": motion}}))
    solution = problem.solve(problem.initial_state(), problem.apriori)
    w = solution.weighting
    system = LinearSystem(solution.H, w.effective(solution.r), w.info, solution.x)
    ordering = problem.layout.ordering(problem.settings.solver.ordering)
    ours = epoch_position_covariance(problem.normal, problem.normal.matrix(system), ordering)
    amd = epoch_position_covariance(problem.normal, problem.normal.matrix(system), None)
    np.testing.assert_allclose(amd, ours, rtol=1e-9, atol=1e-12)
    lay = problem.layout
    keys = gtsam.Ordering()
    for k in range(lay.n_epochs):
        keys.push_back(epoch_key(k))
    for j in range(lay.n_amb):
        keys.push_back(ambiguity_key(j))
    tree = GtsamBackend(problem.normal, None).graph(system).eliminateMultifrontal(keys)
    for k in range(lay.n_epochs):
        theirs = tree.marginalCovariance(epoch_key(k))[:3, :3]
        np.testing.assert_allclose(ours[k], theirs, rtol=1e-8, atol=1e-10)
    assert np.all(np.linalg.eigvalsh(ours) > 0)
