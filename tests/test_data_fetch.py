"""fetch(): present -> mirror -> HTTP, verified by git blob SHA-1, never a partial file.

The HTTP path runs against a real ``http.server`` on 127.0.0.1; the unreachable case uses a
closed local port.
"""

from __future__ import annotations

import http.server
import os
import socket
import threading
from pathlib import Path

import pytest

from bcead.data.fetch import ChecksumMismatchError, fetch
from bcead.data.hashing import git_blob_sha1_bytes
from bcead.data.registry import Entry
from bcead.errors import DataUnavailableError, InputError

PAYLOAD = b"498031.49453 856513.4019 -4843017.9095 4047941.4379\n" * 50


class _Server:
    """A local HTTP server: ``/good`` serves PAYLOAD, ``/bad`` other bytes, ``/flaky`` 503 once."""

    def __init__(self):
        self.hits: dict[str, int] = {}
        owner = self

        class Handler(http.server.BaseHTTPRequestHandler):
            def do_GET(self):
                owner.hits[self.path] = owner.hits.get(self.path, 0) + 1
                if self.path == "/flaky" and owner.hits[self.path] == 1:
                    self.send_error(503)
                    return
                body = {"/good": PAYLOAD, "/flaky": PAYLOAD, "/bad": PAYLOAD[:-1]}.get(self.path)
                if body is None:
                    self.send_error(404)
                    return
                self.send_response(200)
                self.send_header("Content-Length", str(len(body)))
                self.end_headers()
                self.wfile.write(body)

            def log_message(self, *args):
                pass

        self.httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.thread = threading.Thread(target=self.httpd.serve_forever, daemon=True)

    def url(self, path: str) -> str:
        return f"http://127.0.0.1:{self.httpd.server_address[1]}{path}"


@pytest.fixture
def server():
    srv = _Server()
    srv.thread.start()
    yield srv
    srv.httpd.shutdown()
    srv.httpd.server_close()


def _closed_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _entry(url: str, data: bytes = PAYLOAD) -> Entry:
    return Entry("wvu-gnssdata", "truth/drive_9.xyz", url, git_blob_sha1_bytes(data), len(data),
                 "NOASSERTION")


def _no_leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir()) if folder.exists() else []


def test_copy_from_mirror(tmp_path, monkeypatch):
    monkeypatch.delenv("BCEAD_DATA_MIRROR", raising=False)
    mirror = tmp_path / "mirror"
    (mirror / "wvu-gnssdata" / "truth").mkdir(parents=True)
    (mirror / "wvu-gnssdata" / "truth" / "drive_9.xyz").write_bytes(PAYLOAD)
    dest = tmp_path / "data" / "d.xyz"
    entry = _entry(f"http://127.0.0.1:{_closed_port()}/x")
    assert fetch(entry, dest, mirror=mirror, retries=1) == dest
    assert dest.read_bytes() == PAYLOAD
    monkeypatch.setenv("BCEAD_DATA_MIRROR", str(mirror))  # the environment variable works too
    dest.unlink()
    fetch(entry, dest, retries=1)
    assert dest.read_bytes() == PAYLOAD


def test_shared_mirror_provides_the_real_truth_file(mirror, tmp_path):
    from bcead.data.registry import load_registry
    registry = load_registry(Path(__file__).resolve().parents[1] / "config" / "datasets.tsv")
    entry = registry[("wvu-gnssdata", "truth/drive_1.xyz")]
    dest = fetch(entry, tmp_path / "drive_1.xyz", mirror=mirror, retries=1, timeout=2)
    assert dest.stat().st_size == 567683


def test_corrupted_mirror_file_is_an_error_naming_both_hashes(tmp_path):
    mirror = tmp_path / "mirror"
    bad = mirror / "wvu-gnssdata" / "truth" / "drive_9.xyz"
    bad.parent.mkdir(parents=True)
    bad.write_bytes(PAYLOAD.replace(b"4019", b"4018"))
    entry = _entry(f"http://127.0.0.1:{_closed_port()}/x")
    dest = tmp_path / "data" / "d.xyz"
    with pytest.raises(InputError) as info:
        fetch(entry, dest, mirror=mirror, retries=1)
    message = str(info.value)
    assert str(bad) in message
    assert entry.git_blob_sha1 in message
    assert git_blob_sha1_bytes(bad.read_bytes()) in message
    assert _no_leftovers(dest.parent) == []


