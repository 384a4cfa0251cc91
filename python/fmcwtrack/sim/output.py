"""Writing a simulated run to a folder: CSVs, the scenario copy and, at the ADC level, a
DCA1000 capture with its TI .cfg."""

from __future__ import annotations

import os

import numpy as np
from numpy.lib import recfunctions as rfn

from ..errors import FmcwtrackError
from ..io.atomic import atomic_write
from .points import SimResult
from .scenario import radar_to_ti_cfg, scenario_to_toml

LEVELS = ("points", "adc")


def _adc_module():
    try:
        from . import adc  # the raw-ADC synthesizer (the detection issue's signal model)
    except ImportError:
        raise FmcwtrackError(
            "adc level needs fmcwtrack.sim.adc (the raw-ADC synthesizer), which is not in this "
            "build; use --level points"
        ) from None
    if not hasattr(adc, "synthesize_cube"):
        raise FmcwtrackError("adc level needs fmcwtrack.sim.adc.synthesize_cube, which is missing")
    return adc


def adc_cubes(result: SimResult, rng: np.random.Generator | None = None, progress=None):
    """Yields one complex64 cube (chirp, rx, sample) per frame from the run's scatterers via
    ``fmcwtrack.sim.adc.synthesize_cube(config, scatterers, noise_std, rng)``; the scatterers
    are a structured array with fields range, velocity, azimuth, amplitude."""
    adc = _adc_module()
    rng = np.random.default_rng(result.seed + 0x5EED) if rng is None else rng
    cfg = result.scenario.radar
    frames = range(result.num_frames)
    if progress is not None:
        frames = progress(frames)
    for k in frames:
        sc = rfn.repack_fields(
            result.frame_scatterers(k)[["range", "velocity", "azimuth", "amplitude"]]
        )
        yield adc.synthesize_cube(cfg, sc, result.adc_noise_std, rng)


def write_run(
    result: SimResult, out_dir: str | os.PathLike, level: str = "points", progress=None
) -> dict:
    """Writes ``truth.csv``, ``ego.csv`` and ``scenario.toml`` (the scenario as run, with its
    seed), plus ``detections.csv`` (points) or ``capture.bin`` and ``radar.cfg`` (adc).
    Returns {name: path} of the files written."""
    from ..io import csv as csvio
    from ..io import write_dca1000

    if level not in LEVELS:
        raise FmcwtrackError(f"level must be one of {', '.join(LEVELS)}, got {level!r}")
    if level == "adc":
        _adc_module()  # fail before writing anything
    out_dir = os.fspath(out_dir)
    if os.path.exists(out_dir) and not os.path.isdir(out_dir):
        raise FmcwtrackError(f"{out_dir}: exists and is not a folder")
    os.makedirs(out_dir, exist_ok=True)
    paths = {}
    scen = result.scenario.with_(seed=result.seed, frames=result.num_frames)
    if level == "points":
        paths["detections"] = os.path.join(out_dir, "detections.csv")
        csvio.write_detections(paths["detections"], result.detections)
    else:
        paths["capture"] = os.path.join(out_dir, "capture.bin")
        paths["cfg"] = os.path.join(out_dir, "radar.cfg")
        write_dca1000(paths["capture"], adc_cubes(result, progress=progress), scen.radar)
        with atomic_write(paths["cfg"]) as f:
            f.write(radar_to_ti_cfg(scen.radar))
    paths["truth"] = os.path.join(out_dir, "truth.csv")
    paths["ego"] = os.path.join(out_dir, "ego.csv")
    paths["scenario"] = os.path.join(out_dir, "scenario.toml")
    csvio.write_truth(paths["truth"], result.truth)
    csvio.write_ego(paths["ego"], result.ego)
    with atomic_write(paths["scenario"]) as f:
        f.write(scenario_to_toml(scen))
    return paths
