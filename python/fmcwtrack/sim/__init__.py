"""Scenario simulation: raw ADC cubes (sim.adc) and point-level streams, with ground truth."""

from __future__ import annotations

from .library import GROUPS, expand, load_scenario, names
from .output import adc_cubes, write_run
from .points import SCATTERER_DTYPE, SimResult, map_gain_db, processing_gain_db, simulate_points
from .scenario import (
    CLASSES,
    DetectionSpec,
    EgoSpec,
    NoiseSpec,
    ObjectSpec,
    Scenario,
    load_scenario_file,
    radar_for_board,
    radar_to_ti_cfg,
    scenario_from_mapping,
    scenario_to_toml,
)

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
    "map_gain_db",
    "processing_gain_db",
    "radar_for_board",
    "radar_to_ti_cfg",
    "scenario_from_mapping",
    "scenario_to_toml",
    "simulate_points",
    "adc_cubes",
    "write_run",
]
