"""Git blob SHA-1: known ids of the mirror files and of git's empty blob."""

from __future__ import annotations

import pytest

from bcead.data.hashing import git_blob_sha1, git_blob_sha1_bytes


def _present_manifest_rows(wvu):
    rows = (wvu / "MANIFEST.tsv").read_text().splitlines()[1:]
    return [r.split("\t") for r in rows if r.endswith("\tyes")]


def test_every_mirror_file_has_its_manifest_blob_id(mirror):
    wvu = mirror / "wvu-gnssdata"
    rows = _present_manifest_rows(wvu)
    assert len(rows) == 11
    for path, sha1, size, _ in rows:
        assert (wvu / path).stat().st_size == int(size)
        assert git_blob_sha1(wvu / path) == sha1, path


def test_known_ids(tmp_path):
    assert git_blob_sha1_bytes(b"") == "e69de29bb2d1d6434b8b29ae775ad8c2e48c5391"
    # `printf 'hello\n' | git hash-object --stdin`
    assert git_blob_sha1_bytes(b"hello\n") == "ce013625030ba8dba906f756967f9e9ca394464a"
    big = tmp_path / "big"
    data = bytes(range(256)) * 9000  # > one 1 MiB chunk
    big.write_bytes(data)
    assert git_blob_sha1(big) == git_blob_sha1_bytes(data)


def test_missing_file_raises(tmp_path):
    with pytest.raises(FileNotFoundError):
        git_blob_sha1(tmp_path / "nope")
