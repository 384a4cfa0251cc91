"""Static extended objects at the raw-ADC level: a parked car seen from its corner is one track.

The whole chain (synthesised cubes -> Detector -> clustering -> Tracker) on the `parked` scene and
on a second parked car whose corner the clustering cuts off from its sides (the amplitude gate),
so that the corner and the sides seed two tracks in the first frame. About 12 s.
"""

from __future__ import annotations

import pytest

from fmcwtrack import sim
from fmcwtrack.eval import experiments, motion


def _score(run, scenario):
    return motion.score(run["tracks"], run["truth"], run["frames"], motion.static_ids(scenario))


def test_parked_scene_one_track_per_object():
    scen = sim.load_scenario("parked")
    run = experiments.run_adc_experiment(scen, seed=5)  # a held-out seed
    s = _score(run, scen)
    # MOTA is bounded by the M-of-N confirmation (3 of 60 frames before the first confirmation).
    assert s["mota"] >= 0.94
    assert s["id_switches"] == 0
    assert set(s["ids_per_object"].values()) == {1}, s["ids_per_object"]


@pytest.fixture(scope="module")
def corner_car_run():
    # A sedan at 40 degrees, 12 m away: its front corner is 13-18 dB stronger than its sides.
    scen = sim.Scenario(
        name="corner_car",
        frames=60,
        clutter=(
            sim.ObjectSpec(cls="sedan", position=(3.5, 12.0), heading_deg=40.0),
            sim.ObjectSpec(cls="bicycle", position=(-4.5, 9.0), heading_deg=0.0),
            sim.ObjectSpec(cls="pedestrian", position=(-1.5, 16.0)),
            sim.ObjectSpec(cls="post", position=(1.0, 6.5)),
        ),
        seed=2,
    )
    return scen, experiments.run_adc_experiment(scen)


def test_corner_and_sides_of_a_parked_car_are_one_track(corner_car_run):
    scen, run = corner_car_run
    s = _score(run, scen)
    assert set(s["ids_per_object"].values()) == {1}, s["ids_per_object"]
    assert s["mota"] >= 0.94
    # The plain duplicate rule keeps the older track, the corner's: the car gets a second id.
    off = experiments.retrack_experiment(run, track_params={"static_extent_enabled": False})
    s_off = _score(off, scen)
    assert s_off["ids_per_object"][1] == 2
    assert s_off["mota"] < s["mota"] - 0.05
