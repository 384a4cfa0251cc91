"""Named, built-in scenarios: the paper's experiments A, B and C, two harder scenes and the demo.

All use the default AWR1642-like radar (20 Hz frames, range <= ~29.6 m, |v_r| < 8.86 m/s,
azimuth field of view +-60 degrees). Positions are in the scene frame (x right, y forward).

- ``A``: static detection. A static radar and six static targets of known size (two sedans, a
  standing pedestrian, a bicycle, two posts); 5 s; runs = 3 seeds (the paper's three datasets).
- ``B-<class>-<direction>``: tracking. A static radar; one pedestrian (1.4 m/s), bicycle (3 m/s)
  or sedan (5 m/s) moving radially (approaching from far) or tangentially (crossing left to
  right); three clutter items (two posts and a guard rail); runs = 5 seeds. ``B`` is the group.
- ``C``: trajectory correction. The radar on a vehicle driving straight at 5 m/s; static scenery
  (6 posts and a parked sedan); a pedestrian crosses ahead and a bicycle rides in the same
  direction, slower.
- ``crossing``: two pedestrians whose paths cross in an X (1.5 and 1.1 m/s; closest approach
  1 m, about 6 s in) under heavy false alarms (30 per frame).
- ``dense``: 22 objects (pedestrians, bicycles, moving and parked sedans, posts, a guard rail).
- ``default``: the demo scene. A static radar, a pedestrian, a bicycle and a sedan moving, with
  two posts and a parked sedan; 10 s at 20 Hz.

Motion scenes (``motion`` is the group): objects that stop and go on, and static scenes. The
movers follow a route with a speed profile (``ObjectSpec.route``, ``speed_profile``): linear
ramps of speed, i.e. constant braking and acceleration, and standstills at 0.

- ``stop_and_go``: a static radar. A sedan brakes from 6 m/s to a stop 24 m away, waits 2.5 s
  and drives off; a pedestrian waits 3 s at a kerb and walks on; a cyclist waits 2.5 s at a
  crossing and rides on; two posts, a parked sedan and a guard rail; 8 s.
- ``stop_and_go-moving``: the same stops seen from a radar driving at 1 m/s (a car creeping
  up to the crossing), with posts along the road, a parked sedan and a guard rail; 8 s.
- ``standing_people``: a static radar; four people walk in, each stands 5.5-8 s (from different
  times) and walks on; a coat-stand-like post and a bench (a short, low rail) stand next to two
  of the standing places; 20 s.
- ``parked``: a static scene for the raw-ADC level: a sedan parked at 45 degrees to the line
  of sight (seen from its corner), a standing bicycle seen from the side, a standing
  pedestrian and a post; 60 frames.
- ``parked_pair``: two sedans parked side by side 1 m apart, and a pedestrian standing 1 m
  beside a post; 60 frames (each must stay its own track).
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable

from ..errors import FmcwtrackError
from .scenario import NoiseSpec, ObjectSpec, Scenario, load_scenario_file

# Where the movers of experiment B go: (start, velocity, duration).
_B_SPEED = {"pedestrian": 1.4, "bicycle": 3.0, "sedan": 5.0}
_B_RADIAL = {
    "pedestrian": (1.0, 20.0),
    "bicycle": (1.5, 26.0),
    "sedan": (2.0, 27.0),
}  # start (x, y)
_B_RADIAL_END_Y = {"pedestrian": 6.0, "bicycle": 6.0, "sedan": 7.0}
_B_TANGENTIAL = {"pedestrian": (-5.0, 10.0), "bicycle": (-8.0, 14.0), "sedan": (-10.0, 18.0)}
_B_TANGENTIAL_END_X = {"pedestrian": 5.0, "bicycle": 8.0, "sedan": 10.0}
B_CLASSES = ("pedestrian", "bicycle", "sedan")
B_DIRECTIONS = ("radial", "tangential")


def _post(x, y):
    return ObjectSpec(cls="post", position=(x, y))


def scenario_a() -> Scenario:
    return Scenario(
        name="A",
        description="static detection: static radar, six static targets of known size",
        duration_s=5.0,
        objects=(
            ObjectSpec(cls="sedan", position=(-4.0, 14.0), heading_deg=0.0),
            ObjectSpec(cls="sedan", position=(6.0, 22.0), heading_deg=90.0),
            ObjectSpec(cls="pedestrian", position=(2.0, 8.0)),
            ObjectSpec(cls="bicycle", position=(4.0, 13.0), heading_deg=0.0),
            ObjectSpec(cls="post", position=(-1.5, 20.0)),
            ObjectSpec(cls="post", position=(-7.0, 24.0)),
        ),
        seed=1,
        runs=(1, 2, 3),
    )


def _b_clutter():
    return (
        _post(-4.0, 11.0),
        _post(4.5, 19.0),
        ObjectSpec(cls="guard_rail", position=(9.0, 12.0), heading_deg=0.0, length=10.0),
    )


def scenario_b(cls: str, direction: str) -> Scenario:
    v = _B_SPEED[cls]
    if direction == "radial":
        x0, y0 = _B_RADIAL[cls]
        dur = (y0 - _B_RADIAL_END_Y[cls]) / v
        mover = ObjectSpec(cls=cls, position=(x0, y0), velocity=(0.0, -v), end_time=dur)
    else:
        x0, y0 = _B_TANGENTIAL[cls]
        dur = (_B_TANGENTIAL_END_X[cls] - x0) / v
        mover = ObjectSpec(cls=cls, position=(x0, y0), velocity=(v, 0.0), end_time=dur)
    return Scenario(
        name=f"B-{cls}-{direction}",
        description=f"tracking: static radar, a {cls} moving {direction}ly at {v} m/s, 3 clutter items",
        duration_s=round(dur, 6),
        objects=(mover,),
        clutter=_b_clutter(),
        seed=1,
        runs=(1, 2, 3, 4, 5),
    )


def scenario_c() -> Scenario:
    from .scenario import EgoSpec

    posts = tuple(_post(3.5, y) for y in (10.0, 17.0, 24.0, 31.0, 38.0, 45.0))
    return Scenario(
        name="C",
        description="trajectory correction: radar driving at 5 m/s, 6 posts and a parked sedan, "
        "a pedestrian crossing and a bicycle ahead",
        duration_s=8.0,
        ego=EgoSpec(vy=5.0),
        objects=(
            ObjectSpec(cls="pedestrian", position=(-6.0, 36.0), velocity=(1.2, 0.0), end_time=7.0),
            ObjectSpec(cls="bicycle", position=(1.8, 14.0), velocity=(0.0, 3.0)),
        ),
        clutter=(*posts, ObjectSpec(cls="sedan", position=(-3.5, 30.0), heading_deg=0.0)),
        seed=1,
        runs=(1, 2, 3, 4, 5),
    )


def _crossing_pair(t_cross=5.0, gap_m=1.0):
    """Two pedestrians on an X-shaped crossing through (0, 12): the first (1.5 m/s) is at the
    crossing point at ``t_cross``; the second (1.1 m/s) follows so that their closest approach
    is ``gap_m``."""
    cx, cy = 0.0, 12.0
    vs = []
    for d, speed in (((10.0, 4.0), 1.5), ((-10.0, 4.0), 1.1)):
        n = math.hypot(*d)
        vs.append((speed * d[0] / n, speed * d[1] / n))
    (ax, ay), (bx, by) = vs
    # Closest approach of C + v1 tau and C + v2 (tau - delta): delta |v1 x v2| / |v1 - v2|.
    delta = gap_m * math.hypot(ax - bx, ay - by) / abs(ax * by - ay * bx)
    out = []
    for v, t_at in ((vs[0], t_cross), (vs[1], t_cross + delta)):
        out.append(
            ObjectSpec(cls="pedestrian", position=(cx - v[0] * t_at, cy - v[1] * t_at), velocity=v)
        )
    return tuple(out)


def scenario_crossing() -> Scenario:
    return Scenario(
        name="crossing",
        description="two pedestrians crossing close together under heavy false alarms",
        duration_s=10.0,
        objects=_crossing_pair(),
        clutter=(_post(-3.0, 18.0), _post(4.0, 7.0)),
        noise=NoiseSpec(false_alarm_rate=30.0),
        seed=1,
        runs=(1, 2, 3, 4, 5),
    )


def scenario_dense() -> Scenario:
    ped = [
        ((-8.0, 8.0), (1.3, 0.0)),
        ((8.0, 10.0), (-1.2, 0.0)),
        ((-2.0, 22.0), (0.0, -1.4)),
        ((3.0, 6.0), (0.0, 1.0)),
        ((-6.0, 16.0), (1.0, 0.3)),
        ((6.0, 15.0), (-0.9, 0.5)),
        ((0.5, 12.0), (0.0, 0.0)),
        ((-4.0, 26.0), (0.8, -0.6)),
    ]
    bikes = [
        ((-10.0, 19.0), (3.0, 0.0)),
        ((2.5, 27.0), (0.0, -3.5)),
        ((10.0, 24.0), (-2.5, 0.0)),
        ((-3.0, 5.0), (0.0, 2.5)),
    ]
    cars = [((-14.0, 21.5), (4.5, 0.0)), ((5.5, 28.0), (0.0, -4.0)), ((14.0, 25.5), (-5.0, 0.0))]
    objects = [ObjectSpec(cls="pedestrian", position=p, velocity=v) for p, v in ped]
    objects += [ObjectSpec(cls="bicycle", position=p, velocity=v) for p, v in bikes]
    objects += [ObjectSpec(cls="sedan", position=p, velocity=v) for p, v in cars]
    clutter = [
        ObjectSpec(cls="sedan", position=(-8.5, 12.0), heading_deg=0.0),
        ObjectSpec(cls="sedan", position=(9.0, 18.0), heading_deg=0.0),
        _post(-2.0, 9.0),
        _post(4.0, 20.0),
        _post(-7.0, 23.0),
        _post(1.5, 17.0),
        ObjectSpec(cls="guard_rail", position=(-12.0, 14.0), heading_deg=20.0, length=12.0),
    ]
    return Scenario(
        name="dense",
        description="dense scene: 22 objects (8 pedestrians, 4 bicycles, 5 sedans, 4 posts, a guard rail)",
        duration_s=6.0,
        objects=tuple(objects),
        clutter=tuple(clutter),
        seed=1,
        runs=(1, 2, 3),
    )


def scenario_default() -> Scenario:
    return Scenario(
        name="default",
        description="demo: static radar, a pedestrian, a bicycle and a sedan moving, two posts and a parked sedan",
        duration_s=10.0,
        objects=(
            ObjectSpec(cls="pedestrian", position=(-6.0, 8.0), velocity=(1.3, 0.0)),
            ObjectSpec(cls="bicycle", position=(2.0, 26.0), velocity=(0.0, -2.0)),
            ObjectSpec(cls="sedan", position=(-12.0, 17.0), velocity=(3.0, 0.0), end_time=8.0),
        ),
        clutter=(
            _post(-2.5, 13.0),
            _post(5.0, 10.0),
            ObjectSpec(cls="sedan", position=(7.0, 21.0), heading_deg=0.0),
        ),
        seed=7,
    )


def stop_profile(
    v: float, brake_at: float, stop_at: float, go_at: float, cruise_at: float, v_after=None
) -> tuple[tuple[float, float], ...]:
    """Speed-profile knots (t, v) of a stop: speed ``v`` until ``brake_at``, braking at constant
    deceleration to 0 at ``stop_at``, standing until ``go_at``, then accelerating to
    ``v_after`` (default ``v``) at ``cruise_at``."""
    v2 = v if v_after is None else v_after
    return ((brake_at, v), (stop_at, 0.0), (go_at, 0.0), (cruise_at, v2))


def scenario_stop_and_go() -> Scenario:
    return Scenario(
        name="stop_and_go",
        description="stops: static radar; a sedan stops 24 m away for 2.5 s, a pedestrian waits "
        "3 s at a kerb, a cyclist 2.5 s at a crossing; posts, a parked sedan, a guard rail",
        duration_s=8.0,
        objects=(
            # Along a road 24 m ahead: 6 m/s, brakes at 2 m/s^2 to a stop at x = 0, drives off.
            ObjectSpec(
                cls="sedan",
                route=((-12.0, 24.0), (16.0, 24.0)),
                speed_profile=stop_profile(6.0, 0.5, 3.5, 6.0, 8.0, 4.0),
            ),
            # To the kerb at x = -3.5, waits 3 s, walks on across.
            ObjectSpec(
                cls="pedestrian",
                route=((-6.0, 9.0), (8.0, 9.0)),
                speed_profile=stop_profile(1.3, 1.6, 2.2, 5.2, 5.8),
            ),
            # Toward the radar, waits at a crossing at y = 13.9, rides on.
            ObjectSpec(
                cls="bicycle",
                route=((2.5, 20.0), (2.5, 2.0)),
                speed_profile=stop_profile(3.5, 1.0, 2.5, 5.0, 6.5),
            ),
        ),
        clutter=(
            _post(-4.5, 14.0),
            _post(5.5, 18.0),
            ObjectSpec(cls="sedan", position=(-7.0, 20.0), heading_deg=90.0),
            ObjectSpec(cls="guard_rail", position=(9.0, 10.0), heading_deg=0.0, length=10.0),
        ),
        seed=1,
        runs=(1, 2, 3, 4, 5, 6),
    )


def scenario_stop_and_go_moving() -> Scenario:
    from .scenario import EgoSpec

    return Scenario(
        name="stop_and_go-moving",
        description="stops seen from a radar driving at 1 m/s: a sedan stops 20.5-23 m ahead for "
        "2.5 s, a pedestrian waits 3 s, a cyclist 2.5 s; posts, a parked sedan, a guard rail",
        duration_s=8.0,
        ego=EgoSpec(vy=1.0),
        objects=(
            ObjectSpec(
                cls="sedan",
                route=((-12.0, 26.5), (16.0, 26.5)),
                speed_profile=stop_profile(6.0, 0.5, 3.5, 6.0, 8.0, 4.0),
            ),
            ObjectSpec(
                cls="pedestrian",
                route=((-7.0, 18.0), (8.0, 18.0)),
                speed_profile=stop_profile(1.3, 1.6, 2.2, 5.2, 5.8),
            ),
            ObjectSpec(
                cls="bicycle",
                route=((9.0, 23.0), (-12.0, 23.0)),
                speed_profile=stop_profile(3.5, 0.5, 2.0, 4.5, 6.0),
            ),
        ),
        clutter=(
            *(_post(3.5, y) for y in (12.0, 19.0, 26.0)),
            ObjectSpec(cls="sedan", position=(-3.5, 14.0), heading_deg=0.0),
            ObjectSpec(cls="guard_rail", position=(-7.0, 24.0), heading_deg=0.0, length=8.0),
        ),
        seed=1,
        runs=(1, 2, 3, 4, 5, 6),
    )


def _walk_stand_walk(route, v, arrive_at, stand_s, ramp_s=0.6):
    """A person walking ``route`` at ``v``, braking over ``ramp_s`` to stand at the route's
    second point from ``arrive_at`` for ``stand_s``, then walking on."""
    (x0, y0), (x1, y1) = route[0], route[1]
    d = math.hypot(x1 - x0, y1 - y0)
    # Distance covered: v (brake_at - start) + v ramp / 2 = d.
    brake_at = arrive_at - ramp_s
    start = brake_at - (d - 0.5 * v * ramp_s) / v
    if start < 0:
        raise ValueError(f"cannot reach {route[1]} by t = {arrive_at} s at {v} m/s")
    prof = stop_profile(v, brake_at, arrive_at, arrive_at + stand_s, arrive_at + stand_s + ramp_s)
    return ObjectSpec(cls="pedestrian", route=tuple(route), speed_profile=prof, start_time=start)


def scenario_standing_people() -> Scenario:
    people = (
        # Along y = 6 from the left, stands at (-2, 6) for 8 s.
        _walk_stand_walk(((-6.0, 6.0), (-2.0, 6.0), (7.0, 6.0)), 1.2, 4.0, 8.0),
        # Toward the radar, stands at (2.5, 10.5) for 6 s beside the bench, turns right.
        _walk_stand_walk(((2.5, 15.0), (2.5, 10.5), (9.0, 10.5)), 1.0, 6.0, 6.0),
        # From the right along y = 14, stands at (-2.5, 14) for 5.5 s, walks on left.
        _walk_stand_walk(((8.0, 14.0), (-2.5, 14.0), (-9.0, 14.0)), 1.3, 10.0, 5.5),
        # From the lower left, stands at (-5.5, 9.5) for 7 s, walks away.
        _walk_stand_walk(((-9.0, 4.0), (-5.5, 9.5), (-5.5, 20.0)), 1.1, 8.0, 7.0),
    )
    return Scenario(
        name="standing_people",
        description="four people walk in, stand 5.5-8 s each at different times and walk on; "
        "a coat stand and a bench beside two of the standing places",
        duration_s=20.0,
        objects=people,
        clutter=(
            _post(-2.0, 6.8),  # a coat stand 0.8 m behind the first standing place
            ObjectSpec(  # a bench 0.9 m behind the second standing place
                cls="guard_rail", position=(2.5, 11.4), heading_deg=90.0, length=1.6, width=0.45
            ),
        ),
        seed=1,
        runs=(1, 2, 3, 4, 5, 6),
    )


def scenario_parked() -> Scenario:
    return Scenario(
        name="parked",
        description="static extended objects: a sedan at 45 degrees to the line of sight "
        "(seen from its corner), a standing bicycle, a standing pedestrian and a post",
        duration_s=3.0,
        frames=60,
        objects=(),
        clutter=(
            ObjectSpec(cls="sedan", position=(3.5, 13.0), heading_deg=30.0),
            ObjectSpec(cls="bicycle", position=(-3.5, 9.0), heading_deg=90.0),
            ObjectSpec(cls="pedestrian", position=(-1.0, 16.0)),
            _post(6.0, 7.0),
        ),
        seed=2,
        runs=(1, 2, 3, 4, 5, 6),
    )


def scenario_parked_pair() -> Scenario:
    return Scenario(
        name="parked_pair",
        description="no-merge cases: two sedans parked side by side 1 m apart, a pedestrian "
        "standing 1 m beside a post",
        duration_s=3.0,
        frames=60,
        objects=(),
        clutter=(
            ObjectSpec(cls="sedan", position=(-1.4, 15.0), heading_deg=0.0),
            ObjectSpec(cls="sedan", position=(1.4, 15.0), heading_deg=0.0),
            ObjectSpec(cls="pedestrian", position=(5.0, 9.0)),
            _post(6.0, 9.0),
        ),
        seed=2,
        runs=(1, 2, 3, 4, 5, 6),
    )


_BUILDERS: dict[str, Callable[[], Scenario]] = {"A": scenario_a}
for _c in B_CLASSES:
    for _d in B_DIRECTIONS:
        _BUILDERS[f"B-{_c}-{_d}"] = lambda c=_c, d=_d: scenario_b(c, d)
_BUILDERS.update(
    {
        "C": scenario_c,
        "crossing": scenario_crossing,
        "dense": scenario_dense,
        "default": scenario_default,
        "stop_and_go": scenario_stop_and_go,
        "stop_and_go-moving": scenario_stop_and_go_moving,
        "standing_people": scenario_standing_people,
        "parked": scenario_parked,
        "parked_pair": scenario_parked_pair,
    }
)
#: The motion scenes (objects that stop, static scenes).
MOTION_SCENES = ("stop_and_go", "stop_and_go-moving", "standing_people", "parked", "parked_pair")

#: Groups of named scenarios.
GROUPS: dict[str, tuple[str, ...]] = {
    "B": tuple(f"B-{c}-{d}" for c in B_CLASSES for d in B_DIRECTIONS),
    "motion": MOTION_SCENES,
}


def names() -> list[str]:
    """Every built-in scenario name (groups not included)."""
    return list(_BUILDERS)


def expand(name: str) -> list[str]:
    """A group name (``B``) -> its members; a scenario name -> [name]. Unknown names raise."""
    if name in GROUPS:
        return list(GROUPS[name])
    if name in _BUILDERS:
        return [name]
    raise unknown_name(name)


def unknown_name(name: str) -> FmcwtrackError:
    known = ", ".join([*_BUILDERS, *(f"{g} (group)" for g in GROUPS)])
    return FmcwtrackError(f"unknown scenario {name!r} (known: {known}; or a path to a .toml file)")


def get(name: str) -> Scenario:
    """The built-in scenario called ``name``."""
    if name in GROUPS:
        raise FmcwtrackError(f"{name!r} is a group of scenarios: {', '.join(GROUPS[name])}")
    try:
        return _BUILDERS[name]()
    except KeyError:
        raise unknown_name(name) from None


def load_scenario(name_or_path: str | os.PathLike) -> Scenario:
    """A built-in scenario by name (see ``names()``) or a scenario TOML file (a name ending in
    ``.toml``, containing a path separator, or naming an existing file). Unknown names list the
    known ones."""
    s = os.fspath(name_or_path)
    if s.endswith(".toml") or os.path.sep in s or os.path.isfile(s):
        return load_scenario_file(s)
    return get(s)
