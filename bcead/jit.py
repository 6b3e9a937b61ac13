"""How the compiled kernels (:mod:`bcead.core.compiled`) are compiled: numba's ``njit`` with its
on-disk cache wherever a writable place exists, else without one. A run never fails for want of
a cache.

numba caches a compiled function under ``$NUMBA_CACHE_DIR`` when set, else beside its source
(``bcead/core/__pycache__``), else in the user-wide ``~/.cache/numba``; where none of them is
writable (a package installed read-only, run by a user without a writable home), ``njit(cache=
True)`` raises ``cannot cache function ...: no locator available`` at import. Here, when
``NUMBA_CACHE_DIR`` is not set and the package folder is not writable, numba's cache folder
becomes ``<bcead user cache>/numba`` (``$BCEAD_CACHE``, else ``$XDG_CACHE_HOME/bcead``, else
``~/.cache/bcead``; :func:`bcead.data.cache.cache_dir`) when that one can be written; and when
numba still finds no place, the kernels compile in memory in every process (about 5 s), said
once in a warning.
"""

from __future__ import annotations

import logging
import tempfile
from collections.abc import Callable
from pathlib import Path

import numba
from numba.core import config as numba_config

__all__ = ["cache_folder", "kernel"]

log = logging.getLogger(__name__)

_PACKAGE_CACHE = Path(__file__).resolve().parent / "__pycache__"
_STATE: dict = {"prepared": False, "warned": False, "user": None}


def _writable(folder: Path) -> bool:
    """Whether a file can be created in ``folder`` (made if missing): numba's own test."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            return True
    except OSError:
        return False


def cache_folder() -> str | None:
    """The folder numba is told to cache in (``NUMBA_CACHE_DIR``), or None for numba's own
    choice (beside the source). Chosen once per process (see the module doc)."""
    if not _STATE["prepared"]:
        _STATE["prepared"] = True
        if not numba_config.CACHE_DIR and not _writable(_PACKAGE_CACHE):
            from bcead.data.cache import cache_dir  # only on this path: no import cost

            user = _STATE["user"] = cache_dir() / "numba"
            if _writable(user):
                numba_config.CACHE_DIR = str(user)
                log.info("bcead/core is not writable: compiled kernels cached in %s", user)
    return numba_config.CACHE_DIR or None


def kernel(func: Callable) -> Callable:
    """``numba.njit(cache=True, error_model="numpy")(func)``, or the same without a cache
    when no writable cache folder exists."""
    cache_folder()
    try:
        return numba.njit(cache=True, error_model="numpy")(func)
    except RuntimeError as exc:
        if "no locator available" not in str(exc):
            raise
        if not _STATE["warned"]:
            _STATE["warned"] = True
            tried = ", ".join(str(p) for p in (_PACKAGE_CACHE, _STATE["user"]) if p)
            log.warning("no writable cache folder for the compiled kernels (tried %s and "
                        "numba's user cache): they compile in every process (about 5 s); set "
                        "NUMBA_CACHE_DIR to a writable folder to keep them", tried)
        return numba.njit(cache=False, error_model="numpy")(func)
