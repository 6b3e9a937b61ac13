"""Run variants: an estimator under a named settings overlay (bcead.variants)."""

from __future__ import annotations

import pytest
import yaml

from bcead.cli import main
from bcead.datasets import Dataset, load_spec
from bcead.errors import InputError
from bcead.plan import Plan
from bcead.report.tables import display_name
from bcead.variants import Variants, split_run

ELEVATION = {"settings": {"noise": {"weighting": "inverse_sin2"}}, "description": "sin^2"}


def _demo(estimators, variants=None, own=None) -> Dataset:
    entry = {"kind": "demo", "estimators": estimators, **({"variants": own} if own else {})}
    return Dataset.from_config("demo_x", entry, variants=variants)


def test_runs_are_expanded_and_each_variant_follows_its_estimator():
    spec = _demo(["tukey@elev", "paper", "dcs@elev"], {"elev": ELEVATION})
    assert spec.estimators == ("l2", "dcs", "dcs@elev", "mm", "bce", "bce-ad", "tukey@elev")
    assert spec.plain_estimators == ("l2", "dcs", "mm", "bce", "bce-ad")
    assert spec.variants.names == ("elev",)
    assert _demo(["paper@elev"], {"elev": ELEVATION}).estimators == (
        "l2@elev", "dcs@elev", "mm@elev", "bce@elev", "bce-ad@elev")


def test_a_variant_run_has_the_overlay_and_a_plain_run_the_dataset_settings():
    spec = _demo(["tukey", "tukey@elev"], {"elev": ELEVATION})
    assert spec.run_settings("tukey@elev").noise.weighting == "inverse_sin2"
    assert spec.run_settings("tukey").noise.weighting == "inverse_sin"
    mine = _demo(["tukey@elev"], {"elev": ELEVATION},
                 own={"elev": {"settings": {"noise": {"weighting": "none"}}}})
    assert mine.run_settings("tukey@elev").noise.weighting == "none"


def test_unused_variants_are_not_kept_and_the_spec_file_round_trips(tmp_path):
    spec = _demo(["l2", "l2@elev"], {"elev": ELEVATION, "other": ELEVATION})
    assert spec.variants.names == ("elev",)
    spec.write(tmp_path / "s.yaml")
    back = load_spec(tmp_path / "s.yaml")
    assert back.estimators == spec.estimators and back.variants == spec.variants
    assert yaml.safe_load((tmp_path / "s.yaml").read_text())["variants"] == {"elev": ELEVATION}


@pytest.mark.parametrize(("estimators", "variants", "message"), [
    (["tukey@nope"], {"elev": ELEVATION}, "names the variant 'nope', which is not defined"),
    (["tukey@elev"], {"elev": {"settings": {"noise": {"weighting": "x"}}}},
     "variant 'elev': setting 'noise.weighting' must be one of"),
    (["tukey@elev"], {"elev": {"settings": {}}}, "non-empty settings overlay"),
    (["tukey@Elev"], {"Elev": ELEVATION}, "variant names must match"),
    (["nope@elev"], {"elev": ELEVATION}, "unknown estimator 'nope'"),
    (["tukey@elev"], {"elev": {**ELEVATION, "colour": 1}}, "must be a mapping {settings"),
])
def test_bad_variants_are_named(estimators, variants, message):
    with pytest.raises(InputError, match=message.replace("{", r"\{").replace("(", r"\(")):
        _demo(estimators, variants)


def test_names_and_display():
    assert split_run("tukey@wls_start") == ("tukey", "wls_start")
    assert split_run("bce-ad") == ("bce-ad", None)
    assert display_name("geman-mcclure@wls_start") == "GM (wls start)"
    assert Variants.from_config(None, "variants", None) == Variants()


def test_the_plan_knows_every_run_and_its_files():
    plan = Plan.from_config({"estimators": ["l2"], "variants": {"elev": ELEVATION},
                             "datasets": {"demo_x": {"kind": "demo",
                                                     "estimators": ["l2", "l2@elev"]}}})
    assert plan.run_files("demo_x", "trajectory")["l2@elev"] == \
        "resources/estimates/demo_x/l2@elev.csv"
    assert "l2@elev" in plan.run_pattern().split("|")


