"""The benchmarks' shared JSON output: printed, written atomically, with the load average."""

from __future__ import annotations

import json

from bench.timing import emit


def test_emit_prints_and_writes_the_figures_with_the_load_average(tmp_path, capsys):
    path = tmp_path / "out" / "figures.json"
    path.parent.mkdir()
    emit({"solve_s": 0.25}, str(path))
    written = json.loads(path.read_text(encoding="utf-8"))
    assert written["solve_s"] == 0.25 and len(written["load_average"]) == 3
    assert json.loads(capsys.readouterr().out) == written
    assert [p.name for p in path.parent.iterdir()] == ["figures.json"]  # no temporary left


def test_emit_without_a_path_only_prints(tmp_path, capsys):
    emit({"a": 1, "load_average": [0.0, 0.0, 0.0]}, None)
    assert json.loads(capsys.readouterr().out) == {"a": 1, "load_average": [0.0, 0.0, 0.0]}
    assert list(tmp_path.iterdir()) == []
