"""Parameter files (TOML) and frozen, keyword-only parameter dataclasses.

One parameter file holds every stage, one table each: ``[detect]``, ``[cluster]``, ``[track]``,
``[ego]``. Each stage's Python dataclass takes its defaults from the C++ struct (one source of
defaults) and converts to it with ``to_core()``. Unknown keys and wrong types are errors that
name the file, the table and the key.
"""

from __future__ import annotations

import dataclasses
import math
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
    # Every table is checked, whichever command reads the file: a typo in [detect] is an error
    # for `track` as well.
    known = section_keys()
    for section, table in data.items():
        for key in table:
            if key not in known[section]:
                raise FmcwtrackError(f"{path}: [{section}]: {unknown_key_message(section, key)}")
    return data


#: The dataclass that holds each table's keys: (module, class name), imported when needed.
_SECTION_CLASSES = {
    "detect": ("fmcwtrack.detect", "DetectParams"),
    "cluster": ("fmcwtrack.cluster", "ClusterParams"),
    "track": ("fmcwtrack.track", "TrackParams"),
    "ego": ("fmcwtrack.ego", "EgoParams"),
}


def section_keys() -> dict[str, frozenset[str]]:
    """The keys each table of a parameter file accepts."""
    import importlib

    out = {}
    for section, (module, name) in _SECTION_CLASSES.items():
        cls = getattr(importlib.import_module(module), name)
        out[section] = frozenset(f.name for f in dataclasses.fields(cls))
    return out


def unknown_key_message(section: str | None, key: str, known: dict | None = None) -> str:
    """One line for an unknown ``key`` in table ``section``: the table it belongs in, a close
    match, or where the keys are listed."""
    import difflib

    known = section_keys() if known is None else known
    owners = [s for s, keys in known.items() if key in keys and s != section]
    if owners:
        return f"unknown key '{key}': `{key}` belongs in [{owners[0]}]"
    pool = known.get(section, frozenset()) if section else frozenset().union(*known.values())
    close = difflib.get_close_matches(key, sorted(pool), n=1, cutoff=0.6)
    if close:
        return f"unknown key '{key}': did you mean '{close[0]}'?"
    close_any = [
        (s, m[0])
        for s, keys in known.items()
        if s != section and (m := difflib.get_close_matches(key, sorted(keys), n=1, cutoff=0.75))
    ]
    if close_any:
        s, m = close_any[0]
        return f"unknown key '{key}': did you mean '{m}' in [{s}]?"
    return f"unknown key '{key}' ({len(pool)} keys are known; docs/parameters.md lists them)"


def from_mapping(cls, mapping: dict[str, Any] | None, where: str = "parameters"):
    """Builds dataclass ``cls`` from a mapping, naming ``where`` and the key on any error."""
    mapping = dict(mapping or {})
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(mapping) - set(fields))
    if unknown:
        section = next((s for s, (_, n) in _SECTION_CLASSES.items() if n == cls.__name__), None)
        if section is None:
            raise FmcwtrackError(
                f"{where}: unknown key '{unknown[0]}' (known: {', '.join(sorted(fields))})"
            )
        raise FmcwtrackError(f"{where}: {unknown_key_message(section, unknown[0])}")
    defaults = cls()
    kwargs = {}
    for key, value in mapping.items():
        default = getattr(defaults, key)
        kwargs[key] = _coerce(value, default, f"{where}: {key}")
    try:
        return cls(**kwargs)
    except FmcwtrackError as e:
        if str(e).startswith(str(where)):
            raise
        raise FmcwtrackError(f"{where}: {e}") from None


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
        try:
            value = float(value)
        except OverflowError:
            raise FmcwtrackError(f"{where}: must be finite, got {value}") from None
        if not math.isfinite(value) and math.isfinite(default):
            raise FmcwtrackError(f"{where}: must be finite, got {value}")
        return value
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
            value = getattr(dc, f.name)
            try:
                setattr(obj, f.name, value)
            except (TypeError, OverflowError):
                raise FmcwtrackError(f"{f.name}: {value!r} is out of range") from None
    return obj
