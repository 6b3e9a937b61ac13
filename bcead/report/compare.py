"""Compare regenerated results with the committed ones (the CI regeneration check).

Text outputs (tables ``.csv``/``.md``/``.tex``, the figure data ``.csv`` beside every figure,
JSON) are written in fixed formats. By default they agree when their text is the same once
every number is set aside and each number moved by at most one unit of its last printed digit
(``14.49`` -> ``14.48``, ``0.568`` -> ``0.567``): the floating-point order of BLAS kernels and
compiled code differs between CPUs (docs/reproducibility.md), and such moves are reported, with
file, line and field, but are not failures. Markdown emphasis and LaTeX cell colours are set
aside too, since they follow the printed values (a best value can change hands on a tie).
``exact=True`` requires identical bytes. Figure images (``.png``, ``.pdf``) are only required to
exist on both sides: what they show is compared through their data CSV. A file present on one
side only is a difference too.
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path

__all__ = ["BINARY_SUFFIXES", "TEXT_SUFFIXES", "Difference", "Move", "compare_text",
           "compare_trees", "count_files", "failures", "format_differences"]

TEXT_SUFFIXES = frozenset({".csv", ".md", ".tex", ".json", ".txt", ".tsv"})
"""Compared as text (numbers within one unit of their last digit, or exactly)."""

BINARY_SUFFIXES = frozenset({".png", ".pdf", ".svg"})
"""Compared by presence only (their data is in the CSV of the same stem)."""

NUMBER = re.compile(r"(?<![\w.])[-+]?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?(?![\w.])")
"""A printed number: integer, fixed-point or scientific."""

MARKUP = re.compile(r"\\cellcolor\{[^}]*\}|\*\*|(?<![\w*])\*|\*(?![\w*])")
"""Highlighting that follows the printed values: LaTeX cell colours, Markdown bold / italic."""


@dataclass(frozen=True)
class Move:
    """One number that moved within tolerance: where (1-based line, CSV row key and column,
    when known) and its committed and regenerated text."""

    line: int
    old: str
    new: str
    where: str = ""


@dataclass(frozen=True)
class Difference:
    """One mismatch between the committed and the regenerated tree.

    Attributes
    ----------
    path : str
        Path relative to the compared roots.
    kind : str
        ``"changed"``, ``"moved"`` (numbers within one unit of their last digit: not a failure),
        ``"not regenerated"`` (committed only) or ``"not committed"``.
    detail : str
        A unified diff (truncated) for changed text files, else empty.
    moves : tuple of Move
        The numbers that moved, for ``"moved"``.
    """

    path: str
    kind: str
    detail: str = ""
    moves: tuple[Move, ...] = field(default=())


def unit_of_last_digit(text: str) -> float:
    """One unit of the last printed digit of a number: ``"14.49"`` -> 0.01, ``"686"`` -> 1,
    ``"1.5e-03"`` -> 1e-4."""
    mantissa, _, exponent = text.lower().partition("e")
    decimals = len(mantissa.partition(".")[2])
    return 10.0 ** ((int(exponent) if exponent else 0) - decimals)


def _within(old: str, new: str) -> bool:
    unit = max(unit_of_last_digit(old), unit_of_last_digit(new))
    return math.isclose(abs(float(old) - float(new)), unit, rel_tol=1e-9) or \
        abs(float(old) - float(new)) < unit


def _skeleton(line: str) -> tuple[str, list[str]]:
    bare = MARKUP.sub("", line)
    return NUMBER.sub("#", bare), NUMBER.findall(bare)


def _line_moves(x: str, y: str, line: int, header: list[str] | None) -> list[Move] | None:
    """The numbers that moved between two versions of a line, or None when the line changed
    beyond tolerance. With a CSV ``header``, each move names its row key and column."""
    if header is not None:
        a, b = x.split(","), y.split(",")
        if len(a) == len(b):
            moves = []
            for column, (u, v) in enumerate(zip(a, b, strict=True)):
                found = _line_moves(u, v, line, None)
                if found is None:
                    return None
                name = header[column] if column < len(header) else str(column + 1)
                moves += [Move(m.line, m.old, m.new, f"{b[0]}, {name}") for m in found]
            return moves
    (sx, nx), (sy, ny) = _skeleton(x), _skeleton(y)
    if sx != sy or len(nx) != len(ny):
        return None
    pairs = [(u, v) for u, v in zip(nx, ny, strict=True) if u != v]
    if not all(_within(u, v) for u, v in pairs):
        return None
    return [Move(line, u, v) for u, v in pairs]


def compare_text(old: str, new: str, *, csv: bool = False) -> tuple[str, tuple[Move, ...]]:
    """``("same" | "moved" | "changed", moves)`` of two texts: the same once numbers and
    highlighting are set aside, and every number within one unit of its last digit."""
    if old == new:
        return "same", ()
    a, b = old.splitlines(), new.splitlines()
    if len(a) != len(b):
        return "changed", ()
    header = b[0].split(",") if csv and b else None
    moves: list[Move] = []
    for i, (x, y) in enumerate(zip(a, b, strict=True)):
        if x == y:
            continue
        found = _line_moves(x, y, i + 1, header if i > 0 else None)
        if found is None:
            return "changed", ()
        moves += found
    return "moved", tuple(moves)


def _files(root: Path, subdirs: Sequence[str] | None) -> set[str]:
    bases = [root / s for s in subdirs] if subdirs else [root]
    found: set[str] = set()
    for base in bases:
        if base.is_file():
            found.add(base.relative_to(root).as_posix())
        elif base.is_dir():
            found.update(p.relative_to(root).as_posix() for p in base.rglob("*")
                         if p.is_file() and p.suffix in TEXT_SUFFIXES | BINARY_SUFFIXES)
    return found


def _diff(old_text: str, new_text: str, name: str, max_lines: int) -> str:
    old, new = old_text.splitlines(keepends=True), new_text.splitlines(keepends=True)
    lines = list(difflib.unified_diff(old, new, f"committed/{name}", f"regenerated/{name}"))
    if len(lines) > max_lines:
        lines = [*lines[:max_lines], f"... ({len(lines) - max_lines} more diff lines)\n"]
    return "".join(line if line.endswith("\n") else line + "\n" for line in lines)


def _compare_file(a: Path, b: Path, name: str, exact: bool, max_lines: int) -> Difference | None:
    old_bytes, new_bytes = a.read_bytes(), b.read_bytes()
    if old_bytes == new_bytes:
        return None
    old = old_bytes.decode("utf-8", errors="replace")
    new = new_bytes.decode("utf-8", errors="replace")
    if not exact:
        verdict, moves = compare_text(old, new, csv=name.endswith(".csv"))
        if verdict == "moved":
            return Difference(name, "moved", moves=moves)
    return Difference(name, "changed", _diff(old, new, name, max_lines))


def compare_trees(committed: str | PathLike, regenerated: str | PathLike, *,
                  subdirs: Sequence[str] | None = None, max_diff_lines: int = 40,
                  exact: bool = False) -> list[Difference]:
    """Compare two result trees.

    Parameters
    ----------
    committed, regenerated : str or PathLike
        The two ``results/`` folders.
    subdirs : sequence of str, optional
        Only compare these sub-folders or files (e.g. ``["replay", "demo", "summary_demo.md"]``);
        default: everything.
    max_diff_lines : int, default 40
        Longest diff kept per file.
    exact : bool, default False
        Text files must be identical bytes (else numbers may move by one unit of their last
        printed digit: kind ``"moved"``).

    Returns
    -------
    list of Difference
        Sorted by path; empty when the trees agree exactly.
    """
    old_root, new_root = Path(committed), Path(regenerated)
    old, new = _files(old_root, subdirs), _files(new_root, subdirs)
    out = [Difference(p, "not regenerated") for p in old - new]
    out += [Difference(p, "not committed") for p in new - old]
    for name in old & new:
        if Path(name).suffix in TEXT_SUFFIXES:
            found = _compare_file(old_root / name, new_root / name, name, exact, max_diff_lines)
            if found is not None:
                out.append(found)
    return sorted(out, key=lambda d: (d.path, d.kind))


def failures(differences: Iterable[Difference]) -> list[Difference]:
    """The differences that fail the check (all but ``"moved"``)."""
    return [d for d in differences if d.kind != "moved"]


def format_differences(differences: Iterable[Difference], *, compared: int | None = None,
                       max_moves: int = 20) -> str:
    """Readable report of :func:`compare_trees`' result: failures with their diffs, then the
    numbers that moved within tolerance (at most ``max_moves`` per file)."""
    differences = list(differences)
    failed = failures(differences)
    moved = [d for d in differences if d.kind == "moved"]
    files = "" if compared is None else f" ({compared} files compared)"
    if not failed:
        lines = [f"results agree{files}"]
    else:
        lines = [f"{len(failed)} difference(s) between committed and regenerated results{files}:"]
        lines += [f"  {d.kind}: {d.path}" for d in failed]
    if moved:
        n = sum(len(d.moves) for d in moved)
        lines += ["", f"{n} number(s) in {len(moved)} file(s) moved by at most one unit of their "
                      "last printed digit (floating-point order; not a failure):"]
        for d in moved:
            for m in d.moves[:max_moves]:
                where = f" ({m.where})" if m.where else ""
                lines.append(f"  {d.path}:{m.line}{where}: {m.old} -> {m.new}")
            if len(d.moves) > max_moves:
                lines.append(f"  {d.path}: ... {len(d.moves) - max_moves} more")
    for d in failed:
        if d.detail:
            lines += ["", d.detail.rstrip("\n")]
    return "\n".join(lines) + "\n"


def count_files(root: str | PathLike, subdirs: Sequence[str] | None = None) -> int:
    """Number of files :func:`compare_trees` looks at under ``root``."""
    return len(_files(Path(root), subdirs))
