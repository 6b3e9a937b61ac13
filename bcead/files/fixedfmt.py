"""Vectorised fixed-width number formatting into character matrices, for the text writers.

``"%14.3f" % v`` in a Python loop costs about a microsecond per value; the RINEX and ``.gtsam``
writers format 1e5-1e6 values, so digits are written with integer array arithmetic into a
``(rows, width)`` ``uint8`` matrix of ASCII codes. Matrices of the fields of a line are stacked
side by side and the text is the matrix's bytes.
"""

from __future__ import annotations

import numpy as np

SPACE = ord(" ")
_ZERO, _MINUS, _DOT = ord("0"), ord("-"), ord(".")


def fixed_chars(values, decimals: int, width: int) -> np.ndarray:
    """ASCII matrix of ``"%{width}.{decimals}f" % v`` per value; NaN gives blanks.

    Parameters
    ----------
    values : array_like of float
        Numbers to format (any magnitude whose integer part fits ``width``).
    decimals : int
        Digits after the decimal point (0 writes an integer without a point).
    width : int
        Characters per value, right-justified.

    Raises
    ------
    ValueError
        A value needs more than ``width`` characters.

    Examples
    --------
    >>> m = fixed_chars([1.5, -0.0004, float("nan"), -12.9996], 3, 8)
    >>> [bytes(r).decode() for r in m]
    ['   1.500', '   0.000', '        ', ' -13.000']
    """
    v = np.asarray(values, dtype=np.float64).ravel()
    finite = np.isfinite(v)
    a = np.abs(np.where(finite, v, 0.0))
    whole = np.floor(a)
    frac = np.rint((a - whole) * 10.0**decimals).astype(np.int64)
    carry = frac >= 10**decimals
    whole = (whole + carry)
    if np.any(whole >= 9e18):
        raise ValueError(f"value {v[np.argmax(whole >= 9e18)]!r} is too large to format")
    whole = whole.astype(np.int64)
    frac = np.where(carry, 0, frac)
    out = np.full((len(v), width), SPACE, dtype=np.uint8)
    col = width
    for _ in range(decimals):
        col -= 1
        out[:, col] = _ZERO + frac % 10
        frac //= 10
    if decimals:
        col -= 1
        out[:, col] = _DOT
    negative = (v < 0) & ((whole > 0) | (out[:, col:] > _ZERO).any(axis=1) & (decimals > 0))
    first = np.full(len(v), col, dtype=np.int64)  # column of the leftmost character so far
    remaining = whole.copy()
    for position in range(col - 1, -1, -1):
        write = (remaining > 0) | (position == col - 1)
        out[write, position] = _ZERO + remaining[write] % 10
        first[write] = position
        remaining //= 10
    sign = first - 1
    overflow = finite & ((remaining > 0) | (negative & (sign < 0)))
    if overflow.any():
        raise ValueError(f"value {v[np.argmax(overflow)]!r} does not fit in {width} characters "
                         f"with {decimals} decimals")
    rows = np.flatnonzero(negative)
    out[rows, sign[rows]] = _MINUS
    out[~finite] = SPACE
    return out


def text_chars(strings, width: int) -> np.ndarray:
    """ASCII matrix of short strings left-justified to ``width`` (truncated beyond it)."""
    data = np.asarray(strings).astype(f"S{width}")
    return np.frombuffer(np.char.ljust(data, width).tobytes(), dtype=np.uint8).reshape(-1, width)


def blanks(rows: int, width: int) -> np.ndarray:
    """ASCII matrix of blanks."""
    return np.full((rows, width), SPACE, dtype=np.uint8)


def needed_width(values, decimals: int) -> int:
    """Smallest width that holds every finite value with ``decimals`` decimals."""
    v = np.asarray(values, dtype=np.float64)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return 1
    biggest = np.floor(np.max(np.abs(v)) + 0.5 * 10.0**-decimals)
    digits = len(str(int(biggest)))
    return digits + (decimals + 1 if decimals else 0) + int(np.any(v < 0))
