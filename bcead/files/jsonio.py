"""JSON of the project's outputs: the one sanitiser (:func:`json_ready`) and the one encoder hook
for metadata (:func:`json_default`).

Examples
--------
>>> import numpy as np
>>> json_ready({"a": np.float64(1 / 3), "b": [np.nan, np.int64(2)], "c": np.bool_(True)}, 4)
{'a': 0.3333, 'b': [None, 2], 'c': True}
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

__all__ = ["json_default", "json_ready", "json_text"]


def json_ready(value: Any, significant: int | None = None) -> Any:
    """``value`` as plain JSON data: numpy -> Python, tuples -> lists, keys -> str, NaN and
    infinities -> None, floats rounded to ``significant`` digits when given."""
    if isinstance(value, dict):
        return {str(k): json_ready(v, significant) for k, v in value.items()}
    if isinstance(value, list | tuple | np.ndarray):
        return [json_ready(v, significant) for v in value]
    if isinstance(value, np.bool_ | bool):
        return bool(value)
    if isinstance(value, np.integer | int):
        return int(value)
    if isinstance(value, np.floating | float):
        v = float(value)
        if not math.isfinite(v):
            return None
        return v if significant is None else float(f"{v:.{significant}g}")
    return value


def json_text(doc: Any, *, indent: int | None = 1, significant: int | None = None,
              end: str = "\n") -> str:
    """``doc`` sanitised (:func:`json_ready`) as JSON text with sorted keys, then ``end``."""
    return json.dumps(json_ready(doc, significant), indent=indent, sort_keys=True) + end


def json_default(value: object) -> object:
    """``default=`` hook of ``json.dumps`` for metadata: arrays -> lists, numpy scalars ->
    Python, anything else -> its text."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return str(value)
