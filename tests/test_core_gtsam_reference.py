"""The standard model and the DCS kernel against gtsam's own nonlinear factors and M-estimator.

A small GPS-only problem without tropo state is built twice: with bcead's vectorised core, and as
a gtsam NonlinearFactorGraph of built-in ``PseudorangeFactor`` / ``CarrierPhaseFactor`` (their
convention: error = |sat - p| + c (dt_rx - dt_sat) [+ ambiguity m] - measured; clocks in seconds)
plus ``PriorFactor`` / ``BetweenFactor`` on position (Point3), clock (double) and ambiguities,
optimised by ``LevenbergMarquardtOptimizer``. Both must give the same trajectory. gtsam's factors
add the Earth-rotation (Sagnac) term ``w (x_s y - y_s x) / c`` to the range (checked below), so the
comparison runs bcead's model with ``model.sagnac: true``.
"""

from __future__ import annotations

import gtsam
import numpy as np
import pytest

from bcead.constants import C_LIGHT
from bcead.core.keys import ambiguity_key, clock_key, position_key
from bcead.core.noise import dcs_loss, dcs_weight
from bcead.core.problem import Problem
from bcead.estimators import make
from bcead.problems import Faults, make_problem
from bcead.settings import Settings

TIGHT = {"relative_tol": 1e-14, "absolute_tol": 1e-12, "max_iterations": 200}


def _settings(**extra) -> Settings:
    # gtsam's GNSS factors add the Sagnac term themselves: use the same convention here.
    return Settings.from_mapping({"model": {"mode": "standard", "tropo_state": False,
                                            "init": "table", "sagnac": True},
                                  "prior": {"position_var_m2": 1e4},
                                  "solver": TIGHT, **extra})


def _reference_graph(problem: Problem, robust_c: float | None = None):
    """Built-in gtsam factors for the same problem (noise = a-priori, optionally Robust DCS)."""
    lay, model, p = problem.layout, problem.model, problem.model.priors
    graph = gtsam.NonlinearFactorGraph()
    sig = problem.apriori.sigmas()

    def noise(sigma: float):
        base = gtsam.noiseModel.Isotropic.Sigma(1, sigma)
        if robust_c is None:
            return base
        return gtsam.noiseModel.Robust.Create(gtsam.noiseModel.mEstimator.DCS.Create(robust_c),
                                              base)

    for i in range(lay.n_meas):
        k = int(lay.epoch[i])
        sat = model.sat[i]
        graph.add(gtsam.PseudorangeFactor(position_key(k), clock_key(k), model.z[i, 0], sat, 0.0,
                                          noise(sig[i, 0])))
        if lay.dim == 2:
            graph.add(gtsam.CarrierPhaseFactor(position_key(k), clock_key(k),
                                               ambiguity_key(lay.amb[i]), model.z[i, 1], sat,
                                               0.0, noise(sig[i, 1])))
    sd0 = np.sqrt(p.var0)
    graph.add(gtsam.PriorFactorPoint3(position_key(0), p.mean0[:3],
                                      gtsam.noiseModel.Diagonal.Sigmas(sd0[:3])))
    graph.add(gtsam.PriorFactorDouble(clock_key(0), p.mean0[3] / C_LIGHT,
                                      gtsam.noiseModel.Isotropic.Sigma(1, sd0[3] / C_LIGHT)))
    for k in range(lay.n_epochs - 1):
        sd = np.sqrt(p.rw_var[k])
        graph.add(gtsam.BetweenFactorPoint3(position_key(k), position_key(k + 1), np.zeros(3),
                                            gtsam.noiseModel.Diagonal.Sigmas(sd[:3])))
        graph.add(gtsam.BetweenFactorDouble(clock_key(k), clock_key(k + 1), 0.0,
                                            gtsam.noiseModel.Isotropic.Sigma(1, sd[3] / C_LIGHT)))
    for j in range(lay.n_amb):
        sigma = float(np.sqrt(p.amb_var[j]))
        graph.add(gtsam.PriorFactorDouble(ambiguity_key(j), p.amb_mean[j],
                                          gtsam.noiseModel.Isotropic.Sigma(1, sigma)))
    return graph


def _values(problem: Problem, x: np.ndarray) -> gtsam.Values:
    states, amb = problem.model.split(x)
    values = gtsam.Values()
    for k, row in enumerate(states):
        values.insert(position_key(k), row[:3].copy())
        values.insert(clock_key(k), float(row[3] / C_LIGHT))
    for j, a in enumerate(amb):
        values.insert(ambiguity_key(j), float(a))
    return values


