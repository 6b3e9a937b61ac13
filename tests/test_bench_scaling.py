"""bench.scaling's extension rule: mirrored laps of one drive, cut at the requested length."""

from __future__ import annotations

import numpy as np

from bcead.obs import time_seconds, validate
from bcead.problems import make_problem
from bench.scaling import extend_table, linearity


def test_laps_are_mirrored_renumbered_and_cut() -> None:
    table = make_problem(n_epochs=60, rate_hz=1.0, sats_per_system=5, seed=3).table
    lap_s = 60.0                                           # 59 s of epochs + one interval
    out = extend_table(table, minutes=2.5)                 # 150 s: two laps and a half
    validate(out)
    t = time_seconds(out).to_numpy()
    rel = np.unique(t) - t.min()
    np.testing.assert_allclose(rel, np.arange(150.0))      # consecutive 1 s epochs, cut at 150 s
    assert out["epoch"].max() + 1 == 150
    # lap 1 is lap 0 backwards: the receiver turns round at the joint (continuous trajectory)
    rx = out.groupby("epoch")[["sat_x", "sat_y", "sat_z"]].first().to_numpy()
    first = table.groupby("epoch")[["sat_x", "sat_y", "sat_z"]].first().to_numpy()
    np.testing.assert_array_equal(rx[:60], first)
    np.testing.assert_array_equal(rx[60:120], first[::-1])
    np.testing.assert_array_equal(rx[120:150], first[:30])
    # every lap has its own arcs: an arc never spans a joint
    lap = (t - t.min()) // lap_s
    arcs = out[out["arc"] >= 0].assign(lap=lap[out["arc"] >= 0]).groupby("arc")["lap"]
    assert (arcs.nunique() == 1).all()
    in_cut_lap = table.loc[table["epoch"] < 30, "arc"].nunique()     # a slip at epoch 30
    assert out["arc"].nunique() == 2 * table["arc"].nunique() + in_cut_lap


def test_shorter_than_the_drive_is_its_first_minutes() -> None:
    table = make_problem(n_epochs=120, rate_hz=1.0, sats_per_system=4, seed=5).table
    out = extend_table(table, minutes=1.0)
    head = table[table["epoch"] < 60].reset_index(drop=True)
    assert len(out) == len(head)
    np.testing.assert_array_equal(out["pseudorange"].to_numpy(), head["pseudorange"].to_numpy())


def test_linearity_is_the_longest_over_the_shortest() -> None:
    points = [{"estimator": "l2", "minutes": m, "us": u} for m, u in ((30, 2.0), (10, 4.0),
                                                                      (120, 5.0))]
    assert linearity(points, "us") == {"l2": 1.25}
