"""The workflow's plan: outputs from each dataset's estimators and kind, targets, cross checks."""

from __future__ import annotations

from pathlib import Path

import pytest

from bcead.data.registry import load_registry
from bcead.errors import InputError
from bcead.plan import Plan

REPO = Path(__file__).resolve().parents[1]
FILES = {"reference": {"repository": "wvu-gnssdata", "path": "truth/drive_1.xyz"},
         "nav": {"repository": "wvu-gnssdata", "path": "shared_data/brdc.18n"}}


def plan_of(datasets: dict, targets: dict | None = None, estimators=("paper",)) -> Plan:
    return Plan.from_config({"estimators": list(estimators), "settings": {},
                             "datasets": datasets, "targets": targets or {}})


def _stems(plan: Plan, name: str) -> set[str]:
    return {o.stem for o in plan.outputs_of(name)}


def test_outputs_follow_the_estimators_and_the_kind():
    plan = plan_of({"demo_all": {"kind": "demo"},
                    "demo_two": {"kind": "demo", "estimators": ["l2", "dcs"]},
                    "demo_bce": {"kind": "demo", "estimators": ["bce", "bce-ad"]},
                    "mine": {"kind": "wvu-gtsam", "files": {"obs": "a.gtsam",
                                                            "reference": "r.xyz"}}})
    common = {"stats", "stats_extra", "boxplot", "trace", "code_errors", "error_time",
              "error_cdf", "residuals"}
    assert _stems(plan, "demo_two") == common | {"faults"}
    assert _stems(plan, "demo_bce") == _stems(plan, "demo_all") == common | {
        "faults", "features", "features_grid", "domains", "partitions"}
    assert "faults" not in _stems(plan, "mine")
    files = plan.dataset_outputs("demo_two")
    assert "results/demo/demo_two/boxplot_demo_two.png" in files
    assert "resources/estimates/demo_two/dcs.measurements.parquet" in files
    assert not any("bce" in f for f in files)
    assert plan.labels_files("mine") == [] and plan.labels_files("demo_two") == [
        "resources/simulations/demo_two/labels.parquet"]


def test_the_per_epoch_figures_draw_the_detail_estimators_a_dataset_runs():
    datasets = {"demo_all": {"kind": "demo"},
                "demo_two": {"kind": "demo", "estimators": ["dcs", "mm"]}}
    plan = plan_of(datasets)
    assert plan.detail_estimators("demo_all") == ["l2", "bce-ad"]   # the default
    assert plan.detail_estimators("demo_two") == ["dcs"]             # none of them: the first
    chosen = Plan.from_config({"datasets": datasets,
                               "report": {"detail_estimators": ["MM", "dcs", "paper"]}})
    assert chosen.detail_estimators("demo_two") == ["dcs", "mm"]     # table order
    assert chosen.detail_estimators("demo_all") == ["l2", "dcs", "mm", "bce", "bce-ad"]
    with pytest.raises(InputError, match=r"report\.detail_estimators: unknown estimator 'x'"):
        Plan.from_config({"datasets": datasets, "report": {"detail_estimators": ["x"]}})


def test_targets_summaries_and_simulations():
    plan = plan_of({"replay_a_paper": {"kind": "replay", "simulation": "a", "files": FILES,
                                       "observations": "gtsam", "mode": "paper",
                                       "nominal": [1.0, 2.0, 3.0]},
                    "replay_a_standard": {"kind": "replay", "simulation": "a", "files": FILES},
                    "demo_b": {"kind": "demo"}},
                   {"mixed": ["replay_a_paper", "demo_b"], "replay": ["replay_a_standard"]})
    assert plan.summary_stem("mixed") == "summary_mixed_demo_replay"
    assert plan.summary_stem("replay") == "summary_replay"
    assert plan.target_outputs("replay")[-9:] == [
        f"results/summary_replay{x}" for x in (".csv", ".md", ".tex", "_ci.csv", "_diff.csv",
                                               "/intervals.png", "/intervals.pdf",
                                               "/intervals.csv", "/minima.csv")]
    assert plan.summary_stems() == ["summary_mixed_demo_replay", "summary_replay"]
    assert plan.summary_bootstrap("summary_replay") == [
        f"resources/evaluation/replay_a_standard/bootstrap{x}"
        for x in ("_ci.csv", "_diff.csv", ".json")]
    assert plan.bootstrap_options({"resamples": 500}) == "--resamples 500 --level 0.95 --seed 0"
    assert plan.bootstrap_options({"block": 7}).endswith("--block 7")
    with pytest.raises(InputError, match=r"evaluation\.bootstrap\.level"):
        plan.bootstrap_options({"level": 2.0})
    assert list(plan.summary_runs("summary_replay")) == [
        f"replay_a_standard/{e}" for e in ("l2", "dcs", "mm", "bce", "bce-ad")]
    assert plan.simulations("replay") == ["a"] and plan.simulations("demo") == ["demo_b"]
    assert plan.simulation_dataset("a").name == "replay_a_paper"
    assert plan.simulation_dataset("a").simulation_inputs()["nav"] == \
        "data/wvu-gnssdata/shared_data/brdc.18n"


@pytest.mark.parametrize(("config", "message"), [
    ({"datasets": {"demo_a": {"kind": "demo"}}, "targets": {"t": ["demo_b"]}},
     "targets.t: unknown datasets ['demo_b']"),
    ({"datasets": {"demo_a": {"kind": "demo"}}, "targets": {"demo_a": ["demo_a"]}},
     "targets.demo_a: the name is also a dataset's"),
    ({"datasets": {"demo_a": {"kind": "demo", "simulation": "s"},
                   "demo_b": {"kind": "demo", "simulation": "s", "seed": 2}}},
     "datasets.demo_b and datasets.demo_a share simulation 's'"),
])
def test_inconsistent_configurations_name_the_key(config, message):
    with pytest.raises(InputError) as info:
        Plan.from_config({"estimators": ["paper"], "targets": {}, **config})
    assert message in str(info.value)


def test_names_of_rules_and_unknown_registry_files_are_rejected():
    plan = plan_of({"demo_a": {"kind": "demo"},
                    "mine": {"kind": "wvu-gtsam", "files": {
                        "obs": {"repository": "wvu-gnssdata", "path": "gtsam/nope.gtsam"},
                        "reference": "r.xyz"}}})
    with pytest.raises(InputError, match="'demo_a' is the name of a rule"):
        plan.check_names(["fetch", "demo_a"])
    plan.check_names(["fetch", "estimate"])
    plan = Plan(plan.datasets, {}, registry=str(REPO / "config" / "datasets.tsv"))
    with pytest.raises(InputError, match=r"datasets\.mine\.files\.obs: .*gtsam/nope\.gtsam"):
        plan.check_files()
    assert load_registry(plan.registry)[("wvu-gnssdata", "truth/drive_1.xyz")]
    off = Plan({}, {}, fetch={"check_before_run": False})
    assert off.unobtainable([{"repository": "wvu-gnssdata", "path": "truth/nope"}]) is None
