"""Converged by construction: the step criterion of re-weighted solves, the settled robust
iterations, the start setting, and the convergence check of bench.convergence."""

from __future__ import annotations

import json

import numpy as np
import pytest

from bcead.core.problem import Problem
from bcead.core.solve import StepMonitor
from bcead.estimators import make
from bcead.model.settings import SppSettings
from bcead.model.spp import solve_spp
from bcead.problems import Faults, make_problem
from bcead.settings import Settings
from bench import convergence

BASE = {"model": {"mode": "standard", "init": "table", "use_phase": False, "tropo_state": False}}
"""Code-only problems without a troposphere state: fast, and a start far from the minimum."""


def _settings(**sections) -> Settings:
    return Settings.from_mapping({**BASE, **sections})


def _faulty_drive(seed: int = 1, n_epochs: int = 60):
    faults = Faults(fraction=0.25, code_bias_m=(15.0, 60.0), code_sigma_m=1.0)
    return make_problem(n_epochs=n_epochs, sats_per_system=7, phase=False, faults=faults,
                        seed=seed)


def _positions(est) -> np.ndarray:
    return est.trajectory_[["x", "y", "z"]].to_numpy()


class _Layout:
    n_epochs, n_state = 2, 4


class _Model:
    layout = _Layout()


def _step(size: float) -> np.ndarray:
    delta = np.zeros(8)
    delta[4] = size   # epoch 1, x
    return delta


def test_the_step_monitor_bounds_the_distance_by_the_geometric_tail() -> None:
    monitor = StepMonitor(_Model())
    assert monitor.distance() == np.inf
    monitor.add(_step(1.0))
    assert monitor.distance() == 100.0            # no rate yet: the step over 1 %
    for size in (0.9, 0.81, 0.729):
        monitor.add(_step(size))
    assert monitor.distance() == pytest.approx(0.729 * 9.0)     # q / (1 - q) = 9
    assert monitor.steady_rate() == pytest.approx(0.9)
    monitor.restart(0.9)
    monitor.add(_step(0.1))
    monitor.add(_step(0.01))                      # the jump's first ratio 0.1: the floor 0.9
    assert monitor.distance() == pytest.approx(0.01 * 9.0)
    monitor.add(_step(0.02))
    assert monitor.distance() == np.inf           # growing steps: not contracting


@pytest.mark.parametrize("name", ["geman-mcclure", "welsch", "tukey"])
def test_a_solve_the_cost_rule_stopped_early_is_now_converged(name: str) -> None:
    """gtsam's cost test alone (the authors': step_tol_m None, 100 linearisations) stops the
    redescending kernels centimetres to metres from their minimum on a faulty drive; the
    step criterion ends within about step_tol_m (1 mm; the distance is an estimate: 2 mm
    allowed) of it, with or without extrapolation and reused factors."""
    prob = _faulty_drive()
    tight = make(name, _settings(solver={"step_tol_m": 1e-7, "relative_tol": 1e-14,
                                         "absolute_tol": 1e-14})).fit(prob.table)
    old = make(name, _settings(solver={"step_tol_m": None, "max_iterations": 100})
               ).fit(prob.table)
    assert np.linalg.norm(_positions(old) - _positions(tight), axis=1).max() > 0.1
    for solver in ({}, {"extrapolate": False, "reuse_factor": 0}):
        est = make(name, _settings(solver=solver)).fit(prob.table)
        assert est.converged_ and est.solution_.distance_m <= 1e-3
        assert np.linalg.norm(_positions(est) - _positions(tight), axis=1).max() <= 2e-3


def test_the_wls_start_is_the_single_point_solution() -> None:
    """``start: wls``: the robust iterations start at solve_spp's weighted least-squares
    positions of every epoch (no rejection; clocks from the code residuals there); the history
    records the start and its cost; a convex kernel reaches the same minimum from both."""
    prob = _faulty_drive(seed=2, n_epochs=40)
    problem = Problem(prob.table, _settings())
    spp = solve_spp(prob.table, SppSettings(chi2_alpha=None, max_gdop=np.inf))
    x = problem.spp_state()
    np.testing.assert_allclose(problem.trajectory(x)[["x", "y", "z"]].to_numpy(),
                               spp[["x", "y", "z"]].to_numpy(), atol=1e-9)
    runs = {start: make("huber", _settings(start=start)).fit(prob.table)
            for start in ("l2", "wls")}
    first = runs["wls"].history_[0]
    assert first["start"] == "wls"
    assert first["start_cost"] == pytest.approx(problem.evaluate(x, problem.apriori).cost)
    assert runs["l2"].history_[0]["start_cost"] == runs["l2"].history_[0]["cost"]
    assert np.linalg.norm(_positions(runs["l2"]) - _positions(runs["wls"]), axis=1).max() < 2e-3


@pytest.mark.parametrize("name", ["stmm", "stsm"])
def test_the_self_tuning_refits_settle(name: str) -> None:
    """The refit / re-solve iterations stop on the mixture NLL only once the positions settled:
    1000x tighter tolerances move no epoch by more than 1 cm."""
    faults = Faults(fraction=0.2, code_bias_m=(15.0, 25.0), code_sigma_m=2.0, positive=True,
                    phase_sigma_m=0.0, dwell_s=15.0)
    prob = make_problem(faults=faults, seed=5, phase=False, sats_per_system=9, n_epochs=120)
    settings = Settings()
    shipped = make(name, settings).fit(prob.table)
    tight = make(name, convergence.tightened(settings, 1000.0)).fit(prob.table)
    assert shipped.converged_
    assert np.linalg.norm(_positions(shipped) - _positions(tight), axis=1).max() <= 0.01


def test_the_convergence_check_reports_every_estimator(tmp_path, capsys) -> None:
    """bench.convergence on a small table: the shipped and the tightened run, their costs and
    linearisations, the other start, as JSON and Markdown."""
    from bcead.obs import write_table

    prob = _faulty_drive(seed=3, n_epochs=30)
    table = tmp_path / "t.parquet"
    write_table(prob.table, table)
    out = tmp_path / "c.json"
    assert convergence.main(["--table", str(table), "--estimators", "l2,huber,gnc-tls",
                             "--starts", "--json", str(out)]) == 0
    figures = json.loads(out.read_text())
    rows = figures["estimators"]
    assert sorted(rows) == ["gnc-tls", "huber", "l2"]
    assert all(r["converged"] for r in rows.values())
    assert rows["huber"]["tight"]["linearizations"] >= rows["huber"]["shipped"]["linearizations"]
    assert rows["huber"]["other_start"]["start"] == "wls" and "other_start" not in rows["l2"]
    assert "| huber | 0.0" in capsys.readouterr().out
