"""Scenario descriptions: frozen dataclasses, a TOML loader and writer, and trajectories.

A scenario is described in a *scene frame* (x right, y forward, metres; headings in degrees,
counter-clockwise from the scene's +y axis). The radar starts at ``ego.x, ego.y`` with boresight
heading ``ego.heading_deg``; the output *world frame* is the radar frame at the first frame
(``fmcwtrack.conventions``). See docs/sim.md for every key, its default and its unit.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import os
import tomllib
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import FmcwtrackError
from ..params import toml_value as _toml_value

#: Object classes and their default footprint (length along the heading, width across), metres.
CLASS_SIZES: dict[str, tuple[float, float]] = {
    "pedestrian": (0.5, 0.5),
    "bicycle": (1.8, 0.6),
    "sedan": (4.5, 1.8),
    "post": (0.15, 0.15),
    "guard_rail": (20.0, 0.3),
}
CLASSES = tuple(CLASS_SIZES)
#: Classes that may appear as static clutter.
CLUTTER_CLASSES = ("post", "guard_rail", "sedan", "bicycle", "pedestrian")


def _radar_default():
    from ..config import RadarConfig

    return RadarConfig.default()


@dataclass(frozen=True, kw_only=True)
class EgoSpec:
    """The radar's own motion: a start pose in the scene frame, then a constant velocity in its
    own frame (x right, y boresight) and a constant yaw rate (positive counter-clockwise)."""

    x: float = 0.0  # m, start position in the scene frame
    y: float = 0.0  # m
    heading_deg: float = 0.0  # boresight heading, CCW from scene +y
    vx: float = 0.0  # m/s, velocity over ground in the radar's own frame
    vy: float = 0.0  # m/s
    yaw_rate_dps: float = 0.0  # deg/s, positive counter-clockwise
    velocity_noise_mps: float = 0.0  # std of the noise added to ego.csv's vx, vy (odometry)
    yaw_rate_noise_dps: float = 0.0  # std of the noise added to ego.csv's yaw_rate


@dataclass(frozen=True, kw_only=True)
class ObjectSpec:
    """One object: its class, footprint and trajectory in the scene frame.

    The trajectory is one of: a constant velocity from ``position`` at ``start_time``;
    piecewise-linear ``waypoints`` ``(t, x, y)``; or a ``route`` (a polyline of ``(x, y)``
    points, driven from its first point at ``start_time``) with a ``speed_profile`` of
    ``(t, v)`` knots (absolute times in s, speeds in m/s >= 0): the speed ramps linearly between
    knots (constant acceleration: smooth braking, a standstill where it is 0, driving off) and
    stays at the first knot's speed before it and the last knot's after it; the object leaves
    the scene at the route's end. The object exists in [start_time, end_time] (for waypoints:
    by default their first and last times). ``heading_deg`` is the footprint's
    orientation (length axis, CCW from scene +y); None follows the direction of motion (0 when
    static). ``rcs_scale`` multiplies every scatterer's RCS.
    """

    id: int = 0  # 0: assigned automatically (objects first, then clutter, from 1)
    cls: str = "pedestrian"
    length: float | None = None  # m; None: the class default
    width: float | None = None  # m
    position: tuple[float, float] = (0.0, 10.0)  # m, at start_time
    velocity: tuple[float, float] = (0.0, 0.0)  # m/s, scene frame
    waypoints: tuple[tuple[float, float, float], ...] = ()  # (t s, x m, y m)
    route: tuple[tuple[float, float], ...] = ()  # (x m, y m): the path of a speed profile
    speed_profile: tuple[tuple[float, float], ...] = ()  # (t s, v m/s) along the route
    heading_deg: float | None = None
    start_time: float = 0.0  # s
    end_time: float = math.inf  # s
    rcs_scale: float = 1.0

    @property
    def size(self) -> tuple[float, float]:
        dl, dw = CLASS_SIZES[self.cls]
        return (
            self.length if self.length is not None else dl,
            self.width if self.width is not None else dw,
        )

    @property
    def is_static(self) -> bool:
        """True for an object that never moves (a static world object)."""
        if self.route:
            return all(v == 0.0 for _, v in self.speed_profile)
        return not self.waypoints and self.velocity[0] == 0.0 and self.velocity[1] == 0.0

    def time_span(self) -> tuple[float, float]:
        if self.waypoints:
            t0 = self.waypoints[0][0] if self.start_time == 0.0 else self.start_time
            t1 = self.waypoints[-1][0] if math.isinf(self.end_time) else self.end_time
            return max(t0, self.waypoints[0][0]), min(t1, self.waypoints[-1][0])
        return self.start_time, self.end_time


@dataclass(frozen=True, kw_only=True)
class NoiseSpec:
    """Measurement noise of the point level (Gaussian, per detection) and false alarms."""

    range_std_m: float = 0.06
    azimuth_std_deg: float = 1.2
    velocity_std_mps: float = 0.06
    false_alarm_rate: float = 8.0  # mean Poisson false alarms per frame, uniform over the FOV
    position_jitter_m: float = 0.05  # per-frame re-draw of scatterer positions (std)
    rcs_fluctuation: str = "swerling3"  # "swerling1", "swerling3" or "none"


@dataclass(frozen=True, kw_only=True)
class DetectionSpec:
    """The sensor model: field of view, radar equation constant and detection probability.

    SNR_dB = radar_constant_db + 10 log10(RCS) - 40 log10(R): ``radar_constant_db`` is the SNR
    on the detector's range-Doppler map (per virtual element, after the windows, see
    ``points.map_gain_db``) of a 1 m^2 reflector at 1 m: the radar equation of the default
    AWR1642 chirp less ~2 dB losses (docs/sim.md, "Sensitivity"). The detection probability is
    ``pd_max / (1 + exp(-(SNR_dB - snr50_db) / slope_db))``.
    """

    radar_constant_db: float = 80.0
    snr50_db: float = 12.0  # SNR at which Pd = pd_max / 2
    slope_db: float = 1.5  # logistic width
    pd_max: float = 0.99
    fov_azimuth_deg: float = 60.0  # half-width of the azimuth field of view
    min_range_m: float = 0.5
    max_range_m: float = 0.0  # 0: 0.95 x the radar's maximum range
    merge_cells: bool = True  # merge scatterers sharing a range-Doppler-angle resolution cell
    velocity_aliasing: bool = True  # wrap radial velocity into [-v_max, v_max)
    adc_noise_std: float = 32.0  # ADC level: complex noise std per sample, LSB


@dataclass(frozen=True, kw_only=True)
class Scenario:
    """A full simulation description. ``frames`` (if > 0) overrides ``duration_s``; the frame
    period is the radar's. ``runs`` lists the seeds of repeated Monte Carlo runs."""

    name: str = "custom"
    description: str = ""
    radar: Any = field(default_factory=_radar_default)
    duration_s: float = 10.0
    frames: int = 0
    ego: EgoSpec = field(default_factory=EgoSpec)
    objects: tuple[ObjectSpec, ...] = ()
    clutter: tuple[ObjectSpec, ...] = ()
    noise: NoiseSpec = field(default_factory=NoiseSpec)
    detection: DetectionSpec = field(default_factory=DetectionSpec)
    seed: int = 0
    runs: tuple[int, ...] = ()

    def __post_init__(self):
        _validate(self)
        # Assign ids: objects first, then clutter.
        used = {o.id for o in (*self.objects, *self.clutter) if o.id}
        nxt = 1
        fixed = []
        for group in (self.objects, self.clutter):
            out = []
            for o in group:
                if not o.id:
                    while nxt in used:
                        nxt += 1
                    used.add(nxt)
                    o = dataclasses.replace(o, id=nxt)
                out.append(o)
            fixed.append(tuple(out))
        object.__setattr__(self, "objects", fixed[0])
        object.__setattr__(self, "clutter", fixed[1])

    @property
    def frame_period_s(self) -> float:
        return float(self.radar.frame_period_s)

    @property
    def num_frames(self) -> int:
        if self.frames > 0:
            return int(self.frames)
        return max(1, int(round(self.duration_s / self.frame_period_s)))

    @property
    def all_objects(self) -> tuple[ObjectSpec, ...]:
        return (*self.objects, *self.clutter)

    @property
    def max_range_m(self) -> float:
        mr = self.detection.max_range_m
        return float(mr) if mr > 0 else 0.95 * float(self.radar.max_range_m)

    def with_(self, **changes) -> Scenario:
        """A copy with some fields changed (e.g. ``seed=3``, ``frames=40``)."""
        return dataclasses.replace(self, **changes)


