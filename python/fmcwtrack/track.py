"""Tracking: the paper's weighted-feature-similarity tracker (eqs. 2-10, Algorithm 2).

The algorithm lives in C++ (``cpp/include/fmcwtrack/track/``); this module is the thin Python
layer: :class:`TrackParams` (a frozen, keyword-only dataclass whose defaults come from the bound
C++ struct, loadable from the ``[track]`` table of a parameter file) and :class:`Tracker`, one
call per frame, arrays in, a structured array in the tracks schema out.
"""

from __future__ import annotations

import dataclasses
import math
import os
from typing import Any

import numpy as np

from . import _core
from .ego import EgoParams
from .errors import FmcwtrackError
from .io import schema
from .params import fill, from_mapping, load_params_file, mirror

WEIGHTS = ("w_distance", "w_velocity", "w_area", "w_overlap", "w_amplitude")
ASSOCIATORS = ("weighted_similarity", "mahalanobis_gnn")
SOLVERS = ("optimal", "greedy")
#: ``[track] preset = NAME``: the TrackParams constructor each name starts from.
PRESETS = {"paper": "paper"}
#: Reasons reported by :meth:`Tracker.diagnostics` (C++ MatchReason, by value).
MATCH_REASONS = (
    "matched",
    "no_candidate",
    "lost_conflict",
    "birth_suppressed",
    "capacity",
    "merged_fragment",
)

#: Columns of the (n, 12) cluster-feature arrays the core takes (ClusterFeatures order), and the
#: names accepted for each in a structured array (first match wins).
FEATURE_COLUMNS = (
    ("px_m", "px", "x"),
    ("py_m", "py", "y"),
    ("vr_mps", "vr", "velocity"),
    ("area_m2", "area"),
    ("amplitude_db", "amplitude"),
    ("bx_max_m", "bx_max", "xmax"),
    ("bx_min_m", "bx_min", "xmin"),
    ("by_max_m", "by_max", "ymax"),
    ("by_min_m", "by_min", "ymin"),
    ("count",),
    ("range_m", "range"),
    ("azimuth_rad", "azimuth"),
)


