"""Ground truth and ego rows of a simulated scenario.

Truth (``truth.csv``): one row per object and frame while the object exists and its centre is
inside the field of view (range and azimuth limits of ``scenario.detection``). ``x, y`` is the
centre of the object's full footprint in the radar frame, ``xmin..ymax`` the axis-aligned box of
the footprint's four corners in the radar frame, ``world_x, world_y`` the centre in the world
frame (the radar frame at the first frame), ``vx, vy`` the object's velocity over the ground in
the radar frame's axes, and ``moving`` is 1 while its ground speed exceeds ``MOVING_SPEED``.

Objects (``object_rows``): one row per object of the scenario: ``id``, ``class`` and ``static``,
true for a static world object (one that never moves in the scenario: clutter, parked cars,
posts; an object that stops and goes on is not static).

Ego (``ego.csv``): the radar's own velocity over the ground in its own frame and its yaw rate
(rad/s), plus optional odometry noise from ``scenario.ego``.
"""

from __future__ import annotations

import math

import numpy as np

from ..io.schema import EGO_DTYPE, TRUTH_DTYPE
from .scenario import Scenario, scene_to_body
from .targets import footprint_corners

#: Ground speed (m/s) above which a truth object is flagged as moving.
MOVING_SPEED = 0.1


OBJECT_DTYPE = np.dtype([("id", np.int64), ("class", "U16"), ("static", np.bool_)])


def object_rows(scenario: Scenario) -> np.ndarray:
    """One row per object (OBJECT_DTYPE), objects then clutter, as ``scenario.all_objects``."""
    objs = scenario.all_objects
    rows = np.zeros(len(objs), dtype=OBJECT_DTYPE)
    rows["id"] = [o.id for o in objs]
    rows["class"] = [o.cls for o in objs]
    rows["static"] = [o.is_static for o in objs]
    return rows


def frame_times(scenario: Scenario) -> np.ndarray:
    return np.arange(scenario.num_frames) * scenario.frame_period_s


def in_fov(scenario: Scenario, x, y):
    r = np.hypot(x, y)
    az = np.arctan2(x, y)
    d = scenario.detection
    return (
        (r >= d.min_range_m)
        & (r <= scenario.max_range_m)
        & (np.abs(az) <= math.radians(d.fov_azimuth_deg))
    )


def truth_rows(scenario: Scenario, t: np.ndarray, poses, states_by_object) -> np.ndarray:
    """Truth rows (TRUTH_DTYPE), sorted by frame then id."""
    rx, ry, rh, _, _ = poses
    c, s = np.cos(rh), np.sin(rh)
    c0, s0 = c[0], s[0]
    parts = []
    for o, st in zip(scenario.all_objects, states_by_object, strict=True):
        alive, cx, cy, vx, vy, heading = st
        xr, yr = scene_to_body(cx - rx, cy - ry, c, s)
        keep = alive & in_fov(scenario, xr, yr)
        idx = np.flatnonzero(keep)
        if len(idx) == 0:
            continue
        kx, ky = footprint_corners(o, cx[idx], cy[idx], heading[idx])
        kxr, kyr = scene_to_body(kx - rx[idx, None], ky - ry[idx, None], c[idx, None], s[idx, None])
        wx, wy = scene_to_body(cx[idx] - rx[0], cy[idx] - ry[0], c0, s0)
        vxr, vyr = scene_to_body(vx[idx], vy[idx], c[idx], s[idx])
        rows = np.zeros(len(idx), dtype=TRUTH_DTYPE)
        rows["frame"] = idx
        rows["time"] = t[idx]
        rows["id"] = o.id
        rows["class"] = o.cls
        rows["x"], rows["y"] = xr[idx], yr[idx]
        rows["vx"], rows["vy"] = vxr, vyr
        rows["xmin"], rows["xmax"] = kxr.min(axis=1), kxr.max(axis=1)
        rows["ymin"], rows["ymax"] = kyr.min(axis=1), kyr.max(axis=1)
        rows["world_x"], rows["world_y"] = wx, wy
        rows["moving"] = (np.hypot(vx[idx], vy[idx]) > MOVING_SPEED).astype(np.int64)
        parts.append(rows)
    if not parts:
        return np.zeros(0, dtype=TRUTH_DTYPE)
    out = np.concatenate(parts)
    return out[np.lexsort((out["id"], out["frame"]))]


def ego_rows(scenario: Scenario, t: np.ndarray, rng) -> np.ndarray:
    e = scenario.ego
    rows = np.zeros(len(t), dtype=EGO_DTYPE)
    rows["frame"] = np.arange(len(t))
    rows["time"] = t
    rows["vx"] = e.vx
    rows["vy"] = e.vy
    rows["yaw_rate"] = math.radians(e.yaw_rate_dps)
    if e.velocity_noise_mps > 0:
        rows["vx"] += rng.normal(0, e.velocity_noise_mps, len(t))
        rows["vy"] += rng.normal(0, e.velocity_noise_mps, len(t))
    if e.yaw_rate_noise_dps > 0:
        rows["yaw_rate"] += rng.normal(0, math.radians(e.yaw_rate_noise_dps), len(t))
    return rows