def _optimise(graph, values) -> gtsam.Values:
    params = gtsam.LevenbergMarquardtParams()
    params.setRelativeErrorTol(1e-14)
    params.setAbsoluteErrorTol(1e-14)
    params.setMaxIterations(200)
    return gtsam.LevenbergMarquardtOptimizer(graph, values, params).optimize()


def _positions(problem: Problem, values: gtsam.Values) -> np.ndarray:
    return np.array([values.atPoint3(position_key(k)) for k in range(problem.layout.n_epochs)])


@pytest.mark.parametrize("phase", [False, True])
def test_standard_model_equals_gtsam_builtin_factors(phase: bool) -> None:
    prob = make_problem(n_epochs=25, sats_per_system=7, phase=phase, seed=11)
    problem = Problem(prob.table, _settings())
    ours = problem.solve(problem.initial_state(), problem.apriori)
    ref = _optimise(_reference_graph(problem), _values(problem, problem.initial_state()))
    states, _ = problem.model.split(ours.x)
    np.testing.assert_allclose(states[:, :3], _positions(problem, ref), atol=1e-6, rtol=0)
    clocks = np.array([ref.atDouble(clock_key(k)) for k in range(problem.layout.n_epochs)])
    np.testing.assert_allclose(states[:, 3], clocks * C_LIGHT, atol=1e-5, rtol=0)
    # gtsam's error is 0.5 sum r' S^-1 r, the same cost as ours
    assert _reference_graph(problem).error(_values(problem, ours.x)) == pytest.approx(
        ours.cost, rel=1e-9)


def test_gtsam_factors_add_the_sagnac_term() -> None:
    sat, rx = np.array([2.0e7, 1.0e7, 5.0e6]), np.array([856514.1, -4843013.1, 4047939.8])
    noise = gtsam.noiseModel.Isotropic.Sigma(1, 1.0)
    factor = gtsam.PseudorangeFactor(1, 2, 0.0, sat, 0.0, noise)
    sagnac = 7.2921151467e-5 * (sat[0] * rx[1] - sat[1] * rx[0]) / C_LIGHT
    assert factor.evaluateError(rx, 0.0)[0] == pytest.approx(np.linalg.norm(sat - rx) + sagnac,
                                                             abs=1e-6)


def test_dcs_weight_and_loss_equal_gtsam() -> None:
    kernel = gtsam.noiseModel.mEstimator.DCS.Create(2.5)
    e = np.linspace(0.0, 12.0, 97)
    np.testing.assert_allclose(dcs_weight(e**2, 2.5), [kernel.weight(v) for v in e], rtol=1e-12)
    np.testing.assert_allclose(dcs_loss(e**2, 2.5), [kernel.loss(v) for v in e], rtol=1e-12)
    assert dcs_weight(np.array([2.4]), 2.5)[0] == 1.0  # c is on the SQUARED whitened error


@pytest.mark.parametrize("phase", [False, True])
def test_irls_dcs_equals_gtsam_lm_with_robust_dcs(phase: bool) -> None:
    """Both reach the same DCS minimum. Along its flat directions the cost changes by less
    than its round-off (~1e-8 of 230: ranges of 2e7 m) over 0.3 mm, so gtsam's LM, which
    stops on the cost, ends up to 0.3 mm away (its own Gauss-Newton step there is ~1e-4 m);
    bcead's fixed point, iterated to 1e-7 m, is where gtsam's robust linearisation asks for
    no step, and LM started there stays there."""
    faults = Faults(fraction=0.15, code_bias_m=(8.0, 20.0), code_sigma_m=1.0, phase_sigma_m=0.2)
    prob = make_problem(n_epochs=25, sats_per_system=7, phase=phase, faults=faults, seed=12)
    settings = _settings(dcs={"c": 2.5, "block": False}, solver={"step_tol_m": 1e-7})
    est = make("dcs", settings).fit(prob.table)
    problem = est.problem_
    graph = _reference_graph(problem, robust_c=2.5)
    ref = _optimise(graph, _values(problem, est.l2_solution_.x))
    states, _ = problem.model.split(est.solution_.x)
    np.testing.assert_allclose(states[:, :3], _positions(problem, ref), atol=1e-3, rtol=0)
    ours = _values(problem, est.solution_.x)
    assert graph.error(ours) == pytest.approx(est.solution_.cost, rel=1e-9)
    assert graph.error(ours) <= graph.error(ref) * (1 + 1e-9)
    step = graph.linearize(ours).optimize()
    assert max(np.abs(step.at(position_key(k))).max() for k in range(len(states))) < 1e-6
    again = _positions(problem, _optimise(graph, ours))
    np.testing.assert_allclose(again, states[:, :3], atol=1e-6, rtol=0)
    assert est.measurements_["downweighted"].any()
