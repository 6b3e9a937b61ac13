"""The extended estimators against gtsam: M-estimator kernels, IRLS = gtsam LM with a Robust
noise model, and GNC = gtsam's ``GncLMOptimizer``.

The reference problem is code-only GPS without a troposphere state, built as a gtsam
NonlinearFactorGraph of built-in ``PseudorangeFactor`` (one per measurement, whose index in the
graph is the measurement's) plus ``PriorFactor`` / ``BetweenFactor`` on position and clock (the
priors and the random walk, known inliers of GNC); gtsam's factors add the Sagnac term, so bcead
runs with ``model.sagnac: true`` (as tests/test_core_gtsam_reference.py).
"""

from __future__ import annotations

import gtsam
import numpy as np
import pytest

from bcead.constants import C_LIGHT
from bcead.core.keys import clock_key, position_key
from bcead.core.problem import Problem
from bcead.estimators import make
from bcead.estimators.m_estimators import cauchy, geman_mcclure, huber, tukey, welsch
from bcead.problems import Faults, make_problem
from bcead.settings import Settings

M = gtsam.noiseModel.mEstimator
KERNELS = {"huber": (huber, M.Huber), "cauchy": (cauchy, M.Cauchy),
           "geman_mcclure": (geman_mcclure, M.GemanMcClure), "tukey": (tukey, M.Tukey),
           "welsch": (welsch, M.Welsch)}
GTSAM_DEFAULTS = {"huber": 1.345, "cauchy": 0.1, "geman_mcclure": 1.0, "tukey": 4.6851,
                  "welsch": 2.9846}
"""The C++ constructors' defaults (gtsam/linear/LossFunctions.h; the Python binding has none)."""
OWN_DEFAULTS = {"cauchy": 2.3849}
"""Where bcead's default differs (gtsam's Cauchy k = 0.1 breaks the trajectory down)."""
TIGHT = {"relative_tol": 1e-14, "absolute_tol": 1e-12, "max_iterations": 300, "step_tol_m": 1e-6}
"""bcead's solver run to its noise floor (~3e-9 m steps: ranges of 2e7 m in double precision)."""


@pytest.mark.parametrize("section", sorted(KERNELS))
def test_kernel_weight_and_loss_equal_gtsam(section: str) -> None:
    ours, theirs = KERNELS[section]
    default = getattr(Settings(), section).c
    assert default == OWN_DEFAULTS.get(section, GTSAM_DEFAULTS[section])
    x = np.linspace(0.0, 15.0, 151)
    for c in (default, GTSAM_DEFAULTS[section], 2.5):
        kernel = theirs.Create(c)
        w, loss = ours(x, c)
        np.testing.assert_allclose(w, [kernel.weight(v) for v in x], rtol=1e-12, atol=1e-300)
        np.testing.assert_allclose(loss, [kernel.loss(v) for v in x], rtol=1e-12, atol=1e-300)


def _settings(solver: dict | None = None, **extra) -> Settings:
    return Settings.from_mapping({"model": {"mode": "standard", "tropo_state": False,
                                            "init": "table", "sagnac": True,
                                            "use_phase": False},
                                  "prior": {"position_var_m2": 1e4},
                                  "solver": TIGHT if solver is None else solver, **extra})


def _problem(seed: int):
    faults = Faults(fraction=0.15, code_bias_m=(15.0, 40.0), code_sigma_m=1.0)
    prob = make_problem(n_epochs=20, sats_per_system=8, phase=False, faults=faults, seed=seed)
    return prob, Problem(prob.table, _settings())


def _graph(problem: Problem, robust=None) -> tuple[gtsam.NonlinearFactorGraph, list[int]]:
    """gtsam graph of ``problem``: measurement factors first (optionally Robust), then the
    priors and the random walk, whose indices are returned (GNC's known inliers)."""
    lay, model, p = problem.layout, problem.model, problem.model.priors
    graph = gtsam.NonlinearFactorGraph()
    sig = problem.apriori.sigmas()[:, 0]
    for i in range(lay.n_meas):
        noise = gtsam.noiseModel.Isotropic.Sigma(1, sig[i])
        if robust is not None:
            noise = gtsam.noiseModel.Robust.Create(robust, noise)
        graph.add(gtsam.PseudorangeFactor(position_key(int(lay.epoch[i])),
                                          clock_key(int(lay.epoch[i])), model.z[i, 0],
                                          model.sat[i], 0.0, noise))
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
    return graph, list(range(lay.n_meas, graph.size()))


def _values(problem: Problem, x: np.ndarray) -> gtsam.Values:
    states, _ = problem.model.split(x)
    values = gtsam.Values()
    for k, row in enumerate(states):
        values.insert(position_key(k), row[:3].copy())
        values.insert(clock_key(k), float(row[3] / C_LIGHT))
    return values


def _lm_params() -> gtsam.LevenbergMarquardtParams:
    params = gtsam.LevenbergMarquardtParams()
    params.setRelativeErrorTol(1e-14)
    params.setAbsoluteErrorTol(1e-14)
    params.setMaxIterations(200)
    return params


def _positions(problem: Problem, values: gtsam.Values) -> np.ndarray:
    return np.array([values.atPoint3(position_key(k)) for k in range(problem.layout.n_epochs)])


