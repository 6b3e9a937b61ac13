"""Obtain one public file, verified by its git blob SHA-1, never leaving a partial file.

Resolution order for an :class:`~bcead.data.registry.Entry` and a destination ``dest``:

1. ``dest`` already exists and its blob SHA-1 matches: nothing to do;
2. the local mirror has ``<mirror>/<repository>/<path>``: copy it (the mirror is the ``mirror=``
   argument, else the ``BCEAD_DATA_MIRROR`` environment variable);
3. HTTPS download of the pinned URL, with a timeout and retries with exponential back-off.

Copies and downloads go to a temporary file beside ``dest``; the checksum is verified on that
file before it is renamed into place. A mismatch deletes the temporary file and fails naming both
hashes. When no source can provide the file, :class:`~bcead.errors.DataUnavailableError` names
the file, every place looked and the remedies.
"""

from __future__ import annotations

import logging
import os
import shutil
import time
import urllib.error
import urllib.request
from pathlib import Path

from bcead.data.hashing import git_blob_sha1
from bcead.data.registry import Entry
from bcead.errors import DataUnavailableError, InputError
from bcead.files.atomic import atomic_path

log = logging.getLogger(__name__)

MIRROR_ENV = "BCEAD_DATA_MIRROR"
_CHUNK = 1 << 20
_PERMANENT_HTTP = frozenset({400, 401, 403, 404, 410})


class ChecksumMismatchError(DataUnavailableError):
    """A downloaded file's git blob SHA-1 differs from the registry's."""


def resolve_mirror(mirror: str | os.PathLike | None = None) -> Path | None:
    """The mirror folder: ``mirror`` if given, else ``$BCEAD_DATA_MIRROR``, else None."""
    if mirror is not None and str(mirror) != "":
        return Path(mirror).expanduser()
    env = os.environ.get(MIRROR_ENV, "")
    return Path(env).expanduser() if env else None


def export_mirror(mirror: str | os.PathLike | None) -> None:
    """Make ``mirror`` (if given) the ``$BCEAD_DATA_MIRROR`` of this process and its children.

    The workflow hands the mirror to ``bcead fetch`` this way rather than as a rule parameter:
    the mirror never changes the bytes of a verified file, so a run with it and the next one
    without must not re-run the downloads and everything downstream of them.
    """
    if mirror is not None and str(mirror) != "":
        os.environ[MIRROR_ENV] = str(mirror)


def mirror_path(entry: Entry, mirror: str | os.PathLike) -> Path:
    """Where ``entry`` lives in a mirror laid out like upstream: ``<mirror>/<repo>/<path>``."""
    return Path(mirror) / entry.repository / Path(*entry.path.split("/"))


def is_verified(entry: Entry, path: str | os.PathLike) -> bool:
    """True if ``path`` is a file with the entry's size (when known) and blob SHA-1."""
    path = Path(path)
    if not path.is_file():
        return False
    if entry.size_bytes is not None and path.stat().st_size != entry.size_bytes:
        return False
    return git_blob_sha1(path) == entry.git_blob_sha1


