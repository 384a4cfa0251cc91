"""Extended targets as sets of point scatterers with RCS, re-drawn a little every frame.

Each class has a template in its body frame (x right, y forward along the heading): point
positions, the outward normals of the face(s) each point lies on, an RCS (m^2), the probability
that the point reflects in a given frame, and a micro-motion model. Per frame and object:

- a point is visible only if one of its faces looks toward the radar (``n . (radar - p) > 0``),
  so a sedan seen from the front shows no rear scatterers; omnidirectional points (torso, posts,
  wheels) are always visible. Occlusion between different objects is not modelled;
- its RCS is scaled by the aspect ``floor + (1 - floor) cos(incidence)^k`` and fluctuates from
  frame to frame (Swerling 1 or 3, or not at all);
- contour points slide along their edge by up to half their spacing and every point jitters by
  ``noise.position_jitter_m``; a random subset (``p_active``) reflects;
- micro-Doppler: a pedestrian's legs swing (velocity 0 to 2 v along the heading at the gait
  frequency v / 1.4 m) and the arms swing in counter-phase at half the amplitude; bicycle and
  car wheels spread the velocity of their hub by the spokes' and rims' motion, and a cyclist's
  feet follow the pedals.

All functions are vectorised over frames; shapes are (F, K) for F frames and K template points.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .scenario import ObjectSpec, body_to_scene, rot

# Micro-motion kinds.
RIGID, LEG, ARM, WHEEL, PEDAL = 0, 1, 2, 3, 4


@dataclass
class Template:
    bx: np.ndarray  # (K,) body-frame position, m
    by: np.ndarray
    n1: np.ndarray  # (K, 2) outward normal of the point's face (0, 0 for omnidirectional)
    n2: np.ndarray  # (K, 2) second face (corners), else equal to n1
    rcs: np.ndarray  # (K,) m^2
    p_active: np.ndarray  # (K,)
    slide: np.ndarray  # (K,) half-range of the per-frame slide along the edge, m
    face_offset: np.ndarray  # (K,) omnidirectional points sit this far toward the radar, m
    kind: np.ndarray  # (K,) micro-motion kind
    side: np.ndarray  # (K,) +-1: which leg/arm/pedal (phase)
    aspect_floor: float = 0.1
    aspect_power: float = 2.0

    @property
    def omni(self) -> np.ndarray:
        return (self.n1[:, 0] == 0) & (self.n1[:, 1] == 0)


class _Builder:
    def __init__(self):
        self.rows = []

    def add(
        self,
        bx,
        by,
        n1=(0.0, 0.0),
        n2=None,
        rcs=0.1,
        p=0.8,
        slide=0.0,
        face=0.0,
        kind=RIGID,
        side=0.0,
    ):
        self.rows.append(
            (bx, by, *n1, *(n2 if n2 is not None else n1), rcs, p, slide, face, kind, side)
        )

    def edge(self, x0, y0, x1, y1, normal, spacing, rcs, p):
        """Points along a segment (excluding its end points), each sliding within its share."""
        length = math.hypot(x1 - x0, y1 - y0)
        n = max(1, int(round(length / spacing)))
        for i in range(n):
            f = (i + 0.5) / n
            self.add(
                x0 + f * (x1 - x0), y0 + f * (y1 - y0), normal, rcs=rcs, p=p, slide=0.5 * length / n
            )

    def build(self, floor=0.1, power=2.0) -> Template:
        a = np.asarray(self.rows, dtype=float).reshape(-1, 12)
        return Template(
            bx=a[:, 0],
            by=a[:, 1],
            n1=a[:, 2:4],
            n2=a[:, 4:6],
            rcs=a[:, 6],
            p_active=a[:, 7],
            slide=a[:, 8],
            face_offset=a[:, 9],
            kind=a[:, 10].astype(int),
            side=a[:, 11],
            aspect_floor=floor,
            aspect_power=power,
        )


def _box_contour(b: _Builder, length, width, spacing, edge_rcs, corner_rcs, p_edge, p_corner):
    hl, hw = length / 2, width / 2
    b.edge(-hw, hl, hw, hl, (0, 1), spacing, edge_rcs, p_edge)  # front
    b.edge(-hw, -hl, hw, -hl, (0, -1), spacing, edge_rcs, p_edge)  # rear
    b.edge(hw, -hl, hw, hl, (1, 0), spacing, edge_rcs, p_edge)  # right
    b.edge(-hw, -hl, -hw, hl, (-1, 0), spacing, edge_rcs, p_edge)  # left
    for sx in (-1, 1):
        for sy in (-1, 1):
            b.add(sx * hw, sy * hl, (sx, 0), (0, sy), rcs=corner_rcs, p=p_corner)


def template_for(o: ObjectSpec) -> Template:
    """The scatterer template of an object (its class and size)."""
    length, width = o.size
    b = _Builder()
    if o.cls == "pedestrian":
        r = 0.5 * min(length, width)
        b.add(0.0, 0.0, rcs=0.4, p=0.95, face=0.6 * r)  # torso
        for s in (-1.0, 1.0):
            b.add(0.2 * width * s, 0.0, rcs=0.08, p=0.7, face=0.2 * r, kind=LEG, side=s)
            b.add(0.44 * width * s, 0.0, rcs=0.04, p=0.5, kind=ARM, side=s)
        return b.build()
    if o.cls == "bicycle":
        hl, hw = length / 2, width / 2
        b.edge(hw, -hl, hw, hl, (1, 0), 0.3, 0.05, 0.5)  # frame, seen from the side
        b.edge(-hw, -hl, -hw, hl, (-1, 0), 0.3, 0.05, 0.5)
        b.add(0.0, hl, (0, 1), rcs=0.05, p=0.6)  # front wheel rim, from ahead
        b.add(0.0, -hl, (0, -1), rcs=0.05, p=0.6)
        for wy in (0.65 * hl / 0.9, -0.65 * hl / 0.9):
            b.add(0.0, wy, rcs=0.12, p=0.7, kind=WHEEL)  # wheels (spokes): velocity spread
        b.add(0.0, 0.0, rcs=0.35, p=0.9, face=0.15)  # rider
        for s in (-1.0, 1.0):
            b.add(0.15 * s, 0.05, rcs=0.05, p=0.6, kind=PEDAL, side=s)
        return b.build(floor=0.2)
    if o.cls == "sedan":
        _box_contour(b, length, width, 0.3, 0.25, 1.0, 0.6, 0.9)
        hl, hw = length / 2, width / 2
        b.add(0.0, hl, (0, 1), rcs=1.0, p=0.9)  # grille / licence plate
        b.add(0.0, -hl, (0, -1), rcs=1.0, p=0.9)
        for sx in (-1, 1):
            for wy in (hl - 0.9, -(hl - 0.9)):
                b.add(sx * hw, wy, (sx, 0), rcs=0.5, p=0.8, kind=WHEEL)
        return b.build()
    if o.cls == "post":
        b.add(0.0, 0.0, rcs=1.0, p=0.98, face=0.5 * min(length, width))
        return b.build()
    if o.cls == "guard_rail":
        hl, hw = length / 2, width / 2
        b.edge(hw, -hl, hw, hl, (1, 0), 0.5, 0.2, 0.7)
        b.edge(-hw, -hl, -hw, hl, (-1, 0), 0.5, 0.2, 0.7)
        n_posts = max(1, int(length // 2.0))
        for i in range(n_posts):
            b.add(0.0, -hl + (i + 0.5) * length / n_posts, rcs=0.3, p=0.9)
        return b.build(floor=0.05, power=4.0)
    raise ValueError(f"unknown class {o.cls!r}")


def object_scatterers(o, states, t, radar_xy, noise, rng):
    """The scatterers of one object in every frame where it exists.

    ``states`` = (alive, x, y, vx, vy, heading) from ``scenario.object_states``; ``radar_xy`` =
    (rx, ry) radar positions per frame (scene frame). Returns a dict of flat arrays over the
    visible, active scatterers: frame index, scene position (x, y) and velocity (vx, vy), RCS.
    """
    alive, cx, cy, cvx, cvy, heading = states
    rx, ry = radar_xy
    fidx = np.flatnonzero(alive)
    tpl = template_for(o)
    K, F = len(tpl.bx), len(fidx)
    if F == 0 or K == 0:
        return None
    c, s = rot(heading[fidx])[0][:, None], rot(heading[fidx])[1][:, None]
    speed = np.hypot(cvx[fidx], cvy[fidx])[:, None]
    tt = t[fidx][:, None]

    bx = np.broadcast_to(tpl.bx, (F, K)).copy()
    by = np.broadcast_to(tpl.by, (F, K)).copy()
    dvx = np.zeros((F, K))  # body-frame velocity offsets
    dvy = np.zeros((F, K))

    # Slide along the edge (tangent = normal rotated by 90 degrees).
    u = rng.uniform(-1.0, 1.0, (F, K)) * tpl.slide
    bx += u * -tpl.n1[:, 1]
    by += u * tpl.n1[:, 0]

    # Micro-motion.
    kind = tpl.kind
    phase0 = rng.uniform(0, 2 * np.pi)
    if np.any((kind == LEG) | (kind == ARM)):
        w = 2 * np.pi * speed / 1.4  # gait (stride) frequency v / 1.4 m
        amp = 0.22 * np.minimum(speed / 0.5, 1.0)
        ph = w * tt + phase0 + np.where(tpl.side > 0, 0.0, np.pi)
        scale = np.where(kind == LEG, 1.0, np.where(kind == ARM, -0.5, 0.0))
        by += scale * amp * np.sin(ph)
        dvy += scale * amp * w * np.cos(ph)
    if np.any(kind == PEDAL):
        w = 2 * np.pi * speed / 4.0  # one crank turn per ~4 m
        ph = w * tt + phase0 + np.where(tpl.side > 0, 0.0, np.pi)
        m = kind == PEDAL
        by += m * 0.17 * np.sin(ph)
        dvy += m * 0.17 * w * np.cos(ph)
    if np.any(kind == WHEEL):
        spread = 0.9 if o.cls == "bicycle" else 0.5
        dvy += (kind == WHEEL) * speed * rng.uniform(-spread, spread, (F, K))

    sig = noise.position_jitter_m
    if sig > 0:
        bx += rng.normal(0.0, sig, (F, K))
        by += rng.normal(0.0, sig, (F, K))

    # To the scene frame.
    px, py = body_to_scene(bx, by, c, s)
    px += cx[fidx][:, None]
    py += cy[fidx][:, None]
    vx, vy = body_to_scene(dvx, dvy, c, s)
    vx += cvx[fidx][:, None]
    vy += cvy[fidx][:, None]

    # Visibility and aspect, from the direction toward the radar.
    ux = rx[fidx][:, None] - px
    uy = ry[fidx][:, None] - py
    dist = np.maximum(np.hypot(ux, uy), 1e-9)
    ux, uy = ux / dist, uy / dist
    n1x, n1y = body_to_scene(tpl.n1[:, 0], tpl.n1[:, 1], c, s)
    n2x, n2y = body_to_scene(tpl.n2[:, 0], tpl.n2[:, 1], c, s)
    cos_inc = np.maximum(n1x * ux + n1y * uy, n2x * ux + n2y * uy)
    omni = tpl.omni
    visible = omni | (cos_inc > 0)
    aspect = np.where(
        omni,
        1.0,
        tpl.aspect_floor + (1 - tpl.aspect_floor) * np.clip(cos_inc, 0, 1) ** tpl.aspect_power,
    )
    # Round bodies reflect from their radar-facing surface.
    px += tpl.face_offset * ux
    py += tpl.face_offset * uy

    active = rng.random((F, K)) < tpl.p_active
    rcs = tpl.rcs * aspect * o.rcs_scale
    fl = noise.rcs_fluctuation
    if fl == "swerling1":
        rcs = rcs * rng.exponential(1.0, (F, K))
    elif fl == "swerling3":
        rcs = rcs * rng.gamma(2.0, 0.5, (F, K))
    keep = visible & active
    fr = np.broadcast_to(fidx[:, None], (F, K))
    return {
        "frame": fr[keep],
        "x": px[keep],
        "y": py[keep],
        "vx": vx[keep],
        "vy": vy[keep],
        "rcs": rcs[keep],
    }


def footprint_corners(o: ObjectSpec, cx, cy, heading):
    """The four footprint corners in the scene frame: arrays (F, 4) of x and y."""
    length, width = o.size
    bx = np.array([-1, 1, 1, -1]) * width / 2
    by = np.array([-1, -1, 1, 1]) * length / 2
    c, s = rot(heading)
    x, y = body_to_scene(bx, by, c[:, None], s[:, None])
    return x + cx[:, None], y + cy[:, None]