def test_bcead_estimate_runs_a_variant_of_the_spec(tmp_path, capsys):
    spec = _demo(["l2@elev"], {"elev": ELEVATION})
    spec.write(tmp_path / "s.yaml")
    assert main(["estimate", "--spec", str(tmp_path / "s.yaml"), "--estimator", "l2@elev",
                 "--show-config"]) == 0
    assert yaml.safe_load(capsys.readouterr().out)["noise"]["weighting"] == "inverse_sin2"
    assert main(["estimate", "--spec", str(tmp_path / "s.yaml"), "--estimator", "l2",
                 "--show-config"]) == 0
    assert yaml.safe_load(capsys.readouterr().out)["noise"]["weighting"] == "inverse_sin"
    assert main(["estimate", "--estimator", "l2@elev", "--show-config"]) == 2
    assert "needs --spec" in capsys.readouterr().err
    assert main(["estimate", "--spec", str(tmp_path / "s.yaml"), "--estimator", "l2@other",
                 "--show-config"]) == 2
    assert "not defined" in capsys.readouterr().err


def test_the_minima_table_compares_only_start_variants_with_their_plain_run():
    from bcead.report.minima import COLUMNS, minima_frame

    costs = {("d", "tukey"): 10.0, ("d", "tukey@wls_start"): 8.0, ("d", "welsch"): 5.0,
             ("d", "welsch@wls_start"): 5.0 + 1e-12, ("d", "dcs@elevation"): 1.0,
             ("d", "dcs"): 2.0, ("d", "gnc-gm@wls_start"): 3.0}
    overlays = {("d", "wls_start"): {"start": "wls"},
                ("d", "elevation"): {"noise": {"weighting": "inverse_sin"}}}
    frame = minima_frame(costs, overlays)
    assert tuple(frame.columns) == COLUMNS
    assert frame.values.tolist() == [["d", "tukey", "tukey@wls_start", 10.0, 8.0,
                                      "tukey@wls_start"],
                                     ["d", "welsch", "welsch@wls_start", 5.0, 5.0 + 1e-12, "tie"]]


def test_only_start_variants_bring_their_diagnostics_into_the_summary():
    plan = Plan.from_config({"estimators": ["l2"], "variants": {"elev": ELEVATION},
                             "targets": {"t": ["demo_x"]},
                             "datasets": {"demo_x": {"kind": "demo",
                                                     "estimators": ["l2", "l2@elev"]}}})
    assert plan.summary_diagnostics("summary_t_demo") == {}
    assert plan.summary_specs("summary_t_demo") == ["resources/specs/demo_x.yaml"]


def test_the_summary_note_names_the_lower_minimum():
    from bcead.report.minima import minima_frame, sentence

    frame = minima_frame({("d", "gnc-gm"): 3.0, ("d", "gnc-gm@wls_start"): 2.0},
                         {("d", "wls_start"): {"start": "wls"}})
    assert sentence(frame).endswith("is reached by d: GNC-GM (wls start).")
    assert sentence(frame.iloc[:0]) == ""


def test_start_variants_bring_their_and_their_plain_runs_diagnostics_into_the_summary():
    plan = Plan.from_config({"estimators": ["l2"],
                             "variants": {"wls_start": {"settings": {"start": "wls"}},
                                          "elev": ELEVATION},
                             "targets": {"t": ["demo_x"]},
                             "datasets": {"demo_x": {"kind": "demo", "estimators": [
                                 "tukey", "tukey@wls_start", "tukey@elev", "welsch@wls_start"]}}})
    assert plan.summary_diagnostics("summary_t_demo") == {
        f"demo_x/{r}": f"resources/estimates/demo_x/{r}.diagnostics.json"
        for r in ("tukey", "tukey@wls_start")}
    assert plan.dataset("demo_x").run_settings("tukey@wls_start").start == "wls"
