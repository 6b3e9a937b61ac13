"""The odometry motion model: its Jacobian, the sparse core against gtsam (normal equations and
solutions), a synthetic drive recovered to its noise, the fallback to the random walk."""

from __future__ import annotations

import dataclasses

import gtsam
import numpy as np
import pandas as pd
import pytest

from bcead import odometry as odo
from bcead.core.assemble import LinearSystem
from bcead.core.gtsam_backend import GtsamBackend
from bcead.core.keys import epoch_key
from bcead.core.odometry import _TRI_A, _TRI_B, OdometryFactors
from bcead.core.problem import Problem
from bcead.errors import InputError
from bcead.estimators import make
from bcead.problems import Car, drive_problem
from bcead.settings import Settings

TIGHT = {"relative_tol": 1e-12, "absolute_tol": 1e-12, "linearization_tol_m": 1e-9}


def _settings(**sections) -> Settings:
    motion = {"model": "odometry", **sections.pop("motion", {})}
    return Settings.from_mapping({"model": {"init": "table", "min_system_measurements": 0},
                                  "motion": motion, **sections})


@pytest.fixture(scope="module")
def drive():
    return drive_problem(n_epochs=200)


def _perturbed(problem: Problem, seed: int = 0) -> np.ndarray:
    """A state near the start: positions +-2 m, headings +-0.2 rad, odometry states nonzero."""
    rng = np.random.default_rng(seed)
    x = problem.initial_state().copy()
    lay = problem.layout
    states = x[: lay.n_epochs * lay.n_state].reshape(lay.n_epochs, lay.n_state)
    states[:, :3] += rng.normal(0, 2.0, (lay.n_epochs, 3))
    for name, sigma in (("heading", 0.2), ("grade", 0.05)):
        states[:, lay.state_names.index(name)] += rng.normal(0, sigma, lay.n_epochs)
    for name, value in (("gyro_bias", 0.01), ("odo_scale", 0.03), ("lever_arm", 1.0)):
        x[lay.constant_col(name)] = value
    return x


def test_layout_appends_the_odometry_states(drive) -> None:
    problem = Problem(drive.table, _settings())
    lay = problem.layout
    assert lay.state_names[-2:] == ("heading", "grade")
    assert lay.constants == ("gyro_bias", "odo_scale", "lever_arm")
    assert lay.n_vars == lay.n_epochs * lay.n_state + 3      # code only: no ambiguities
    assert lay.n_measured == lay.n_state - 2 and len(lay.velocity_cols) == 0
    # the constants are eliminated last
    order = lay.ordering()
    assert set(order[-3:]) == {lay.constant_col(n) for n in lay.constants}
    motion = problem.model.priors.motion
    assert isinstance(motion, OdometryFactors) and motion.n == lay.n_epochs - 1
    # the odometry governs position and heading: no random walk on them where it covers
    heading = lay.state_names.index("heading")
    assert np.isinf(problem.model.priors.rw_var[:, [0, 1, 2, heading]]).all()


def test_jacobian_equals_finite_differences(drive) -> None:
    problem = Problem(drive.table, _settings())
    motion = problem.model.priors.motion
    flat = _perturbed(problem)
    _, J = motion.residual_jacobian(flat)
    for col in range(J.shape[2]):
        for factor in (0, 57, motion.n - 1):
            g = motion.index[factor, col]
            step = 1e-6 * max(1.0, abs(flat[g]))
            plus, minus = flat.copy(), flat.copy()
            plus[g] += step
            minus[g] -= step
            numeric = (motion.residual_jacobian(plus)[0][factor]
                       - motion.residual_jacobian(minus)[0][factor])
            np.testing.assert_allclose(J[factor, :, col], numeric / (2 * step), rtol=1e-6,
                                       atol=1e-8)