@mirror(_core.TrackerParams, (_core.TrackerCapacity, ("max_tracks", "max_clusters")))
class TrackParams:
    """Every tunable of the tracker, and its capacity (sizes fixed when the tracker is built):
    names and defaults are the C++ ``TrackerParams`` and ``TrackerCapacity``
    (``cpp/include/fmcwtrack/track/tracker_params.hpp``; units in the names; docs/parameters.md).
    """

    #: Keys that counted frames, replaced by time constants in seconds (a preset then means the
    #: same at any frame rate): the message says what to write instead.
    REMOVED = {
        "delete_misses": "deletion counts seconds now: write max_coast_s = K / frame rate "
        "(K = 6 frames at 20 Hz is max_coast_s = 0.3)",
        "amplitude_alpha": "the amplitude smoothing is a time constant now: write "
        "amplitude_tau_s = -T / ln(1 - alpha) for frame period T (alpha 0.3 at 20 Hz is "
        "amplitude_tau_s = 0.14018366)",
    }

    def __post_init__(self):
        weights = {k: getattr(self, k) for k in WEIGHTS}
        for k, v in weights.items():
            if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
                raise FmcwtrackError(f"TrackParams: {k} = {v!r}: must be a finite number")
            if v < 0:
                raise FmcwtrackError(f"TrackParams: {k} = {v!r}: weights must be >= 0")
        total = sum(weights.values())
        if abs(total - 1.0) > 1e-4:
            listed = ", ".join(f"{k}={v:g}" for k, v in weights.items())
            raise FmcwtrackError(f"TrackParams: weights must sum to 1, got {total:g} ({listed})")
        if self.associator not in ASSOCIATORS:
            raise FmcwtrackError(
                f"TrackParams: associator = {self.associator!r}: must be one of "
                f"{', '.join(ASSOCIATORS)}"
            )
        if self.solver not in SOLVERS:
            raise FmcwtrackError(
                f"TrackParams: solver = {self.solver!r}: must be one of {', '.join(SOLVERS)}"
            )
        for k in ("max_tracks", "max_clusters"):
            v = getattr(self, k)
            if not isinstance(v, int) or isinstance(v, bool) or v < 1:
                raise FmcwtrackError(f"TrackParams: {k} = {v!r}: must be an integer >= 1")
        core = self._core_params()
        try:
            core.validate()
        except _core.StatusError as e:
            field = str(e).split(": ")[1] if ": " in str(e) else ""
            value = f" = {getattr(self, field)!r}" if hasattr(self, field) else ""
            raise FmcwtrackError(f"TrackParams: {field}{value}: {str(e).split(': ')[-1]}") from None

    def _core_params(self) -> Any:
        return fill(self, _core.TrackerParams)

    def to_core(self, diagnostics: bool = False) -> tuple[Any, Any]:
        """(TrackerCapacity, TrackerParams) for the C++ tracker."""
        cap = fill(self, _core.TrackerCapacity, ("max_tracks", "max_clusters"))
        cap.diagnostics = diagnostics
        return cap, self._core_params()

    @classmethod
    def paper(cls, **overrides) -> TrackParams:
        """The paper's Algorithm 2 alone (C++ ``TrackerParams::paper()``): the defaults with every
        extended-object rule disabled; keyword arguments override fields."""
        core = _core.TrackerParams.paper()
        names = [f.name for f in dataclasses.fields(cls) if f.name.endswith("_enabled")]
        flags = {name: getattr(core, name) for name in names}
        return cls(**{**flags, **overrides})

    @classmethod
    def from_mapping(cls, mapping: dict[str, Any] | None, where: str = "[track]") -> TrackParams:
        """From a ``[track]`` table; ``preset = "paper"`` starts from :meth:`paper`, the other
        keys override it."""
        mapping = dict(mapping or {})
        if "preset" not in mapping:
            return from_mapping(cls, mapping, where)
        preset = mapping.pop("preset")
        if preset not in PRESETS:
            raise FmcwtrackError(
                f"{where}: preset = {preset!r}: must be one of {', '.join(sorted(PRESETS))}"
            )
        keys = from_mapping(cls, mapping, where)  # types and values checked, named
        return getattr(cls, PRESETS[preset])(**{k: getattr(keys, k) for k in mapping})

    @classmethod
    def from_file(cls, path: str | os.PathLike | None) -> TrackParams:
        """The ``[track]`` table of a TOML parameter file (defaults when absent)."""
        return cls.from_mapping(load_params_file(path).get("track"), f"{path}: [track]")


def features_array(features) -> np.ndarray:
    """Cluster features as the core's (n, 12) float64 array (see FEATURE_COLUMNS).

    Takes an (n, 12) array, or a structured array / dict of arrays with the names of
    FEATURE_COLUMNS. ``count``, ``range`` and ``azimuth`` may be absent (range and azimuth are
    recomputed from the centroid in C++ anyway); ``area`` defaults to the box area.
    """
    if isinstance(features, np.ndarray) and features.dtype.names is None:
        arr = np.asarray(features, dtype=np.float64)
        if arr.ndim == 1 and arr.size == 0:
            arr = arr.reshape(0, 12)
        if arr.ndim != 2 or arr.shape[1] != 12:
            raise FmcwtrackError(f"features: expected an (n, 12) array, got shape {arr.shape}")
        return np.ascontiguousarray(arr)
    names = features.dtype.names if isinstance(features, np.ndarray) else tuple(features)
    cols = []
    for aliases in FEATURE_COLUMNS:
        name = next((a for a in aliases if a in names), None)
        cols.append(None if name is None else np.asarray(features[name], dtype=np.float64))
    n = next((len(c) for c in cols if c is not None), 0)
    required = (0, 1, 2, 4, 5, 6, 7, 8)
    for i in required:
        if cols[i] is None:
            raise FmcwtrackError(f"features: missing field '{FEATURE_COLUMNS[i][0]}'")
    if cols[3] is None:
        cols[3] = np.maximum(cols[5] - cols[6], 0) * np.maximum(cols[7] - cols[8], 0)
    if cols[9] is None:
        cols[9] = np.ones(n)
    if cols[10] is None:
        cols[10] = np.hypot(cols[0], cols[1])
    if cols[11] is None:
        cols[11] = np.arctan2(cols[0], cols[1])
    return np.ascontiguousarray(np.stack(cols, axis=1)) if n else np.zeros((0, 12))


