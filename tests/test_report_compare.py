"""Regeneration check: identical tables pass, changed numbers and missing files fail readably."""

from __future__ import annotations

import subprocess
import sys

import pytest

from bcead.report.compare import compare_text, compare_trees, failures, format_differences


def _tree(root, value="1.000"):
    (root / "replay" / "d").mkdir(parents=True)
    (root / "replay" / "d" / "stats_replay_d.csv").write_text(f"statistic,l2\nmedian,{value}\n")
    (root / "replay" / "d" / "boxplot_replay_d.png").write_bytes(b"\x89PNG" + value.encode())
    (root / "wvu").mkdir()
    (root / "wvu" / "stats_x.csv").write_text("other\n")
    return root


def test_identical_trees_agree_and_images_compare_by_presence(tmp_path):
    a, b = _tree(tmp_path / "a"), _tree(tmp_path / "b")
    (b / "replay" / "d" / "boxplot_replay_d.png").write_bytes(b"different pixels")
    assert compare_trees(a, b) == []


def test_changed_value_gives_a_diff(tmp_path):
    a, b = _tree(tmp_path / "a"), _tree(tmp_path / "b", "1.002")
    diffs = compare_trees(a, b, subdirs=["replay"])
    assert [(d.path, d.kind) for d in diffs] == [("replay/d/stats_replay_d.csv", "changed")]
    text = format_differences(diffs)
    assert "-median,1.000" in text and "+median,1.002" in text


def test_one_unit_of_the_last_digit_is_a_reported_move_unless_exact(tmp_path):
    a, b = _tree(tmp_path / "a"), _tree(tmp_path / "b", "1.001")
    diffs = compare_trees(a, b, subdirs=["replay"])
    assert [(d.path, d.kind) for d in diffs] == [("replay/d/stats_replay_d.csv", "moved")]
    assert failures(diffs) == []
    text = format_differences(diffs, compared=2)
    assert text.startswith("results agree (2 files compared)")
    assert "replay/d/stats_replay_d.csv:2 (median, l2): 1.000 -> 1.001" in text
    exact = compare_trees(a, b, subdirs=["replay"], exact=True)
    assert [d.kind for d in exact] == ["changed"]


@pytest.mark.parametrize(("old", "new", "verdict"), [
    ("max,14.49,0.568\n", "max,14.48,0.567\n", "moved"),     # the other machine
    ("max,14.49\n", "max,14.47\n", "changed"),               # two units
    ("n,686\n", "n,687\n", "moved"),                         # integers: one count
    ("max,1.5e-03\n", "max,1.6e-03\n", "moved"),
    ("max,14.49\n", "p95,14.49\n", "changed"),               # text around the numbers
    ("max,14.49\n", "max,\n", "changed"),
])
def test_numbers_compare_to_their_last_printed_digit(old, new, verdict):
    assert compare_text("statistic,l2,bce\n" + old, "statistic,l2,bce\n" + new,
                        csv=True)[0] == verdict


def test_highlighting_that_follows_a_moved_value_is_set_aside():
    old = "| max (m) | **14.49** | 14.50 |\n"
    new = "| max (m) | 14.50 | **14.49** |\n"
    verdict, moves = compare_text(old, new)
    assert verdict == "moved" and [(m.old, m.new) for m in moves] == [("14.49", "14.50"),
                                                                      ("14.50", "14.49")]
    tex_old = "max & \\cellcolor{green!25}14.49 & 14.50 \\\\\n"
    tex_new = "max & 14.48 & \\cellcolor{green!25}14.47 \\\\\n"
    assert compare_text(tex_old, tex_new)[0] == "changed"   # 14.50 -> 14.47 is three units


def test_missing_and_extra_files(tmp_path):
    a, b = _tree(tmp_path / "a"), _tree(tmp_path / "b")
    (a / "replay" / "d" / "boxplot_replay_d.png").unlink()
    (b / "replay" / "d" / "stats_replay_d.csv").unlink()
    kinds = {d.path: d.kind for d in compare_trees(a, b)}
    assert kinds == {"replay/d/boxplot_replay_d.png": "not committed",
                     "replay/d/stats_replay_d.csv": "not regenerated"}


def test_only_selected_subfolders_are_compared(tmp_path):
    a, b = _tree(tmp_path / "a"), _tree(tmp_path / "b")
    (b / "wvu" / "stats_x.csv").write_text("changed\n")
    assert compare_trees(a, b, subdirs=["replay"]) == []
    assert len(compare_trees(a, b)) == 1


def test_command_exit_status(tmp_path):
    a, b = _tree(tmp_path / "a"), _tree(tmp_path / "b")
    ok = subprocess.run([sys.executable, "-m", "bcead.cli", "compare", str(a), str(b), "--only",
                         "replay"], capture_output=True, text=True)
    assert ok.returncode == 0 and "results agree (2 files compared)" in ok.stdout
    (b / "replay" / "d" / "stats_replay_d.csv").write_text("statistic,l2\nmedian,1.001\n")
    moved = subprocess.run([sys.executable, "-m", "bcead.cli", "compare", str(a), str(b),
                            "--only", "replay"], capture_output=True, text=True)
    assert moved.returncode == 0 and "1.000 -> 1.001" in moved.stdout
    exact = subprocess.run([sys.executable, "-m", "bcead.cli", "compare", str(a), str(b),
                            "--only", "replay", "--exact"], capture_output=True, text=True)
    assert exact.returncode == 1
    (b / "replay" / "d" / "stats_replay_d.csv").write_text("statistic,l2\nmedian,2.000\n")
    bad = subprocess.run([sys.executable, "-m", "bcead.cli", "compare", str(a), str(b)],
                         capture_output=True, text=True)
    assert bad.returncode == 1 and "changed: replay/d/stats_replay_d.csv" in bad.stdout
    missing = subprocess.run([sys.executable, "-m", "bcead.cli", "compare", str(a),
                              str(tmp_path / "nope")], capture_output=True, text=True)
    assert missing.returncode == 2 and missing.stderr.startswith("bcead: error:")