def _err(where: str, msg: str) -> FmcwtrackError:
    return FmcwtrackError(f"{where}: {msg}")


def _validate(s: Scenario, where: str = "scenario") -> None:
    if not (s.duration_s > 0 and math.isfinite(s.duration_s)):
        raise _err(f"{where}: duration_s", f"must be a positive number, got {s.duration_s!r}")
    if s.seed < 0 or any(r < 0 for r in s.runs):
        raise _err(f"{where}: seed", "seeds must be >= 0")
    if s.frames < 0:
        raise _err(f"{where}: frames", f"must be >= 0, got {s.frames!r}")
    for table in ("ego", "noise", "detection"):
        spec = getattr(s, table)
        for f in dataclasses.fields(spec):
            v = getattr(spec, f.name)
            if isinstance(v, float) and not math.isfinite(v):
                raise _err(f"{where}: {table}.{f.name}", f"must be finite, got {v!r}")
    n = s.noise
    for k in (
        "range_std_m",
        "azimuth_std_deg",
        "velocity_std_mps",
        "false_alarm_rate",
        "position_jitter_m",
    ):
        v = getattr(n, k)
        if not (v >= 0 and math.isfinite(v)):
            raise _err(f"{where}: noise.{k}", f"must be a finite number >= 0, got {v!r}")
    if n.rcs_fluctuation not in ("swerling1", "swerling3", "none"):
        raise _err(
            f"{where}: noise.rcs_fluctuation",
            f"must be swerling1, swerling3 or none, got {n.rcs_fluctuation!r}",
        )
    d = s.detection
    if not 0 < d.pd_max <= 1:
        raise _err(f"{where}: detection.pd_max", f"must be in (0, 1], got {d.pd_max!r}")
    if not d.slope_db > 0:
        raise _err(f"{where}: detection.slope_db", f"must be > 0, got {d.slope_db!r}")
    if not 0 < d.fov_azimuth_deg <= 90:
        raise _err(
            f"{where}: detection.fov_azimuth_deg", f"must be in (0, 90], got {d.fov_azimuth_deg!r}"
        )
    if d.min_range_m < 0 or d.max_range_m < 0 or (d.max_range_m and d.max_range_m <= d.min_range_m):
        raise _err(
            f"{where}: detection.max_range_m",
            "need 0 <= min_range_m < max_range_m (0 = radar maximum)",
        )
    if not d.adc_noise_std > 0:
        raise _err(f"{where}: detection.adc_noise_std", f"must be > 0, got {d.adc_noise_std!r}")
    for group, objs in (("objects", s.objects), ("clutter", s.clutter)):
        for i, o in enumerate(objs):
            w = f"{where}: {group}[{i}]"
            if o.cls not in CLASS_SIZES:
                raise _err(f"{w}.class", f"unknown class {o.cls!r} (known: {', '.join(CLASSES)})")
            length, width = o.size
            if not (length > 0 and width > 0):
                raise _err(f"{w}.length", f"size must be positive, got {length!r} x {width!r}")
            nums = [*o.position, *o.velocity, *(v for wp in o.waypoints for v in wp)]
            if not all(math.isfinite(v) for v in nums):
                raise _err(f"{w}.position", "positions, velocities and waypoints must be finite")
            if not o.rcs_scale > 0:
                raise _err(f"{w}.rcs_scale", f"must be > 0, got {o.rcs_scale!r}")
            nums += [v for p in (*o.route, *o.speed_profile) for v in p]
            if not all(math.isfinite(v) for v in nums):
                raise _err(f"{w}.route", "routes and speed profiles must be finite")
            if o.route or o.speed_profile:
                _validate_route(o, w)
            if o.waypoints:
                if len(o.waypoints) < 2:
                    raise _err(f"{w}.waypoints", "need at least two (t, x, y) waypoints")
                ts = [wp[0] for wp in o.waypoints]
                if any(b <= a for a, b in zip(ts, ts[1:], strict=False)):
                    raise _err(f"{w}.waypoints", "times must be strictly increasing")
            t0, t1 = o.time_span()
            if not t1 > t0:
                raise _err(f"{w}.end_time", f"must be after start_time ({t0} >= {t1})")
            if group == "clutter" and not o.is_static:
                raise _err(
                    f"{w}.velocity", "clutter must be static (no velocity, waypoints or route)"
                )
    ids = [o.id for o in s.all_objects if o.id]
    if len(ids) != len(set(ids)):
        raise _err(f"{where}: objects.id", "object ids must be unique")


