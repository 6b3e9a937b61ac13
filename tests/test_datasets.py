"""Dataset specs: every config entry resolves, round-trips through its YAML file, fails by key."""

from __future__ import annotations

import dataclasses
import types
import typing
from pathlib import Path

import pytest
import yaml

from bcead.data.embedded import embedded_path
from bcead.datasets import KINDS, Dataset, FileRef, Kind, load_spec, register_kind
from bcead.errors import InputError
from bcead.fields import documented
from bcead.ingest import TableSource
from bcead.model.settings import ObservationSettings
from bcead.plan import Plan
from bcead.replay.options import ReplayKeys

REPO = Path(__file__).resolve().parents[1]
PART1 = "smartloc-part1/Berlin_Potsdamer_Platz_part1_{}.txt.gz"


def shipped_plan() -> Plan:
    return Plan.from_config(yaml.safe_load((REPO / "config" / "config.yaml").read_text()))


def test_every_shipped_dataset_resolves_with_the_kinds_defaults():
    from bcead.estimators import ESTIMATORS, GROUPS

    plan = shipped_plan()
    paper_targets = set(plan.targets["all"])
    protocol = set(plan.targets["protocol"])
    for spec in plan.datasets.values():
        expected = GROUPS["paper"] if spec.name in paper_targets else tuple(ESTIMATORS)
        if spec.name in protocol:
            expected = plan.protocols["protocol"].candidates
        assert spec.plain_estimators == tuple(e for e in expected if "@" not in e), spec.name
        assert spec.settings.model.mode == spec.mode
        group = "real" if spec.name in plan.targets["real"] else \
            "protocol" if spec.name in protocol else spec.kind_spec.group
        assert spec.group == group
        assert spec.reference_format in ("xyz", "smartloc")
    for name in plan.targets["real"]:
        real = plan.dataset(name)
        assert all(ref.embedded for _, ref in real.files.refs()) and real.peers
        assert (real.settings.motion.model == "constant_velocity") == name.endswith("_cv")
    paper = plan.dataset("replay_drive_2_hq_paper")
    assert (paper.format, paper.simulation, paper.settings.bce.mean_sign) == ("gtsam",
                                                                             "drive_2_hq",
                                                                             "authors")
    assert paper.table_settings().nominal == paper.nominal            # the .gtsam's point
    standard = plan.dataset("drive_1_lq_standard")
    assert standard.format == "rinex" and standard.table_settings().nominal is None
    assert standard.table_files()["dcb"] == ["data/wvu-gnssdata/shared_data/p1c1_12.DCB",
                                             "data/wvu-gnssdata/shared_data/p1p2_12.DCB"]
    assert plan.dataset("smartloc_berlin_gendarmenmarkt").reference_format == "smartloc"
    assert plan.dataset("demo_paper").title.startswith("Demo: ")


def test_a_written_spec_reads_back_equal(tmp_path):
    for spec in shipped_plan().datasets.values():
        spec.write(tmp_path / f"{spec.name}.yaml")
        assert load_spec(tmp_path / f"{spec.name}.yaml") == spec
    text = (tmp_path / "demo_standard.yaml").read_text()
    assert text.startswith("name: demo_standard\nkind: demo\n")


@pytest.mark.parametrize(("value", "expected", "local"), [
    ("mydata/a.19o", "mydata/a.19o", "mydata/a.19o"),
    ({"repository": "wvu-gnssdata", "path": "truth/drive_1.xyz"},
     {"repository": "wvu-gnssdata", "path": "truth/drive_1.xyz"},
     "data/wvu-gnssdata/truth/drive_1.xyz"),
    ({"embedded": PART1.format("GT")}, {"embedded": PART1.format("GT")},
     str(embedded_path(PART1.format("GT")))),
])
def test_a_file_is_a_path_a_registry_entry_or_an_embedded_file(value, expected, local):
    ref = FileRef.from_config(value, "datasets.x.files.obs", None)
    assert ref.to_config() == expected and ref.local_path() == local


@pytest.mark.parametrize(("value", "message"), [
    ({"embedded": "nope.txt.gz"}, "unknown embedded file 'nope.txt.gz'"),
    ({"repository": "wvu-gnssdata"}, "must be a path, {repository: ..., path: ...}"),
    ("", "must be a path"),
])
def test_bad_file_specs_name_the_key(value, message):
    with pytest.raises(InputError, match=r"datasets\.x\.files\.obs") as info:
        FileRef.from_config(value, "datasets.x.files.obs", None)
    assert message in str(info.value)