@pytest.mark.parametrize("kernel", ["none", "huber", "cauchy"])
def test_compiled_terms_equal_the_numpy_form(drive, kernel: str) -> None:
    problem = Problem(drive.table, _settings(motion={"odometry": {"kernel": kernel}}))
    motion = problem.model.priors.motion
    x = _perturbed(problem, seed=2)
    r, J, W, cost = motion.linearize(x)
    compiled_cost, grad, hess = motion.terms(x)
    expected = np.bincount(motion.index.ravel(), np.einsum("mai,ma->mi", J, W * r).ravel(),
                           minlength=len(x))
    expected[motion.constants] += x[motion.constants] / motion.constant_var
    blocks = np.einsum("mai,maj->mij", J, W[:, :, None] * J)[:, _TRI_A, _TRI_B]
    assert compiled_cost == pytest.approx(cost, rel=1e-13)
    np.testing.assert_allclose(grad, expected, rtol=0, atol=1e-12 * np.abs(expected).max())
    np.testing.assert_allclose(hess, np.concatenate([blocks.ravel(), 1 / motion.constant_var]),
                               rtol=0, atol=1e-12 * np.abs(hess).max())


def _gtsam_hessian(problem: Problem, system: LinearSystem) -> tuple[np.ndarray, np.ndarray]:
    graph = GtsamBackend(problem.normal, None).graph(system)
    ordering = gtsam.Ordering()
    for k in range(problem.layout.n_epochs):
        ordering.push_back(epoch_key(k))
    return graph.hessian(ordering)


@pytest.mark.parametrize("kernel", ["none", "huber"])
def test_normal_equations_equal_gtsam_hessian(drive, kernel: str) -> None:
    problem = Problem(drive.table, _settings(motion={"odometry": {"kernel": kernel}}))
    x = _perturbed(problem, seed=1)
    H, r = problem.model.linearize(x)
    system = LinearSystem(H, r + 0.3, problem.apriori.information(), x, lam=1e-3)
    info, eta = _gtsam_hessian(problem, system)
    n = problem.normal.n
    dense = np.zeros((n, n))
    dense[problem.normal.I, problem.normal.J] = problem.normal.matrix(system)
    dense = dense + np.tril(dense, -1).T
    np.testing.assert_allclose(dense, info, rtol=1e-9, atol=1e-9 * np.abs(info).max())
    np.testing.assert_allclose(problem.normal.gradient(system), eta, rtol=1e-9,
                               atol=1e-9 * np.abs(eta).max())
    # the gradient is that of the total cost (IRLS: at fixed weights, exact for 'none')
    if kernel == "none":
        p, lay = problem.normal, problem.layout
        for j, h in ((lay.n_state * 40 + lay.state_names.index("heading"), 1e-5),
                     (lay.n_state * 41 + 1, 1e-3)):     # y: ~5e6 m, a smaller step rounds
            step = np.zeros(n)
            step[j] = h
            numeric = (p.prior_cost(x + step) - p.prior_cost(x - step)) / (2 * h)
            assert numeric == pytest.approx(p.prior_gradient(x)[j], rel=1e-6)


@pytest.mark.parametrize(("name", "kernel"), [("l2", "none"), ("huber", "none"),
                                              ("dcs", "none"), ("l2", "huber")])
def test_sparse_and_gtsam_backends_agree_to_a_millimetre(drive, name: str, kernel: str) -> None:
    runs = {}
    for backend in ("sparse", "gtsam"):
        settings = _settings(motion={"odometry": {"kernel": kernel}},
                             solver={"backend": backend, **TIGHT})
        runs[backend] = make(name, settings).fit(drive.table)
    a, b = runs["sparse"], runs["gtsam"]
    xyz = ["x", "y", "z"]
    difference = np.abs(a.trajectory_[xyz].to_numpy() - b.trajectory_[xyz].to_numpy())
    assert difference.max() < 1e-3
    lay = a.problem_.layout
    heading = lay.state_names.index("heading")
    sa, _ = a.problem_.model.split(a.solution_.x)
    sb, _ = b.problem_.model.split(b.solution_.x)
    assert np.abs(sa[:, heading] - sb[:, heading]).max() < 1e-5     # 10 urad