def _validate_route(o: ObjectSpec, w: str) -> None:
    if o.waypoints:
        raise _err(f"{w}.route", "give either waypoints or a route, not both")
    if len(o.route) < 2:
        raise _err(f"{w}.route", "need at least two (x, y) points")
    if not o.speed_profile:
        raise _err(f"{w}.speed_profile", "a route needs a speed profile of (t, v) knots")
    if any(a == b for a, b in zip(o.route, o.route[1:], strict=False)):
        raise _err(f"{w}.route", "consecutive points must differ")
    ts = [k[0] for k in o.speed_profile]
    if any(b <= a for a, b in zip(ts, ts[1:], strict=False)):
        raise _err(f"{w}.speed_profile", "times must be strictly increasing")
    if any(v < 0 for _, v in o.speed_profile):
        raise _err(f"{w}.speed_profile", "speeds must be >= 0")
    if o.velocity != (0.0, 0.0):
        raise _err(f"{w}.velocity", "a route's speed comes from its speed profile")


# ----------------------------------------------------------------------------------------------
# Trajectories (vectorised over frame times)


def route_distance(profile, t: np.ndarray, start_time: float = 0.0):
    """Distance along a route and speed at times ``t`` for a ``speed_profile`` of (t, v) knots:
    the speed is piecewise linear between knots (constant acceleration), constant before the
    first and after the last; the distance is 0 at ``start_time``. Returns (s, v)."""
    k = np.asarray(profile, dtype=float).reshape(-1, 2)
    kt, kv = k[:, 0], k[:, 1]
    # Distance at each knot from the first knot (trapezoids: exact for linear speed).
    ks = np.concatenate([[0.0], np.cumsum(0.5 * (kv[1:] + kv[:-1]) * np.diff(kt))])

    def dist(tt):
        tt = np.asarray(tt, dtype=float)
        seg = np.clip(np.searchsorted(kt, tt, side="right") - 1, 0, len(kt) - 1)
        t0, v0, s0 = kt[seg], kv[seg], ks[seg]
        nxt = np.minimum(seg + 1, len(kt) - 1)
        span = kt[nxt] - t0
        a = np.where(span > 0, (kv[nxt] - v0) / np.where(span > 0, span, 1.0), 0.0)
        before = tt < kt[0]
        dt = tt - t0
        after = (seg == len(kt) - 1) | before
        a = np.where(after, 0.0, a)
        return s0 + v0 * dt + 0.5 * a * dt * dt, v0 + a * dt

    s, v = dist(t)
    s_start, _ = dist(start_time)
    return s - s_start, np.maximum(v, 0.0)


