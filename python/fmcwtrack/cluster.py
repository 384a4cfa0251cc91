"""Clustering of plots: the paper's Algorithm 1 (a DBSCAN variant) or standard DBSCAN, and the
cluster feature vectors of eq. (1). The algorithm is the C++ core's (``fmcwtrack._core``); this
module only moves arrays in and out, one call per frame.

``cluster_points(points, params)`` takes a structured array or a dict of arrays with fields ``x, y,
velocity, amplitude`` (metres, m/s, dB; extra fields are ignored) and returns ``(labels,
features)``: int32 labels (-1 noise or skipped), and one row of ``FEATURES_DTYPE`` per cluster
(row k describes label k). Rules, defaults and design choices: ``docs/cluster.md`` and
``cpp/include/fmcwtrack/cluster/dbscan.hpp``.
"""

from __future__ import annotations

import dataclasses
import sys
import threading
import types
from collections.abc import Mapping
from typing import Any

import numpy as np

from . import _core
from .errors import FmcwtrackError
from .params import from_mapping, to_core

#: One row per cluster: px, py, vr, area, amplitude, bx_max, bx_min, by_max, by_min (float32,
#: SI units), count (int32), range, azimuth (float32, metres and radians).
FEATURES_DTYPE: np.dtype = _core.cluster_features_dtype()
FEATURE_FIELDS: tuple[str, ...] = FEATURES_DTYPE.names
POINT_FIELDS = ("x", "y", "velocity", "amplitude")

_CORE_DEFAULTS = _core.ClusterParams()
_local = threading.local()


def _default(name: str):
    value = getattr(_CORE_DEFAULTS, name)
    if isinstance(value, float):  # the C++ float, written as its shortest decimal
        return float(str(np.float32(value)))
    return value


@dataclasses.dataclass(frozen=True, kw_only=True)
class ClusterParams:
    """Tunables of the clustering; defaults come from the C++ ``ClusterParams``.

    mode: ``"paper"`` (Algorithm 1) or ``"standard"`` (DBSCAN: gates, amplitude rule and
    min_strong_cluster_size off). gate_reference: ``"reaching"`` or ``"seed"``.
    velocity_scale_s: None (default) is the mode's own, 4 s in paper mode and 0 in standard
    mode, so that ``ClusterParams(mode="standard")`` is scikit-learn's DBSCAN on (x, y); a
    number applies in either mode.
    """

    eps_m: float = _default("eps_m")
    min_pts: int = _default("min_pts")
    amplitude_threshold_db: float = _default("amplitude_threshold_db")
    velocity_threshold_mps: float = _default("velocity_threshold_mps")
    mode: str = _default("mode")
    amplitude_noise_rule: bool = _default("amplitude_noise_rule")
    velocity_gate: bool = _default("velocity_gate")
    amplitude_gate: bool = _default("amplitude_gate")
    gate_reference: str = _default("gate_reference")
    min_strong_cluster_size: int = _default("min_strong_cluster_size")
    velocity_scale_s: float | None = _default("velocity_scale_s")
    min_box_range_m: float = _default("min_box_range_m")
    min_box_azimuth_rad: float = _default("min_box_azimuth_rad")

    def __post_init__(self):
        self.to_core().validate()  # StatusError (a ValueError) naming the field

    def to_core(self) -> _core.ClusterParams:
        return to_core(self, _core.ClusterParams)

    @classmethod
    def from_mapping(cls, mapping: Mapping[str, Any] | None, where: str = "[cluster]"):
        """From a ``[cluster]`` TOML table; errors name ``where`` and the key."""
        try:
            return from_mapping(cls, mapping, where)
        except _core.StatusError as e:
            raise FmcwtrackError(f"{where}: {str(e).removeprefix('ClusterParams: ')}") from None


def _columns(points) -> tuple[np.ndarray, ...]:
    if isinstance(points, np.ndarray) and points.dtype.names is not None:
        have = points.dtype.names
        get = points.__getitem__
    elif isinstance(points, Mapping):
        have = tuple(points.keys())
        get = points.__getitem__
    else:
        raise FmcwtrackError(
            "points: expected a structured array or a dict of arrays with fields "
            "x, y, velocity, amplitude"
        )
    cols = []
    n = None
    for name in POINT_FIELDS:
        if name not in have:
            raise FmcwtrackError(f"points: missing field '{name}' (need {', '.join(POINT_FIELDS)})")
        col = np.asarray(get(name))
        if col.ndim != 1:
            raise FmcwtrackError(f"points: field '{name}' must be 1-D, got shape {col.shape}")
        if n is None:
            n = col.shape[0]
        elif col.shape[0] != n:
            raise FmcwtrackError(
                f"points: field '{name}' has {col.shape[0]} entries, field 'x' has {n}"
            )
        if not (np.issubdtype(col.dtype, np.floating) or np.issubdtype(col.dtype, np.integer)):
            raise FmcwtrackError(f"points: field '{name}' must be numeric, got {col.dtype}")
        cols.append(np.ascontiguousarray(col, dtype=np.float32))
    return tuple(cols)