@pytest.mark.parametrize(("entry", "message"), [
    ({"kind": "demo", "colour": "red"}, "unknown setting 'datasets.demo_x.colour'"),
    ({"kind": "radio"}, "setting 'datasets.demo_x.kind' must be one of"),
    ({}, "setting 'datasets.demo_x.kind' is required"),
    ({"kind": "smartloc", "files": {"obs": "a.txt"}}, "datasets.demo_x.files.reference is "
                                                      "required for kind 'smartloc'"),
    ({"kind": "replay", "files": {"reference": "r.xyz", "nav": "n.18n"}},
     "replay dataset names must contain 'replay'"),
    ({"kind": "demo", "mode": "paper"}, "mode 'paper' needs the nominal point"),
    ({"kind": "demo", "estimators": ["l2", "l1"]}, "unknown estimator 'l1'"),
    ({"kind": "demo", "settings": {"bce": {"colour": 1}}},
     "datasets.demo_x.settings: unknown setting 'bce.colour'"),
    ({"kind": "demo", "table": {"iono": "magic"}}, "'datasets.demo_x.table.iono' must be one"),
    ({"kind": "demo", "replay": {"fill_gaps_s": 2.0}}, "demo has no reference gaps"),
    ({"kind": "demo", "nominal": [1.0, 2.0]}, "'datasets.demo_x.nominal' must be a list of 3"),
    ({"kind": "demo", "simulation": "a-b"}, "'datasets.demo_x.simulation' must match"),
])
def test_bad_entries_name_the_key(entry, message):
    with pytest.raises(InputError) as info:
        Dataset.from_config("demo_x", entry, source="config/config.yaml")
    assert message in str(info.value) and str(info.value).startswith("config/config.yaml: ")


def test_estimators_take_names_and_groups_in_table_order():
    def names(estimators, default=("paper",)):
        return Dataset.from_config("demo_x", {"kind": "demo", "estimators": estimators},
                                   estimators=default).estimators

    assert names(["bce", "L2"]) == ("l2", "bce")
    assert names(None, ["dcs", "l2"]) == ("l2", "dcs")
    assert names(["paper"]) == ("l2", "dcs", "mm", "bce", "bce-ad")


def _leaves(cls, prefix=()):
    """(path, field, type) of every documented leaf field of a settings class."""
    hints = typing.get_type_hints(cls)
    for fld in documented(cls):
        hint = hints[fld.name]
        if dataclasses.is_dataclass(hint):
            yield from _leaves(hint, (*prefix, fld.name))
        else:
            yield (*prefix, fld.name), fld, hint


def _other_value(fld, hint):
    """A valid value different from the field's default."""
    meta, default = fld.metadata, fld.default
    choices = meta["choices"]() if callable(meta["choices"]) else meta["choices"]
    if choices:
        return next(c for c in choices if c != default)
    union = typing.get_origin(hint) in (typing.Union, types.UnionType)
    base = next(a for a in typing.get_args(hint) if a is not type(None)) if union else hint
    if typing.get_origin(base) is tuple:
        return ["G", "R"] if typing.get_args(base)[0] is str else [1.6e7, 2.9e7]
    if base is bool:
        return not default
    low, high = meta["low"], meta["high"]
    value = 3.0 if default is None else default * 0.5 + 1.0
    value = min(max(value, low if low is not None else value), high if high else value)
    return int(value) if base is int else float(value)


def _nested(path, value):
    out = value
    for key in reversed(path):
        out = {key: out}
    return out


@pytest.mark.parametrize(("path", "fld", "hint"), list(_leaves(ObservationSettings)),
                         ids=lambda p: ".".join(p) if isinstance(p, tuple) else "")
def test_every_table_setting_reaches_the_table_builder(tmp_path, path, fld, hint):
    """A new observation setting is one documented field: config -> spec file -> table source."""
    value = _other_value(fld, hint)
    entry = {"kind": "wvu-rinex", "files": {"obs": "a.19o", "nav": "b.18n", "reference": "c"},
             "table": _nested(path, value)}
    Dataset.from_config("mine", entry).write(tmp_path / "mine.yaml")
    got = TableSource.of(load_spec(tmp_path / "mine.yaml")).settings
    for key in path:
        got = getattr(got, key)
    assert got == (tuple(value) if isinstance(value, list) else value) and got != fld.default


@pytest.mark.parametrize(("path", "fld", "hint"), list(_leaves(ReplayKeys)),
                         ids=lambda p: ".".join(p) if isinstance(p, tuple) else "")