def fetch(entry: Entry, dest: str | os.PathLike, *, mirror: str | os.PathLike | None = None,
          timeout: float = 60, retries: int = 3, backoff: float = 1.0) -> Path:
    """Make ``dest`` a verified copy of ``entry`` and return its path.

    Parameters
    ----------
    entry : Entry
        The registry row of the file.
    dest : str or PathLike
        Where the file goes; its folder is created.
    mirror : str or PathLike, optional
        Local folder laid out like upstream (``<mirror>/<repository>/<path>``); default
        ``$BCEAD_DATA_MIRROR``.
    timeout : float, default=60
        Seconds to wait for the server on each network operation.
    retries : int, default=3
        Download attempts before giving up (transient errors only; HTTP 4xx fails at once).
    backoff : float, default=1.0
        Seconds before the second attempt, doubled for each further one.

    Raises
    ------
    InputError
        The mirror holds the file but with a different blob SHA-1 (names both hashes).
    ChecksumMismatchError
        The downloaded file has a different blob SHA-1 (names both hashes).
    DataUnavailableError
        Neither the mirror nor the network could provide the file.
    """
    dest = Path(dest)
    looked: list[str] = []
    if dest.is_file():
        if is_verified(entry, dest):
            log.debug("%s: present and verified", dest)
            return dest
        found = git_blob_sha1(dest)
        log.warning("%s exists but its git blob SHA-1 is %s, expected %s: fetching it again",
                    dest, found, entry.git_blob_sha1)
        looked.append(f"{dest} exists but has git blob SHA-1 {found}")
    root = resolve_mirror(mirror)
    if root is not None:
        source = mirror_path(entry, root)
        if source.is_file():
            _copy_verified(entry, source, dest)
            log.info("%s: copied from mirror %s", dest, source)
            return dest
        looked.append(f"mirror file {source} does not exist")
    else:
        looked.append(f"no mirror set (mirror= or ${MIRROR_ENV})")
    try:
        _download_verified(entry, dest, timeout=timeout, retries=retries, backoff=backoff)
    except ChecksumMismatchError:
        raise
    except (urllib.error.URLError, OSError) as exc:
        looked.append(f"download of {entry.url} failed ({_describe(exc)})")
        raise DataUnavailableError(unavailable_message(entry, dest, looked)) from None
    log.info("%s: downloaded from %s", dest, entry.url)
    return dest


def unavailable_message(entry: Entry, dest: str | os.PathLike, looked: list[str]) -> str:
    """The one-paragraph explanation of why ``entry`` could not be obtained, with remedies."""
    return (f"{entry.name} is not available: " + "; ".join(looked) + ". Remedies: set mirror= "
            f"(config key 'mirror') or ${MIRROR_ENV} to a folder laid out like the upstream "
            f"repositories (<mirror>/{entry.repository}/{entry.path}); or download {entry.url} "
            f"manually to {dest} (git blob SHA-1 {entry.git_blob_sha1}); or run the 'replay' or "
            "'demo' targets, which need no observation files.")


def _copy_verified(entry: Entry, source: Path, dest: Path) -> None:
    with atomic_path(dest) as tmp:
        shutil.copyfile(source, tmp)
        found = git_blob_sha1(tmp)
        if found != entry.git_blob_sha1:
            raise InputError(source, f"mirror copy of {entry.name} has git blob SHA-1 {found}, "
                                     f"the registry expects {entry.git_blob_sha1}; replace or "
                                     "remove the mirror file")


def _download_verified(entry: Entry, dest: Path, *, timeout: float, retries: int,
                       backoff: float) -> None:
    attempts = max(1, int(retries))
    for attempt in range(1, attempts + 1):
        try:
            with atomic_path(dest) as tmp:
                _download(entry.url, tmp, timeout)
                found = git_blob_sha1(tmp)
                if found != entry.git_blob_sha1:
                    raise ChecksumMismatchError(
                        f"{entry.name}: download from {entry.url} has git blob SHA-1 {found}, "
                        f"the registry expects {entry.git_blob_sha1}; the file was discarded")
            return
        except urllib.error.HTTPError as exc:
            if exc.code in _PERMANENT_HTTP or attempt == attempts:
                raise
            log.warning("%s: %s (attempt %d of %d)", entry.url, _describe(exc), attempt, attempts)
        except (urllib.error.URLError, OSError) as exc:
            if attempt == attempts:
                raise
            log.warning("%s: %s (attempt %d of %d)", entry.url, _describe(exc), attempt, attempts)
        time.sleep(backoff * 2 ** (attempt - 1))


def _download(url: str, target: Path, timeout: float) -> None:
    request = urllib.request.Request(url, headers={"User-Agent": "bcead-fetch"})
    with urllib.request.urlopen(request, timeout=timeout) as response, target.open("wb") as out:
        shutil.copyfileobj(response, out, _CHUNK)


def _describe(exc: BaseException) -> str:
    if isinstance(exc, urllib.error.HTTPError):
        return f"HTTP {exc.code} {exc.reason}"
    if isinstance(exc, urllib.error.URLError):
        return f"{type(exc.reason).__name__}: {exc.reason}"
    return f"{type(exc).__name__}: {exc}"
