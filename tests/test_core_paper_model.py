"""Paper mode on a small hand-made ``.gtsam`` file reproduces the authors' documented model
([BCE] examples/test_gnss_bce.cpp; [BCE] examples/test_gnss_maxmix.cpp): the elevation quirk,
variance / sin(e'), the computed range and corrections, priors and random walk, position =
nominal - delta, the never-selected null hypothesis of their max-mixture and the growing means of
their BCE sign."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from bcead.core.frames import enu_of
from bcead.core.problem import Problem
from bcead.estimators import make
from bcead.io.gtsam_text import gtsam_to_table, read_gtsam_rows, write_gtsam
from bcead.problems import NOMINAL, make_problem, outlier_problem
from bcead.settings import Settings

PAPER = {"preset": "authors"}


def _gtsam_rows(table: pd.DataFrame) -> pd.DataFrame:
    """The .gtsam rows a converter would have written for ``table`` (GPS, about NOMINAL)."""
    sat = table[["sat_x", "sat_y", "sat_z"]].to_numpy()
    arc_rank = table.groupby("prn")["arc"].rank(method="dense").astype(int)
    return pd.DataFrame({
        "week": table["week"], "sow": table["tow"], "count": table["epoch"], "system": "GPS",
        "prn": table["prn"], "range": table["pseudorange"], "phase": table["phase"],
        "S1": table["snr"].round(1),
        "rho": np.linalg.norm(sat - NOMINAL, axis=1), "cb": table["sat_clock"],
        "rel": table["relativity"], "grav_delay": table["shapiro"],
        "trop_slant": table["tropo"], "iono_slant": table["iono"], "windup": table["windup"],
        "satPC": table["sat_pco"], "satX": sat[:, 0], "satY": sat[:, 1], "satZ": sat[:, 2],
        "break_flag": arc_rank, "c1Del": table["code_bias"]})


@pytest.fixture(scope="module")
def gtsam_file(tmp_path_factory) -> tuple[pd.DataFrame, pd.DataFrame]:
    prob = make_problem(n_epochs=20, sats_per_system=6, iono_m=3.0, windup=True, seed=21)
    rows = _gtsam_rows(prob.table)
    # one satellite straight above the nominal point: its e' must be 45 degrees
    up = enu_of(NOMINAL + np.eye(3), NOMINAL)   # rows: ENU of the ECEF axes
    zenith = NOMINAL + 2.0e7 * np.linalg.solve(up.T, [0.0, 0.0, 1.0])
    sel = rows["prn"] == 3
    rows.loc[sel, ["satX", "satY", "satZ"]] = zenith
    rows.loc[sel, "rho"] = np.linalg.norm(zenith - NOMINAL)
    path = tmp_path_factory.mktemp("gtsam") / "drive_w_ss.gtsam"
    write_gtsam(rows, path)
    back = read_gtsam_rows(path)
    return back, gtsam_to_table(back, NOMINAL.tolist(), path)


def test_paper_model_quantities(gtsam_file) -> None:
    rows, table = gtsam_file
    problem = Problem(table, Settings.from_mapping(PAPER))
    model, lay = problem.model, problem.layout
    rows = rows.iloc[lay.rows].reset_index(drop=True)
    e = np.radians(table["elevation"].to_numpy()[lay.rows])
    e_quirk = np.arctan(np.sin(e))                     # calcEl: atan2(U, |ENU|)
    np.testing.assert_allclose(np.radians(model.elevation_used), e_quirk, atol=1e-9)
    zenith = (rows["prn"] == 3).to_numpy()
    np.testing.assert_allclose(model.elevation_used[zenith], 45.0, atol=1e-6)
    var = np.einsum("nii->ni", problem.apriori.cov)
    np.testing.assert_allclose(var[:, 0], 6.25 / np.sin(e_quirk), rtol=1e-9)
    np.testing.assert_allclose(var[:, 1], 0.00390625 / np.sin(e_quirk), rtol=1e-9)
    assert np.all(problem.apriori.cov[:, 0, 1] == 0.0)
    mapping = 1.001 / np.sqrt(0.002001 + np.sin(e_quirk) ** 2)
    np.testing.assert_allclose(model.H[:, 0, 4], mapping, rtol=1e-9)
    u = rows[["satX", "satY", "satZ"]].to_numpy() - NOMINAL
    np.testing.assert_allclose(model.H[:, 0, :3], u / np.linalg.norm(u, axis=1)[:, None],
                               atol=1e-12)
    # the reader's formulas (GnssData.cpp readGNSS_SingleFreq), iono subtracted for both
    rho_c = (rows["rho"] - rows["cb"] + rows["rel"] + rows["grav_delay"] + rows["trop_slant"]
             - rows["iono_slant"] - rows["satPC"]).to_numpy()
    range_c = (rows["range"] - rows["c1Del"]).to_numpy()
    phase_c = (rows["phase"] - 0.017 * rows["windup"]).to_numpy()
    np.testing.assert_allclose(model.z[:, 0], range_c - rho_c, atol=1e-6)
    np.testing.assert_allclose(model.z[:, 1], phase_c - rho_c, atol=1e-6)
    p = model.priors
    np.testing.assert_array_equal(p.var0, [1, 1, 1, 3e6, 0.1])
    np.testing.assert_allclose(p.rw_var, np.broadcast_to(np.array([0.5, 0.5, 0.5, 1e3, 1e-3])
                                                    * 10 * 1.0, p.rw_var.shape))  # dt = 1 s
    np.testing.assert_allclose(p.amb_mean, (phase_c - range_c)[lay.arc_first], atol=1e-6)
    np.testing.assert_allclose(p.amb_var, 3e6)
    x0 = problem.initial_state()
    np.testing.assert_array_equal(x0[:lay.n_epochs * lay.n_state], 0.0)
    np.testing.assert_allclose(x0[lay.n_epochs * lay.n_state:],
                               (rows["phase"] - rows["range"]).to_numpy()[lay.arc_first])


def test_position_is_nominal_minus_delta(gtsam_file) -> None:
    _, table = gtsam_file
    problem = Problem(table, Settings.from_mapping(PAPER))
    x = problem.initial_state()
    states, _ = problem.model.split(x)
    states[:, :3] = [1.0, -2.0, 3.0]
    traj = problem.trajectory(x)
    np.testing.assert_allclose(traj[["x", "y", "z"]].to_numpy() - NOMINAL,
                               np.broadcast_to([-1.0, 2.0, -3.0], (len(traj), 3)), atol=1e-9)


def test_authors_max_mixture_never_selects_the_null() -> None:
    prob = outlier_problem(n_epochs=40)
    mm = make("mm", Settings.from_mapping(PAPER)).fit(prob.table)
    entry = mm.history_[-1]
    assert entry["null_hypothesis"] == "authors"
    assert entry["null_by_density"] > 0          # a Gaussian density would pick the null ...
    assert entry["counts"][1] == 0               # ... their likelihood never does
    assert (mm.measurements_["label_final"] == 0).all()
    # = l2 with their constant unweighted diag(6.25, 0.0039) model
    l2 = make("l2", Settings.from_mapping({**PAPER, "noise": {"weighting": "none"}})
              ).fit(prob.table)
    np.testing.assert_allclose(mm.trajectory_[["x", "y", "z"]], l2.trajectory_[["x", "y", "z"]],
                               atol=1e-6)
    correct = make("mm", Settings.from_mapping({**PAPER, "mm": {"null_hypothesis": "correct"}})
                   ).fit(prob.table)
    assert correct.history_[-1]["counts"][1] > 0


def test_authors_mean_sign_doubles_the_bias_every_iteration() -> None:
    prob = outlier_problem(n_epochs=60)
    biggest = {}
    for sign in ("authors", "correct"):
        settings = Settings.from_mapping({**PAPER, "bce": {"mean_sign": sign, "stopping": "never",
                                                           "max_iterations": 5}})
        est = make("bce", settings).fit(prob.table)
        biggest[sign] = [np.abs(np.array(h["means"])[:, 0]).max() for h in est.history_[2:]]
    grow = np.diff(biggest["authors"])
    assert np.all(grow > 10.0)                   # 24 -> 48 -> 72 -> 96 m: r + mu each time
    assert np.ptp(biggest["correct"]) < 3.0      # the centred residual keeps mu in place
