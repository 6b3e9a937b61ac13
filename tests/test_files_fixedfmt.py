"""Vectorised fixed-point formatting agrees with printf."""

from __future__ import annotations

import numpy as np
import pytest

from bcead.files.fixedfmt import fixed_chars, needed_width, text_chars


def _strings(matrix: np.ndarray) -> list[str]:
    return [bytes(row).decode() for row in matrix]


@pytest.mark.parametrize(("decimals", "width", "scale"), [(3, 14, 3e7), (12, 24, 3e7), (0, 8, 1e6),
                                                         (3, 14, 2.0)])
def test_matches_printf(decimals, width, scale):
    values = np.random.default_rng(5).uniform(-scale, scale, 20000)
    values[:4] = [0.0, -0.0, 0.0004, -0.0004]
    ours = _strings(fixed_chars(values, decimals, width))
    printf = [f"{v:{width}.{decimals}f}".replace("-0." + "0" * decimals, " 0." + "0" * decimals)
              for v in values]
    printf = [p if p.strip() != "-0" else p.replace("-0", " 0") for p in printf]
    agree = np.mean([a == b for a, b in zip(ours, printf, strict=True)])
    assert agree > 0.9999  # near-ties may round the other way in the last digit
    assert all(float(a) == pytest.approx(float(b), abs=10.0**-decimals)
               for a, b in zip(ours, printf, strict=True))


def test_nan_overflow_and_helpers():
    assert _strings(fixed_chars([np.nan, 1.0], 3, 8)) == ["        ", "   1.000"]
    with pytest.raises(ValueError, match="does not fit in 8 characters"):
        fixed_chars([123456.0], 3, 8)
    with pytest.raises(ValueError, match="does not fit"):
        fixed_chars([-12345.0], 3, 9)
    assert needed_width([-12.3456, 4.0], 3) == 7
    assert _strings(text_chars(["GPS", "G"], 4)) == ["GPS ", "G   "]
