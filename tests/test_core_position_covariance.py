"""The position uncertainty of every run (issue 20.3): the marginal covariance each estimator
reports (batch: selected inversion of the final normal matrix; per epoch: its own normal
matrix), its east-north-up form in the trajectory CSV and RTKLIB's .pos, on the embedded real
smartLoc part 1 and on small synthetic problems."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pymap3d
import pytest

from bcead.cli import main
from bcead.data.embedded import embedded_path
from bcead.estimators import make
from bcead.problems import make_problem
from bcead.settings import Settings

PART1 = "smartloc-part1/Berlin_Potsdamer_Platz_part1_{}.txt.gz"


@pytest.fixture(scope="module")
def synthetic():
    return make_problem(n_epochs=20, sats_per_system=6, systems=("G",), phase=True, seed=6)


@pytest.mark.parametrize("name", ["l2", "dcs", "bce"])
def test_a_batch_estimators_covariance_is_the_inverse_of_its_final_normal_matrix(synthetic,
                                                                                  name):
    settings = Settings.from_mapping({"model": {"init": "table"}, "bce": {"max_iterations": 3}})
    est = make(name, settings).fit(synthetic.table)
    cov = est.position_covariance()
    problem, sol = est.problem_, est.solution_
    lay = problem.layout
    from bcead.core.noise import NoiseModel

    final = NoiseModel(np.linalg.inv(sol.weighting.info), sol.weighting.shift)
    for k in (0, lay.n_epochs // 2, lay.n_epochs - 1):
        dense = problem.covariance(sol.x, final, k * lay.n_state + np.arange(3))
        np.testing.assert_allclose(cov[k], dense, rtol=1e-7, atol=1e-12)


def test_a_per_epoch_estimators_covariance_is_its_epochs_own(synthetic):
    est = make("wls", Settings.from_mapping({"model": {"init": "table"}})).fit(synthetic.table)
    sol, lay = est.solution_, est.problem_.layout
    h, w = sol.H[:, 0, :], sol.weighting.info[:, 0, 0]
    for k in (0, 7):
        rows = lay.epoch == k
        normal = np.einsum("n,ni,nj->ij", w[rows], h[rows], h[rows])
        np.testing.assert_allclose(est.position_covariance()[k],
                                   np.linalg.inv(normal)[:3, :3], rtol=1e-6)


def test_the_solution_rotates_the_covariance_into_east_north_up(synthetic):
    result = make("l2", Settings.from_mapping({"model": {"init": "table"}})).fit(
        synthetic.table).result_
    out = result.solution()
    ecef = result.position_covariance
    lat, lon, h = pymap3d.ecef2geodetic(*out[["x", "y", "z"]].to_numpy()[0])
    np.testing.assert_allclose([out["lat_deg"][0], out["lon_deg"][0], out["height_m"][0]],
                               [lat, lon, h])
    up = np.array(pymap3d.enu2ecef(0, 0, 1, lat, lon, h)) - out[["x", "y", "z"]].to_numpy()[0]
    assert out["cov_uu"][0] == pytest.approx(up @ ecef[0] @ up, rel=1e-6)
    traces = out["cov_ee"] + out["cov_nn"] + out["cov_uu"]
    np.testing.assert_allclose(traces, np.trace(ecef, axis1=1, axis2=2), rtol=1e-10)
    np.testing.assert_allclose(out["sd_horizontal_m"], np.sqrt(out["cov_ee"] + out["cov_nn"]))
    assert (out["ns"] == 6).all()


@pytest.fixture(scope="module")
def part1(tmp_path_factory):
    folder = tmp_path_factory.mktemp("part1")
    assert main(["observations", "--obs", str(embedded_path(PART1.format("Input"))), "--out",
                 str(folder / "t.parquet")]) == 0
    return folder


@pytest.mark.parametrize("name", ["l2", "wls"])
def test_estimate_writes_geodetic_columns_and_the_pos_file_on_real_data(part1, name):
    csv, pos = part1 / f"{name}.csv", part1 / f"{name}.pos"
    assert main(["estimate", str(part1 / "t.parquet"), "--estimator", name, "--out", str(csv),
                 "--pos", str(pos)]) == 0
    trajectory = pd.read_csv(csv)
    assert list(trajectory.columns)[-4:] == ["lat_deg", "lon_deg", "height_m",
                                             "sd_horizontal_m"]
    assert trajectory["lat_deg"].between(52.50, 52.52).all()        # Potsdamer Platz
    assert trajectory["lon_deg"].between(13.36, 13.39).all()
    assert (trajectory["sd_horizontal_m"] > 0).all()
    rows = np.array([ln.split() for ln in pos.read_text().splitlines()
                     if not ln.startswith("%")], dtype=float)
    assert len(rows) == len(trajectory)
    np.testing.assert_allclose(rows[:, 2], trajectory["lat_deg"], atol=1e-9)
    horizontal = np.sqrt(rows[:, 7] ** 2 + rows[:, 8] ** 2)         # sdn, sde
    np.testing.assert_allclose(horizontal, trajectory["sd_horizontal_m"], atol=2e-4)
    assert (rows[:, 6] >= 4).all()                                  # ns
