"""Ego motion of a moving radar: static/moving separation (eqs. 11-12), ego velocity from the
radar itself (RANSAC + least squares), pose integration into the world frame, and ``ego.csv``
alignment with detection frames.

Thin layer over the C++ core (``cpp/include/fmcwtrack/ego/``): structured arrays in, structured
arrays out, one C++ call per batch of frames. Conventions: ``fmcwtrack.conventions`` (radial
velocity positive receding; ego (vx, vy) is the radar's velocity over the ground in its own frame;
yaw rate positive counter-clockwise; the world frame is the radar frame at the first frame).
Design and measured numbers: ``docs/ego.md``.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from . import _core
from .errors import FmcwtrackError
from .io import schema
from .params import core_defaults, from_mapping

# ---------------------------------------------------------------------------------- parameters


def _f32(value):
    # The C++ fields are float: show their defaults as the decimal the C++ source writes.
    return float(str(np.float32(value))) if isinstance(value, float) else value


_D = {k: _f32(v) for k, v in core_defaults(_core.EgoParams()).items()}


@dataclasses.dataclass(frozen=True, kw_only=True)
class EgoParams:
    """Tunables of the ego-motion stage (the ``[ego]`` table of a parameter file).

    Defaults come from the C++ structs (``_core.EgoParams``); see docs/ego.md for the table.
    """

    delta_v0_mps: float = _D["delta_v0_mps"]
    delta_v_per_speed: float = _D["delta_v_per_speed"]
    delta_v_per_tangential: float = _D["delta_v_per_tangential"]
    delta_v_per_sigma: float = _D["delta_v_per_sigma"]
    ransac_iterations: int = _D["ransac_iterations"]
    ransac_inlier_threshold_mps: float = _D["ransac_inlier_threshold_mps"]
    ransac_min_pair_sine: float = _D["ransac_min_pair_sine"]
    ransac_seed: int = _D["ransac_seed"]
    min_inliers: int = _D["min_inliers"]
    min_inlier_fraction: float = _D["min_inlier_fraction"]
    max_condition: float = _D["max_condition"]
    covariance_sigma_floor_mps: float = _D["covariance_sigma_floor_mps"]
    min_directions: int = _D["min_directions"]
    direction_gap_rad: float = _D["direction_gap_rad"]
    filter_accel_sigma_mps2: float = _D["filter_accel_sigma_mps2"]
    filter_gate: float = _D["filter_gate"]
    filter_max_rejects: int = _D["filter_max_rejects"]
    estimate_from_radar: bool = _D["estimate_from_radar"]
    smooth: bool = _D["smooth"]
    filter_frame: str = _D["filter_frame"]
    moving_min_ego_speed_mps: float = _D["moving_min_ego_speed_mps"]
    claim_margin_m: float = _D["claim_margin_m"]
    moving_alpha: float = _D["moving_alpha"]
    moving_on_fraction: float = _D["moving_on_fraction"]
    moving_off_fraction: float = _D["moving_off_fraction"]
    moving_velocity_alpha: float = _D["moving_velocity_alpha"]
    moving_ground_speed_mps: float = _D["moving_ground_speed_mps"]
    doppler_sigma_mps: float = _D["doppler_sigma_mps"]
    doppler_veto: float = _D["doppler_veto"]
    doppler_veto_moving: float = _D["doppler_veto_moving"]
    activity_alpha: float = _D["activity_alpha"]
    activity_rms_mps: float = _D["activity_rms_mps"]
    activity_min_plots: int = _D["activity_min_plots"]
    activity_latch: bool = _D["activity_latch"]
    moving_velocity_significance: float = _D["moving_velocity_significance"]
    doppler_mean_alpha: float = _D["doppler_mean_alpha"]
    doppler_mean_significance: float = _D["doppler_mean_significance"]
    doppler_mean_min_mps: float = _D["doppler_mean_min_mps"]

    @classmethod
    def from_mapping(cls, mapping: dict[str, Any] | None, where: str = "[ego]") -> EgoParams:
        """From a TOML table; errors name ``where`` and the key. Values are validated."""
        params = from_mapping(cls, mapping, where)
        try:
            params.to_core().validate()
        except _core.StatusError as e:
            raise FmcwtrackError(f"{where}: {e}") from None
        return params

    def to_core(self) -> _core.EgoParams:
        core = _core.EgoParams()
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.name == "ransac_seed" and not 0 <= value < 2**64:
                raise FmcwtrackError("ransac_seed: must be in [0, 2^64)")
            try:
                setattr(core, f.name, value)
            except TypeError:
                raise FmcwtrackError(f"{f.name}: bad value {value!r}") from None
            except _core.StatusError as e:
                raise FmcwtrackError(str(e)) from None
        return core


def _core_params(params: EgoParams | None) -> _core.EgoParams:
    if params is None:
        params = EgoParams()
    if not isinstance(params, EgoParams):
        raise TypeError(f"params must be EgoParams or None, not {type(params).__name__}")
    core = params.to_core()
    core.validate()
    return core


# ---------------------------------------------------------------------------------- inputs


def _field(arr, name, where):
    try:
        col = arr[name]
    except (KeyError, ValueError, IndexError):
        raise FmcwtrackError(f"{where}: missing field '{name}'") from None
    return np.asarray(col)


def _plots(detections, where="detections"):
    """(x, y, velocity, frame, time) as float64/int64 arrays from a structured array or dict."""
    if isinstance(detections, np.ndarray) and detections.dtype.names is None:
        raise FmcwtrackError(f"{where}: expected a structured array or a dict of arrays")
    x = _field(detections, "x", where).astype(np.float64, copy=False).ravel()
    y = _field(detections, "y", where).astype(np.float64, copy=False).ravel()
    v = _field(detections, "velocity", where).astype(np.float64, copy=False).ravel()
    if not (x.shape == y.shape == v.shape):
        raise FmcwtrackError(f"{where}: fields x, y and velocity differ in length")
    names = detections.dtype.names if isinstance(detections, np.ndarray) else tuple(detections)
    if "frame" in names:
        frame = _field(detections, "frame", where).astype(np.int64).ravel()
    else:
        frame = np.zeros(x.shape, np.int64)
    if "time" in names:
        time = _field(detections, "time", where).astype(np.float64).ravel()
    else:
        time = None
    if frame.size and (np.diff(frame) < 0).any():
        i = int(np.flatnonzero(np.diff(frame) < 0)[0]) + 1
        raise FmcwtrackError(f"{where}: row {i + 1}: frames must not decrease")
    return x, y, v, frame, time


def _frames(frame, time):
    """Unique frames, their first-row time (or NaN) and the row offsets of each frame."""
    if frame.size == 0:
        return np.zeros(0, np.int64), np.zeros(0), np.zeros(1, np.int64)
    starts = np.concatenate([[0], np.flatnonzero(np.diff(frame)) + 1])
    offsets = np.concatenate([starts, [frame.size]]).astype(np.int64)
    times = time[starts] if time is not None else np.full(starts.size, np.nan)
    return frame[starts], times, offsets


# ---------------------------------------------------------------------------------- estimation

#: One row per frame of ``estimate_ego_velocity``: the ego schema's columns first (so the result
#: can be written with ``fmcwtrack.io.csv.write_ego``), then the fit's diagnostics.
EGO_ESTIMATE_DTYPE = np.dtype(
    list(schema.EGO_DTYPE.descr)
    + [
        ("valid", np.bool_),  # an ego velocity is available (else vx = vy = 0: static assumed)
        ("unreliable", np.bool_),  # this frame's fit was unreliable (see flags)
        ("flags", np.int64),  # EgoFitFlags bits: 1 too few plots, 2 too few inliers,
        #                       4 low inlier fraction, 8 ill-conditioned (poor azimuth spread),
        #                       16 fewer than min_directions distinct inlier directions
        ("fit_vx", np.float64),  # this frame's own fit, before the filter
        ("fit_vy", np.float64),
        ("inliers", np.int64),
        ("used", np.int64),  # usable plots in the fit
        ("skipped", np.int64),  # non-finite plots or plots at the origin
        ("residual_rms", np.float64),  # RMS of the inliers' residuals (m/s)
        ("condition", np.float64),  # condition number of the inliers' normal matrix
        ("gated", np.bool_),  # the filter rejected this frame's fit (chi-square gate)
    ]
)

FIT_TOO_FEW_PLOTS = 1
FIT_TOO_FEW_INLIERS = 2
FIT_LOW_INLIER_FRACTION = 4
FIT_ILL_CONDITIONED = 8
FIT_FEW_DIRECTIONS = 16


def estimate_ego_velocity(detections, params: EgoParams | None = None) -> np.ndarray:
    """Estimates the radar's velocity over the ground from its detections alone, one record per
    frame present in ``detections`` (a structured array or dict with ``x, y, velocity`` and
    optionally ``frame, time``; frames must not decrease, and without ``frame`` it is one frame).

    Each frame: RANSAC on V_r = -(vx sin az + vy cos az), then least squares on the inliers; with
    ``params.smooth`` (default) a small Kalman filter over frames smooths it (``vx, vy``), while
    ``fit_vx, fit_vy`` are the frame's own fit. Returns an array of ``EGO_ESTIMATE_DTYPE``;
    ``yaw_rate`` is 0 (not observable from the Doppler of one radar).
    """
    core = _core_params(params)
    x, y, v, frame, time = _plots(detections)
    frames, times, offsets = _frames(frame, time)
    if time is None:
        times = np.arange(frames.size, dtype=np.float64)
        if frames.size > 1:
            raise FmcwtrackError("detections: several frames need a 'time' field")
    r = _core.ego_estimate(x, y, v, offsets, times, core)
    out = np.zeros(frames.size, EGO_ESTIMATE_DTYPE)
    out["frame"] = frames
    out["time"] = times if time is not None else 0.0
    for name in EGO_ESTIMATE_DTYPE.names:
        if name in r:
            out[name] = r[name]
    return out


# ---------------------------------------------------------------------------------- separation


def separate_static(detections, ego, params: EgoParams | None = None):
    """Compensates radial velocities for the radar's motion and classifies plots moving (eq. 12).

    ``ego`` is either one ego motion for all detections (a record, mapping or structured array
    of one row with ``vx, vy``; a static radar is ``{"vx": 0, "vy": 0}``), or an array of ego rows
    with ``frame`` (the ego.csv schema), matched to the detections' frames with ``align_ego``.

    Returns ``(compensated_velocity, moving)``: float64 V_r - V_static per detection and a bool
    mask. Detections with non-finite x, y or velocity keep their velocity and are not moving.
    """
    core = _core_params(params)
    x, y, v, frame, time = _plots(detections)
    frames, times, offsets = _frames(frame, time)
    if isinstance(ego, np.ndarray) and ego.ndim >= 1 and "frame" in (ego.dtype.names or ()):
        det = np.zeros(frames.size, [("frame", np.int64), ("time", np.float64)])
        det["frame"] = frames
        det["time"] = times
        rows = align_ego(ego, det if time is not None else frames)
        evx, evy = rows["vx"], rows["vy"]
    else:
        evx = np.full(frames.size, _scalar(ego, "vx"))
        evy = np.full(frames.size, _scalar(ego, "vy"))
    if not (np.isfinite(evx).all() and np.isfinite(evy).all()):
        raise FmcwtrackError("ego: non-finite velocity (vx, vy)")
    return _core.ego_separate_static(x, y, v, offsets, evx, evy, core)


def _scalar(obj, name):
    try:
        value = getattr(obj, name) if hasattr(obj, name) else obj[name]
    except (KeyError, ValueError, IndexError, TypeError):
        raise FmcwtrackError(f"ego: missing field '{name}'") from None
    arr = np.asarray(value, dtype=np.float64).ravel()
    if arr.size != 1:
        raise FmcwtrackError(f"ego: field '{name}' must be one value for one ego motion")
    if not np.isfinite(arr[0]):
        raise FmcwtrackError(f"ego: field '{name}': non-finite value {arr[0]!r}")
    return float(arr[0])


POSE_DTYPE = np.dtype(
    [
        ("frame", np.int64),
        ("time", np.float64),
        ("x", np.float64),
        ("y", np.float64),
        ("yaw", np.float64),
    ]
)


def integrate_poses(ego_rows) -> np.ndarray:
    """Integrates the radar's pose (x, y, yaw) in the world frame over the ego rows' times.

    ``ego_rows``: the ego.csv schema (``time, vx, vy`` and optionally ``frame, yaw_rate``), in
    time order. The world frame is the radar frame at the first row; each interval uses the mean
    of its two rows' twists, integrated exactly (docs/ego.md). Returns ``POSE_DTYPE`` rows.
    """
    rows = np.asarray(ego_rows)
    names = rows.dtype.names or ()
    for c in ("time", "vx", "vy"):
        if c not in names:
            raise FmcwtrackError(f"ego: missing field '{c}'")
    yaw_rate = rows["yaw_rate"] if "yaw_rate" in names else np.zeros(rows.size)
    _check_finite(rows, ("time", "vx", "vy") + (("yaw_rate",) if "yaw_rate" in names else ()))
    t = rows["time"].astype(np.float64)
    if t.size and (np.diff(t) < 0).any():
        i = int(np.flatnonzero(np.diff(t) < 0)[0]) + 1
        raise FmcwtrackError(f"ego: row {i + 1}: column 'time' goes backwards")
    px, py, yaw = _core.ego_integrate_poses(t, rows["vx"], rows["vy"], yaw_rate)
    out = np.zeros(rows.size, POSE_DTYPE)
    out["frame"] = rows["frame"] if "frame" in names else np.arange(rows.size)
    out["time"] = t
    out["x"], out["y"], out["yaw"] = px, py, yaw
    return out


def to_world(x, y, poses):
    """Radar-frame points -> world frame. ``poses``: one POSE_DTYPE row, or one per point."""
    x, y, px, py, pyaw = _broadcast_pose(x, y, poses)
    return _core.ego_to_world(x, y, px, py, pyaw)


def to_radar(world_x, world_y, poses):
    """World-frame points -> the radar frame at ``poses`` (the inverse of ``to_world``)."""
    x, y, px, py, pyaw = _broadcast_pose(world_x, world_y, poses)
    return _core.ego_to_radar(x, y, px, py, pyaw)


def _broadcast_pose(x, y, poses):
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    poses = np.asarray(poses)
    shape = np.broadcast_shapes(x.shape, y.shape, poses.shape)
    b = [
        np.ascontiguousarray(np.broadcast_to(a, shape), dtype=np.float64).ravel()
        for a in (x, y, poses["x"], poses["y"], poses["yaw"])
    ]
    return tuple(b)


# ---------------------------------------------------------------------------------- ego.csv


def _check_finite(rows, columns):
    for c in columns:
        col = np.asarray(rows[c], dtype=np.float64)
        bad = ~np.isfinite(col)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            frame = f" (frame {int(rows['frame'][i])})" if "frame" in rows.dtype.names else ""
            raise FmcwtrackError(f"ego: row {i + 1}{frame}: column '{c}': non-finite value")


def _list(frames, limit=8):
    frames = [int(f) for f in frames]
    text = ", ".join(str(f) for f in frames[:limit])
    return text + (f" and {len(frames) - limit} more" if len(frames) > limit else "")


def align_ego(ego_rows, frames, *, interpolate: bool = False, time_tolerance_s: float = 1e-3):
    """Matches ego rows (ego.csv schema) to detection frames: one ego row per detection frame.

    ``frames``: the detections (a structured array with ``frame`` and optionally ``time``), or an
    array of frame numbers. Rules (docs/ego.md):

    - A detection frame with its own ego row takes it. When both carry times they must agree
      within ``time_tolerance_s``, else the error names the frames.
    - A detection frame missing from ego.csv is an error naming the frames (the default, as in
      ``fmcwtrack track --ego``), or, with ``interpolate=True`` and lying between two ego rows,
      is interpolated linearly between those neighbours (in time when the detections carry
      times, otherwise in frame number); yaw_rate likewise.
    - A detection frame before the first or after the last ego row is an error naming the frames
      (no extrapolation). Duplicate ego frames and non-finite values are errors.

    Returns an array of ``schema.EGO_DTYPE``, one row per unique detection frame, in order; its
    ``time`` is the detections' time when given.
    """
    rows = np.asarray(ego_rows)
    names = rows.dtype.names or ()
    for c in ("frame", "vx", "vy"):
        if c not in names:
            raise FmcwtrackError(f"ego: missing field '{c}'")
    has_time = "time" in names
    _check_finite(rows, tuple(c for c in ("time", "vx", "vy", "yaw_rate") if c in names))
    ef = rows["frame"].astype(np.int64)
    if ef.size == 0:
        raise FmcwtrackError("ego: no rows")
    order = np.argsort(ef, kind="stable")
    if (np.diff(ef[order]) == 0).any():
        dup = np.unique(ef[order][1:][np.diff(ef[order]) == 0])
        raise FmcwtrackError(f"ego: duplicate rows for frames {_list(dup)}")
    rows = rows[order]
    ef = ef[order]
    et = rows["time"].astype(np.float64) if has_time else None
    if et is not None and (np.diff(et) < 0).any():
        i = int(np.flatnonzero(np.diff(et) < 0)[0]) + 1
        raise FmcwtrackError(f"ego: frame {int(ef[i])}: time goes backwards")
    yaw = rows["yaw_rate"].astype(np.float64) if "yaw_rate" in names else np.zeros(ef.size)

    det = np.asarray(frames)
    if det.dtype.names is not None:
        if "frame" not in det.dtype.names:
            raise FmcwtrackError("detections: missing field 'frame'")
        df = det["frame"].astype(np.int64)
        dt = det["time"].astype(np.float64) if "time" in det.dtype.names else None
    else:
        df = det.astype(np.int64).ravel()
        dt = None
    df, first = np.unique(df, return_index=True)
    dt = dt[first] if dt is not None else None
    if dt is not None and not np.isfinite(dt).all():
        raise FmcwtrackError("detections: non-finite time")

    outside = df[(df < ef[0]) | (df > ef[-1])]
    if outside.size:
        raise FmcwtrackError(
            f"ego: detection frames {_list(outside)} are outside the ego file's frames "
            f"{int(ef[0])}..{int(ef[-1])}"
        )
    pos = np.searchsorted(ef, df)
    exact = ef[np.minimum(pos, ef.size - 1)] == df
    missing = df[~exact]
    if missing.size and not interpolate:
        raise FmcwtrackError(f"ego: no rows for detection frames {_list(missing)}")
    if dt is not None and et is not None and exact.any():
        gap = np.abs(et[pos[exact]] - dt[exact])
        bad = gap > time_tolerance_s
        if bad.any():
            f = df[exact][bad]
            i = int(np.flatnonzero(bad)[0])
            raise FmcwtrackError(
                f"ego: times do not match the detections for frames {_list(f)} (frame "
                f"{int(f[0])}: ego time {et[pos[exact]][i]:.6g} s, detections "
                f"{dt[exact][i]:.6g} s)"
            )

    if dt is not None and et is not None and missing.size:
        # A missing frame's time must lie between its neighbours' (else the files disagree).
        lo = et[pos[~exact] - 1] - time_tolerance_s
        hi = et[pos[~exact]] + time_tolerance_s
        tm = dt[~exact]
        bad = (tm < lo) | (tm > hi)
        if bad.any():
            raise FmcwtrackError(
                f"ego: detection frames {_list(missing[bad])} have times outside those of "
                f"their neighbouring ego rows"
            )
    out = np.zeros(df.size, schema.EGO_DTYPE)
    out["frame"] = df
    if dt is not None and et is not None:
        # Interpolate in time, with the detections' times of the missing frames.
        key_e, key_d = et, dt
    else:
        key_e, key_d = ef.astype(np.float64), df.astype(np.float64)
    for c, col in (("vx", rows["vx"]), ("vy", rows["vy"]), ("yaw_rate", yaw)):
        out[c] = np.interp(key_d, key_e, col.astype(np.float64))
        out[c][exact] = col[pos[exact]]
    if dt is not None:
        out["time"] = dt
    elif et is not None:
        out["time"] = np.interp(df.astype(np.float64), ef.astype(np.float64), et)
    return out


#: A frame fits a moving platform when the moving fit explains this many times the plots that a
#: static radar explains (measured on the simulator: static scenes 0 % of frames at 3, 0-51 %
#: at 1.5; scenes driven at 1-5 m/s 72-100 %).
MOVING_CHECK_RATIO = 3


@dataclasses.dataclass(frozen=True)
class MovingRadarCheck:
    """The outcome of :func:`check_moving_radar`: ``moving`` when most sampled frames fit a
    moving platform; ``frames`` sampled, ``moving_frames`` of them that fit one, and the median
    fitted speed over those (m/s, 0 when none)."""

    moving: bool
    frames: int
    moving_frames: int
    speed_mps: float


def check_moving_radar(
    detections, params: EgoParams | None = None, *, max_frames: int = 64
) -> MovingRadarCheck:
    """Does a detections file look like a recording from a moving radar?

    Up to ``max_frames`` frames, evenly spread over the file, are fitted by the ego-velocity
    estimator (:func:`estimate_ego_velocity` without the filter: RANSAC + least squares of the
    static-scenery Doppler law V_r = -(vx sin az + vy cos az)). A frame fits a moving platform
    when its fit is reliable (``unreliable`` false), the fitted speed is at least
    ``params.moving_min_ego_speed_mps`` (0.5 m/s: the speed from which the tracker treats the
    radar as moving), and the fit's inliers are at least ``MOVING_CHECK_RATIO`` (3) times the
    plots a static radar explains (|V_r| below the same inlier threshold). The radar looks
    moving when more than half of the sampled frames fit one. The comparison with the static
    law, rather than a fixed inlier fraction, is what separates the cases: from a moving radar
    the static scenery is often under half the plots (false alarms and movers), while from a
    static radar a large mover can be fitted by a wrong platform speed, but the static
    scenery at V_r = 0 then explains as many plots.
    """
    base = params if params is not None else EgoParams()
    frames = np.unique(np.asarray(detections["frame"], np.int64))
    if frames.size == 0:
        return MovingRadarCheck(False, 0, 0, 0.0)
    if frames.size > max_frames:
        frames = frames[np.linspace(0, frames.size - 1, max_frames).round().astype(np.int64)]
    rows = detections[np.isin(detections["frame"], frames)]
    fit = estimate_ego_velocity(rows, dataclasses.replace(base, smooth=False))
    speed = np.hypot(fit["fit_vx"], fit["fit_vy"])
    still = np.abs(np.asarray(rows["velocity"], np.float64)) < base.ransac_inlier_threshold_mps
    _, start = np.unique(np.asarray(rows["frame"], np.int64), return_index=True)
    static_fit = np.add.reduceat(still.astype(np.int64), start) if rows.size else np.zeros(0)
    ok = (
        ~fit["unreliable"]
        & (speed >= base.moving_min_ego_speed_mps)
        & (fit["inliers"] >= MOVING_CHECK_RATIO * static_fit)
    )
    n_ok = int(ok.sum())
    return MovingRadarCheck(
        moving=2 * n_ok > fit.size,
        frames=int(fit.size),
        moving_frames=n_ok,
        speed_mps=float(np.median(speed[ok])) if n_ok else 0.0,
    )


__all__ = [
    "EGO_ESTIMATE_DTYPE",
    "POSE_DTYPE",
    "EgoParams",
    "MovingRadarCheck",
    "align_ego",
    "check_moving_radar",
    "estimate_ego_velocity",
    "integrate_poses",
    "separate_static",
    "to_radar",
    "to_world",
]


# ---------------------------------------------------------------------------------- evaluation


def track_simulated_run(run, ego_params: EgoParams | None = None, *, use_ego: bool = True):
    """Tracks a simulated run (``fmcwtrack.sim.simulate_points``) frame by frame with
    ``Tracker(ego_params=...)``, giving it the run's ego motion when ``use_ego`` (else the
    pipeline estimates it from the radar when ``ego_params.estimate_from_radar``). Returns
    ``(rows, lasts)``: per frame the tracker's output rows and a copy of ``Tracker.last``."""
    from .io.csv import frames_of
    from .track import Tracker

    tr = Tracker(ego_params=ego_params if ego_params is not None else EgoParams())
    ego = align_ego(run.ego, run.detections)
    rows, lasts = [], []
    for k, (frame, time, det) in enumerate(frames_of(run.detections)):
        e = (ego["vx"][k], ego["vy"][k], ego["yaw_rate"][k]) if use_ego else None
        rows.append(tr.step(det, time, ego=e, frame=frame))
        lasts.append(dict(tr.last))
    return rows, lasts


