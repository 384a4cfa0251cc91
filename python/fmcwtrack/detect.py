"""The detection front end: raw cube -> structured array of detections (C++ core, bound).

``Detector(config, params)`` is configured once; ``process(cube)`` runs one frame. The stage
functions (``range_doppler``, ``cfar``, ``angle_spectrum``, ``estimate_angles``) run one step on
numpy arrays, for plots and tests. Parameters: ``DetectParams``, whose defaults are those of the
C++ ``DetectorParams`` / ``DetectorCapacity`` structs; see docs/detect.md for the table.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from . import _core
from .errors import FmcwtrackError
from .params import fill, from_mapping, load_params_file, mirror

DETECTION_DTYPE: np.dtype = _core.DETECTION_DTYPE
"""Fields of a detection: range [m], azimuth [rad], x, y [m], velocity [m/s], amplitude [dB],
snr [dB] (float32), range_bin, doppler_bin (signed), angle_bin (int32), elevation [rad, up] and
z [m] (float32; 0 without an elevated antenna row)."""

_CAPACITY_NAMES = ("max_peaks", "max_detections")


@mirror(_core.DetectorParams, (_core.DetectorCapacity, _CAPACITY_NAMES))
class DetectParams:
    """Tunables of the detection chain (frozen, keyword-only): names and defaults are the C++
    ``DetectorParams`` and ``DetectorCapacity`` (``cpp/include/fmcwtrack/detect/``;
    docs/parameters.md). ``DetectParams.from_toml(path)`` reads the ``[detect]`` table."""

    def to_core(self) -> tuple[Any, Any]:
        """(DetectorParams, DetectorCapacity) for the C++ detector."""
        for n in _CAPACITY_NAMES:
            if getattr(self, n) < 1:
                raise FmcwtrackError(f"DetectParams: {n}: must be >= 1")
        return fill(self, _core.DetectorParams), fill(self, _core.DetectorCapacity, _CAPACITY_NAMES)

    @classmethod
    def from_mapping(cls, mapping, where: str = "[detect]"):
        return from_mapping(cls, mapping, where)

    @classmethod
    def from_toml(cls, path: str | os.PathLike):
        data = load_params_file(path)
        return from_mapping(cls, data.get("detect", {}), f"{path}: [detect]")


def _params(params):
    if params is None:
        return DetectParams()
    if isinstance(params, dict):
        return DetectParams.from_mapping(params)
    if not isinstance(params, DetectParams):
        raise TypeError("params must be a DetectParams, a dict or None")
    return params


class Detector:
    """Range/Doppler FFT, CFAR, max pooling, TDM compensation and beamforming, per frame.

    ``process(cube)`` takes a complex64 ``(chirp, rx, sample)`` cube (C-contiguous; other
    layouts are an error) and returns a structured array of ``DETECTION_DTYPE``, strongest cell
    first. ``stats`` describes the last frame (CFAR hits, peaks before and after capacity,
    overflow, non-finite samples). ``range_doppler_map()`` is a read-only zero-copy view of the
    last frame's (range, Doppler) map in dB, valid until the next ``process``.
    """

    def __init__(self, config, params: DetectParams | dict | None = None):
        self.config = config
        self.params = _params(params)
        core, cap = self.params.to_core()
        self._det = _core.Detector(config, core, cap)

    def process(self, cube: np.ndarray) -> np.ndarray:
        if not isinstance(cube, np.ndarray):
            raise TypeError("cube must be a numpy array")
        return self._det.process(cube)

    @property
    def stats(self) -> dict:
        return self._det.stats

    def range_doppler_map(self) -> np.ndarray:
        return self._det.range_doppler_map()

    def power_map(self) -> np.ndarray:
        return self._det.power_map()

    def spectrum(self) -> np.ndarray:
        """Read-only view of the complex (range, element, Doppler) spectrum of the last frame."""
        return self._det.spectrum()

    def cfar_mask(self) -> np.ndarray:
        return self._det.cfar_mask().astype(bool)

    def noise_map(self) -> np.ndarray:
        return self._det.noise_map()

    def sidelobe_envelopes(self) -> tuple:
        """(range, Doppler, angle) worst-case sidelobe envelopes of the windows in use: linear
        power relative to the peak sample, by bin offset 0..n/2 (docs/detect.md)."""
        return self._det.sidelobe_envelopes()

    def reset_dc_calibration(self) -> None:
        """``dc_removal = "calibration"``: forget the DC signature; the next frames measure it."""
        self._det.reset_dc_calibration()


def cfg_processing(path: str | os.PathLike) -> dict:
    """The ``clutterRemoval`` / ``calibDcRangeSig`` commands of a TI .cfg as DetectParams
    fields (only those the file sets): ``static_clutter_removal``; ``dc_removal``
    ("calibration" when enabled), ``dc_near_bins`` = positiveBinIdx + 1, ``dc_far_bins`` =
    -negativeBinIdx, ``dc_calibration_chirps`` = numAvg."""
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            text = f.read()
    except OSError as e:
        raise FmcwtrackError(f"{path}: cannot read config: {e.strerror or e}") from None
    c = _core.parse_ti_cfg_processing(text, os.fspath(path))
    out: dict = {}
    if "clutter_removal" in c:
        out["static_clutter_removal"] = bool(c["clutter_removal"])
    if c.get("calib_dc_enabled"):
        out["dc_removal"] = "calibration"
        out["dc_near_bins"] = int(c["calib_dc_positive_bin"]) + 1
        out["dc_far_bins"] = -int(c["calib_dc_negative_bin"])
        out["dc_calibration_chirps"] = int(c["calib_dc_num_avg"])
    return out


def params_for_run(
    params_path: str | os.PathLike | None = None,
    cfg_path: str | os.PathLike | None = None,
    static_clutter_removal: bool | None = None,
):
    """DetectParams of a command-line run. Precedence: the command-line option
    (``static_clutter_removal`` not None), then keys set in the ``[detect]`` table of
    ``params_path``, then the .cfg's ``clutterRemoval`` / ``calibDcRangeSig``, then defaults."""
    table: dict = {}
    if params_path:
        table = dict(load_params_file(params_path).get("detect", {}))
    merged = dict(cfg_processing(cfg_path)) if cfg_path else {}
    merged.update(table)
    if static_clutter_removal is not None:
        merged["static_clutter_removal"] = bool(static_clutter_removal)
    where = f"{params_path}: [detect]" if params_path else "[detect]"
    return from_mapping(DetectParams, merged, where)