def test_every_replay_option_reaches_the_simulator(tmp_path, path, fld, hint):
    """A new replay option is one documented field: config -> spec file -> bcead simulate."""
    from bcead.cli import build_parser
    from bcead.commands.simulate import replay_options

    value = _other_value(fld, hint)
    entry = {"kind": "replay", "files": {"reference": "r.xyz", "nav": "n.18n"},
             "replay": _nested(path, value)}
    Dataset.from_config("replay_x", entry).write(tmp_path / "replay_x.yaml")
    args = build_parser("simulate").parse_args(["simulate", "--spec",
                                                str(tmp_path / "replay_x.yaml"), "--out", "o"])
    options = replay_options(args, load_spec(args.spec).replay)
    assert getattr(options, path[-1]) == value != fld.default


def test_a_new_kind_is_one_registry_entry(monkeypatch, tmp_path):
    """A kind registered once is accepted, documented and its dataset resolves by its rules."""
    from bcead.docs import datasets as dataset_reference

    monkeypatch.setitem(KINDS, "urban-rtk", Kind("urban-rtk", "an RTKLIB-preprocessed smartLoc "
                                                 "recording", "urban", "smartloc",
                                                 ("obs", "reference"), "smartloc"))
    assert "| `urban-rtk` | `urban` | smartloc |" in dataset_reference.kinds_table()
    assert "urban-rtk" in dataset_reference.schema_block()
    spec = Dataset.from_config("part1", {"kind": "urban-rtk", "files": {
        "obs": {"embedded": PART1.format("Input")},
        "reference": {"embedded": PART1.format("GT")}}})
    assert (spec.group, spec.reference_format, spec.format) == ("urban", "smartloc", "smartloc")
    with pytest.raises(InputError, match=r"files\.reference is required for kind 'urban-rtk'"):
        Dataset.from_config("part1", {"kind": "urban-rtk", "files": {"obs": "x"}})
    assert register_kind(KINDS["urban-rtk"]) is KINDS["urban-rtk"]


def test_a_new_kind_runs_end_to_end(monkeypatch, tmp_path):
    """Registered in one place, a kind's dataset goes config -> spec -> table -> l2 -> errors
    through the commands, here on the embedded smartLoc part-1 recording (RTKLIB preprocessing)."""
    import json

    from bcead.cli import main

    monkeypatch.setitem(KINDS, "smartloc-rtk", Kind("smartloc-rtk", "smartLoc, RTKLIB "
                                                    "preprocessing", "smartloc", "smartloc",
                                                    ("obs", "reference"), "smartloc"))
    name = "smartloc_rtk_part1"
    part = "smartloc-part1/Berlin_Potsdamer_Platz_RTK_part1_{}.txt.gz"
    spec = Dataset.from_config(name, {"kind": "smartloc-rtk", "table": {"elevation_mask_deg":
                                                                        5.0},
                                      "files": {"obs": {"embedded": part.format("Input")},
                                                "reference": {"embedded": part.format("GT")}}})
    spec.write(tmp_path / "spec.yaml")
    out = {k: tmp_path / f"{k}.{ext}" for k, ext in
           (("table", "parquet"), ("traj", "csv"), ("errors", "parquet"), ("summary", "json"))}
    assert main(["observations", "--spec", str(tmp_path / "spec.yaml"), "--out",
                 str(out["table"])]) == 0
    assert main(["estimate", str(out["table"]), "--estimator", "l2", "--spec",
                 str(tmp_path / "spec.yaml"), "--out", str(out["traj"])]) == 0
    assert main(["evaluate", str(out["traj"]), "--reference", spec.reference_file(),
                 "--reference-format", spec.reference_format, "--out", str(out["errors"]),
                 "--summary", str(out["summary"])]) == 0
    from bcead.obs import read_table

    assert read_table(out["table"])["elevation"].min() >= 5.0
    summary = json.loads(out["summary"].read_text())
    assert summary["n_matched"] > 500 and summary["median"] < 50.0


PEER = {"name": "libRSF stmm", "median": 15.71, "rmse": 18.92, "max": 53.7, "source": "libRSF"}


def test_peers_read_back_and_reach_the_summary_command(tmp_path):
    entry = {"kind": "smartloc", "files": {"obs": "a.txt", "reference": "b.txt"},
             "peers": [PEER]}
    spec = Dataset.from_config("urban_x", entry)
    assert spec.peers[0].name == "libRSF stmm" and dict(spec.peers[0].values)["rmse"] == 18.92
    spec.write(tmp_path / "s.yaml")
    assert load_spec(tmp_path / "s.yaml") == spec
    run = tmp_path / "l2.summary.json"
    run.write_text('{"median": 12.0, "variance": 4.0, "max": 40.0, "rmse": 20.0, "p95": 30.0}')
    from bcead.cli import main

    code = main(["report", "summary", "--summary", f"urban_x/l2={run}", "--specs",
                 str(tmp_path / "s.yaml"), "--title", "T", "--out-stem", str(tmp_path / "o")])
    assert code in (0, None)
    lines = (tmp_path / "o.csv").read_text().splitlines()
    assert lines[0] == "dataset,statistic,l2,peer:libRSF stmm"
    assert lines[4] == "urban_x,rmse,20.000,18.920"