def test_synthetic_drive_recovers_heading_and_positions_within_their_noise() -> None:
    car = Car(scale=0.03, gyro_bias=0.008, lever_arm=1.5, grade=0.04)
    prob = drive_problem(n_epochs=300, car=car, seed=7)
    problem = Problem(prob.table, _settings())
    sol = problem.solve(problem.initial_state(), problem.apriori)
    assert sol.converged
    lay = problem.layout
    states, _ = problem.model.split(sol.x)
    heading = lay.state_names.index("heading")
    col = {n: lay.constant_col(n) for n in lay.constants}
    # posterior covariance of positions, headings and the sensor's constants
    epochs = np.arange(0, lay.n_epochs, 10)
    pick = [k * lay.n_state + c for k in epochs for c in (0, 1, 2, heading)]
    pick += list(col.values())
    cov = problem.covariance(sol.x, problem.apriori, np.array(pick))
    truth = prob.truth[["x", "y", "z"]].to_numpy()
    est = problem.trajectory(sol.x)[["x", "y", "z"]].to_numpy()
    chi2_pos, z_heading = [], []
    for i, k in enumerate(epochs):
        block = cov[4 * i:4 * i + 3, 4 * i:4 * i + 3]
        d = est[k] - truth[k]
        chi2_pos.append(d @ np.linalg.solve(block, d))
        z_heading.append((states[k, heading] - prob.info["heading"][k])
                         / np.sqrt(cov[4 * i + 3, 4 * i + 3]))
    # one trajectory: errors strongly correlated along it, so loose but two-sided bounds
    assert 0.1 < np.mean(chi2_pos) < 9.0 and max(chi2_pos) < 40.0
    assert np.max(np.abs(z_heading)) < 3.5
    assert np.degrees(np.max(np.abs(states[:, heading] - prob.info["heading"]))) < 2.0
    # the sensors' systematic errors, each within 3 sigma of its posterior
    last = len(epochs) * 4
    for i, (name, true) in enumerate((("gyro_bias", car.gyro_bias),
                                      ("odo_scale", car.scale), ("lever_arm", car.lever_arm))):
        sigma = np.sqrt(cov[last + i, last + i])
        assert abs(sol.x[col[name]] - true) < 3.0 * sigma, name
    # GNSS alone: far worse than with the odometry
    gnss = Problem(prob.table, Settings.from_mapping({"model": {"init": "table",
                                                                "min_system_measurements": 0}}))
    only = gnss.solve(gnss.initial_state(), gnss.apriori)
    err_gnss = np.linalg.norm(gnss.trajectory(only.x)[["x", "y", "z"]].to_numpy() - truth, axis=1)
    assert np.sqrt(np.mean(np.linalg.norm(est - truth, axis=1) ** 2)) < \
        0.7 * np.sqrt(np.mean(err_gnss**2))


def test_intervals_without_odometry_fall_back_to_the_random_walk(drive) -> None:
    records = odo.of(drive.table).records
    t0 = records["tow"].iloc[0]
    keep = ~records["tow"].between(t0 + 10.0, t0 + 13.0)
    table = drive.table.copy()
    odo.attach(table, odo.Odometry.from_frame(records[keep], "gap"))
    problem = Problem(table, _settings())
    sol = problem.solve(problem.initial_state(), problem.apriori)
    summary = problem.motion_summary(sol.x)
    t, kept = problem.layout.tow, records["tow"][keep]
    before, after = kept[kept < t0 + 10.0].max(), kept[kept > t0 + 13.0].min()
    gap = (t[1:] > before) & (t[:-1] < after)           # overlap the spacing of 3.2 s
    assert summary["random_walk_intervals"] == int(gap.sum()) > 0
    assert summary["odometry_intervals"] + summary["random_walk_intervals"] == len(t) - 1
    inside = int(kept.between(t[0], t[-1]).sum())     # and one on each side of the span
    assert inside <= summary["odometry_records"] <= inside + 2
    heading = problem.layout.state_names.index("heading")
    rw = problem.model.priors.rw_var
    assert np.isfinite(rw[gap][:, [0, 1, 2, heading]]).all()
    assert np.isinf(rw[~gap][:, [0, 1, 2, heading]]).all()
    assert sol.converged and np.isfinite(sol.x).all()


