"""The dev/test protocol: configuration, the time window of a dataset, the choice and its table."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from bcead.cli import main
from bcead.datasets import Dataset
from bcead.errors import InputError
from bcead.evaluate.bootstrap import BootstrapSettings
from bcead.evaluate.protocol import choose, run_split
from bcead.ingest import in_window
from bcead.model.settings import ObservationSettings
from bcead.obs import validate
from bcead.plan import Plan
from bcead.report import protocol as protocol_report

SETTINGS = BootstrapSettings(resamples=200, seed=1)


def _frame(values, t0: float = 0.0) -> pd.DataFrame:
    n = len(values)
    tow = t0 + 0.2 * np.arange(n)
    return pd.DataFrame({"week": np.zeros(n, "int64"), "tow": tow, "ref_tow": tow,
                         "horizontal": np.asarray(values, float)})


def _errors(rng, shifts: dict[str, float], n: int = 300) -> dict[str, pd.DataFrame]:
    base = 5.0 + np.abs(np.cumsum(rng.standard_normal(n))) * 0.1
    return {run: _frame(base + shift + 0.01 * rng.standard_normal(n))
            for run, shift in shifts.items()}


def test_the_choice_is_the_lowest_criterion_on_dev_first_on_a_tie():
    assert choose({"a": np.array([3.0, 3.0]), "b": np.array([1.0, 9.0])}, "median") == ("a", 3.0)
    assert choose({"a": np.array([2.0]), "b": np.array([2.0])}, "rmse")[0] == "a"


def test_a_choice_that_transfers_and_one_that_does_not():
    rng = np.random.default_rng(0)
    dev = _errors(rng, {"l2": 3.0, "tukey": 0.0, "dcs": 1.0})
    same = _errors(rng, {"l2": 3.0, "tukey": 0.0, "dcs": 1.0})
    flipped = _errors(rng, {"l2": 3.0, "tukey": 2.0, "dcs": 0.0})
    good = run_split(("first", dev), ("second", same), "median", SETTINGS)
    assert good.chosen == "tukey" and good.hindsight == "tukey" and good.transferred
    assert good.regret == 0.0 and good.test_best_set == ("tukey",)
    bad = run_split(("first", dev), ("second", flipped), "median", SETTINGS)
    assert bad.chosen == "tukey" and bad.hindsight == "dcs" and not bad.transferred
    assert bad.regret == pytest.approx(2.0, abs=0.05) and bad.regret_low > 0
    assert bad.chosen_dev < bad.chosen_test


def test_the_table_says_where_the_choice_did_not_transfer(tmp_path):
    rng = np.random.default_rng(1)
    dev = _errors(rng, {"l2": 3.0, "tukey": 0.0})
    test = _errors(rng, {"l2": 0.0, "tukey": 2.0})
    frame = protocol_report.outcome_frame([run_split(("a", dev), ("b", test), "rmse",
                                                     SETTINGS)])
    assert tuple(frame.columns) == protocol_report.COLUMNS
    paths = protocol_report.write_all(frame, tmp_path / "p", title="P", label="tab:p",
                                      labels={"a": "first half"})
    md = paths[1].read_text()
    assert "| first half -> b | rmse | Tukey (" in md and "| no (1 of 2) |" in md
    assert paths[0].read_text().splitlines()[1].split(",")[15] == "false"
    assert "\\begin{tabular}" in paths[2].read_text()


def _parquet(path, frame):
    frame.to_parquet(path)
    return path


def test_bcead_report_protocol_is_deterministic(tmp_path):
    rng = np.random.default_rng(2)
    pairs = []
    for d in ("a", "b"):
        for run, frame in _errors(rng, {"l2": 2.0, "dcs": 0.0}).items():
            pairs.append(f"{d}/{run}={_parquet(tmp_path / f'{d}_{run}.parquet', frame)}")
    argv = ["report", "protocol", "--errors", *pairs, "--split", "a:b", "b:a", "--title", "P",
            "--out-stem", str(tmp_path / "protocol"), "--resamples", "200"]
    assert main(argv) == 0
    first = (tmp_path / "protocol.csv").read_text()
    assert len(first.splitlines()) == 3 and first.splitlines()[1].startswith("a,b,median,dcs,")
    assert main(argv) == 0 and (tmp_path / "protocol.csv").read_text() == first
    assert main([*argv[:-6], "--split", "a:c", "--title", "P", "--out-stem",
                 str(tmp_path / "x")]) == 2


def test_a_time_window_keeps_the_epochs_from_start_to_before_end():
    table = pd.DataFrame({"week": 0, "tow": [10.0, 10.0, 10.2, 10.4, 10.6], "x": range(5)})
    assert in_window(table, (0.2, 0.6))["x"].tolist() == [2, 3]
    assert in_window(table, None) is table
    with pytest.raises(InputError, match="no epoch lies in the window"):
        in_window(table, (5.0, 6.0))
    with pytest.raises(InputError, match="start < end"):
        ObservationSettings(window_s=(3.0, 1.0))


def test_the_embedded_part1_halves_have_343_epochs_each():
    from bcead.ingest import load_table
    from bcead.obs import time_seconds

    files = {"obs": {"embedded": "smartloc-part1/Berlin_Potsdamer_Platz_part1_Input.txt.gz"},
             "reference": {"embedded": "smartloc-part1/Berlin_Potsdamer_Platz_part1_GT.txt.gz"}}
    halves = [load_table(Dataset.from_config("x", {"kind": "smartloc", "files": files,
                                                   "table": {"window_s": w}}))
              for w in ([0.0, 72.05], [72.05, 1000.0])]
    epochs = [np.unique(time_seconds(t)) for t in halves]
    assert [len(e) for e in epochs] == [343, 343] and epochs[0].max() < epochs[1].min()
    for half in halves:  # each a valid table on its own: epochs numbered from 0
        validate(half, "half")
        assert half["epoch"].iloc[0] == 0 and half["epoch"].iloc[-1] == 342


CONFIG = {"estimators": ["l2", "dcs"],
          "datasets": {"demo_a": {"kind": "demo"}, "demo_b": {"kind": "demo", "seed": 2}},
          "protocols": {"proto": {"candidates": ["l2", "dcs"],
                                  "splits": [{"dev": "demo_a", "test": "demo_b"}]}}}


def test_a_protocol_is_a_target_of_its_table_and_its_datasets_summary():
    plan = Plan.from_config(CONFIG)
    assert plan.targets["proto"] == ["demo_a", "demo_b"]
    assert plan.target_outputs("proto")[:3] == ["results/proto.csv", "results/proto.md",
                                                "results/proto.tex"]
    assert not any("/demo/" in f for f in plan.target_outputs("proto"))  # no figures
    assert plan.protocol_splits("proto") == "demo_a:demo_b"
    assert plan.protocol_errors("proto")["demo_b/dcs"] == \
        "resources/evaluation/demo_b/dcs.errors.parquet"
    assert plan.protocol_pattern() == "proto" and Plan.from_config({}).protocol_pattern() == "(?!)"


@pytest.mark.parametrize(("protocol", "message"), [
    ({"candidates": ["l2", "bce"], "splits": [{"dev": "demo_a", "test": "demo_b"}]},
     "does not run the candidates ['bce']"),
    ({"candidates": ["l2"], "splits": [{"dev": "demo_a", "test": "demo_x"}]},
     "unknown datasets ['demo_x']"),
    ({"candidates": ["l2"], "splits": [{"dev": "demo_a", "test": "demo_a"}]},
     "dev and test must be different"),
    ({"candidates": ["l2"], "splits": [], "criterion": "max"}, "must be one of"),
    ({"splits": [{"dev": "demo_a", "test": "demo_b"}]}, "candidates' is required"),
])
def test_bad_protocols_are_named(protocol, message):
    with pytest.raises(InputError, match=message.replace("[", r"\[").replace("]", r"\]")):
        Plan.from_config({**CONFIG, "protocols": {"proto": protocol}})


def test_a_protocol_named_like_a_dataset_is_refused():
    with pytest.raises(InputError, match="also a target's or a dataset's"):
        Plan.from_config({**CONFIG, "protocols": {"demo_a": CONFIG["protocols"]["proto"]}})