@pytest.mark.parametrize(("peer", "message"), [
    ({"median": 1.0}, "a 'name'"),
    ({"name": "x"}, "at least one of"),
    ({"name": "x", "median": -1.0}, "bad: \\['median'\\]"),
    ({"name": "x", "median": 1.0, "mean": 2.0}, "unknown keys \\['mean'\\]"),
])
def test_bad_peers_name_the_key(peer, message):
    entry = {"kind": "smartloc", "files": {"obs": "a.txt", "reference": "b.txt"},
             "peers": [peer]}
    with pytest.raises(InputError, match=f"datasets.x.peers\\[0\\].*{message}"):
        Dataset.from_config("x", entry)


def test_a_kind_notice_is_in_every_title():
    zipped = {"obs": "u.zip", "reference": "u.zip"}
    spec = Dataset.from_config("u", {"kind": "urbannav", "files": zipped, "title": "HK"})
    assert spec.title == "HK (UrbanNav, CC BY-NC-SA 4.0, non-commercial)"
    assert spec.group == "urbannav" and spec.format == "smartloc"


def test_a_users_rinex_dataset_has_its_own_group_and_neutral_labels():
    """Kind `rinex` (a user's files): results/rinex/<name>/, "reference" in the figures; the
    WVU kinds keep their RTK reference and their group; `group:` still wins."""
    from bcead.plan import Plan

    files = {"obs": "mine.20o", "nav": "brdc.20n", "reference": "mine.xyz"}
    config = {"datasets": {"station": {"kind": "rinex", "files": files},
                           "grouped": {"kind": "rinex", "files": files, "group": "mine"},
                           "drive": {"kind": "wvu-rinex", "files": files}}}
    plan = Plan.from_config(config)
    assert plan.result_dir("station") == "results/rinex/station"
    assert plan.result_dir("grouped") == "results/mine/grouped"
    assert plan.result_dir("drive") == "results/wvu/drive"
    assert plan.dataset("station").reference_label == "reference"
    assert plan.dataset("drive").reference_label == "RTK reference"
    assert plan.dataset("station").format == "rinex"
    with pytest.raises(InputError, match=r"files\.nav is required for kind 'rinex'"):
        Dataset.from_config("x", {"kind": "rinex", "files": {"obs": "a", "reference": "b"}})


STATION = [4789028.4701, 176610.0133, 4195017.0310]   # georinex demo.10o APPROX POSITION


def test_a_static_reference_replaces_the_reference_file(tmp_path):
    entry = {"kind": "wvu-rinex", "files": {"obs": "s.10o", "nav": "s.10n"},
             "static_reference": STATION}
    spec = Dataset.from_config("station", entry)
    assert spec.reference_file() is None and spec.reference_inputs() == []
    assert spec.reference_options() == "--static-reference 4789028.4701,176610.0133,4195017.0310"
    spec.write(tmp_path / "s.yaml")
    assert load_spec(tmp_path / "s.yaml") == spec
    with_file = Dataset.from_config("drive", {"kind": "wvu-rinex", "files": {
        "obs": "a b.19o", "nav": "b.18n", "reference": "my truth.xyz"}})
    assert with_file.reference_inputs() == ["my truth.xyz"]
    assert with_file.reference_options() == "--reference 'my truth.xyz' --reference-format xyz"


@pytest.mark.parametrize(("entry", "message"), [
    ({"kind": "wvu-rinex", "files": {"obs": "s.10o", "nav": "s.10n", "reference": "r.xyz"},
      "static_reference": STATION}, "give files.reference or static_reference, not both"),
    ({"kind": "wvu-rinex", "files": {"obs": "s.10o", "nav": "s.10n"},
      "static_reference": [1.0, 2.0, 3.0]}, "datasets.station.static_reference"),
    ({"kind": "demo", "static_reference": STATION}, "scored against their simulated reference"),
    ({"kind": "wvu-rinex", "files": {"obs": "s.10o", "nav": "s.10n"}},
     "files.reference is required"),
])
def test_bad_static_references_name_the_key(entry, message):
    name = "demo_station" if entry["kind"] == "demo" else "station"
    with pytest.raises(InputError, match=message):
        Dataset.from_config(name, entry, source="my.yaml")
