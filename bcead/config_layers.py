"""Which file of a layered workflow configuration holds a key, and config errors in one line.

Snakemake merges the workflow's ``configfile:`` (``config/config.yaml``), then every
``--configfile`` in order, then ``--config KEY=VALUE``; a later layer wins key by key. A bad key
is reported against the layer that holds it (:func:`blame`), so an overlay's typo names the
overlay, and a schema violation is one line, ``<file>: <key path>: <what is wrong>``
(:func:`config_error`), not the schema dump of ``jsonschema``.

Examples
--------
>>> layers = [Layer("config/config.yaml", {"settings": {}, "datasets": {"d": {"kind": "demo"}}}),
...           Layer("my.yaml", {"settings": {"bce": {"max_iteratons": 3}}})]
>>> holder(layers, ["settings", "bce", "max_iteratons"])
'my.yaml'
>>> holder(layers, ["datasets", "d", "settings", "bce", "max_iteratons"])
'my.yaml'
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bcead.errors import InputError

__all__ = ["Layer", "blame", "config_error", "holder", "key_of", "workflow_layers"]

MAX_MESSAGE = 300
"""Longest message kept from a schema violation (instances are cut, never the key)."""

LEADING_KEY = re.compile(r"^((?:datasets|targets|settings|report|compute|fetch|evaluation)\b"
                         r"[\w.\[\]-]*)")
SETTING_KEY = re.compile(r"setting '([^']+)'")
"""The key paths an InputError of :mod:`bcead.fields` or :mod:`bcead.plan` names: a leading
``datasets.<name>...`` and / or a quoted ``setting '<key>'`` (relative to the leading one when it
does not repeat it)."""


@dataclass(frozen=True)
class Layer:
    """One layer of the configuration: its name (a file, or ``--config``) and its content."""

    name: str
    data: Mapping


def _load(path: str | os.PathLike) -> Mapping:
    import yaml

    try:
        with open(path, encoding="utf-8") as handle:
            data = yaml.safe_load(handle)
    except (OSError, yaml.YAMLError):
        return {}
    return data if isinstance(data, Mapping) else {}


def _shown(path: str | os.PathLike) -> str:
    """``path`` relative to the working directory when it lies below it."""
    try:
        return Path(path).resolve().relative_to(Path.cwd().resolve()).as_posix()
    except ValueError:
        return str(path)


def workflow_layers(workflow_file: str, configfiles: Iterable[str | os.PathLike],
                    overrides: Mapping | None = None) -> list[Layer]:
    """The layers Snakemake merged, lowest priority first: ``workflow_file`` (the
    ``configfile:`` directive), each ``--configfile``, the ``--config`` values."""
    layers = [Layer(workflow_file, _load(workflow_file))]
    layers += [Layer(_shown(f), _load(f)) for f in configfiles]
    if overrides:
        layers.append(Layer("--config", dict(overrides)))
    return layers


def _depth(data: Any, keys: Sequence[str]) -> int:
    """How many leading ``keys`` a nested mapping holds."""
    for i, key in enumerate(keys):
        if not isinstance(data, Mapping) or key not in data:
            return i
        data = data[key]
    return len(keys)


def holder(layers: Sequence[Layer], keys: Sequence[str]) -> str:
    """The highest-priority layer holding the key path ``keys`` (a dataset's merged
    ``settings`` are also looked up at the top level), else the one holding most of it."""
    return _holder(layers, keys)[0]


def _holder(layers: Sequence[Layer], keys: Sequence[str]) -> tuple[str, list[str]]:
    """:func:`holder` and the key path found there."""
    keys = [str(k) for k in keys]
    candidates = [keys]
    if len(keys) > 2 and keys[0] == "datasets" and keys[2] == "settings":
        candidates.append(keys[2:])
    for path in candidates:
        for layer in reversed(layers):
            if _depth(layer.data, path) == len(path):
                return layer.name, path
    best = max(reversed(layers), key=lambda layer: _depth(layer.data, keys))
    return best.name, keys


def key_of(message: str) -> list[str]:
    """The key path named by a configuration error message (``[]`` if none)."""
    lead, setting = LEADING_KEY.search(message), SETTING_KEY.search(message)
    text = lead.group(1).rstrip(".:") if lead else ""
    if setting:
        key = setting.group(1)
        text = key if not text or key.startswith(text) else f"{text}.{key}"
    return [part for part in re.split(r"\.|\[\d+\]", text) if part]


def blame(exc: InputError, layers: Sequence[Layer]) -> InputError:
    """``exc`` re-attributed to the layer holding the key it names (unchanged if none).

    Settings errors carry their key prefix in the path (``config/config.yaml:
    datasets.d.settings``); it is kept in the message, as ``settings`` when the key is one of
    the top-level settings merged into the dataset.
    """
    _, sep, prefix = (exc.path or "").partition(": ")
    prefix = prefix if sep else ""
    keys = key_of(f"{prefix}: {exc.message}" if prefix else exc.message)
    if not keys:
        return exc
    name, found = _holder(layers, keys)
    if prefix and found != keys and prefix.startswith("datasets."):
        prefix = "settings"
    return InputError(name, f"{prefix}: {exc.message}" if prefix else exc.message, exc.line)


def _schema_violation(exc: Exception):
    """The jsonschema ValidationError inside a Snakemake validation error, or None."""
    from jsonschema.exceptions import ValidationError

    seen = exc
    while seen is not None:
        if isinstance(seen, ValidationError):
            return seen
        seen = seen.__cause__ or seen.__context__
    return None


def _violation_text(error) -> tuple[list[str], str]:
    """Key path and one-line message of a jsonschema ValidationError."""
    keys = [str(k) for k in error.absolute_path]
    if error.validator == "additionalProperties" and isinstance(error.instance, Mapping):
        allowed = set(error.schema.get("properties", {}))
        extra = sorted(set(error.instance) - allowed, key=str)
        if extra:
            return [*keys, str(extra[0])], (f"unknown key '{extra[0]}'; expected one of "
                                            f"{sorted(allowed)}")
    return keys, _cut(error.message)


def _cut(text: str) -> str:
    """``text`` on one line, at most :data:`MAX_MESSAGE` characters."""
    text = " ".join(text.split())
    return text if len(text) <= MAX_MESSAGE else text[:MAX_MESSAGE] + " ..."


def config_error(exc: Exception, layers: Sequence[Layer]) -> str:
    """One line for a configuration error: a schema violation (from ``snakemake.utils.
    validate``) or an :class:`InputError`, named after the layer that holds the key."""
    if isinstance(exc, InputError):
        return _cut(str(blame(exc, layers)))
    error = _schema_violation(exc)
    if error is None:
        return _cut(str(exc))
    keys, message = _violation_text(error)
    where = ".".join(keys) or "<top>"
    return f"{holder(layers, keys)}: {where}: {message}"