def route_point(route, s: np.ndarray):
    """Position and unit tangent on a polyline ``route`` at arc lengths ``s`` (clamped to the
    route): (x, y, tx, ty, length)."""
    p = np.asarray(route, dtype=float).reshape(-1, 2)
    d = np.diff(p, axis=0)
    seg_len = np.hypot(d[:, 0], d[:, 1])
    cum = np.concatenate([[0.0], np.cumsum(seg_len)])
    total = float(cum[-1])
    sc = np.clip(s, 0.0, total)
    seg = np.clip(np.searchsorted(cum, sc, side="right") - 1, 0, len(seg_len) - 1)
    f = (sc - cum[seg]) / seg_len[seg]
    x = p[seg, 0] + f * d[seg, 0]
    y = p[seg, 1] + f * d[seg, 1]
    return x, y, d[seg, 0] / seg_len[seg], d[seg, 1] / seg_len[seg], total


def rot(heading: np.ndarray):
    """cos, sin of a heading (rad, CCW from +y). Body (x right, y forward) -> scene:
    sx = bx cos h - by sin h, sy = bx sin h + by cos h."""
    return np.cos(heading), np.sin(heading)


def body_to_scene(bx, by, c, s):
    return bx * c - by * s, bx * s + by * c


def scene_to_body(sx, sy, c, s):
    return sx * c + sy * s, -sx * s + sy * c


