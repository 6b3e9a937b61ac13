"""Fail-fast check: which registry files can be obtained before anything runs.

The workflow calls :func:`missing_files` once at start-up so that a run without network or mirror
stops at once with one clear message instead of failing after hours of other jobs.
"""

from __future__ import annotations

import logging
import os
import urllib.error
import urllib.request
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from bcead.data.fetch import is_verified, mirror_path, resolve_mirror, unavailable_message
from bcead.data.registry import Entry

log = logging.getLogger(__name__)

PROBE_TIMEOUT = 4.0
"""Seconds the one network probe may take."""


@dataclass(frozen=True)
class Missing:
    """A file that cannot be obtained, with the places looked and the remedies."""

    entry: Entry
    dest: Path
    looked: tuple[str, ...]

    @property
    def message(self) -> str:
        """One-paragraph explanation (the same text :func:`bcead.data.fetch.fetch` raises)."""
        return unavailable_message(self.entry, self.dest, list(self.looked))


def destination(entry: Entry, dest_root: str | os.PathLike) -> Path:
    """``<dest_root>/<repository>/<path>``, where the workflow keeps each download."""
    return Path(dest_root) / entry.repository / Path(*entry.path.split("/"))


def missing_files(entries: Iterable[Entry], dest_root: str | os.PathLike,
                  mirror: str | os.PathLike | None = None, *, probe_network: bool = True,
                  verify_present: bool = False,
                  probe_timeout: float = PROBE_TIMEOUT) -> list[Missing]:
    """Return the entries that are neither present, nor in the mirror, nor downloadable.

    Parameters
    ----------
    entries : iterable of Entry
        The files the run needs.
    dest_root : str or PathLike
        Download folder; entry ``e`` is expected at ``<dest_root>/<e.repository>/<e.path>``.
    mirror : str or PathLike, optional
        Local mirror (default ``$BCEAD_DATA_MIRROR``). Mirror files are checked for presence
        only; :func:`~bcead.data.fetch.fetch` verifies them when it copies.
    probe_network : bool, default=True
        Probe the network once (``probe_timeout`` seconds, the first remaining entry's URL); if
        it answers, files neither present nor mirrored count as downloadable. If False, they
        count as missing.
    verify_present : bool, default=False
        Also check the blob SHA-1 of files already present (reads them); otherwise a present
        file of the right size counts as present.
    probe_timeout : float, default=4.0
        Seconds for the network probe.
    """
    root = resolve_mirror(mirror)
    pending: list[tuple[Entry, Path, list[str]]] = []
    for entry in entries:
        dest = destination(entry, dest_root)
        if _present(entry, dest, verify_present):
            continue
        looked = [f"{dest} is absent or does not match"]
        if root is not None:
            source = mirror_path(entry, root)
            if source.is_file():
                continue
            looked.append(f"mirror file {source} does not exist")
        else:
            looked.append("no mirror set (mirror= or $BCEAD_DATA_MIRROR)")
        pending.append((entry, dest, looked))
    if not pending:
        return []
    if probe_network:
        error = probe(pending[0][0].url, probe_timeout)
        if error is None:
            return []
        note = f"the network probe of {pending[0][0].url} failed ({error})"
    else:
        note = "the network was not probed"
    return [Missing(entry, dest, (*looked, note)) for entry, dest, looked in pending]


def probe(url: str, timeout: float = PROBE_TIMEOUT) -> str | None:
    """HEAD-request ``url``; return None if the server answers at all (any HTTP status), else a
    short text of the connection error."""
    request = urllib.request.Request(url, method="HEAD", headers={"User-Agent": "bcead-fetch"})
    try:
        with urllib.request.urlopen(request, timeout=timeout):
            return None
    except urllib.error.HTTPError:
        return None  # reachable; a missing file is reported by fetch itself
    except (urllib.error.URLError, OSError) as exc:
        reason = getattr(exc, "reason", exc)
        return f"{type(reason).__name__}: {reason}"


def _present(entry: Entry, dest: Path, verify: bool) -> bool:
    if not dest.is_file():
        return False
    if verify:
        return is_verified(entry, dest)
    return entry.size_bytes is None or dest.stat().st_size == entry.size_bytes


def unobtainable_message(wanted: Iterable[dict], registry: str | os.PathLike,
                         mirror: str | os.PathLike | None, *, dest_root: str = "data",
                         probe_network: bool = True) -> str | None:
    """The workflow's stop message when files it must fetch cannot be obtained, else None.

    ``wanted`` holds the ``repository`` / ``path`` of every scheduled download; the message lists
    the missing ones, where they were looked for and the remedies.
    """
    from bcead.data.registry import load_registry

    table = load_registry(registry)
    keys = sorted({(w["repository"], w["path"]) for w in wanted})
    missing = missing_files([table[k] for k in keys], dest_root, mirror,
                            probe_network=probe_network)
    if not missing:
        return None
    shown = mirror or os.environ.get("BCEAD_DATA_MIRROR") or "(none)"
    lines = [f"{len(missing)} of the {len(keys)} public files this run needs cannot be obtained "
             "(nothing was run):"]
    lines += [f"  - {m.entry.name} -> {m.dest}" for m in missing]
    lines += [
        f"Looked in: {dest_root}/, the mirror {shown}, and the network ({missing[0].looked[-1]}).",
        "Remedies:",
        "  - point to a local mirror laid out like the upstream repositories:",
        "      snakemake --cores 2 --config mirror=DIR   or   export BCEAD_DATA_MIRROR=DIR",
        "  - or place the files above yourself (checked against config/datasets.tsv),",
        "  - or run what needs no download: snakemake --cores 2 real demo (embedded data), "
        "and, with the drives' ephemerides and trajectories mirrored or cached, "
        "snakemake --cores 2 replay --config mirror=../shared/data",
    ]
    return "\n".join(lines)