def doppler_bins(loops: int) -> np.ndarray:
    """Signed Doppler bin of each index of the (unshifted) Doppler axis."""
    d = np.arange(loops)
    return np.where(d < loops // 2, d, d - loops)


def angle_grid(params: DetectParams | None = None) -> np.ndarray:
    """sin(azimuth) of each angle bin (array frame, before azimuth_sign)."""
    p = _params(params).angle_bins
    return 2.0 * (np.arange(p) - p // 2) / p


def range_doppler(config, cube: np.ndarray, params: DetectParams | None = None):
    """Steps 1-4 alone: returns (spectrum (range, element, Doppler) complex64, power map dB)."""
    rd = _core.RangeDoppler(config, _params(params).to_core()[0])
    rd.process(cube)
    return np.array(rd.spectrum()), np.array(rd.power_db())


def cfar(power: np.ndarray, elements: int, params: DetectParams | None = None):
    """CFAR alone on a linear (range, Doppler) power map -> (hit mask, noise estimate)."""
    return _core.cfar(np.asarray(power, np.float32), int(elements), _params(params).to_core()[0])


def angle_spectrum(data: np.ndarray, params: DetectParams | None = None) -> np.ndarray:
    """FFT beam power in dB of a snapshot ``(V,)``, or Capon spectrum of a covariance ``(V, V)``,
    on ``angle_grid(params)``."""
    return _core.angle_spectrum(np.asarray(data, np.complex64), _params(params).to_core()[0])


def estimate_angles(data: np.ndarray, params: DetectParams | None = None) -> list:
    """Angle peaks [(sin_az, rel_db, bin)] of a snapshot (FFT) or covariance (Capon)."""
    return _core.estimate_angles(np.asarray(data, np.complex64), _params(params).to_core()[0])


def to_detections_schema(
    d: np.ndarray, frame: int, time: float, amplitude: str = "snr", with_z: bool = False
) -> np.ndarray:
    """One frame of ``Detector.process`` output as rows of the detections CSV schema.

    ``amplitude="snr"`` (default) writes the detection's SNR in dB into the ``amplitude``
    column, so amplitude thresholds downstream (clustering's A_thres, the tracker's S_amp) do
    not depend on receiver gain or ADC scaling; ``"power"`` writes the integrated power in dB.
    ``with_z`` adds the ``z`` column (boards with an elevated antenna row).
    """
    from .io.schema import DETECTIONS_DTYPE, DETECTIONS_Z_DTYPE

    if amplitude not in ("snr", "power"):
        raise FmcwtrackError(f"amplitude must be 'snr' or 'power', not {amplitude!r}")
    out = np.zeros(d.size, DETECTIONS_Z_DTYPE if with_z else DETECTIONS_DTYPE)
    out["frame"] = frame
    out["time"] = time
    for name in ("x", "y", "range", "azimuth", "velocity", *(("z",) if with_z else ())):
        out[name] = d[name]
    out["amplitude"] = d["snr"] if amplitude == "snr" else d["amplitude"]
    return out


__all__ = [
    "cfg_processing",
    "params_for_run",
    "to_detections_schema",
    "DETECTION_DTYPE",
    "DetectParams",
    "Detector",
    "angle_grid",
    "angle_spectrum",
    "cfar",
    "doppler_bins",
    "estimate_angles",
    "range_doppler",
]
