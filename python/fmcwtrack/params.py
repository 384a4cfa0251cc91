"""Parameter files (TOML) and the frozen, keyword-only parameter dataclasses that mirror the C++
parameter structs.

One parameter file holds every stage, one table each: ``[detect]``, ``[cluster]``, ``[track]``,
``[ego]``. Each stage's dataclass is made by :func:`mirror` from the bound C++ struct: one field
per bound field, with the same name and the C++ default (one source of names and defaults; the
meaning of each field is its one-line comment in the C++ header, gathered into
docs/parameters.md by tools/gen_params_doc.py). Nested C++ structs are bound with flat names,
so a TOML table stays flat. Unknown keys and wrong types are errors that name the file, the
table and the key; renamed keys listed in a class's ``ALIASES`` are still accepted, and a key
listed in its ``REMOVED`` gets a message naming the key that replaced it.
"""

from __future__ import annotations

import dataclasses
import math
import os
import tomllib
from typing import Any

import numpy as np

from .errors import FmcwtrackError

SECTIONS = ("detect", "cluster", "track", "ego")


def toml_value(v) -> str:
    """``v`` (bool, int, float, str, or a list of them) as a TOML value."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {v!r} to TOML")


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
        mod = importlib.import_module(module)
        cls = getattr(mod, name)
        aliases = frozenset(getattr(cls, "ALIASES", {}))
        # ``preset = NAME`` where the table's from_mapping starts from a named constructor
        # (``[track] preset = "paper"``, fmcwtrack.track.PRESETS).
        named = frozenset({"preset"}) if getattr(mod, "PRESETS", None) else frozenset()
        out[section] = frozenset(f.name for f in dataclasses.fields(cls)) | aliases | named
    return out


def unknown_key_message(section: str | None, key: str, known: dict | None = None) -> str:
    """One line for an unknown ``key`` in table ``section``: the table it belongs in, a close
    match, or where the keys are listed."""
    import difflib
    import importlib

    if section in _SECTION_CLASSES:  # a key that was replaced: what to write instead
        module, name = _SECTION_CLASSES[section]
        removed = getattr(getattr(importlib.import_module(module), name), "REMOVED", {})
        if key in removed:
            return f"'{key}' is no longer a key: {removed[key]}"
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


def core_fields(core_type) -> tuple[str, ...]:
    """The bound fields of a C++ params struct (its pybind11 properties), in binding order."""
    return tuple(
        name
        for name, value in vars(core_type).items()
        if isinstance(value, property) and not name.startswith("_")
    )


def _python_default(core, name: str):
    """The C++ default of ``core.name``; a float as the shortest decimal that the C++ field
    reads back unchanged (the decimal the C++ source writes for a float, the value for a
    double)."""
    value = getattr(core, name)
    if isinstance(value, float) and math.isfinite(value):
        short = float(str(np.float32(value)))
        probe = type(core)()
        setattr(probe, name, short)
        if getattr(probe, name) == value:
            return short
    return value


def mirror(*sources, exclude: tuple[str, ...] = ()):
    """Class decorator: makes ``cls`` a frozen, keyword-only dataclass with one field per bound
    field of each source, named as in C++, typed and defaulted by the C++ default.

    A source is a bound C++ struct type (every field) or ``(type, names)`` (those fields only).
    Fields the class body annotates itself are kept as written.
    """

    def wrap(cls):
        own = dict(cls.__dict__.get("__annotations__", {}))
        annotations = {}
        for source in sources:
            core_type, names = source if isinstance(source, tuple) else (source, None)
            core = core_type()
            for name in names if names is not None else core_fields(core_type):
                if name in exclude:
                    continue
                if name in own:  # written in the class body (e.g. an optional): kept, in place
                    annotations[name] = own.pop(name)
                    continue
                value = _python_default(core, name)
                annotations[name] = type(value)
                setattr(cls, name, dataclasses.field(default=value))
        cls.__annotations__ = {**annotations, **own}
        cls.core_sources = tuple(s if isinstance(s, tuple) else (s, None) for s in sources)
        return dataclasses.dataclass(frozen=True, kw_only=True)(cls)

    return wrap


def fill(dc, core_type, names=None):
    """A new bound C++ struct ``core_type`` with the dataclass's value of each of its fields
    (``names``, or every bound field the dataclass has)."""
    obj = core_type()
    own = {f.name for f in dataclasses.fields(dc)}
    for name in names if names is not None else core_fields(core_type):
        if name in own:
            value = getattr(dc, name)
            try:
                setattr(obj, name, value)
            except (TypeError, OverflowError):
                raise FmcwtrackError(f"{name}: {value!r} is out of range") from None
    return obj


def from_mapping(cls, mapping: dict[str, Any] | None, where: str = "parameters"):
    """Builds dataclass ``cls`` from a mapping, naming ``where`` and the key on any error."""
    mapping = dict(mapping or {})
    for old, new in getattr(cls, "ALIASES", {}).items():
        if old in mapping:
            if new in mapping:
                raise FmcwtrackError(f"{where}: '{old}' and '{new}' are the same key; give one")
            mapping[new] = mapping.pop(old)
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