def ego_poses(ego: EgoSpec, t: np.ndarray):
    """Radar pose and velocity in the scene frame at times ``t``:
    (x, y, heading rad, vx_scene, vy_scene)."""
    h0 = math.radians(ego.heading_deg)
    w = math.radians(ego.yaw_rate_dps)
    h = h0 + w * t
    if abs(w) < 1e-12:
        c0, s0 = math.cos(h0), math.sin(h0)
        ix, iy = c0 * t, s0 * t  # integral of cos h, sin h
    else:
        ix = (np.sin(h) - math.sin(h0)) / w
        iy = -(np.cos(h) - math.cos(h0)) / w
    # integral of R(h) v = [ix, -iy; iy, ix] @ [vx, vy]
    x = ego.x + ix * ego.vx - iy * ego.vy
    y = ego.y + iy * ego.vx + ix * ego.vy
    c, s = rot(h)
    vxs, vys = body_to_scene(ego.vx, ego.vy, c, s)
    return x, y, h, vxs * np.ones_like(t), vys * np.ones_like(t)


def object_states(o: ObjectSpec, t: np.ndarray):
    """Object state at times ``t``: (alive, x, y, vx, vy, heading rad), scene frame."""
    t0, t1 = o.time_span()
    alive = (t >= t0 - 1e-9) & (t <= t1 + 1e-9)
    if o.route:
        dist, speed = route_distance(o.speed_profile, t, o.start_time)
        x, y, tx, ty, total = route_point(o.route, dist)
        alive &= dist <= total + 1e-9  # it leaves at the route's end
        vx, vy = speed * tx, speed * ty
        if o.heading_deg is None:  # the route's direction, also while standing
            return alive, x, y, vx, vy, np.arctan2(-tx, ty)
    elif o.waypoints:
        wp = np.asarray(o.waypoints, dtype=float)
        x = np.interp(t, wp[:, 0], wp[:, 1])
        y = np.interp(t, wp[:, 0], wp[:, 2])
        seg = np.clip(np.searchsorted(wp[:, 0], t, side="right") - 1, 0, len(wp) - 2)
        dt = wp[seg + 1, 0] - wp[seg, 0]
        vx = (wp[seg + 1, 1] - wp[seg, 1]) / dt
        vy = (wp[seg + 1, 2] - wp[seg, 2]) / dt
    else:
        dt = t - o.start_time
        x = o.position[0] + o.velocity[0] * dt
        y = o.position[1] + o.velocity[1] * dt
        vx = np.full_like(t, o.velocity[0])
        vy = np.full_like(t, o.velocity[1])
    if o.heading_deg is not None:
        heading = np.full_like(t, math.radians(o.heading_deg))
    else:
        speed = np.hypot(vx, vy)
        heading = np.where(speed > 1e-9, np.arctan2(-vx, vy), np.nan)
        # Hold the last direction of motion through stops; 0 if never moving.
        idx = np.where(np.isfinite(heading), np.arange(len(t)), -1)
        idx = np.maximum.accumulate(idx)
        first = np.flatnonzero(np.isfinite(heading))
        fill = heading[first[0]] if len(first) else 0.0
        heading = np.where(idx >= 0, heading[np.maximum(idx, 0)], fill)
    return alive, x, y, vx, vy, heading


# ----------------------------------------------------------------------------------------------
# TOML


_TOP_KEYS = {
    "name",
    "description",
    "duration_s",
    "frames",
    "seed",
    "runs",
    "radar",
    "ego",
    "noise",
    "detection",
    "objects",
    "clutter",
}
_RADAR_KEYS = (
    "start_freq_hz",
    "slope_hz_per_s",
    "idle_time_s",
    "adc_start_time_s",
    "ramp_end_time_s",
    "samples_per_chirp",
    "sample_rate_hz",
    "loops_per_frame",
    "tx_order",
    "num_rx",
    "frame_period_s",
    "azimuth_sign",
    "iq_swap",
)


def _check_type(value, default, where):
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise _err(where, f"expected true or false, got {value!r}")
        return value
    if isinstance(default, int) and not isinstance(default, bool):
        if isinstance(value, bool) or not isinstance(value, int):
            raise _err(where, f"expected an integer, got {value!r}")
        return value
    if isinstance(default, float):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise _err(where, f"expected a number, got {value!r}")
        return float(value)
    if isinstance(default, str):
        if not isinstance(value, str):
            raise _err(where, f"expected a string, got {value!r}")
        return value
    return value


def _table(cls, data, where):
    if not isinstance(data, dict):
        raise _err(where, f"must be a table, got {type(data).__name__}")
    fields = [f.name for f in dataclasses.fields(cls)]
    defaults = cls()
    kwargs = {}
    for key, value in data.items():
        if key not in fields:
            raise _err(f"{where}.{key}", f"unknown key (known: {', '.join(fields)})")
        kwargs[key] = _check_type(value, getattr(defaults, key), f"{where}.{key}")
    return cls(**kwargs)


