"""Atomic outputs: the temporary file never shows, write errors name the target, and the outputs
of an all_or_none block are all kept or all undone."""

from __future__ import annotations

import pytest

from bcead.errors import InputError
from bcead.files.atomic import all_or_none, atomic_path, write_text


def test_write_error_names_the_target_not_the_temporary_file(tmp_path):
    parent = tmp_path / "a_file"
    parent.write_text("")
    with pytest.raises(InputError) as info:
        write_text(parent / "out.txt", "x")
    assert info.value.path == str(parent / "out.txt")
    assert "cannot write this output" in info.value.message and ".part" not in str(info.value)


def test_an_error_in_the_body_leaves_no_file(tmp_path):
    target = tmp_path / "out.txt"
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        tmp.write_text("half")
        raise RuntimeError("failed")
    assert list(tmp_path.iterdir()) == []


def test_an_input_error_inside_the_body_is_not_renamed(tmp_path):
    """An OSError about another file (an input read while writing) passes through unchanged."""
    with pytest.raises(FileNotFoundError) as info, atomic_path(tmp_path / "out.txt"):
        (tmp_path / "input.txt").read_text()
    assert info.value.filename == str(tmp_path / "input.txt")


def test_all_or_none_keeps_everything_on_success(tmp_path):
    (tmp_path / "old.txt").write_text("before")
    with all_or_none():
        write_text(tmp_path / "new" / "a.txt", "a")
        write_text(tmp_path / "old.txt", "after")
        assert (tmp_path / "new" / "a.txt").read_text() == "a"  # visible inside the block
    assert (tmp_path / "old.txt").read_text() == "after"
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["a.txt", "new", "old.txt"]


def test_all_or_none_undoes_everything_on_failure(tmp_path):
    (tmp_path / "old.txt").write_text("before")
    with pytest.raises(InputError), all_or_none():
        write_text(tmp_path / "new" / "deeper" / "a.txt", "a")
        write_text(tmp_path / "old.txt", "after")
        write_text(tmp_path / "old.txt", "again")
        with all_or_none():  # joins the outer block
            write_text(tmp_path / "b.txt", "b")
        write_text(tmp_path / "old.txt" / "c.txt", "c")  # a file is no folder
    assert (tmp_path / "old.txt").read_text() == "before"
    assert [p.name for p in tmp_path.rglob("*")] == ["old.txt"]
