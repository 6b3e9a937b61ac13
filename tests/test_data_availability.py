"""missing_files() and `bcead fetch`: the fail-fast check and the one-line CLI errors."""

from __future__ import annotations

import socket

import pytest

from bcead.cli import main
from bcead.data.availability import destination, missing_files
from bcead.data.hashing import git_blob_sha1_bytes
from bcead.data.registry import Entry, format_registry

DATA = b"1 2 3 4\n"


def _closed_url(name: str) -> str:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    return f"http://127.0.0.1:{port}/{name}"


def _entries() -> list[Entry]:
    return [Entry("repo", f"f{i}.txt", _closed_url(f"f{i}.txt"), git_blob_sha1_bytes(DATA),
                  len(DATA), "MIT") for i in range(3)]


def test_present_or_mirrored_files_are_not_missing(tmp_path):
    a, b, c = _entries()
    data, mirror = tmp_path / "data", tmp_path / "mirror"
    destination(a, data).parent.mkdir(parents=True)
    destination(a, data).write_bytes(DATA)
    (mirror / "repo").mkdir(parents=True)
    (mirror / "repo" / "f1.txt").write_bytes(DATA)
    missing = missing_files([a, b, c], data, mirror, probe_timeout=2)
    assert [m.entry for m in missing] == [c]
    looked = " ".join(missing[0].looked)
    assert str(mirror / "repo" / "f2.txt") in looked and "network probe" in looked
    assert "Remedies" in missing[0].message
    assert missing_files([a, b, c], data, mirror, probe_network=False)[0].entry == c


def test_wrong_size_counts_as_missing_and_verify_checks_content(tmp_path):
    (a,) = _entries()[:1]
    dest = destination(a, tmp_path)
    dest.parent.mkdir(parents=True)
    dest.write_bytes(DATA[:-1] + b"x")  # right size, wrong content
    assert missing_files([a], tmp_path, tmp_path / "m", probe_network=False) == []
    assert len(missing_files([a], tmp_path, tmp_path / "m", probe_network=False,
                             verify_present=True)) == 1
    dest.write_bytes(b"short")
    assert len(missing_files([a], tmp_path, tmp_path / "m", probe_network=False)) == 1


@pytest.fixture
def registry(tmp_path):
    path = tmp_path / "datasets.tsv"
    path.write_text(format_registry(_entries()))
    return path


def test_cli_fetch_from_mirror_and_check(registry, tmp_path, capsys):
    mirror = tmp_path / "mirror"
    (mirror / "repo").mkdir(parents=True)
    (mirror / "repo" / "f0.txt").write_bytes(DATA)
    out = tmp_path / "out" / "f0.txt"
    assert main(["fetch", "--registry", str(registry), "--repository", "repo", "--path",
                 "f0.txt", "--out", str(out), "--mirror", str(mirror)]) == 0
    assert out.read_bytes() == DATA
    assert main(["fetch", "--check", "--registry", str(registry), "--path", "f0.txt",
                 "--data-dir", str(tmp_path / "out2"), "--mirror", str(mirror)]) == 0
    capsys.readouterr()
    code = main(["fetch", "--check", "--registry", str(registry), "--no-probe",
                 "--data-dir", str(tmp_path / "out2"), "--mirror", str(mirror)])
    captured = capsys.readouterr()
    assert code == 2
    assert captured.out.count("\n") == 2 and "repo/f1.txt" in captured.out
    assert captured.err.count("\n") == 1
    assert captured.err.startswith("bcead: error: 2 of 3 files cannot be obtained")


def test_cli_unavailable_file_exits_2_with_one_line(registry, tmp_path, capsys):
    out = tmp_path / "out" / "f1.txt"
    code = main(["fetch", "--registry", str(registry), "--repository", "repo", "--path",
                 "f1.txt", "--out", str(out), "--mirror", str(tmp_path / "none"),
                 "--retries", "1", "--timeout", "2"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert err.startswith("bcead: error: repo/f1.txt is not available")
    assert not out.exists()


def test_cli_unknown_entry_exits_2(registry, capsys):
    code = main(["fetch", "--registry", str(registry), "--repository", "repo", "--path", "zz"])
    err = capsys.readouterr().err
    assert code == 2 and "no entry for repository 'repo' path 'zz'" in err


def test_urban_datasets_offline_are_listed_missing_before_running(tmp_path, monkeypatch):
    """The registry files of Chemnitz City and UrbanNav (obs and reference; an UrbanNav zip is
    both), with no download, mirror or network: every one is reported, with the remedies."""
    from pathlib import Path

    from bcead.data.registry import load_registry

    monkeypatch.delenv("BCEAD_DATA_MIRROR", raising=False)
    registry = load_registry(Path(__file__).resolve().parents[1] / "config" / "datasets.tsv")
    files = {"chemnitz": ["datasets/Chemnitz City/Chemnitz_Input.txt",
                          "datasets/Chemnitz City/Chemnitz_GT.txt"],
             "urbannav": ["datasets/UrbanNav/UrbanNav_HK_Deep_Urban.zip"] * 2}
    entries = list(dict.fromkeys(registry[("librsf", p)] for paths in files.values()
                                 for p in paths))
    missing = missing_files(entries, tmp_path / "data", None, probe_network=False)
    assert [m.entry.path for m in missing] == [e.path for e in entries]
    message = missing[2].message
    assert "librsf/datasets/UrbanNav/UrbanNav_HK_Deep_Urban.zip" in message
    assert "Remedies" in message and "%20" not in missing[0].entry.path
