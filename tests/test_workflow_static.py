"""The workflow's static checks: lint, formatting, and the configuration schema."""

from __future__ import annotations

import copy
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
SCHEMA = REPO / "workflow" / "schemas" / "config.schema.yaml"
SNAKEFILES = [REPO / "Snakefile", *sorted((REPO / "workflow" / "rules").glob("*.smk"))]


def _tool(name: str) -> str:
    found = BIN / name
    return str(found) if found.exists() else shutil.which(name) or name


def _config() -> dict:
    return yaml.safe_load((REPO / "config" / "config.yaml").read_text())


def _validate(config: dict) -> dict:
    from snakemake.utils import validate

    config = copy.deepcopy(config)
    validate(config, str(SCHEMA))
    return config


def test_snakemake_lint_has_no_findings(tmp_path):
    shutil.copytree(REPO / "config", tmp_path / "config")
    run = subprocess.run([_tool("snakemake"), "--lint", "-s", str(REPO / "Snakefile"),
                          "--directory", str(tmp_path)], capture_output=True, text=True)
    out = run.stdout + run.stderr
    assert run.returncode == 0, out
    assert "Lints for" not in out and "in a good condition" in out


def test_snakefiles_are_snakefmt_formatted():
    run = subprocess.run([_tool("snakefmt"), "--check", *map(str, SNAKEFILES)],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr


def test_schema_accepts_the_shipped_config_and_fills_defaults():
    config = _validate(_config())
    demo = config["datasets"]["demo_standard"]
    assert demo["reference_format"] is None and demo["estimators"] is None  # kind's, top-level
    assert demo["table"]["iono"] == "klobuchar" and demo["replay"]["fill_gaps_s"] == 0.0
    assert config["compute"]["light"]["threads"] == 1
    assert config["estimators"] == ["paper", "extended"]


def test_every_schema_property_has_a_description_and_optional_ones_a_default():
    schema = yaml.safe_load(SCHEMA.read_text())

    def walk(node, path, required=()):
        if not isinstance(node, dict):
            return
        for name, sub in node.get("properties", {}).items():
            where = f"{path}.{name}"
            assert "description" in sub, f"{where} has no description"
            assert "default" in sub or name in required, f"{where} has no default"
            walk(sub, where, sub.get("required", ()))
        for key in ("additionalProperties", "items"):
            sub = node.get(key)
            walk(sub, f"{path}[{key}]", sub.get("required", ()) if isinstance(sub, dict) else ())
        for name, sub in node.get("$defs", {}).items():
            walk(sub, f"$defs.{name}", sub.get("required", ()))

    walk(schema, "config")


@pytest.mark.parametrize(("change", "message"), [
    (lambda c: c.update(colour="red"), "'colour' was unexpected"),
    (lambda c: c["datasets"]["demo_standard"].update(colour="red"), "'colour' was unexpected"),
    (lambda c: c["datasets"]["demo_standard"].update(mode="fancy"), "'fancy' is not one of"),
    (lambda c: c["datasets"]["drive_1_lq_paper"]["files"].update(obs={"repository": "x"}),
     "is not valid under any of the given schemas"),
    (lambda c: c["evaluation"].update(tolerance_s=-0.01), "less than or equal to the minimum"),
    (lambda c: c["datasets"]["demo_standard"].update(table={"iono": "magic"}),
     "'magic' is not one of"),
    (lambda c: c["datasets"]["demo_standard"].update(files={"obs": {"embedded": 3}}),
     "is not valid under any of the given schemas"),
])
def test_schema_rejects_bad_keys_and_values(change, message):
    from snakemake.exceptions import WorkflowError

    config = _config()
    change(config)
    with pytest.raises(WorkflowError, match="Error validating config file") as info:
        _validate(config)
    assert message in str(info.value)


def test_generated_dataset_schema_and_readme_section_are_up_to_date():
    from bcead.docs import datasets as dataset_reference

    assert dataset_reference.outdated(REPO) == [], \
        f"regenerate with: {dataset_reference.COMMAND}"


def _functions(text: str) -> dict[str, int]:
    """Name -> body length (lines, docstring and blank lines excluded) of each top-level def;
    a ``rule:`` block that ends a def (a rule made by a function) is a rule, not code."""
    out, name = {}, None
    for line in text.splitlines():
        if line.startswith("def "):
            name = line[4:].split("(")[0]
            out[name], in_doc = 0, False
        elif name and line.strip() == "rule:":
            name = None
        elif name and (line.startswith("    ") or not line.strip()):
            stripped = line.strip()
            if stripped.startswith('"""'):
                in_doc = not (stripped.endswith('"""') and len(stripped) > 3) and not in_doc
            elif stripped and not in_doc:
                out[name] += 1
            elif in_doc and stripped.endswith('"""'):
                in_doc = False
        else:
            name = None
    return out


def test_workflow_functions_are_a_few_lines():
    for path in sorted((REPO / "workflow" / "rules").glob("*.smk")):
        for name, length in _functions(path.read_text()).items():
            assert length <= 6, f"{path.name}: {name} has {length} lines; move it to bcead"


def test_no_rule_with_a_shell_command_is_the_body_of_a_loop():
    """Snakemake evaluates a rule's shell expression again when its job runs: in a loop's body
    every such rule would run the last iteration's command (rules made by a function are safe)."""
    for path in SNAKEFILES:
        lines = path.read_text().splitlines()
        for i, line in enumerate(lines):
            if not line.startswith("for "):
                continue
            body = []
            for following in lines[i + 1:]:
                if following.strip() and not following.startswith(" "):
                    break
                body.append(following.strip())
            if "rule:" in body:
                assert not {"shell:", "run:", "script:"} & set(body), \
                    f"{path.name}:{i + 1}: a rule with a command in a loop; make it in a function"