def _plot_columns(points) -> tuple[np.ndarray, ...]:
    names = getattr(getattr(points, "dtype", None), "names", None)
    if names is None and isinstance(points, dict):
        names = tuple(points)
    if names is None:
        raise FmcwtrackError(
            "detections: expected a structured array or a dict with x, y, velocity, amplitude"
        )
    cols = []
    for name in ("x", "y", "velocity", "amplitude"):
        if name not in names:
            raise FmcwtrackError(f"detections: missing field '{name}'")
        col = np.ascontiguousarray(np.asarray(points[name], dtype=np.float32).reshape(-1))
        cols.append(col)
    if len({c.size for c in cols}) != 1:
        raise FmcwtrackError("detections: fields x, y, velocity, amplitude differ in length")
    return tuple(cols)


def _ego_tuple(ego) -> tuple[float, float, float] | None:
    if ego is None:
        return None
    if isinstance(ego, np.ndarray) and ego.dtype.names:
        ego = ego.reshape(-1)[0]
    if isinstance(ego, (np.void, dict)) or hasattr(ego, "dtype"):
        try:
            vals = (float(ego["vx"]), float(ego["vy"]), float(ego["yaw_rate"]))
        except (KeyError, ValueError, IndexError):
            raise FmcwtrackError("ego: needs fields vx, vy, yaw_rate") from None
    else:
        vals = tuple(float(v) for v in ego)
        if len(vals) != 3:
            raise FmcwtrackError("ego: expected (vx, vy, yaw_rate)")
    for name, v in zip(("vx", "vy", "yaw_rate"), vals, strict=True):
        if not math.isfinite(v):
            raise FmcwtrackError(f"ego: {name} = {v!r} is not finite")
    return vals


