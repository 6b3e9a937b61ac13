"""Documented dataclass fields and their checked mapping I/O (settings and dataset specs).

:func:`field_` attaches unit, meaning, source, choices and bounds to a dataclass field; classes
deriving from :class:`Validated` check those on construction, however they are built (sections
are fields whose type is another documented dataclass). :func:`build` turns a nested mapping
into the nested frozen dataclasses, raising :class:`~bcead.errors.InputError` that names the key
path; :func:`to_mapping` is its inverse; :func:`fields_table` renders the Markdown reference and
:func:`json_schema` the JSON schema of the same fields.

A field type is ``bool``, ``int``, ``float``, ``str``, a tuple of one of them (``tuple[str,
...]`` any length, ``tuple[float, float, float]`` exactly three), another documented dataclass
(a section), any of these ``| None``, or a class with the three hooks ``from_config(value, key,
source)`` (classmethod), ``to_config()`` and ``json_schema()`` (classmethod). Fields without
documentation (plain ``dataclasses.field``) are internal: not read from mappings, not written,
not documented.

Examples
--------
>>> from dataclasses import dataclass
>>> @dataclass(frozen=True)
... class Mask(Validated):
...     deg: float = field_(10.0, "elevation mask", "deg", low=0.0, high=90.0)
>>> build(Mask, {"deg": 15}, "", None)
Mask(deg=15.0)
>>> Mask(deg=95.0)
Traceback (most recent call last):
...
bcead.errors.InputError: <input>: setting 'Mask.deg' must lie in [0.0, 90.0], got 95.0
"""

from __future__ import annotations

import dataclasses
import functools
import json
import re
import types
import typing
from dataclasses import field
from os import PathLike
from typing import Any

from bcead.errors import InputError

MISSING = dataclasses.MISSING
"""Default of a required field."""

_JSON_TYPES = {bool: "boolean", int: "integer", float: "number", str: "string"}


def field_(default: Any, doc: str, unit: str = "-", source: str = "",
           choices: tuple | typing.Callable[[], tuple] = (), low: float | None = None,
           high: float | None = None, pattern: str | None = None) -> Any:
    """A dataclass field with its documentation (``doc``, ``unit``, ``source``) and checks
    (``choices``, a tuple or a function returning one; bounds ``low``/``high``; a regular
    expression ``pattern`` for strings) in its metadata. ``default`` :data:`MISSING` makes the
    field required."""
    meta = {"doc": doc, "unit": unit, "source": source, "choices": choices, "low": low,
            "high": high, "pattern": pattern}
    return field(default=default, metadata=meta)