@pytest.mark.parametrize("name, section, atol", [("huber", "huber", 1e-4),
                                                 ("welsch", "welsch", 1e-3)])
def test_irls_equals_gtsam_lm_with_a_robust_noise_model(name: str, section: str,
                                                        atol: float) -> None:
    """Huber (convex) and Welsch (redescending) from l2: IRLS and gtsam's LM with the Robust
    model reach the same minimum (the IRLS cost not above gtsam's; positions to 0.1 mm, 1 mm
    for Welsch, whose flat directions both methods approach linearly)."""
    prob, problem = _problem(seed=21)
    est = make(name, _settings()).fit(prob.table)
    c = getattr(est.settings_, section).c
    graph, _ = _graph(problem, KERNELS[section][1].Create(c))
    start = _values(problem, est.l2_solution_.x)
    ref = gtsam.LevenbergMarquardtOptimizer(graph, start, _lm_params()).optimize()
    states, _ = problem.model.split(est.solution_.x)
    np.testing.assert_allclose(states[:, :3], _positions(problem, ref), atol=atol, rtol=0)
    ours = graph.error(_values(problem, est.solution_.x))
    assert ours <= graph.error(ref) * (1 + 1e-9)


@pytest.mark.parametrize("name", ["huber", "cauchy", "geman-mcclure", "tukey", "welsch"])
def test_the_shipped_stop_is_within_its_tolerance_of_the_converged_minimum(name: str) -> None:
    """At the SHIPPED solver settings each kernel ends within about solver.step_tol_m (1 mm;
    the distance is an estimate: 2 mm allowed) of the minimum that bcead's solver run to its
    noise floor reaches (the one of the test above: gtsam's LM agrees with it), and reports a
    converged solve."""
    prob, _ = _problem(seed=21)
    shipped = make(name, _settings(solver={})).fit(prob.table)
    tight = make(name, _settings()).fit(prob.table)
    assert shipped.converged_ and shipped.solution_.distance_m <= 1e-3
    apart = np.linalg.norm(shipped.trajectory_[["x", "y", "z"]].to_numpy()
                           - tight.trajectory_[["x", "y", "z"]].to_numpy(), axis=1)
    assert apart.max() <= 2.0 * shipped.settings_.solver.step_tol_m


@pytest.mark.parametrize("name, loss", [("gnc-gm", gtsam.GncLossType.GM),
                                        ("gnc-tls", gtsam.GncLossType.TLS)])
def test_gnc_agrees_with_gtsam_gnc_optimizer(name: str, loss) -> None:
    """gtsam's GncOptimizer exactly (``gnc.mu0: gtsam``, ``gnc.converge: false``): from the
    same initial values (gtsam solves l2 from them, bcead too), mu0 over every factor there,
    priors and random walk known inliers, the same p = 0.99 threshold: the same inlier set and
    the same solution within 1 mm."""
    prob, problem = _problem(seed=22)
    est = make(name, _settings(gnc={"mu0": "gtsam", "converge": False})).fit(prob.table)
    graph, known = _graph(problem)
    params = gtsam.GncLMParams(_lm_params())
    params.setLossType(loss)
    params.setKnownInliers(known)
    gnc = gtsam.GncLMOptimizer(graph, _values(problem, problem.initial_state()), params)
    gnc.setInlierCostThresholdsAtProbability(est.settings_.gnc.inlier_probability)
    ref = gnc.optimize()
    n = problem.layout.n_meas
    theirs = np.asarray(gnc.getWeights())[:n] >= 0.5
    ours = est.measurements_["label_final"].to_numpy() == 0
    faulty = prob.faulty[problem.layout.rows]
    assert faulty.any() and np.array_equal(ours, theirs)
    assert (~ours)[faulty].mean() > 0.7
    states, _ = problem.model.split(est.solution_.x)
    np.testing.assert_allclose(states[:, :3], _positions(problem, ref), atol=1e-3, rtol=0)


def test_converged_gnc_gm_ends_at_a_minimum_of_the_geman_mcclure_cost() -> None:
    """``gnc.converge`` (default): GNC-GM's answer is a fixed point of gtsam's LM with the
    Geman-McClure kernel of its surrogate at mu = 1 (c^2 = 2 barc2 on the whitened norm); gtsam's
    own stop (the solve with the weights of the previous mu) is not."""
    prob, problem = _problem(seed=22)
    ours = make("gnc-gm", _settings(solver={})).fit(prob.table)
    theirs = make("gnc-gm", _settings(solver={}, gnc={"converge": False})).fit(prob.table)
    barc2 = ours.history_[1]["barc2"]
    graph, _ = _graph(problem, M.GemanMcClure.Create(np.sqrt(2.0 * barc2)))

    def moved(est) -> float:
        start = _values(problem, est.solution_.x)
        ref = gtsam.LevenbergMarquardtOptimizer(graph, start, _lm_params()).optimize()
        states, _ = problem.model.split(est.solution_.x)
        return float(np.abs(states[:, :3] - _positions(problem, ref)).max())

    assert ours.converged_ and moved(ours) < 2e-3 < moved(theirs)
