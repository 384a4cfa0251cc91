"""fmcwtrack.ego on the simulator's scenario C (radar driving at 5 m/s past 6 posts and a parked
sedan while a pedestrian crosses and a bicycle rides ahead): plot-level separation and ego
velocity from the radar alone. Tracking-level checks live in test_ego_tracking.py."""

from __future__ import annotations

import numpy as np
import pytest

from fmcwtrack.ego import EgoParams, estimate_ego_velocity, separate_static

sim = pytest.importorskip("fmcwtrack.sim")
if not hasattr(sim, "simulate_points"):
    pytest.skip("the point-level simulator is not merged yet", allow_module_level=True)


@pytest.fixture(scope="module")
def runs():
    sc = sim.load_scenario("C")
    return [sim.simulate_points(sc, seed) for seed in sc.runs]


def _static_and_moving(r):
    truth = r.truth
    moving_ids = np.unique(truth["id"][truth["moving"] == 1])
    static_ids = np.setdiff1d(np.unique(truth["id"]), moving_ids)
    return np.isin(r.detection_source, static_ids), np.isin(r.detection_source, moving_ids)


def test_scenario_c_static_plots_are_static_with_ego_csv(runs):
    for r in runs:
        is_static, is_moving = _static_and_moving(r)
        vc, moving = separate_static(r.detections, r.ego)
        assert (~moving[is_static]).mean() >= 0.98
        # Compensated static plots are ~0 m/s; uncompensated they show the drive (-5 cos az).
        assert np.median(np.abs(vc[is_static])) < 0.1
        assert np.median(np.abs(r.detections["velocity"][is_static])) > 3.0
        # The bicycle rides ahead (radial): its plots are moving.
        bike = np.isin(r.detection_source, r.truth["id"][r.truth["class"] == "bicycle"])
        assert moving[bike].mean() >= 0.95


def test_scenario_c_ego_velocity_from_the_radar_alone(runs):
    for r in runs:
        est = estimate_ego_velocity(r.detections)
        ego = r.ego[np.searchsorted(r.ego["frame"], est["frame"])]
        err = np.hypot(est["vx"] - ego["vx"], est["vy"] - ego["vy"])
        assert np.median(err) <= 0.1
        # Frames with >= 10 static plots (the condition), each frame's own fit.
        is_static, _ = _static_and_moving(r)
        counts = np.bincount(r.detections["frame"][is_static], minlength=est["frame"].max() + 1)
        rich = counts[est["frame"]] >= 10
        fit_err = np.hypot(est["fit_vx"] - ego["vx"], est["fit_vy"] - ego["vy"])
        assert np.median(fit_err[rich]) <= 0.1
        assert np.median(err[rich]) <= 0.06
        # Using the estimate for the separation still keeps static plots static.
        vc, moving = separate_static(r.detections, est)
        assert (~moving[is_static]).mean() >= 0.98


def test_scenario_c_unreliable_frames_are_flagged_not_used(runs):
    r = runs[0]
    est = estimate_ego_velocity(r.detections, EgoParams(smooth=False))
    # At the end of the drive the radar has passed the scenery: few static plots remain.
    assert est["unreliable"][-10:].all()
    assert not est["unreliable"][20:100].any()
