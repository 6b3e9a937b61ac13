"""Shared fixtures: the public data files and the data mirror.

Public files (the registry ``config/datasets.tsv``) are obtained through the library's own path,
:func:`bcead.data.cache.obtain`: a verified copy in the user cache (``$BCEAD_CACHE``, else
``~/.cache/bcead``), else the data mirror (``$BCEAD_DATA_MIRROR``, else ``../shared/data`` beside
the checkout), else the pinned HTTPS URL. A test that needs them is skipped, with one reason for
the whole session, only when none of these can provide them. Embedded data (the demo, the
smartLoc part-1 recordings) and the files under ``tests/data`` need nothing.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from bcead.data.cache import cache_dir, obtain
from bcead.errors import DataUnavailableError

REPO = Path(__file__).resolve().parents[1]
REGISTRY = REPO / "config" / "datasets.tsv"
GEORINEX_SAMPLES = REPO / "tests" / "data" / "georinex"
WVU_FILES = ("shared_data/brdc.18n", "shared_data/rapid.sp3", "shared_data/p1c1_12.DCB",
             "shared_data/p1p2_12.DCB", "truth/drive_1.xyz", "truth/drive_2.xyz",
             "truth/drive_3.xyz")
"""The public WVU files the tests read (all small; the observation files are not among them)."""

collect_ignore = ["toy_estimator.py"]
"""Modules imported by tests in their own processes, not test modules (their doctests would
import them into the collecting process)."""


def data_mirror() -> Path | None:
    """``$BCEAD_DATA_MIRROR``, else ``../shared/data`` beside the checkout if it exists."""
    if os.environ.get("BCEAD_DATA_MIRROR"):
        return Path(os.environ["BCEAD_DATA_MIRROR"]).resolve()
    beside = REPO.parent / "shared" / "data"
    return beside.resolve() if beside.is_dir() else None


class PublicData:
    """Registry files for the tests; the first unobtainable one skips every later request."""

    def __init__(self) -> None:
        self.failure: str | None = None

    def get(self, repository: str, path: str) -> Path:
        """The verified local copy of ``repository``/``path`` (or skip the test)."""
        if self.failure is None:
            try:
                return obtain(repository, path, registry=REGISTRY, mirror=data_mirror(),
                              timeout=10, retries=1)
            except DataUnavailableError as exc:
                cause = str(exc).split(". Remedies:", 1)[0].split(": ", 1)[-1]
                self.failure = ("public data unobtainable: no data mirror (set BCEAD_DATA_MIRROR "
                                "or place ../shared/data beside the checkout), nothing cached "
                                f"and no network ({cause})")
        pytest.skip(self.failure)


@pytest.fixture(scope="session")
def public_data() -> PublicData:
    """Getter of public registry files (see the module doc)."""
    return PublicData()


@pytest.fixture(scope="session")
def wvu(public_data: PublicData) -> Path:
    """The small files of the WVU GnssData release, as ``<cache>/wvu-gnssdata/<path>``."""
    for path in WVU_FILES:
        public_data.get("wvu-gnssdata", path)
    return cache_dir() / "wvu-gnssdata"


@pytest.fixture(scope="session")
def mirror() -> Path:
    """The data mirror itself, for the tests of what only it holds (its layout and upstream
    manifests, the mirror option of the workflow)."""
    root = data_mirror()
    if root is None or not root.is_dir():
        pytest.skip("needs the data mirror itself (set BCEAD_DATA_MIRROR or place "
                    "../shared/data beside the checkout): its layout and upstream manifests")
    return root


@pytest.fixture(scope="session")
def georinex_samples() -> Path:
    """Real-world RINEX / SP3 format cases from georinex's tests (shipped in tests/data)."""
    return GEORINEX_SAMPLES


@pytest.fixture(scope="session")
def nav(wvu: Path):
    """The broadcast navigation file of the drives' day (``shared_data/brdc.18n``)."""
    from bcead.io.nav import read_nav

    return read_nav(wvu / "shared_data" / "brdc.18n")


@pytest.fixture(scope="session")
def eph(nav):
    """Broadcast ephemeris of :func:`nav`."""
    from bcead.model.broadcast import BroadcastEphemeris

    return BroadcastEphemeris(nav)
