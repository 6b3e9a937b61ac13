"""Generated parts of files: spliced between markers, checked and written by one command line."""

from __future__ import annotations

from pathlib import Path

import pytest

from bcead.docs import generated

BEGIN, END = "<!-- BEGIN x -->", "<!-- END x -->"


def _render(text: str) -> str:
    return generated.splice(text, BEGIN, END, f"{BEGIN}\nfresh\n{END}", "doc.md")


def _renderers(root: Path) -> generated.Renderers:
    return {Path("doc.md"): _render}


def test_check_names_the_stale_file_and_write_fixes_it(tmp_path, capsys):
    (tmp_path / "doc.md").write_text(f"head\n{BEGIN}\nold\n{END}\ntail\n", encoding="utf-8")
    argv = ["--root", str(tmp_path)]
    assert generated.main([*argv, "--check"], "d", _renderers, tmp_path, "cmd --write") == 1
    assert "doc.md is out of date: run cmd --write" in capsys.readouterr().err
    assert generated.main([*argv, "--write"], "d", _renderers, tmp_path, "cmd") == 0
    assert (tmp_path / "doc.md").read_text(encoding="utf-8") == \
        f"head\n{BEGIN}\nfresh\n{END}\ntail\n"
    assert generated.main([*argv, "--check"], "d", _renderers, tmp_path, "cmd") == 0


def test_missing_markers_are_an_error_naming_the_file():
    with pytest.raises(ValueError, match=r"doc\.md: the markers"):
        _render("no markers here\n")