class Validated:
    """Base of documented dataclasses: every documented field is checked on construction
    (type, choices, bounds; ints in float fields become floats, lists become tuples), so a
    directly built instance is as valid as one read from a file."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        hints = _hints(type(self))
        for fld in documented(type(self)):
            value = getattr(self, fld.name)
            checked = _check(value, hints[fld.name], fld.metadata, f"{name}.{fld.name}", None)
            if checked is not value:
                object.__setattr__(self, fld.name, checked)


@functools.cache
def documented(cls: type) -> tuple[dataclasses.Field, ...]:
    """The fields of ``cls`` that are configuration keys (documented fields and sections)."""
    hints = _hints(cls)
    return tuple(f for f in dataclasses.fields(cls)
                 if "doc" in f.metadata or _is_section(hints[f.name]))


def build(cls: type, mapping: dict, path: str, source: str | PathLike | None,
          **internal: Any) -> Any:
    """The dataclass ``cls`` from ``mapping``; InputError names the key path under ``path``.

    ``internal`` gives values of undocumented fields (not configuration keys).
    """
    if not isinstance(mapping, dict):
        raise InputError(source, f"setting '{path.rstrip('.') or '<top>'}' must be a mapping")
    hints = _hints(cls)
    names = {f.name: f for f in documented(cls)}
    unknown = sorted(set(mapping) - set(names), key=str)
    if unknown:
        where = f"{path}{unknown[0]}"
        raise InputError(source, f"unknown setting '{where}'; expected one of "
                                 f"{sorted(names)} under '{path.rstrip('.') or '<top>'}'")
    values = {name: _parse(value, hints[name], names[name].metadata, f"{path}{name}", source)
              for name, value in mapping.items()}
    missing = [n for n, f in names.items() if n not in values and _required(f)]
    if missing:
        raise InputError(source, f"setting '{path}{missing[0]}' is required")
    return cls(**values, **internal)


def to_mapping(obj: Any) -> dict:
    """The configuration keys of ``obj`` as a plain nested mapping that :func:`build` reads."""
    return {f.name: _plain(getattr(obj, f.name)) for f in documented(type(obj))}


def fields_table(cls: type, prefix: str = "") -> str:
    """Markdown reference of every field: key, default (as JSON / YAML writes it), unit,
    meaning, source."""
    head = ["| key | default | unit | meaning | source |", "|---|---|---|---|---|"]
    rows = [] if prefix else head
    hints = _hints(cls)
    for fld in documented(cls):
        key, hint = f"{prefix}{fld.name}", hints[fld.name]
        if _is_section(hint):
            rows.append(fields_table(_strip_none(hint), key + "."))
            continue
        m = fld.metadata
        choices = _choices(m)
        shown = f" ({' / '.join(map(str, choices))})" if choices else ""
        default = "required" if _required(fld) else \
            f"`{json.dumps(_shown_default(fld, hint))}`"
        rows.append(f"| `{key}` | {default} | {m['unit']} | {m['doc']}{shown} | {m['source']} |")
    return "\n".join(rows)


def json_schema(cls: type) -> dict:
    """JSON schema (draft 2020-12 vocabulary) of the configuration keys of ``cls``."""
    hints = _hints(cls)
    properties, required = {}, []
    for fld in documented(cls):
        hint = hints[fld.name]
        if _is_section(hint):
            properties[fld.name] = {"description": _summary(_strip_none(hint)),
                                    **json_schema(_strip_none(hint)), "default": {}}
            continue
        schema = {"description": _describe(fld.metadata), **_schema(hint, fld.metadata)}
        if _required(fld):
            required.append(fld.name)
        else:
            schema.setdefault("default", _shown_default(fld, hint))
        properties[fld.name] = schema
    out = {"type": "object", "additionalProperties": False}
    if required:
        out["required"] = required
    return {**out, "properties": properties}


def merge(base: dict, over: dict) -> dict:
    """Recursive dict update: ``over`` wins, nested mappings are merged."""
    out = dict(base)
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merge(out[key], value)
        else:
            out[key] = value
    return out


def to_plain(value: Any) -> Any:
    """Tuples -> lists, recursively (YAML/JSON-ready)."""
    if isinstance(value, dict):
        return {k: to_plain(v) for k, v in value.items()}
    if isinstance(value, tuple | list):
        return [to_plain(v) for v in value]
    return value


# --- parsing and checking ----------------------------------------------------------------------


def _parse(value: Any, hint: Any, meta: dict, key: str, source: Any) -> Any:
    """A mapping value (YAML/JSON forms) -> the field's Python value."""
    inner = _strip_none(hint)
    if value is None:
        return _check(value, hint, meta, key, source)
    if _is_section(inner):
        if not isinstance(value, dict):
            raise InputError(source, f"setting '{key}' must be a mapping")
        return build(inner, value, key + ".", source)
    if hasattr(inner, "from_config") and not isinstance(value, inner):
        return inner.from_config(value, key, source)
    elem = _hook_elements(inner)
    if elem is not None and isinstance(value, list | tuple):
        return tuple(v if isinstance(v, elem) else elem.from_config(v, f"{key}[{i}]", source)
                     for i, v in enumerate(value))
    return _check(value, hint, meta, key, source)


def _hook_elements(hint: Any) -> type | None:
    """The element class of ``tuple[C, ...]`` when ``C`` has configuration hooks."""
    args = typing.get_args(hint) if typing.get_origin(hint) is tuple else ()
    return args[0] if args and hasattr(args[0], "from_config") else None


