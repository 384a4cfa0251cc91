"""Parameter files (TOML) and frozen, keyword-only parameter dataclasses.

One parameter file holds every stage, one table each: ``[detect]``, ``[cluster]``, ``[track]``,
``[ego]``. Each stage's Python dataclass takes its defaults from the C++ struct (one source of
defaults) and converts to it with ``to_core()``. Unknown keys and wrong types are errors that
name the file, the table and the key.
"""

from __future__ import annotations

import dataclasses
import os
import tomllib
from typing import Any

from .errors import FmcwtrackError

SECTIONS = ("detect", "cluster", "track", "ego")


def load_params_file(path: str | os.PathLike | None) -> dict[str, dict[str, Any]]:
    """Reads a TOML parameter file into {section: {key: value}}; None gives {}."""
    if path is None:
        return {}
    try:
        with open(path, "rb") as f:
            data = tomllib.load(f)
    except OSError as e:
        raise FmcwtrackError(f"{path}: cannot read parameter file: {e.strerror or e}") from None
    except tomllib.TOMLDecodeError as e:
        raise FmcwtrackError(f"{path}: malformed TOML: {e}") from None
    except UnicodeDecodeError as e:
        raise FmcwtrackError(f"{path}: not a UTF-8 text file (byte {e.start})") from None
    for key, value in data.items():
        if key not in SECTIONS:
            raise FmcwtrackError(f"{path}: unknown table [{key}] (known: {', '.join(SECTIONS)})")
        if not isinstance(value, dict):
            raise FmcwtrackError(f"{path}: '{key}' must be a table [{key}]")
    return data


def from_mapping(cls, mapping: dict[str, Any] | None, where: str = "parameters"):
    """Builds dataclass ``cls`` from a mapping, naming ``where`` and the key on any error."""
    mapping = dict(mapping or {})
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(mapping) - set(fields))
    if unknown:
        raise FmcwtrackError(
            f"{where}: unknown key '{unknown[0]}' (known: {', '.join(sorted(fields))})"
        )
    defaults = cls()
    kwargs = {}
    for key, value in mapping.items():
        default = getattr(defaults, key)
        kwargs[key] = _coerce(value, default, f"{where}: {key}")
    return cls(**kwargs)


def _coerce(value, default, where):
    if default is None:  # an optional number (None: the stage's own default)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise FmcwtrackError(f"{where}: expected a number, got {value!r}")
        return float(value)
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise FmcwtrackError(f"{where}: expected true or false, got {value!r}")
        return value
    if isinstance(default, int):
        if isinstance(value, bool) or not isinstance(value, int):
            raise FmcwtrackError(f"{where}: expected an integer, got {value!r}")
        return value
    if isinstance(default, float):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise FmcwtrackError(f"{where}: expected a number, got {value!r}")
        return float(value)
    if isinstance(default, str):
        if not isinstance(value, str):
            raise FmcwtrackError(f"{where}: expected a string, got {value!r}")
        return value
    if isinstance(default, tuple):
        if not isinstance(value, (list, tuple)):
            raise FmcwtrackError(f"{where}: expected a list, got {value!r}")
        return tuple(value)
    return value


def core_defaults(core_struct) -> dict[str, Any]:
    """The default value of every bound field of a C++ params struct instance."""
    out = {}
    for name in dir(core_struct):
        if name.startswith("_"):
            continue
        value = getattr(core_struct, name)
        if isinstance(value, (bool, int, float, str)):
            out[name] = value
    return out


def to_core(dc, core_type):
    """Copies the dataclass's fields onto a new instance of the bound C++ struct ``core_type``."""
    obj = core_type()
    for f in dataclasses.fields(dc):
        if hasattr(obj, f.name):
            setattr(obj, f.name, getattr(dc, f.name))
    return obj
