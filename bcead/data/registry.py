"""The dataset registry, ``config/datasets.tsv``: one row per public file.

Columns (tab separated, one header row)::

    repository  path  url  git_blob_sha1  size_bytes  license

``repository`` is the short name of an upstream repository (``wvu-gnssdata``, ``librsf``) and also
the top folder of a mirror laid out like upstream (``<mirror>/<repository>/<path>``). ``url`` is
pinned at a commit. ``size_bytes`` is ``NA`` where the size is not known (files of 4 MiB or more
that were never downloaded here). ``license`` is the SPDX id of the file's dataset: libRSF's
datasets are CC BY-SA 4.0 except UrbanNav, CC BY-NC-SA 4.0 (non-commercial use only).

The TSV is generated from the upstream manifests by :func:`registry_from_manifests` (one source of
truth; a test checks that the committed file equals what it produces): the WVU release and
libRSF's public datasets (smartLoc, smartLoc-RTKLIB, Chemnitz City, UrbanNav)::

    python -m bcead.data.registry --wvu ../shared/data/wvu-gnssdata/MANIFEST.tsv \\
        --librsf ../shared/data/librsf-formats/MANIFEST.tsv --out config/datasets.tsv
"""

from __future__ import annotations

import argparse
import re
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from os import PathLike
from pathlib import Path
from urllib.parse import quote

from bcead.errors import InputError
from bcead.files.atomic import write_text
from bcead.files.text import read_text

COLUMNS = ("repository", "path", "url", "git_blob_sha1", "size_bytes", "license")
UNKNOWN_SIZE = "NA"


@dataclass(frozen=True)
class Upstream:
    """A pinned upstream repository: its short name, GitHub slug, commit and licence.

    ``folder_licenses`` are ``(folder prefix, SPDX id)`` pairs for folders licensed otherwise
    than ``license``; the first matching prefix wins.
    """

    name: str
    slug: str
    commit: str
    license: str
    folder_licenses: tuple[tuple[str, str], ...] = ()

    def url(self, path: str) -> str:
        """The raw-file URL of ``path`` at the pinned commit (percent-encoded: libRSF has
        ``datasets/Chemnitz City/``)."""
        return f"https://raw.githubusercontent.com/{self.slug}/{self.commit}/{quote(path)}"

    def license_of(self, path: str) -> str:
        """The SPDX licence id of the file ``path``."""
        return next((spdx for prefix, spdx in self.folder_licenses if path.startswith(prefix)),
                    self.license)


WVU = Upstream("wvu-gnssdata", "wvu-navLab/GnssData", "b89acd12c3aa85608081f30e6c00ce931263a7e1",
               "NOASSERTION")  # the release states no licence
LIBRSF = Upstream("librsf", "TUC-ProAut/libRSF", "d54801a232af02c0cda6012dabd3dea6c5fd77c5",
                  "CC-BY-SA-4.0", (("datasets/UrbanNav/", "CC-BY-NC-SA-4.0"),))
"""libRSF's datasets (each folder's readme): smartLoc, smartLoc-RTKLIB and Chemnitz City are
CC BY-SA 4.0; UrbanNav is CC BY-NC-SA 4.0, non-commercial."""


@dataclass(frozen=True)
class Entry:
    """One public file of the registry.

    Attributes
    ----------
    repository : str
        Short upstream name, also the mirror's top folder.
    path : str
        Path inside the upstream repository (``/``-separated).
    url : str
        Download URL pinned at a commit.
    git_blob_sha1 : str
        Expected git blob SHA-1 (40 hex digits).
    size_bytes : int or None
        Expected size in bytes, None when unknown.
    license : str
        SPDX licence id (``NOASSERTION`` when the upstream states none).
    """

    repository: str
    path: str
    url: str
    git_blob_sha1: str
    size_bytes: int | None
    license: str

    @property
    def name(self) -> str:
        """``<repository>/<path>``, the file's name in messages and in a mirror."""
        return f"{self.repository}/{self.path}"


class Registry(Mapping[tuple[str, str], Entry]):
    """Read-only mapping ``(repository, path) -> Entry`` in file order."""

    def __init__(self, entries: Iterable[Entry], source: str | PathLike | None = None):
        self.source = None if source is None else str(source)
        self._entries: dict[tuple[str, str], Entry] = {}
        for entry in entries:
            self._entries[(entry.repository, entry.path)] = entry

    def __getitem__(self, key: tuple[str, str]) -> Entry:
        try:
            return self._entries[key]
        except KeyError:
            repository, path = key
            known = sorted({r for r, _ in self._entries})
            raise InputError(self.source, f"no entry for repository '{repository}' path "
                                          f"'{path}'; known repositories: {known}") from None

    def __iter__(self) -> Iterator[tuple[str, str]]:
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)

    def entries(self, repository: str | None = None) -> list[Entry]:
        """All entries, or those of one repository, in file order."""
        return [e for e in self._entries.values() if repository in (None, e.repository)]


_SHA1 = re.compile(r"[0-9a-f]{40}")


