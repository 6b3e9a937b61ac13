"""Public files for library users, tests and benchmarks: verified copies in a user cache.

:func:`obtain` makes ``<cache>/<repository>/<path>`` a verified copy of a registry entry
(:func:`bcead.data.fetch.fetch`: the copy already there, else the mirror, else the pinned HTTPS
URL). The cache is ``$BCEAD_CACHE``, else ``$XDG_CACHE_HOME/bcead``, else ``~/.cache/bcead``. The
workflow keeps its own copies under ``data/`` instead (rule ``fetch``).
"""

from __future__ import annotations

import os
from pathlib import Path

from bcead.data.availability import destination
from bcead.data.fetch import fetch
from bcead.data.registry import load_registry

CACHE_ENV = "BCEAD_CACHE"
DEFAULT_REGISTRY = Path("config") / "datasets.tsv"
"""The registry of public files, relative to the project folder."""


def cache_dir() -> Path:
    """The user cache of public files (see the module doc)."""
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV]).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base).expanduser() / "bcead"


def obtain(repository: str, path: str, *, registry: str | os.PathLike = DEFAULT_REGISTRY,
           mirror: str | os.PathLike | None = None, timeout: float = 60,
           retries: int = 3) -> Path:
    """The verified cached copy of the registry file ``repository``/``path``.

    Raises
    ------
    InputError
        The registry has no such entry, or the mirror's copy has the wrong checksum.
    DataUnavailableError
        Neither the cache, the mirror nor the network can provide the file.
    """
    entry = load_registry(registry)[(repository, path)]
    return fetch(entry, destination(entry, cache_dir()), mirror=mirror, timeout=timeout,
                 retries=retries)