class Tracker:
    """The tracker over a stream of frames.

    ``step(detections, time, ego=None)`` clusters one frame of detections (in C++) and tracks;
    ``step_clusters(features, time, ego=None)`` tracks already-clustered features. Both return a
    structured array of ``schema.TRACKS_DTYPE`` (confirmed and coasting tracks; tentative ones
    too with ``include_tentative=True``), ordered by track id. The full state of every live track
    (including covariance, age, hits, misses) of the last frame is in :attr:`last`.
    """

    def __init__(
        self,
        params: TrackParams | None = None,
        cluster_params=None,
        *,
        include_tentative: bool = False,
        diagnostics: bool = False,
        ego_params=None,
    ):
        self.params = params if params is not None else TrackParams()
        if not isinstance(self.params, TrackParams):
            raise FmcwtrackError("Tracker: params must be a TrackParams")
        self.cluster_params = cluster_params
        self.include_tentative = include_tentative
        if cluster_params is not None and not hasattr(cluster_params, "to_core"):
            raise FmcwtrackError("Tracker: cluster_params must be a ClusterParams")
        self._diagnostics = diagnostics
        self._frame = 0
        self.last: dict[str, np.ndarray] = {}
        # Moving radar (fmcwtrack.ego, docs/ego.md): the chain's ego-motion stage is on once ego
        # motion is given to step() or ego_params is set; without ego motion it equals the
        # static path.
        self.ego_params = ego_params
        self._core = self._chain(None, 1024)

    def _chain(self, ego_params, max_plots: int):
        """The C++ PerceptionChain: [ego motion ->] clustering -> tracking."""
        cap, core = self.params.to_core(self._diagnostics and ego_params is None)
        cp = self.cluster_params.to_core() if self.cluster_params is not None else None
        return _core.PerceptionChain(
            cap,
            core,
            cp if cp is not None else _core.ClusterParams(),
            None if ego_params is None else ego_params.to_core(),
            max_plots,
        )

    def step_clusters(self, features, time: float, ego=None, frame: int | None = None):
        """Tracks one frame of cluster features; returns the tracks of that frame."""
        arr = features_array(features)
        out = self._core.step(arr, float(time), _ego_tuple(ego))
        return self._finish(out, float(time), frame)

    def step(self, detections, time: float, ego=None, frame: int | None = None):
        """Clusters one frame of detections (fields x, y, velocity, amplitude; a structured array
        such as a frame of ``read_detections``, or a dict of arrays) and tracks the clusters,
        in one C++ call. The labels of the plots are in ``last["labels"]``.

        With ``ego`` (vx, vy, yaw_rate) or ``ego_params`` (an ``fmcwtrack.ego.EgoParams``) the
        frame goes through the ego-motion pipeline (docs/ego.md): radial velocities compensated
        before clustering, the filter in the world frame, ``world_x, world_y`` from the
        integrated pose, ``vx, vy`` over the ground (radar axes), moving flags from the plots;
        ``last`` then also holds ``plot_moving``, ``compensated_velocity`` and ``ego``."""
        x, y, v, a = _plot_columns(detections)
        if not self._core.ego_motion and (ego is not None or self.ego_params is not None):
            self._start_ego(len(x))
        out = self._core.step_plots(x, y, v, a, float(time), _ego_tuple(ego))
        return self._finish(out, float(time), frame)

    def _start_ego(self, n: int) -> None:
        if self._frame > 0:
            raise FmcwtrackError(
                "Tracker.step: ego motion given after frames without it; build the Tracker "
                "with ego_params=EgoParams() to track a moving radar from its first frame"
            )
        ep = self.ego_params if self.ego_params is not None else EgoParams()
        self._core = self._chain(ep, max(4096, 2 * n))

    def diagnostics(self) -> dict[str, np.ndarray]:
        """Similarity split by term for the last frame (rows: tracks before births)."""
        if self._core.ego_motion:
            raise FmcwtrackError("Tracker.diagnostics: not available on the ego-motion path")
        return self._core.diagnostics()

    def _finish(self, out: dict, time: float, frame: int | None) -> np.ndarray:
        self.last = out
        fr = self._frame if frame is None else int(frame)
        self._frame = fr + 1
        keep = np.ones(len(out["id"]), bool) if self.include_tentative else out["status"] != 0
        return tracks_array(out, keep, fr, time)


def tracks_array(out: dict, keep: np.ndarray, frame: int, time: float) -> np.ndarray:
    """The tracks-schema rows of a core step result."""
    st = out["state"][keep]
    rows = np.zeros(int(keep.sum()), dtype=schema.TRACKS_DTYPE)
    rows["frame"] = frame
    rows["time"] = time
    rows["track_id"] = out["id"][keep].astype(np.int64)
    rows["status"] = np.asarray(schema.TRACK_STATUSES)[out["status"][keep]]
    rows["moving"] = out["moving"][keep]
    rows["motion"] = np.asarray(schema.TRACK_MOTIONS)[out["motion"][keep]]
    rows["x"], rows["y"], rows["vx"], rows["vy"] = st[:, 0], st[:, 1], st[:, 2], st[:, 3]
    rows["xmax"], rows["xmin"], rows["ymax"], rows["ymin"] = st[:, 4], st[:, 5], st[:, 6], st[:, 7]
    rows["world_x"] = out["world"][keep, 0]
    rows["world_y"] = out["world"][keep, 1]
    return rows


__all__ = ["TrackParams", "Tracker", "features_array", "tracks_array"]