def _pair(value, where):
    if not (
        isinstance(value, (list, tuple))
        and len(value) == 2
        and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
    ):
        raise _err(where, f"expected [x, y] numbers, got {value!r}")
    return (float(value[0]), float(value[1]))


def _object(data, where) -> ObjectSpec:
    if not isinstance(data, dict):
        raise _err(where, "must be a table")
    data = dict(data)
    if "class" not in data:
        raise _err(f"{where}.class", f"missing (one of: {', '.join(CLASSES)})")
    kwargs: dict[str, Any] = {"cls": data.pop("class")}
    if not isinstance(kwargs["cls"], str) or kwargs["cls"] not in CLASS_SIZES:
        raise _err(
            f"{where}.class", f"unknown class {kwargs['cls']!r} (known: {', '.join(CLASSES)})"
        )
    if "size" in data:
        sz = _pair(data.pop("size"), f"{where}.size")
        kwargs["length"], kwargs["width"] = sz
    for k in ("position", "velocity"):
        if k in data:
            kwargs[k] = _pair(data.pop(k), f"{where}.{k}")
    if "waypoints" in data:
        wps = data.pop("waypoints")
        if not isinstance(wps, list):
            raise _err(f"{where}.waypoints", "expected a list of [t, x, y]")
        out = []
        for j, wp in enumerate(wps):
            if not (
                isinstance(wp, list)
                and len(wp) == 3
                and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in wp)
            ):
                raise _err(f"{where}.waypoints[{j}]", f"expected [t, x, y] numbers, got {wp!r}")
            out.append(tuple(float(v) for v in wp))
        kwargs["waypoints"] = tuple(out)
    for key, n, names in (("route", 2, "[x, y]"), ("speed_profile", 2, "[t, v]")):
        if key in data:
            items = data.pop(key)
            if not isinstance(items, list):
                raise _err(f"{where}.{key}", f"expected a list of {names}")
            pts = []
            for j, it in enumerate(items):
                if not (
                    isinstance(it, list)
                    and len(it) == n
                    and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in it)
                ):
                    raise _err(f"{where}.{key}[{j}]", f"expected {names} numbers, got {it!r}")
                pts.append(tuple(float(v) for v in it))
            kwargs[key] = tuple(pts)
    simple = {
        "id": 0,
        "heading_deg": 0.0,
        "start_time": 0.0,
        "end_time": 0.0,
        "rcs_scale": 1.0,
        "length": 0.0,
        "width": 0.0,
    }
    for k, v in data.items():
        if k not in simple:
            known = (
                "class",
                "size",
                "position",
                "velocity",
                "waypoints",
                "route",
                "speed_profile",
                *simple,
            )
            raise _err(f"{where}.{k}", f"unknown key (known: {', '.join(known)})")
        kwargs[k] = _check_type(v, simple[k], f"{where}.{k}")
    return ObjectSpec(**kwargs)


def _radar(data, where, base_dir):
    from ..config import RadarConfig

    if not isinstance(data, dict):
        raise _err(where, "must be a table")
    data = dict(data)
    if "cfg" in data:
        path = data.pop("cfg")
        if not isinstance(path, str):
            raise _err(f"{where}.cfg", "expected a path string")
        if base_dir and not os.path.isabs(path):
            path = os.path.join(base_dir, path)
        cfg = RadarConfig.from_ti_cfg(path)
    else:
        cfg = RadarConfig.default()
    board = data.pop("board", None)
    if board is not None:
        if not isinstance(board, str) or board not in RadarConfig.board_names():
            raise _err(f"{where}.board", f"must be one of {', '.join(RadarConfig.board_names())}")
        cfg.set_board(board)
    for k, v in data.items():
        if k not in _RADAR_KEYS:
            raise _err(f"{where}.{k}", f"unknown key (known: cfg, board, {', '.join(_RADAR_KEYS)})")
        default = getattr(cfg, k)
        if k == "tx_order":
            if not (isinstance(v, list) and all(isinstance(i, int) for i in v)):
                raise _err(f"{where}.{k}", f"expected a list of integers, got {v!r}")
        else:
            v = _check_type(v, default, f"{where}.{k}")
        try:
            setattr(cfg, k, v)
        except (ValueError, TypeError) as e:
            raise _err(f"{where}.{k}", str(e)) from None
    try:
        cfg.validate()
    except ValueError as e:
        raise _err(where, str(e)) from None
    return cfg