def test_a_robust_kernel_limits_a_wheel_slip(drive) -> None:
    # the odometer reads 3 times the speed for 2 s: 10 % of the drive's distance, which the
    # scale state absorbs under a convex kernel; the redescending Cauchy kernel rejects it
    records = odo.of(drive.table).records
    t0 = records["tow"].iloc[0]
    slip = records["tow"].between(t0 + 20.0, t0 + 22.0)
    table = drive.table.copy()
    odo.attach(table, odo.Odometry.from_frame(records.assign(
        vx=np.where(slip, 3.0 * records["vx"], records["vx"])), "slip"))
    truth = drive.truth[["x", "y", "z"]].to_numpy()
    errors = {}
    for kernel in ("none", "cauchy"):
        problem = Problem(table, _settings(motion={"odometry": {"kernel": kernel}}))
        sol = problem.solve(problem.initial_state(), problem.apriori)
        est = problem.trajectory(sol.x)[["x", "y", "z"]].to_numpy()
        errors[kernel] = np.sqrt(np.mean(np.linalg.norm(est - truth, axis=1) ** 2))
    assert errors["cauchy"] < 0.3 * errors["none"]


def test_odometry_needs_the_standard_model(drive) -> None:
    table = drive.table.copy()
    table.attrs["nominal"] = list(drive.table[["rx_x", "rx_y", "rx_z"]].iloc[0])
    settings = dataclasses.replace(_settings(), model=dataclasses.replace(
        _settings().model, mode="paper"))
    with pytest.raises(InputError, match=r"motion\.model odometry needs model\.mode standard"):
        Problem(table, settings)


def test_hold_integration_and_diagnostics(drive, tmp_path) -> None:
    from bcead.cli import main
    from bcead.obs import write_table

    write_table(drive.table, tmp_path / "t.parquet")
    (tmp_path / "s.yaml").write_text("model: {init: table, min_system_measurements: 0}\n"
                                     "motion: {model: odometry, odometry: {integration: hold}}\n")
    assert main(["estimate", str(tmp_path / "t.parquet"), "--config", str(tmp_path / "s.yaml"),
                 "--estimator", "l2", "--out", str(tmp_path / "l2.csv"), "--diagnostics",
                 str(tmp_path / "d.json")]) == 0
    import json

    motion = json.loads((tmp_path / "d.json").read_text())["motion"]
    assert motion["model"] == "odometry" and motion["integration"] == "hold"
    assert motion["odometry_intervals"] == 199 and motion["random_walk_intervals"] == 0
    assert abs(motion["odo_scale"] - drive.info["car"].scale) < 0.01
    trajectory = pd.read_csv(tmp_path / "l2.csv")
    assert len(trajectory) == 200


def test_the_factorisation_choice_gives_the_same_solution(drive) -> None:
    runs = {}
    for kind in ("supernodal", "simplicial", "auto"):
        problem = Problem(drive.table, _settings(solver={"factorization": kind, **TIGHT}))
        runs[kind] = problem.solve(problem.initial_state(), problem.apriori).x
    np.testing.assert_allclose(runs["simplicial"], runs["supernodal"], rtol=0, atol=1e-7)
    np.testing.assert_allclose(runs["auto"], runs["supernodal"], rtol=0, atol=1e-7)
