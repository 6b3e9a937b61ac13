"""The fast assembly's bookkeeping: chunking changes no bit, the weight entries are cached only
for read-only stacks, and the epoch sums of every chunk land at their epochs."""

from __future__ import annotations

import numpy as np
import pytest

import bcead.core.assemble as assemble
from bcead.core.assemble import LinearSystem
from bcead.core.noise import NoiseModel, info_terms
from bcead.core.problem import Problem
from bcead.problems import make_problem
from bcead.settings import Settings


def _system(problem: Problem, rng: np.random.Generator) -> LinearSystem:
    x = problem.initial_state() + rng.normal(0, 0.5, problem.normal.n)
    H, r = problem.model.linearize(x)
    cov = problem.apriori.cov.copy()
    if cov.shape[1] == 2:
        rho = rng.uniform(-0.7, 0.7, len(cov))
        cov[:, 0, 1] = cov[:, 1, 0] = rho * np.sqrt(cov[:, 0, 0] * cov[:, 1, 1])
    return LinearSystem(H, r + 0.2, NoiseModel(cov, np.zeros_like(r)).info, x, lam=1e-4)


@pytest.mark.parametrize("motion", ["random_walk", "constant_velocity"])
@pytest.mark.parametrize("phase", [True, False])
def test_chunked_sums_equal_one_chunk_bit_for_bit(monkeypatch, motion: str, phase: bool) -> None:
    prob = make_problem(n_epochs=40, sats_per_system=6, systems=("G", "R"), phase=phase, seed=8)
    settings = Settings.from_mapping({"model": {"init": "table", "min_system_measurements": 0},
                                      "motion": {"model": motion}})
    out = {}
    for chunk in (10**9, 7, 64):        # one chunk; chunks smaller than an epoch; a few epochs
        monkeypatch.setattr(assemble, "CHUNK", chunk)
        problem = Problem(prob.table, settings)
        system = _system(problem, np.random.default_rng(1))
        assert (len(problem.normal._chunks) == 2) == (chunk > 10**6)   # epoch bounds
        out[chunk] = problem.normal.assemble(system)
    for chunk in (7, 64):
        np.testing.assert_array_equal(out[chunk][0], out[10**9][0])
        np.testing.assert_array_equal(out[chunk][1], out[10**9][1])


def test_assembly_equals_the_dense_normal_equations() -> None:
    prob = make_problem(n_epochs=15, sats_per_system=5, systems=("G", "R"), seed=2)
    settings = Settings.from_mapping({"model": {"init": "table", "min_system_measurements": 0},
                                      "motion": {"model": "constant_velocity"}})
    problem = Problem(prob.table, settings)
    system = _system(problem, np.random.default_rng(3))
    lay, normal = problem.layout, problem.normal
    # dense J' W J over all variables, measurement by measurement
    n = normal.n
    A = normal.design(system.H)
    N = np.zeros((n, n))
    g = np.zeros(n)
    cols = np.concatenate([lay.epoch_cols(), lay.amb_cols()[:, None]], axis=1) \
        if lay.dim == 2 else lay.epoch_cols()
    for m in range(lay.n_meas):
        a, W = A[m], system.info[m]
        N[np.ix_(cols[m], cols[m])] += a.T @ W @ a
        g[cols[m]] -= a.T @ W @ system.e[m]
    dense = np.zeros((n, n))
    dense[normal.I, normal.J] = normal.matrix(LinearSystem(system.H, system.e, system.info,
                                                           system.x))
    dense = dense + np.tril(dense, -1).T
    prior = np.zeros((n, n))       # constant part: the matrix at zero measurement weight
    zero = LinearSystem(system.H, system.e, np.zeros_like(system.info), system.x)
    prior[normal.I, normal.J] = normal.matrix(zero)
    prior = prior + np.tril(prior, -1).T
    np.testing.assert_allclose(dense - prior, N, rtol=1e-10, atol=1e-10 * np.abs(N).max())
    grad = normal.gradient(system) + normal.prior_gradient(system.x)
    np.testing.assert_allclose(grad, g, rtol=1e-10, atol=1e-10 * np.abs(g).max())


def test_weight_entries_are_kept_only_for_read_only_stacks() -> None:
    rng = np.random.default_rng(0)
    cov = np.tile(np.eye(2), (50, 1, 1)) * rng.uniform(1, 2, (50, 1, 1))
    info = NoiseModel(cov, np.zeros((50, 2))).info
    assert not info.flags.writeable
    assert info_terms(info) is info_terms(info)
    writable = np.array(info)
    first = info_terms(writable)[0].copy()
    writable *= 2.0                                   # in place: its entries must follow
    np.testing.assert_array_equal(info_terms(writable)[0], 2.0 * first)
    with pytest.raises(ValueError):
        info[0, 0, 0] = 1.0