def scenario_from_mapping(
    data: dict, where: str = "scenario", base_dir: str | None = None
) -> Scenario:
    """Builds a Scenario from a parsed TOML mapping; errors name ``where`` and the key."""
    if not isinstance(data, dict):
        raise _err(where, "must be a table")
    for k in data:
        if k not in _TOP_KEYS:
            raise _err(f"{where}: {k}", f"unknown key (known: {', '.join(sorted(_TOP_KEYS))})")
    kwargs: dict[str, Any] = {}
    defaults = Scenario.__dataclass_fields__
    for k in ("name", "description", "duration_s", "frames", "seed"):
        if k in data:
            d = defaults[k].default
            kwargs[k] = _check_type(data[k], d, f"{where}: {k}")
    if "runs" in data:
        r = data["runs"]
        if not (
            isinstance(r, list) and all(isinstance(i, int) and not isinstance(i, bool) for i in r)
        ):
            raise _err(f"{where}: runs", f"expected a list of integer seeds, got {r!r}")
        kwargs["runs"] = tuple(r)
    if "radar" in data:
        kwargs["radar"] = _radar(data["radar"], f"{where}: radar", base_dir)
    if "ego" in data:
        kwargs["ego"] = _table(EgoSpec, data["ego"], f"{where}: ego")
    if "noise" in data:
        kwargs["noise"] = _table(NoiseSpec, data["noise"], f"{where}: noise")
    if "detection" in data:
        kwargs["detection"] = _table(DetectionSpec, data["detection"], f"{where}: detection")
    for group in ("objects", "clutter"):
        if group in data:
            items = data[group]
            if not isinstance(items, list):
                raise _err(f"{where}: {group}", f"expected an array of tables [[{group}]]")
            kwargs[group] = tuple(_object(o, f"{where}: {group}[{i}]") for i, o in enumerate(items))
    try:
        return Scenario(**kwargs)
    except FmcwtrackError as e:
        msg = str(e)
        if where != "scenario" and msg.startswith("scenario:"):
            msg = where + msg[len("scenario") :]
        raise FmcwtrackError(msg) from None


def load_scenario_file(path: str | os.PathLike) -> Scenario:
    """Reads a scenario TOML file. Errors name the file, the key and the reason."""
    path = os.fspath(path)
    try:
        with open(path, "rb") as f:
            data = tomllib.load(f)
    except OSError as e:
        raise FmcwtrackError(f"{path}: cannot read scenario: {e.strerror or e}") from None
    except tomllib.TOMLDecodeError as e:
        raise FmcwtrackError(f"{path}: malformed TOML: {e}") from None
    except UnicodeDecodeError as e:
        raise FmcwtrackError(f"{path}: not a UTF-8 text file (byte {e.start})") from None
    return scenario_from_mapping(data, where=path, base_dir=os.path.dirname(os.path.abspath(path)))


def _dataclass_lines(obj, skip=()) -> list[str]:
    defaults = type(obj)()
    return [
        f"{f.name} = {_toml_value(getattr(obj, f.name))}"
        for f in dataclasses.fields(obj)
        if f.name not in skip and getattr(obj, f.name) != getattr(defaults, f.name)
    ]


