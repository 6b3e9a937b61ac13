"""The user cache of public files: where it is, filled from a mirror, what an offline miss says."""

from __future__ import annotations

import socket
from pathlib import Path

import pytest

from bcead.data.cache import cache_dir, obtain
from bcead.data.hashing import git_blob_sha1_bytes
from bcead.data.registry import COLUMNS
from bcead.errors import DataUnavailableError, InputError

PAYLOAD = b"518400.0 856514.1 -4843013.0 4047939.8\n"


def _closed_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@pytest.fixture()
def registry(tmp_path) -> Path:
    """A one-row registry whose URL nobody answers."""
    url = f"http://127.0.0.1:{_closed_port()}/drive_9.xyz"
    row = ["wvu-gnssdata", "truth/drive_9.xyz", url, git_blob_sha1_bytes(PAYLOAD),
           str(len(PAYLOAD)), "NOASSERTION"]
    path = tmp_path / "datasets.tsv"
    path.write_text("\t".join(COLUMNS) + "\n" + "\t".join(row) + "\n")
    return path


def test_cache_folder_from_the_environment(monkeypatch, tmp_path):
    monkeypatch.setenv("BCEAD_CACHE", str(tmp_path / "c"))
    assert cache_dir() == tmp_path / "c"
    monkeypatch.delenv("BCEAD_CACHE")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache_dir() == tmp_path / "xdg" / "bcead"


def test_a_mirrored_file_is_cached_verified_then_used_offline(monkeypatch, tmp_path, registry):
    monkeypatch.setenv("BCEAD_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv("BCEAD_DATA_MIRROR", raising=False)
    mirror = tmp_path / "mirror" / "wvu-gnssdata" / "truth"
    mirror.mkdir(parents=True)
    (mirror / "drive_9.xyz").write_bytes(PAYLOAD)
    path = obtain("wvu-gnssdata", "truth/drive_9.xyz", registry=registry,
                  mirror=tmp_path / "mirror", retries=1)
    assert path == tmp_path / "cache" / "wvu-gnssdata" / "truth" / "drive_9.xyz"
    assert path.read_bytes() == PAYLOAD
    (mirror / "drive_9.xyz").unlink()        # no mirror, no network: the cached copy serves
    assert obtain("wvu-gnssdata", "truth/drive_9.xyz", registry=registry, retries=1) == path


def test_nothing_cached_mirrored_or_reachable_names_the_remedies(monkeypatch, tmp_path,
                                                                 registry):
    monkeypatch.setenv("BCEAD_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv("BCEAD_DATA_MIRROR", raising=False)
    with pytest.raises(DataUnavailableError, match=r"truth/drive_9\.xyz is not available.*"
                                                   r"BCEAD_DATA_MIRROR"):
        obtain("wvu-gnssdata", "truth/drive_9.xyz", registry=registry, retries=1, timeout=2)
    with pytest.raises(InputError, match=r"truth/nope\.xyz"):
        obtain("wvu-gnssdata", "truth/nope.xyz", registry=registry)