def _check(value: Any, hint: Any, meta: dict, key: str, source: Any) -> Any:
    """``value`` checked against the field's type, choices and bounds (normalised)."""
    if value is None:
        if _nullable(hint):
            return None
        raise InputError(source, f"setting '{key}' may not be null")
    base = _strip_none(hint)
    if dataclasses.is_dataclass(base) or hasattr(base, "from_config"):
        if not isinstance(value, base):
            raise InputError(source, f"setting '{key}' must be a {base.__name__}")
        return value
    if typing.get_origin(base) is tuple:
        return _check_tuple(value, typing.get_args(base), meta, key, source)
    return _check_scalar(value, base, meta, key, source)


def _check_tuple(value: Any, args: tuple, meta: dict, key: str, source: Any) -> tuple:
    variable = len(args) == 2 and args[1] is Ellipsis
    elem = args[0]
    what = _list_name(elem, None if variable else len(args))
    if not isinstance(value, list | tuple) or (not variable and len(value) != len(args)):
        raise InputError(source, f"setting '{key}' must be {what}, got {value!r}")
    if not all(_is_type(v, elem) for v in value):
        raise InputError(source, f"setting '{key}' must be {what}, got {value!r}")
    return tuple(_check_scalar(v, elem, meta, key, source) for v in value)


def _check_scalar(value: Any, base: type, meta: dict, key: str, source: Any) -> Any:
    if not _is_type(value, base):
        raise InputError(source, f"setting '{key}' must be {base.__name__}, got {value!r}")
    if base is float and type(value) is not float:
        value = float(value)
    choices = _choices(meta)
    if choices and value not in choices:
        raise InputError(source, f"setting '{key}' must be one of {list(choices)}, "
                                 f"got {value!r}")
    low, high = meta.get("low"), meta.get("high")
    if (low is not None and value < low) or (high is not None and value > high):
        raise InputError(source, f"setting '{key}' must lie in [{low}, {high}], got {value!r}")
    pattern = meta.get("pattern")
    if pattern and isinstance(value, str) and not re.fullmatch(pattern, value):
        raise InputError(source, f"setting '{key}' must match {pattern}, got {value!r}")
    return value


def _is_type(value: Any, base: type) -> bool:
    if base is bool:
        return isinstance(value, bool)
    if base is int:
        return isinstance(value, int) and not isinstance(value, bool)
    if base is float:
        return isinstance(value, int | float) and not isinstance(value, bool)
    return isinstance(value, base)


def _list_name(elem: type, n: int | None) -> str:
    noun = {str: "strings", float: "numbers", int: "integers", bool: "booleans"}.get(
        elem, f"{elem.__name__} values")
    return f"a list of {noun}" if n is None else f"a list of {n} {noun}"


# --- types, defaults, documentation -------------------------------------------------------------


@functools.cache
def _hints(cls: type) -> dict[str, Any]:
    return typing.get_type_hints(cls)


def _union_args(hint: Any) -> tuple:
    if typing.get_origin(hint) in (typing.Union, types.UnionType):
        return typing.get_args(hint)
    return ()


def _nullable(hint: Any) -> bool:
    return type(None) in _union_args(hint)


def _strip_none(hint: Any) -> Any:
    args = [a for a in _union_args(hint) if a is not type(None)]
    return args[0] if args else hint


@functools.cache
def _is_section(hint: Any) -> bool:
    """A nested dataclass with documented fields (plain nested dataclasses are internal)."""
    base = _strip_none(hint)
    return isinstance(base, type) and dataclasses.is_dataclass(base) and \
        not hasattr(base, "from_config") and \
        any("doc" in f.metadata for f in dataclasses.fields(base))


def _required(fld: dataclasses.Field) -> bool:
    return fld.default is MISSING and fld.default_factory is MISSING


def _default(fld: dataclasses.Field) -> Any:
    return fld.default if fld.default_factory is MISSING else fld.default_factory()


def _shown_default(fld: dataclasses.Field, hint: Any) -> Any:
    """The default as a configuration value (a hook class's schema may give its own, e.g. the
    empty mapping of settings merged over others)."""
    base = _strip_none(hint)
    if hasattr(base, "json_schema") and "default" in base.json_schema():
        return base.json_schema()["default"]
    return _plain(_default(fld))


def _choices(meta: dict) -> tuple:
    choices = meta.get("choices") or ()
    return tuple(choices() if callable(choices) else choices)


