"""The CLI's error contract on every command, over the generated corpus of
``cli_contract_cases.py``: exit status 2, one line ``bcead: error: ...`` naming the user's file,
option or column, no traceback, and nothing left in the output folder."""

from __future__ import annotations

import logging
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from cli_contract_cases import CASES, NEEDS_READONLY, Context, Demo, rinex_with_bad_c1
from demo_files import run_demo

from bcead.cli import main


@pytest.fixture(scope="module")
def demo(tmp_path_factory) -> Demo:
    """The demo's files, its observation table, an l2 run and its evaluation."""
    folder = tmp_path_factory.mktemp("contract-demo")
    files = run_demo(folder, seed=7)
    d = {"table": folder / "table.parquet", "trajectory": folder / "l2.csv",
         "diagnostics": folder / "l2.json", "measurements": folder / "l2.measurements.parquet",
         "errors": folder / "l2.errors.parquet", "summary": folder / "l2.summary.json"}
    for argv in (["observations", "--obs", files["out"], "--nav", files["nav"], "--out",
                  d["table"]],
                 ["estimate", d["table"], "--estimator", "l2", "--out", d["trajectory"],
                  "--diagnostics", d["diagnostics"], "--measurements", d["measurements"]],
                 ["evaluate", d["trajectory"], "--reference", files["ref"], "--out", d["errors"],
                  "--summary", d["summary"]]):
        assert main([str(a) for a in argv]) == 0
    return Demo(obs=files["out"], nav=files["nav"], reference=files["ref"],
                gtsam_ss=files["gtsam_ss"], labels=files["labels"], **d)


def _chattr(flag: str, path: Path) -> bool:
    if shutil.which("chattr") is None:
        return False
    return subprocess.run(["chattr", flag, str(path)], capture_output=True).returncode == 0


def _writable(folder: Path) -> bool:
    try:
        (folder / ".probe").write_text("")
    except OSError:
        return False
    (folder / ".probe").unlink()
    return True


@pytest.fixture()
def readonly(tmp_path):
    """A folder nobody can write to: mode 0555, made immutable too when running as root."""
    folder = tmp_path / "readonly"
    folder.mkdir()
    folder.chmod(0o555)
    immutable = _writable(folder) and _chattr("+i", folder)
    yield folder if not _writable(folder) else None
    if immutable:
        _chattr("-i", folder)
    folder.chmod(0o755)


def run_cli(argv: list[str]) -> int:
    """``bcead argv`` in this process; its exit status (argparse exits)."""
    try:
        return main(argv)
    except SystemExit as exc:
        return int(exc.code or 0)


@pytest.mark.parametrize("name", sorted(CASES))
def test_bad_input_keeps_the_contract(name, demo, tmp_path, readonly, capsys, monkeypatch):
    if name in NEEDS_READONLY and readonly is None:
        pytest.skip("cannot make a read-only folder on this machine")
    inputs, out = tmp_path / "inputs", tmp_path / "out"
    inputs.mkdir()
    out.mkdir()
    argv, mention = CASES[name](Context(demo, inputs, out, readonly))
    before = {p: p.stat().st_mtime_ns for p in out.rglob("*")}
    code = run_cli(argv)
    err = capsys.readouterr().err
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("bcead: error: "), err
    assert mention in lines[0], lines[0]
    assert ".part" not in lines[0] and ".bak" not in lines[0]
    assert {p: p.stat().st_mtime_ns for p in out.rglob("*")} == before, "outputs left behind"
    if readonly is not None:
        assert not any(readonly.iterdir())
    assert code == 2


def test_every_command_has_cases():
    """The corpus covers every sub-command of bcead."""
    from bcead.cli import _command_modules

    commands = {name.replace("_", "-") for name in _command_modules()}
    assert commands <= {name.split("_")[0] for name in CASES}


def test_invalid_choice_is_one_line_without_usage(capsys):
    assert run_cli(["observations", "--obs", "x", "--out", "y", "--format", "foo"]) == 2
    assert capsys.readouterr().err == (
        "bcead: error: --format: invalid choice 'foo' (choose from 'auto', 'rinex', 'gtsam', "
        "'smartloc'); see 'bcead observations --help'\n")


def test_help_still_prints_the_usage(capsys):
    assert run_cli(["estimate", "--help"]) == 0
    assert capsys.readouterr().out.startswith("usage: bcead estimate")


def test_settings_reference_needs_no_table_or_estimator(capsys):
    assert run_cli(["estimate", "--settings-reference"]) == 0
    out = capsys.readouterr().out
    assert "| noise." in out or "noise" in out.split("\n", 3)[-1]


def test_a_failed_output_removes_the_outputs_written_before_it(demo, tmp_path, capsys):
    """--out is written first, --diagnostics fails: --out (and the folder made for it) go."""
    out = tmp_path / "o" / "traj.csv"
    assert run_cli(["estimate", str(demo.table), "--estimator", "l2", "--out", str(out),
                    "--diagnostics", "/proc/d.json"]) == 2
    assert "/proc/d.json" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_a_failed_run_restores_the_outputs_it_overwrote(demo, tmp_path, capsys):
    errors, summary = tmp_path / "e.parquet", tmp_path / "s" / "s.json"
    errors.write_bytes(b"previous run")
    assert run_cli(["evaluate", str(demo.trajectory), "--reference", str(demo.reference),
                    "--out", str(errors), "--summary", str(tmp_path / "e.parquet" / "s.json")]) == 2
    capsys.readouterr()
    assert errors.read_bytes() == b"previous run"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["e.parquet"]
    assert not summary.exists()


def test_dropped_rinex_records_are_counted_in_one_warning(demo, tmp_path, caplog, capsys):
    """C1 = 9999999999.999 in 10 % of the records: the table is built without them, and one
    warning says how many records (and epochs) were dropped and why."""
    inputs = tmp_path / "inputs"
    inputs.mkdir()
    obs = rinex_with_bad_c1(Context(demo, inputs, tmp_path, None), 0.1, "c1.19O")
    out = tmp_path / "t.parquet"
    with caplog.at_level(logging.WARNING):
        assert run_cli(["observations", "--obs", str(obs), "--nav", str(demo.nav), "--out",
                        str(out)]) == 0
    warnings = [r.getMessage() for r in caplog.records if r.levelno >= logging.WARNING]
    assert len(warnings) == 1, warnings
    n_bad = sum(line.startswith("9999999999.999") for line in obs.read_text().splitlines())
    assert f"dropped {n_bad} of " in warnings[0]
    assert f"{n_bad} pseudorange outside [1.5e+07, 3e+07] m" in warnings[0]
    assert "epochs then kept fewer than 4 satellites" in warnings[0]
    assert "\n" not in warnings[0] and out.is_file() and capsys.readouterr().err == ""


def test_valid_runs_give_no_warning(demo, tmp_path):
    """The CLI as a process: a valid run prints nothing on stderr."""
    run = subprocess.run([sys.executable, "-m", "bcead.cli", "observations", "--obs",
                          str(demo.obs), "--nav", str(demo.nav), "--out",
                          str(tmp_path / "t.parquet")], capture_output=True, text=True)
    assert run.returncode == 0 and run.stderr == ""
