"""Atomic output: write to a temporary file beside the target, then rename it into place.

Nothing half-written is ever left under the target name: on any exception the temporary file is
removed and the target (if it existed) is untouched. An ``OSError`` while writing (a read-only or
missing folder, a full disk) becomes an :class:`~bcead.errors.InputError` naming the TARGET, never
the temporary ``.part`` file.

Inside :func:`all_or_none` (every ``bcead`` command runs in one) the outputs form one transaction:
each is renamed into place as soon as it is written, so a command may read back what it wrote, but
if the block fails, every output it wrote is removed again (an overwritten file gets its previous
content back) and the folders it created are removed when empty.
"""

from __future__ import annotations

import contextlib
import contextvars
import errno
import os
import secrets
import shutil
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

from bcead.errors import InputError

_OUTPUT_ERRNOS = frozenset({errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EROFS})
"""Write errors that name no file but can only come from writing the output."""


@dataclass
class _Journal:
    """What the outputs of one :func:`all_or_none` block changed, to undo it on failure."""

    created: list[Path] = field(default_factory=list)
    backups: list[tuple[Path, Path]] = field(default_factory=list)
    folders: list[Path] = field(default_factory=list)

    def before_replace(self, target: Path) -> None:
        """Record ``target`` (and keep its current content) before it is replaced."""
        if any(target == t for t in self.created) or any(target == t for t, _ in self.backups):
            return
        if not target.is_file():
            self.created.append(target)
            return
        backup = target.with_name(f".{target.name}.{secrets.token_hex(4)}.bak")
        try:
            os.link(target, backup)  # the old content stays reachable, without a copy
        except OSError:
            shutil.copy2(target, backup)
        self.backups.append((target, backup))

    def commit(self) -> None:
        for _, backup in self.backups:
            with contextlib.suppress(OSError):
                backup.unlink()

    def rollback(self) -> None:
        for target in reversed(self.created):
            with contextlib.suppress(OSError):
                target.unlink()
        for target, backup in reversed(self.backups):
            with contextlib.suppress(OSError):
                os.replace(backup, target)
        for folder in reversed(self.folders):
            with contextlib.suppress(OSError):
                folder.rmdir()  # only when empty


_JOURNAL: contextvars.ContextVar[_Journal | None] = contextvars.ContextVar("bcead_outputs",
                                                                          default=None)


@contextlib.contextmanager
def all_or_none() -> Iterator[None]:
    """Keep the outputs written in the block only if the block completes (nested blocks join
    the outermost one).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> try:
    ...     with all_or_none():
    ...         write_text(folder / "a.txt", "a")
    ...         raise ValueError("the second output failed")
    ... except ValueError:
    ...     pass
    >>> (folder / "a.txt").exists()
    False
    """
    if _JOURNAL.get() is not None:
        yield
        return
    journal = _Journal()
    token = _JOURNAL.set(journal)
    try:
        yield
    except BaseException:
        journal.rollback()
        raise
    else:
        journal.commit()
    finally:
        _JOURNAL.reset(token)


@contextlib.contextmanager
def atomic_path(target: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path in the target's folder; rename it to ``target`` on success.

    Raises
    ------
    InputError
        The output cannot be written (names ``target`` and the reason).

    Examples
    --------
    >>> import pandas as pd, tempfile, pathlib
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "t.csv"
    >>> with atomic_path(out) as tmp:
    ...     pd.DataFrame({"a": [1]}).to_csv(tmp, index=False)
    >>> out.read_text().splitlines()[0]
    'a'
    """
    target = Path(target)
    journal = _JOURNAL.get()
    try:
        made = _make_folders(target.parent)
        if journal is not None:
            journal.folders.extend(made)
        fd, name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".part", dir=target.parent)
        os.close(fd)
    except OSError as exc:
        raise output_error(target, exc) from None
    tmp = Path(name)
    try:
        yield tmp
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the file normal permissions
        if journal is not None:
            journal.before_replace(target)
        os.replace(tmp, target)
    except OSError as exc:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        if _is_output_error(exc, tmp, target):
            raise output_error(target, exc, tmp) from None
        raise
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        raise


def output_error(target: Path, exc: OSError, tmp: Path | None = None) -> InputError:
    """The one-line error of an output that cannot be written, naming ``target`` (never its
    temporary file)."""
    if exc.strerror:
        reason = exc.strerror[0].lower() + exc.strerror[1:]
        where = None if exc.filename is None else Path(exc.filename)
        if where is not None and where != target and not _is_temporary(where, target):
            reason = f"{reason}: {where}"  # e.g. a parent folder that is a file
    else:
        reason = str(exc) if tmp is None else str(exc).replace(str(tmp), str(target))
    return InputError(target, f"cannot write this output ({reason})")


def _is_temporary(path: Path, target: Path) -> bool:
    return path.parent == target.parent and path.name.startswith(f".{target.name}.")


def _is_output_error(exc: OSError, tmp: Path, target: Path) -> bool:
    names = {str(tmp), str(target)}
    if exc.filename is not None:
        return str(exc.filename) in names
    return str(tmp) in str(exc) or exc.errno in _OUTPUT_ERRNOS


def _make_folders(folder: Path) -> list[Path]:
    """Create ``folder`` and its missing parents; return the created ones, outermost first."""
    missing = []
    while not folder.exists() and folder != folder.parent:
        missing.append(folder)
        folder = folder.parent
    for path in reversed(missing):
        path.mkdir(exist_ok=True)
    return list(reversed(missing))


def write_text(target: str | os.PathLike, text: str) -> None:
    """Write ``text`` to ``target`` atomically (UTF-8, ``\\n`` line ends)."""
    with atomic_path(target) as tmp:
        tmp.write_text(text, encoding="utf-8", newline="\n")


def write_bytes(target: str | os.PathLike, data: bytes) -> None:
    """Write ``data`` to ``target`` atomically."""
    with atomic_path(target) as tmp:
        tmp.write_bytes(data)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
