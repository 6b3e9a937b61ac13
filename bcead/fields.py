"""Documented dataclass fields and their checked mapping I/O (settings and dataset specs).

:func:`field_` attaches unit, meaning, source, choices and bounds to a dataclass field;
:func:`build` turns a nested mapping into the nested frozen dataclasses, raising
:class:`~bcead.errors.InputError` that names the key path; :func:`fields_table` renders the
Markdown reference.
"""

from __future__ import annotations

import dataclasses
import typing
from dataclasses import field
from os import PathLike
from typing import Any

from bcead.errors import InputError


def field_(default: Any, doc: str, unit: str = "-", source: str = "", choices: tuple = (),
           low: float | None = None, high: float | None = None) -> Any:
    """A dataclass field with its documentation (``doc``, ``unit``, ``source``) and checks
    (``choices``, bounds ``low``/``high``) in its metadata."""
    meta = {"doc": doc, "unit": unit, "source": source, "choices": choices, "low": low,
            "high": high}
    return field(default=default, metadata=meta)


def fields_table(cls: type, prefix: str = "") -> str:
    """Markdown reference of every field: key, default, unit, meaning, source."""
    head = ["| key | default | unit | meaning | source |", "|---|---|---|---|---|"]
    rows = [] if prefix else head
    hints = typing.get_type_hints(cls)
    for fld in dataclasses.fields(cls):
        key = f"{prefix}{fld.name}"
        if dataclasses.is_dataclass(hints[fld.name]):
            rows.append(fields_table(hints[fld.name], key + "."))
            continue
        m = fld.metadata
        choices = f" ({' / '.join(m['choices'])})" if m["choices"] else ""
        rows.append(f"| `{key}` | `{fld.default!r}` | {m['unit']} | {m['doc']}{choices} | "
                    f"{m['source']} |")
    return "\n".join(rows)


def merge(base: dict, over: dict) -> dict:
    """Recursive dict update: ``over`` wins, nested mappings are merged."""
    out = dict(base)
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merge(out[key], value)
        else:
            out[key] = value
    return out


def build(cls: type, mapping: dict, path: str, source: str | PathLike | None) -> Any:
    """The dataclass ``cls`` from ``mapping``; InputError names the key path under ``path``."""
    hints = typing.get_type_hints(cls)
    names = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(mapping) - set(names))
    if unknown:
        where = f"{path}{unknown[0]}"
        raise InputError(source, f"unknown setting '{where}'; expected one of "
                                 f"{sorted(names)} under '{path.rstrip('.') or '<top>'}'")
    values = {}
    for name, value in mapping.items():
        key, hint = f"{path}{name}", hints[name]
        if dataclasses.is_dataclass(hint):
            if not isinstance(value, dict):
                raise InputError(source, f"setting '{key}' must be a mapping")
            values[name] = build(hint, value, key + ".", source)
        else:
            values[name] = _check(value, hint, names[name].metadata, key, source)
    return cls(**values)


def _check(value: Any, hint: Any, meta: dict, key: str, source: Any) -> Any:
    args = typing.get_args(hint)
    if value is None:
        if type(None) in args:
            return None
        raise InputError(source, f"setting '{key}' may not be null")
    base = next((a for a in args if a is not type(None)), hint) if args and \
        typing.get_origin(hint) is not tuple else hint
    if typing.get_origin(base) is tuple:
        if not isinstance(value, list | tuple) or not all(isinstance(v, str) for v in value):
            raise InputError(source, f"setting '{key}' must be a list of strings, got {value!r}")
        return tuple(value)
    ok = {bool: isinstance(value, bool),
          int: isinstance(value, int) and not isinstance(value, bool),
          float: isinstance(value, int | float) and not isinstance(value, bool),
          str: isinstance(value, str)}[base]
    if not ok:
        raise InputError(source, f"setting '{key}' must be {base.__name__}, got {value!r}")
    value = float(value) if base is float else value
    if meta.get("choices") and value not in meta["choices"]:
        raise InputError(source, f"setting '{key}' must be one of {list(meta['choices'])}, "
                                 f"got {value!r}")
    low, high = meta.get("low"), meta.get("high")
    if (low is not None and value < low) or (high is not None and value > high):
        raise InputError(source, f"setting '{key}' must lie in [{low}, {high}], got {value!r}")
    return value


def to_plain(value: Any) -> Any:
    """Tuples -> lists, recursively (YAML/JSON-ready)."""
    if isinstance(value, dict):
        return {k: to_plain(v) for k, v in value.items()}
    if isinstance(value, tuple):
        return list(value)
    return value