def load_registry(path: str | PathLike) -> Registry:
    """Read and validate ``config/datasets.tsv``.

    Parameters
    ----------
    path : str or PathLike
        The registry TSV.

    Raises
    ------
    InputError
        On a wrong header, a row with the wrong number of fields, a malformed SHA-1, size or URL,
        or a duplicate ``(repository, path)``.
    """
    lines = read_text(path, "a registry TSV").splitlines()
    if not lines or tuple(lines[0].split("\t")) != COLUMNS:
        raise InputError(path, f"header must be the tab-separated columns {list(COLUMNS)}", 1)
    entries, seen = [], set()
    for number, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        entry = _parse_row(path, number, line)
        if (entry.repository, entry.path) in seen:
            raise InputError(path, f"duplicate entry {entry.name}", number)
        seen.add((entry.repository, entry.path))
        entries.append(entry)
    return Registry(entries, path)


def _parse_row(path: str | PathLike, number: int, line: str) -> Entry:
    fields = line.split("\t")
    if len(fields) != len(COLUMNS):
        raise InputError(path, f"expected {len(COLUMNS)} tab-separated fields "
                               f"{list(COLUMNS)}, found {len(fields)}", number)
    repository, file_path, url, sha1, size, license_id = fields
    if not _SHA1.fullmatch(sha1):
        raise InputError(path, f"git_blob_sha1 '{sha1}' is not 40 lower-case hex digits", number)
    if not url.startswith(("https://", "http://")):
        raise InputError(path, f"url '{url}' is not an http(s) URL", number)
    if not repository or not file_path or file_path.startswith("/") or ".." in file_path.split("/"):
        raise InputError(path, f"repository '{repository}' and path '{file_path}' must be "
                               "non-empty and the path relative without '..'", number)
    if size in ("", UNKNOWN_SIZE):
        size_bytes = None
    elif size.isdigit():
        size_bytes = int(size)
    else:
        raise InputError(path, f"size_bytes '{size}' is neither a byte count nor "
                               f"'{UNKNOWN_SIZE}'", number)
    return Entry(repository, file_path, url, sha1, size_bytes, license_id)


def read_manifest(path: str | PathLike, upstream: Upstream) -> list[Entry]:
    """Entries from an upstream manifest (``path  git_blob_sha1  size_bytes  ...`` TSV).

    Lines starting with ``#`` are comments; a size that is not a plain integer (``unknown``,
    ``unknown(>=4MiB)``) is recorded as unknown.
    """
    rows = [ln for ln in Path(path).read_text(encoding="utf-8").splitlines()
            if ln.strip() and not ln.startswith("#")]
    if not rows:
        raise InputError(path, "manifest has no header row")
    header = rows[0].split("\t")
    try:
        i_path, i_sha, i_size = (header.index(c) for c in ("path", "git_blob_sha1", "size_bytes"))
    except ValueError:
        raise InputError(path, "manifest header must name path, git_blob_sha1 and "
                               f"size_bytes, found {header}") from None
    entries = []
    for row in rows[1:]:
        fields = row.split("\t")
        size = fields[i_size].strip()
        entries.append(Entry(upstream.name, fields[i_path], upstream.url(fields[i_path]),
                             fields[i_sha], int(size) if size.isdigit() else None,
                             upstream.license_of(fields[i_path])))
    return entries


def registry_from_manifests(wvu_manifest: str | PathLike,
                            librsf_manifest: str | PathLike) -> list[Entry]:
    """The registry rows generated from the two upstream manifests, WVU first, then libRSF's
    datasets in manifest order."""
    return read_manifest(wvu_manifest, WVU) + read_manifest(librsf_manifest, LIBRSF)


def format_registry(entries: Iterable[Entry]) -> str:
    """The TSV text of ``entries`` (header row, ``\\n`` line ends)."""
    lines = ["\t".join(COLUMNS)]
    for e in entries:
        size = UNKNOWN_SIZE if e.size_bytes is None else str(e.size_bytes)
        lines.append("\t".join((e.repository, e.path, e.url, e.git_blob_sha1, size, e.license)))
    return "\n".join(lines) + "\n"


def write_registry(entries: Iterable[Entry], path: str | PathLike) -> None:
    """Write ``entries`` as a registry TSV atomically."""
    write_text(path, format_registry(entries))


def main(argv: list[str] | None = None) -> int:
    """Regenerate ``config/datasets.tsv`` from the upstream manifests."""
    parser = argparse.ArgumentParser(prog="python -m bcead.data.registry",
                                     description=main.__doc__)
    parser.add_argument("--wvu", required=True, help="wvu-gnssdata MANIFEST.tsv")
    parser.add_argument("--librsf", required=True,
                        help="libRSF datasets manifest (librsf-formats/MANIFEST.tsv)")
    parser.add_argument("--out", default="config/datasets.tsv", help="registry to write")
    args = parser.parse_args(argv)
    write_registry(registry_from_manifests(args.wvu, args.librsf), args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
