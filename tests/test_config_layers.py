"""Config errors name the layer (config/config.yaml, an overlay, --config) that holds the key, in
one line; real schema violations (snakemake.utils.validate) and real plan errors."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
import yaml

from bcead.config_layers import Layer, config_error, holder, key_of, workflow_layers
from bcead.errors import InputError
from bcead.plan import Plan

REPO = Path(__file__).resolve().parents[1]
SCHEMA = REPO / "workflow" / "schemas" / "config.schema.yaml"


def _shipped() -> dict:
    return yaml.safe_load((REPO / "config" / "config.yaml").read_text())


def _layers(overlay: dict, overrides: dict | None = None) -> list[Layer]:
    layers = [Layer("config/config.yaml", _shipped()), Layer("my.yaml", overlay)]
    return layers + ([Layer("--config", overrides)] if overrides else [])


def _merged(layers: list[Layer]) -> dict:
    from snakemake.utils import update_config

    config: dict = {}
    for layer in layers:
        update_config(config, copy.deepcopy(dict(layer.data)))
    return config


def _error(layers: list[Layer]) -> str:
    """The one line the workflow prints for the merged configuration of ``layers``."""
    from snakemake.exceptions import WorkflowError
    from snakemake.utils import validate

    config = _merged(layers)
    try:
        validate(config, str(SCHEMA))
        Plan.from_config(config, "config/config.yaml")
    except (WorkflowError, InputError) as exc:
        return config_error(exc, layers)
    raise AssertionError("the configuration was accepted")


MINE = {"kind": "rinex", "files": {"obs": "a.obs", "nav": "b.nav", "reference": "c.xyz"}}


@pytest.mark.parametrize(("overlay", "overrides", "start"), [
    ({"datasets": {"mine": {**MINE, "colour": "red"}}}, None,
     "my.yaml: datasets.mine.colour: unknown key 'colour'; expected one of ['estimators',"),
    ({"report": {"dpi": 10}}, None, "my.yaml: report.dpi: 10 is less than the minimum of 50"),
    ({"report": {"dpi": 300}}, {"report": {"dpi": "high"}},
     "--config: report.dpi: 'high' is not of type 'integer'"),
    ({"datasets": {"mine": {**MINE, "table": {"iono": "magic"}}}}, None,
     "my.yaml: datasets.mine.table.iono: 'magic' is not one of"),
    ({"settings": {"bce": {"max_iteratons": 3}}}, None,
     "my.yaml: settings: unknown setting 'bce.max_iteratons'"),
    ({"datasets": {"mine": {**MINE, "settings": {"dcs": {"cc": 1}}}}}, None,
     "my.yaml: datasets.mine.settings: unknown setting 'dcs.cc'"),
    ({"datasets": {"mine": {"kind": "rinex", "files": {"obs": "a.obs"}}}}, None,
     "my.yaml: datasets.mine.files.nav is required for kind 'rinex'"),
    ({"targets": {"mine": ["nope"]}}, None, "my.yaml: targets.mine: unknown datasets ['nope']"),
])
def test_each_error_names_the_layer_that_holds_the_key_in_one_short_line(overlay, overrides,
                                                                         start):
    line = _error(_layers(overlay, overrides))
    assert line.startswith(start), line
    assert "\n" not in line and len(line) < 420


def test_a_key_of_the_shipped_file_is_still_blamed_on_it():
    shipped = _shipped()
    shipped["datasets"]["demo_standard"]["mode"] = "fancy"
    line = _error([Layer("config/config.yaml", shipped), Layer("my.yaml", {"report": {}})])
    assert line.startswith("config/config.yaml: datasets.demo_standard.mode: 'fancy' is not one")


def test_key_paths_and_holders():
    assert key_of("datasets.d.files.obs is required") == ["datasets", "d", "files", "obs"]
    assert key_of("unknown setting 'datasets.x.colour'; expected") == ["datasets", "x", "colour"]
    assert key_of("no key here") == []
    layers = [Layer("a.yaml", {"datasets": {"d": {"kind": "demo"}}}),
              Layer("b.yaml", {"datasets": {"d": {"seed": 2}}})]
    assert holder(layers, ["datasets", "d", "kind"]) == "a.yaml"
    assert holder(layers, ["datasets", "d", "seed"]) == "b.yaml"
    assert holder(layers, ["datasets", "d", "missing"]) == "b.yaml"   # the later, deepest


def test_workflow_layers_read_the_files_in_merge_order(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "config").mkdir()
    (tmp_path / "config" / "config.yaml").write_text("report: {dpi: 150}\n")
    (tmp_path / "my.yaml").write_text("report: {dpi: 10}\n")
    layers = workflow_layers("config/config.yaml", [tmp_path / "my.yaml"], {"mirror": "/m"})
    assert [layer.name for layer in layers] == ["config/config.yaml", "my.yaml", "--config"]
    assert layers[1].data == {"report": {"dpi": 10}}
