"""The fast path (fixed-pattern normal equations + CHOLMOD) against gtsam's elimination.

The normal matrix and gradient assembled with precomputed scatter indices equal gtsam's own
Hessian of the JacobianFactor graph of the same linearisation (full 2x2 weights included), and
both backends give the same solution (< 1e-6 m) for every estimator on small problems.
"""

from __future__ import annotations

import gtsam
import numpy as np
import pytest

from bcead.core.assemble import LinearSystem
from bcead.core.gtsam_backend import GtsamBackend
from bcead.core.keys import ambiguity_key, epoch_key
from bcead.core.problem import Problem
from bcead.estimators import ESTIMATORS, make
from bcead.problems import Faults, make_problem, outlier_problem
from bcead.settings import Settings


def _dense(problem: Problem, values: np.ndarray) -> np.ndarray:
    n = problem.normal.n
    dense = np.zeros((n, n))
    dense[problem.normal.I, problem.normal.J] = values
    return dense + np.tril(dense, -1).T


def _correlated_info(problem: Problem, rng: np.random.Generator) -> np.ndarray:
    cov = problem.apriori.cov.copy()
    if cov.shape[1] == 2:
        rho = rng.uniform(-0.8, 0.8, len(cov))
        cov[:, 0, 1] = cov[:, 1, 0] = rho * np.sqrt(cov[:, 0, 0] * cov[:, 1, 1])
    return np.linalg.inv(cov)


@pytest.mark.parametrize("mode", ["paper", "standard"])
@pytest.mark.parametrize("systems", [("G",), ("G", "R")])
@pytest.mark.parametrize("phase", [True, False])
def test_normal_equations_equal_gtsam_hessian(mode, systems, phase) -> None:
    prob = make_problem(n_epochs=12, sats_per_system=5, systems=systems, phase=phase, seed=3)
    problem = Problem(prob.table, Settings.from_mapping({"model": {
        "mode": mode, "init": "table", "min_system_measurements": 0}}))
    assert problem.layout.systems == systems
    rng = np.random.default_rng(0)
    x = problem.initial_state() + rng.normal(0, 1.0, problem.normal.n)
    H, r = problem.model.linearize(x)
    system = LinearSystem(H, r + 0.3, _correlated_info(problem, rng), x, lam=1e-3)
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


@pytest.mark.parametrize("name", sorted(ESTIMATORS))
@pytest.mark.parametrize(("mode", "phase"), [("paper", True), ("standard", True),
                                             ("standard", False)])
def test_backends_give_the_same_solution(name: str, mode: str, phase: bool) -> None:
    prob = outlier_problem(n_epochs=30, sats_per_system=7, phase=phase)
    runs = {}
    for backend in ("sparse", "gtsam"):
        # re-weighted solves to 1e-7 m: the backends' rounding differs, so two stops within
        # the shipped 1 mm of the minimum may be up to that apart
        settings = Settings.from_mapping({"model": {"mode": mode, "init": "table"},
                                          "solver": {"backend": backend, "step_tol_m": 1e-7},
                                          "bce": {"max_iterations": 3}})
        runs[backend] = make(name, settings).fit(prob.table)
    a, b = runs["sparse"], runs["gtsam"]
    np.testing.assert_allclose(a.trajectory_[["x", "y", "z"]], b.trajectory_[["x", "y", "z"]],
                               atol=1e-6, rtol=0)
    assert [h["n_clusters"] for h in a.history_] == [h["n_clusters"] for h in b.history_]


def test_orderings_agree_and_ambiguities_never_first() -> None:
    faults = Faults(fraction=0.1)
    prob = make_problem(n_epochs=40, sats_per_system=6, faults=faults, seed=9)
    out = {}
    for ordering in ("arc_end", "auto"):
        settings = Settings.from_mapping({"model": {"init": "table"},
                                          "solver": {"ordering": ordering}})
        problem = Problem(prob.table, settings)
        out[ordering] = problem.solve(problem.initial_state(), problem.apriori).x
    np.testing.assert_allclose(out["arc_end"], out["auto"], atol=1e-6, rtol=0)
    lay = problem.layout
    perm = lay.ordering("arc_end")
    cut = lay.n_epochs * lay.n_state
    assert perm[0] < cut and sorted(perm) == list(range(lay.n_vars))
    position = np.empty_like(perm)
    position[perm] = np.arange(len(perm))
    last_epoch = np.zeros(lay.n_amb, dtype=int)
    np.maximum.at(last_epoch, lay.amb, lay.epoch)
    # each ambiguity comes right after the last epoch state of its arc
    for j, k in enumerate(last_epoch):
        assert position[cut + j] > position[(k + 1) * lay.n_state - 1]
        if k + 1 < lay.n_epochs:
            assert position[cut + j] < position[(k + 1) * lay.n_state]