def test_tampered_existing_file_is_fetched_again(tmp_path):
    mirror = tmp_path / "mirror"
    good = mirror / "wvu-gnssdata" / "truth" / "drive_9.xyz"
    good.parent.mkdir(parents=True)
    good.write_bytes(PAYLOAD)
    dest = tmp_path / "d.xyz"
    dest.write_bytes(PAYLOAD[:-2] + b"9\n")  # same size, different content
    fetch(_entry("http://127.0.0.1:1/x"), dest, mirror=mirror, retries=1)
    assert dest.read_bytes() == PAYLOAD


def test_present_and_verified_file_is_left_alone(tmp_path):
    dest = tmp_path / "d.xyz"
    dest.write_bytes(PAYLOAD)
    before = dest.stat().st_mtime_ns
    fetch(_entry(f"http://127.0.0.1:{_closed_port()}/x"), dest, mirror=tmp_path / "none")
    assert dest.stat().st_mtime_ns == before


def test_unreachable_file_gives_the_clear_message_and_no_file(tmp_path, monkeypatch):
    monkeypatch.delenv("BCEAD_DATA_MIRROR", raising=False)
    url = f"http://127.0.0.1:{_closed_port()}/truth/drive_9.xyz"
    dest = tmp_path / "data" / "d.xyz"
    mirror = tmp_path / "empty-mirror"
    with pytest.raises(DataUnavailableError) as info:
        fetch(_entry(url), dest, mirror=mirror, retries=2, backoff=0, timeout=2)
    message = str(info.value)
    for part in ("wvu-gnssdata/truth/drive_9.xyz", str(mirror / "wvu-gnssdata"), url,
                 "ConnectionRefusedError", "BCEAD_DATA_MIRROR", f"manually to {dest}",
                 "'replay' or 'demo'"):
        assert part in message
    assert _no_leftovers(dest.parent) == []


def test_http_download_verified(server, tmp_path):
    dest = tmp_path / "data" / "d.xyz"
    fetch(_entry(server.url("/good")), dest, mirror=tmp_path / "none", timeout=5)
    assert dest.read_bytes() == PAYLOAD
    assert _no_leftovers(dest.parent) == ["d.xyz"]


def test_http_download_with_wrong_content_fails_naming_both_hashes(server, tmp_path):
    dest = tmp_path / "data" / "d.xyz"
    entry = _entry(server.url("/bad"))
    with pytest.raises(ChecksumMismatchError) as info:
        fetch(entry, dest, mirror=tmp_path / "none", timeout=5, backoff=0)
    assert entry.git_blob_sha1 in str(info.value)
    assert git_blob_sha1_bytes(PAYLOAD[:-1]) in str(info.value)
    assert _no_leftovers(dest.parent) == []
    assert server.hits["/bad"] == 1  # a checksum mismatch is not retried


def test_transient_http_error_is_retried_but_404_is_not(server, tmp_path):
    dest = tmp_path / "d.xyz"
    fetch(_entry(server.url("/flaky")), dest, mirror=tmp_path / "none", backoff=0, retries=3)
    assert dest.read_bytes() == PAYLOAD and server.hits["/flaky"] == 2
    with pytest.raises(DataUnavailableError, match="HTTP 404"):
        fetch(_entry(server.url("/gone")), tmp_path / "e.xyz", mirror=tmp_path / "none",
              backoff=0, retries=3)
    assert server.hits["/gone"] == 1
    assert not (tmp_path / "e.xyz").exists()


def test_export_mirror_sets_the_environment_only_when_given(monkeypatch, tmp_path):
    from bcead.data.fetch import MIRROR_ENV, export_mirror, resolve_mirror

    monkeypatch.setenv(MIRROR_ENV, "")  # restored after the test, whatever export_mirror sets
    monkeypatch.delenv(MIRROR_ENV)
    export_mirror(None)
    export_mirror("")
    assert MIRROR_ENV not in os.environ and resolve_mirror() is None
    export_mirror(tmp_path)
    assert resolve_mirror() == tmp_path
