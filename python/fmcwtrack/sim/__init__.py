"""Scenario simulation: raw ADC cubes (sim.adc) and point-level streams, with ground truth."""

from __future__ import annotations

import os

from .library import GROUPS, expand, names
from .points import SCATTERER_DTYPE, SimResult, processing_gain_db, simulate_points
from .scenario import (
    CLASSES,
    DetectionSpec,
    EgoSpec,
    NoiseSpec,
    ObjectSpec,
    Scenario,
    load_scenario_file,
    radar_to_ti_cfg,
    scenario_from_mapping,
    scenario_to_toml,
)


def load_scenario(name_or_path: str | os.PathLike) -> Scenario:
    """A built-in scenario by name (``A``, ``B-sedan-radial``, ``C``, ``crossing``, ``dense``,
    ``default``; see ``names()``) or a scenario TOML file. Unknown names list the known ones."""
    from . import library

    s = os.fspath(name_or_path)
    if s.endswith(".toml") or os.path.sep in s or os.path.isfile(s):
        return load_scenario_file(s)
    return library.get(s)


__all__ = [
    "CLASSES",
    "GROUPS",
    "SCATTERER_DTYPE",
    "DetectionSpec",
    "EgoSpec",
    "NoiseSpec",
    "ObjectSpec",
    "Scenario",
    "SimResult",
    "expand",
    "load_scenario",
    "load_scenario_file",
    "names",
    "processing_gain_db",
    "radar_to_ti_cfg",
    "scenario_from_mapping",
    "scenario_to_toml",
    "simulate_points",
]