def moving_radar_scores(run, rows, lasts) -> dict[str, float]:
    """The acceptance numbers of a moving radar (docs/ego.md) for one tracked simulated run,
    against the simulator's truth (``run.truth``, ``run.detection_source``):

    - ``static_plots_static`` / ``moving_plots_moving`` (and ``<class>_plots_moving`` per
      mover): per-plot rates of the two-stage classification (``Tracker.last["plot_moving"]``);
      the same with the suffix ``_doppler`` for eq. (12) alone (``plot_moving_doppler``);
    - ``static_objects_as_moving_tracks``: tracks reported moving at least once whose object is
      static; a track's object is the one contributing most of its clusters' plots over its life;
    - ``<class>_world_error_m``: mean distance of the mover's tracks (world_x, world_y) to its
      true world position, over ``<class>_track_rows`` rows;
    - ``ego_error_median_mps``: median over frames of |ego used - ego true|.
    """
    from collections import Counter, defaultdict

    from .io.csv import frames_of

    truth, src = run.truth, run.detection_source
    cls = dict(zip(truth["id"].tolist(), truth["class"].tolist(), strict=False))
    moving_ids = sorted(set(truth["id"][truth["moving"] == 1].tolist()))
    static_ids = sorted(set(cls) - set(moving_ids))
    masks = {
        key: np.concatenate([np.asarray(last[key], bool) for last in lasts])
        for key in ("plot_moving", "plot_moving_doppler")
    }
    owner = defaultdict(Counter)
    start = 0
    for (_, _, det), last in zip(frames_of(run.detections), lasts, strict=True):
        s = src[start : start + det.size]
        for tid, c in zip(last["id"].tolist(), last["cluster"].tolist(), strict=True):
            if c >= 0:
                owner[tid][int(np.bincount(s[last["labels"] == c]).argmax())] += 1
        start += det.size
    obj = {t: c.most_common(1)[0][0] for t, c in owner.items()}
    tracks = np.concatenate(rows)
    bad = {
        int(t)
        for t, m in zip(tracks["track_id"], tracks["moving"], strict=True)
        if m and obj.get(int(t)) in static_ids
    }
    is_static, is_moving = np.isin(src, static_ids), np.isin(src, moving_ids)
    out: dict[str, float] = {}
    for key, suffix in (("plot_moving", ""), ("plot_moving_doppler", "_doppler")):
        pm = masks[key]
        out["static_plots_static" + suffix] = float((~pm[is_static]).mean())
        out["moving_plots_moving" + suffix] = float(pm[is_moving].mean())
        for i in moving_ids:
            out[f"{cls[i]}_plots_moving{suffix}"] = float(pm[src == i].mean())
    out["static_objects_as_moving_tracks"] = len(bad)
    track_obj = np.array([obj.get(int(t), -1) for t in tracks["track_id"]])
    for i in moving_ids:
        t = truth[truth["id"] == i]
        sel = tracks[track_obj == i]
        idx = np.searchsorted(t["frame"], sel["frame"])
        ok = (idx < t.size) & (t["frame"][np.minimum(idx, t.size - 1)] == sel["frame"])
        tt = t[idx[ok]]
        err = np.hypot(tt["world_x"] - sel["world_x"][ok], tt["world_y"] - sel["world_y"][ok])
        out[f"{cls[i]}_world_error_m"] = float(err.mean()) if err.size else float("nan")
        out[f"{cls[i]}_track_rows"] = int(err.size)
    ego = align_ego(run.ego, run.detections)
    est = np.array([(s["ego"]["vx"], s["ego"]["vy"]) for s in lasts])
    out["ego_error_median_mps"] = float(
        np.median(np.hypot(est[:, 0] - ego["vx"], est[:, 1] - ego["vy"]))
    )
    return out
