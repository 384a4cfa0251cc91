"""Named parameter presets: parameter files shipped with the package.

A preset is a TOML parameter file like any ``--params`` file (tables ``[detect]``,
``[cluster]``, ``[track]``, ``[ego]``), stored as ``fmcwtrack/presets/<name>.toml``. A preset
changes nothing by itself: the defaults stay the C++ defaults; ``--preset NAME`` starts from the
preset's values and ``--params P.toml`` overrides them key by key on top.

- ``indoor-people``: people walking indoors, seen by a TI IWR6843 people-counting point cloud
  (``fmcwtrack import ti-pc3``), 10 Hz frames. Tuned on the Joybien PC3 recordings
  (docs/real_data.md says how, and on which files).
- ``baseline``: the plain baseline kept beside the defaults in reports (``fmcwtrack report``,
  ``fmcwtrack.eval.motion``): standard DBSCAN (scikit-learn's, eps 1.5 m, MinPts 2), the
  Mahalanobis GNN associator, the constant-velocity Kalman filter and none of the
  extended-object rules (``[track] preset = "paper"``). Not tuned.
"""

from __future__ import annotations

import importlib.resources
import os
from typing import Any

from ..errors import FmcwtrackError
from ..params import load_params_file


def names() -> list[str]:
    """The names of the shipped presets, sorted."""
    root = importlib.resources.files(__name__)
    return sorted(
        p.name[: -len(".toml")]
        for p in root.iterdir()
        if p.name.endswith(".toml") and not p.name.startswith(".")
    )


def describe() -> str:
    """``name: first comment line`` of every preset, for --help."""
    out = []
    root = importlib.resources.files(__name__)
    for n in names():
        first = root.joinpath(f"{n}.toml").read_text(encoding="utf-8").splitlines()
        title = next((ln.lstrip("# ").strip() for ln in first if ln.startswith("#")), "")
        out.append(f"{n} ({title})" if title else n)
    return "; ".join(out)


def load_preset(name: str) -> dict[str, dict[str, Any]]:
    """The tables of preset ``name``; an unknown name is an error listing the known ones."""
    known = names()
    if name not in known:
        raise FmcwtrackError(f"unknown preset '{name}' (known: {', '.join(known) or 'none'})")
    with importlib.resources.as_file(
        importlib.resources.files(__name__).joinpath(f"{name}.toml")
    ) as path:
        return load_params_file(path)


def merge(base: dict, override: dict) -> dict[str, dict[str, Any]]:
    """``override``'s keys on top of ``base``'s, table by table (neither is modified)."""
    out = {k: dict(v) for k, v in base.items()}
    for table, values in override.items():
        out.setdefault(table, {}).update(values)
    return out


def load_params(
    params: str | os.PathLike | None = None, preset: str | None = None
) -> dict[str, dict[str, Any]]:
    """The parameter tables of ``preset`` (if any) with the file ``params`` (if any) on top."""
    base = load_preset(preset) if preset is not None else {}
    return merge(base, load_params_file(params))


def where(params: str | os.PathLike | None, preset: str | None) -> str:
    """How to name the merged parameters in an error message."""
    parts = ([f"preset {preset}"] if preset else []) + ([str(params)] if params else [])
    return " + ".join(parts) or "parameters"


__all__ = ["describe", "load_params", "load_preset", "merge", "names", "where"]