def scenario_to_toml(s: Scenario) -> str:
    """Writes a Scenario as TOML that ``load_scenario_file`` reads back to an equal scenario."""
    out = [f"name = {_toml_value(s.name)}"]
    if s.description:
        out.append(f"description = {_toml_value(s.description)}")
    out.append(f"duration_s = {_toml_value(float(s.duration_s))}")
    if s.frames:
        out.append(f"frames = {s.frames}")
    out.append(f"seed = {s.seed}")
    if s.runs:
        out.append(f"runs = {_toml_value(list(s.runs))}")
    out.append("\n[radar]")
    if s.radar.has_board_geometry and s.radar.board in type(s.radar).board_names():
        out.append(f"board = {_toml_value(s.radar.board)}")
    for k in _RADAR_KEYS:
        v = getattr(s.radar, k)
        out.append(f"{k} = {_toml_value(list(v) if k == 'tx_order' else v)}")
    for name in ("ego", "noise", "detection"):
        lines = _dataclass_lines(getattr(s, name))
        if lines:
            out.append(f"\n[{name}]")
            out.extend(lines)
    for group in ("objects", "clutter"):
        for o in getattr(s, group):
            out.append(f"\n[[{group}]]")
            out.append(f"id = {o.id}")
            out.append(f"class = {_toml_value(o.cls)}")
            out.append(f"size = {_toml_value([float(v) for v in o.size])}")
            if o.waypoints:
                out.append(f"waypoints = {_toml_value([list(w) for w in o.waypoints])}")
            elif o.route:
                out.append(f"route = {_toml_value([list(p) for p in o.route])}")
                out.append(f"speed_profile = {_toml_value([list(k) for k in o.speed_profile])}")
            else:
                out.append(f"position = {_toml_value([float(v) for v in o.position])}")
                if not o.is_static:
                    out.append(f"velocity = {_toml_value([float(v) for v in o.velocity])}")
            if o.heading_deg is not None:
                out.append(f"heading_deg = {_toml_value(float(o.heading_deg))}")
            if o.start_time != 0.0:
                out.append(f"start_time = {_toml_value(float(o.start_time))}")
            if not math.isinf(o.end_time):
                out.append(f"end_time = {_toml_value(float(o.end_time))}")
            if o.rcs_scale != 1.0:
                out.append(f"rcs_scale = {_toml_value(float(o.rcs_scale))}")
    return "\n".join(out) + "\n"


#: TDM slot order used for a board's simulated chirps: TI's xwr18xx/xwr68xx profiles send TX0,
#: TX2 (the azimuth pair) and then TX1.
def radar_for_board(cfg, board: str | None = None, antenna=None):
    """``cfg`` with a board's geometry (or an antenna TOML) and its chirp slots: all its TX,
    in the order TI's demo profiles use (TX0, TX2, TX1 for 3 TX)."""
    from ..config import with_geometry

    if board is None and antenna is None:
        return copy.copy(cfg)
    out = with_geometry(cfg, board, antenna)
    n_tx = out.antenna_tx_count
    out.rx_channels = list(range(out.antenna_rx_count))
    out.tx_order = [0, 2, 1] if n_tx == 3 else list(range(n_tx))
    return out


def radar_to_ti_cfg(cfg) -> str:
    """A TI mmWave SDK CLI .cfg for a RadarConfig (16-bit complex, TDM); parse_ti_cfg reads it
    back to the same parameters."""
    rx_mask = 0
    for ch in cfg.rx_channels:
        rx_mask |= 1 << int(ch)
    order = list(cfg.tx_order)
    tx_mask = 0
    for t in order:
        tx_mask |= 1 << t
    lines = [
        "% written by fmcwtrack simulate"
        + (
            f" for board {cfg.board} (read it with --board {cfg.board})"
            if cfg.has_board_geometry
            else ""
        ),
        "sensorStop",
        "flushCfg",
        "dfeDataOutputMode 1",
        f"channelCfg {rx_mask} {tx_mask} 0",
        "adcCfg 2 1",
        f"adcbufCfg -1 0 {1 if cfg.iq_swap else 0} 1 1",
        f"profileCfg 0 {cfg.start_freq_hz / 1e9:.6g} {cfg.idle_time_s * 1e6:.6g} {cfg.adc_start_time_s * 1e6:.6g} {cfg.ramp_end_time_s * 1e6:.6g} 0 0 {cfg.slope_hz_per_s / 1e12:.6g} 1 {int(cfg.samples_per_chirp)} {int(round(cfg.sample_rate_hz / 1e3))} 0 0 30",
    ]
    for i, t in enumerate(order):
        lines.append(f"chirpCfg {i} {i} 0 0 0 0 0 {1 << t}")
    lines.append(
        f"frameCfg 0 {len(order) - 1} {int(cfg.loops_per_frame)} 0 {cfg.frame_period_s * 1e3:.6g} 1 0"
    )
    if cfg.calibration_tx_count or cfg.range_bias_m:
        gains = list(cfg.channel_gains) or [1.0] * 4
        values = " ".join(f"{g.real:.6g} {g.imag:.6g}" for g in gains)
        lines.append(f"compRangeBiasAndRxChanPhase {cfg.range_bias_m:.6g} {values}")
    lines.append("sensorStart")
    return "\n".join(lines) + "\n"
