"""Public files for the benchmarks: verified copies through the library's own path.

:func:`public_file` is :func:`bcead.data.cache.obtain` (the user cache, else the mirror, else the
pinned download) with the mirror ``$BCEAD_DATA_MIRROR``, else ``../shared/data`` beside the
checkout when it exists.
"""

from __future__ import annotations

import os
from pathlib import Path

from bcead.data.cache import obtain

REPO = Path(__file__).resolve().parents[1]


def default_mirror() -> Path | None:
    """``$BCEAD_DATA_MIRROR``, else ``../shared/data`` beside the checkout, else None."""
    if os.environ.get("BCEAD_DATA_MIRROR"):
        return Path(os.environ["BCEAD_DATA_MIRROR"])
    beside = REPO.parent / "shared" / "data"
    return beside if beside.is_dir() else None


def public_file(path: str, repository: str = "wvu-gnssdata") -> Path:
    """The verified local copy of a registry file (``config/datasets.tsv``)."""
    return obtain(repository, path, registry=REPO / "config" / "datasets.tsv",
                  mirror=default_mirror())