def _plain(value: Any) -> Any:
    if dataclasses.is_dataclass(value) and _is_section(type(value)):
        return to_mapping(value)
    if hasattr(value, "to_config"):
        return value.to_config()
    if isinstance(value, tuple | list):
        return [_plain(v) for v in value]
    return value


def _summary(cls: type) -> str:
    return " ".join((cls.__doc__ or cls.__name__).strip().split("\n\n")[0].split())


def _describe(meta: dict) -> str:
    text = meta["doc"]
    if meta.get("unit") not in (None, "", "-"):
        text += f" [{meta['unit']}]"
    if meta.get("source"):
        text += f" (source: {meta['source']})"
    return text


def _schema(hint: Any, meta: dict) -> dict:
    nullable, base = _nullable(hint), _strip_none(hint)
    if _is_section(base):
        schema = json_schema(base)
    elif hasattr(base, "json_schema"):
        schema = base.json_schema()
    elif typing.get_origin(base) is tuple:
        args = typing.get_args(base)
        schema = {"type": "array", "items": _scalar_schema(args[0], meta)}
        if not (len(args) == 2 and args[1] is Ellipsis):
            schema.update(minItems=len(args), maxItems=len(args))
    else:
        schema = _scalar_schema(base, meta)
    if not nullable:
        return schema
    if isinstance(schema.get("type"), str):
        schema["type"] = [schema["type"], "null"]
        if "enum" in schema:
            schema["enum"] = [*schema["enum"], None]
        return schema
    return {"anyOf": [schema, {"type": "null"}]}


def _scalar_schema(base: type, meta: dict) -> dict:
    if hasattr(base, "json_schema"):
        return base.json_schema()
    schema: dict[str, Any] = {"type": _JSON_TYPES[base]}
    if _choices(meta):
        schema["enum"] = list(_choices(meta))
    if meta.get("low") is not None:
        schema["minimum"] = meta["low"]
    if meta.get("high") is not None:
        schema["maximum"] = meta["high"]
    if meta.get("pattern"):
        schema["pattern"] = f"^{meta['pattern']}$"
    return schema


# --- command-line flags from fields ---------------------------------------------------------


def add_flag(parser: Any, cls: type, name: str, flag: str, *, metavar: str | None = None,
             default: Any = None, default_text: str | None = None) -> None:
    """Add ``flag`` to an argparse ``parser`` for the documented field ``name`` of ``cls``: its
    type, choices and bounds are those of the field (a bad value is an argparse error naming
    the flag), its help the field's meaning, unit and default. The flag defaults to
    ``default`` (None: not given, so that a command can lay it over a spec's value);
    ``default_text`` words the default in the help (e.g. ``"the spec's, else 10"``)."""
    fld = {f.name: f for f in documented(cls)}[name]
    meta, hint = fld.metadata, _strip_none(_hints(cls)[name])
    unit = "" if meta.get("unit") in (None, "", "-") else f" [{meta['unit']}]"
    shown = default_text or (default if default is not None else
                             json.dumps(_shown_default(fld, _hints(cls)[name])))
    parser.add_argument(flag, type=_flag_type(hint, meta, flag), choices=_choices(meta) or None,
                        default=default, metavar=metavar,
                        help=f"{meta['doc']}{unit} (default: {shown})")


def _flag_type(hint: Any, meta: dict, flag: str) -> typing.Callable[[str], Any]:
    """argparse ``type`` of a scalar field: the conversion and the field's bounds."""
    import argparse

    kind = hint if hint in (int, float) else str

    def parse(text: str) -> Any:
        try:
            value = kind(text)
        except ValueError:
            what = "an integer" if kind is int else "a number"
            raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None
        low, high = meta.get("low"), meta.get("high")
        if kind is not str and (value != value or (low is not None and value < low)
                                or (high is not None and value > high)):
            bound = f"in [{low:g}, {high:g}]" if low is not None and high is not None else \
                f">= {low:g}" if low is not None else f"<= {high:g}"
            raise argparse.ArgumentTypeError(f"must be {bound}, got {text}")
        return value

    parse.__name__ = kind.__name__  # argparse names the type in its own messages
    return parse