class Clusterer:
    """A clusterer configured once and fed one frame per ``process()`` call.

    With ``max_plots=None`` the capacity grows to fit each frame (no overflow ever); with a
    fixed ``max_plots`` the core's overflow policy applies: plots beyond the capacity get label
    -1 and ``stats.plot_overflow`` is set. ``max_clusters=None`` means one per plot.
    ``stats`` holds the last frame's ``ClusterStats``. One instance per thread: ``process``
    releases the GIL and reuses the instance's buffers.
    """

    def __init__(
        self,
        params: ClusterParams | None = None,
        *,
        max_plots: int | None = None,
        max_clusters: int | None = None,
    ):
        self.params = params if params is not None else ClusterParams()
        if not isinstance(self.params, ClusterParams):
            raise FmcwtrackError("params: expected fmcwtrack.ClusterParams")
        self._grow = max_plots is None
        self._max_clusters = max_clusters
        self._core_params = self.params.to_core()
        self._impl = None
        self.stats = None
        self._configure(max_plots if max_plots is not None else 1024)

    def _configure(self, max_plots: int):
        clusters = self._max_clusters if self._max_clusters is not None else max_plots
        self._impl = _core.Clusterer(int(max_plots), int(clusters), self._core_params)

    @property
    def max_plots(self) -> int:
        return self._impl.max_plots

    def process(self, points) -> tuple[np.ndarray, np.ndarray]:
        """Clusters one frame: returns (labels int32, features FEATURES_DTYPE)."""
        x, y, v, a = _columns(points)
        if self._grow and x.shape[0] > self._impl.max_plots:
            self._configure(1 << (int(x.shape[0]) - 1).bit_length())
        labels, features, self.stats = self._impl.process(x, y, v, a)
        return labels, features


def cluster_points(points, params: ClusterParams | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Clusters one frame of plots; see the module docstring."""
    x, y, v, a = _columns(points)
    p = params if params is not None else ClusterParams()
    if not isinstance(p, ClusterParams):
        raise FmcwtrackError("params: expected fmcwtrack.ClusterParams")
    # A configured core clusterer is kept per thread and reused while the parameters stay the
    # same and the frame fits, so that a loop of cluster_points() calls does not reallocate.
    cached = getattr(_local, "clusterer", None)
    n = int(x.shape[0])
    if cached is None or cached[0] != p or cached[1].max_plots < n:
        cap = max(1024, 1 << max(n - 1, 0).bit_length())
        cached = (p, _core.Clusterer(cap, cap, p.to_core()))
        _local.clusterer = cached
    labels, features, _ = cached[1].process(x, y, v, a)
    return labels, features


def compute_features(points, labels, params: ClusterParams | None = None) -> np.ndarray:
    """Eq. (1) features of labelled plots (label k >= 0 is cluster k; -1 is ignored)."""
    x, y, v, a = _columns(points)
    labels = np.ascontiguousarray(labels, dtype=np.int32)
    if labels.shape != x.shape:
        raise FmcwtrackError(f"labels: expected shape {x.shape}, got {labels.shape}")
    p = params if params is not None else ClusterParams()
    k = int(labels.max()) + 1 if labels.size else 0
    return _core.compute_cluster_features(
        x, y, v, a, labels, max(k, 0), p.min_box_range_m, p.min_box_azimuth_rad
    )


__all__ = [
    "FEATURES_DTYPE",
    "FEATURE_FIELDS",
    "ClusterParams",
    "Clusterer",
    "cluster_points",
    "compute_features",
]


class _ClusterModule(types.ModuleType):
    """This module, made to answer a call with a pointer to the function."""

    def __call__(self, *args, **kwargs):
        raise TypeError(
            "fmcwtrack.cluster is the clustering module; call "
            "fmcwtrack.cluster_points(points, params) to cluster a frame"
        )


sys.modules[__name__].__class__ = _ClusterModule
