"""Moving radar, end to end (docs/ego.md): the ego-motion pipeline behind ``Tracker.step`` on the
simulator's scenario C (radar driving at 5 m/s past 6 posts and a parked sedan while a
pedestrian crosses ahead and a bicycle rides ahead), and the static-radar identity."""

from __future__ import annotations

import numpy as np
import pytest

from fmcwtrack.ego import EgoParams, moving_radar_scores, track_simulated_run
from fmcwtrack.errors import FmcwtrackError
from fmcwtrack.io.csv import frames_of
from fmcwtrack.track import Tracker

try:
    from fmcwtrack import sim
except ImportError:  # pragma: no cover
    sim = None
needs_sim = pytest.mark.skipif(
    sim is None or not hasattr(sim, "simulate_points"),
    reason="the point-level simulator is not merged yet",
)


def run_stream(r, ego_params=None, use_ego=True):
    """Tracks a simulated run frame by frame (fmcwtrack.ego.track_simulated_run)."""
    return track_simulated_run(r, ego_params, use_ego=use_ego)


@pytest.fixture(scope="module")
def scenario_c():
    if sim is None or not hasattr(sim, "simulate_points"):
        pytest.skip("the point-level simulator is not merged yet")
    sc = sim.load_scenario("C")
    return [sim.simulate_points(sc, seed) for seed in sc.runs]


def check_scene(m, moving_min):
    """The goals of docs/ego.md on one seed of scenario C, as far as they are reached."""
    assert m["static_plots_static"] >= 0.98, m
    assert m["pedestrian_world_error_m"] <= 0.5, m
    assert m["pedestrian_track_rows"] >= 25, m  # it is tracked at all (the tracker fragments it)
    assert m["bicycle_plots_moving"] >= 0.95, m
    # Two-stage classification: the feedback from the tracks adds the pedestrian crossing ahead
    # (Doppler ~0) without costing the static plots much.
    assert m["pedestrian_plots_moving_doppler"] < 0.2, m
    assert m["moving_plots_moving"] >= m["moving_plots_moving_doppler"] + 0.1, m
    assert m["static_plots_static"] >= m["static_plots_static_doppler"] - 0.01, m
    # The issue asks >= 95 % of the moving plots moving (docs/ego.md: reached on every seed
    # with ego.csv; from the radar alone not yet on every seed). What is reached is asserted per
    # seed so that a regression shows.
    assert m["moving_plots_moving"] >= moving_min, m


@pytest.mark.parametrize("filter_frame", ["world", "radar"])
def test_scenario_c_with_ego_csv(scenario_c, filter_frame):
    for r in scenario_c:
        m = moving_radar_scores(r, *run_stream(r, EgoParams(filter_frame=filter_frame)))
        check_scene(m, 0.95)
        assert m["static_plots_static"] >= 0.995, m
        # The world-frame filter (the default) reports no static object as a moving track; the
        # radar-frame filter one, on some seeds (docs/ego.md, "Which filter frame").
        assert m["static_objects_as_moving_tracks"] <= (0 if filter_frame == "world" else 1), m


def test_scenario_c_ego_from_the_radar_alone(scenario_c):
    for r in scenario_c:
        rows, lasts = run_stream(r, EgoParams(estimate_from_radar=True), use_ego=False)
        m = moving_radar_scores(r, rows, lasts)
        assert m["ego_error_median_mps"] <= 0.1, m
        check_scene(m, 0.95)
        assert m["static_objects_as_moving_tracks"] == 0, m  # no post or parked car


@needs_sim
@pytest.mark.parametrize("scene", ["default", "crossing"])
def test_static_radar_gives_exactly_the_trackers_result(scene):
    sc = sim.load_scenario(scene)
    r = sim.simulate_points(sc, sc.seed)
    assert (r.ego["vx"] == 0).all() and (r.ego["vy"] == 0).all()
    plain = Tracker()
    ego = Tracker(ego_params=EgoParams())
    for frame, time, det in frames_of(r.detections):
        a = plain.step(det, time, frame=frame)
        b = ego.step(det, time, ego=(0.0, 0.0, 0.0), frame=frame)
        np.testing.assert_array_equal(a, b)
        for key in ("state", "covariance", "id", "status", "moving", "world"):
            np.testing.assert_array_equal(plain.last[key], ego.last[key])


def test_ego_bad_input(scenario_c):
    r = scenario_c[0]
    (_, t0, d0), (_, t1, d1) = frames_of(r.detections)[:2]
    tr = Tracker(ego_params=EgoParams())
    with pytest.raises(ValueError, match="ego"):
        tr.step(d0, t0, ego=(np.nan, 5.0, 0.0))
    tr = Tracker()
    tr.step(d0, t0)
    with pytest.raises(FmcwtrackError, match="ego motion given after frames without it"):
        tr.step(d1, t1, ego=(0.0, 5.0, 0.0))


def test_cli_track_with_ego_and_moving_only(tmp_path, scenario_c, capsys):
    from fmcwtrack.cli import main
    from fmcwtrack.io.csv import read_tracks, write_detections, write_ego

    r = scenario_c[0]
    det, ego = tmp_path / "det.csv", tmp_path / "ego.csv"
    write_detections(det, r.detections)
    write_ego(ego, r.ego[r.ego["frame"] != 50])  # one missing row
    out = tmp_path / "tracks.csv"
    assert main(["track", str(det), "--ego", str(ego), "-o", str(out)]) == 2
    assert "no ego row for frame(s) 50" in capsys.readouterr().err
    assert main(["track", str(det), "--ego", str(ego), "-o", str(out), "--interpolate-ego"]) == 0
    tracks = read_tracks(out)
    moving = tmp_path / "moving.csv"
    args = ["--ego", str(ego), "--interpolate-ego", "--moving-only"]
    assert main(["track", str(det), *args, "-o", str(moving)]) == 0
    only = read_tracks(moving)
    assert only.size > 0 and (only["moving"] == 1).all()
    np.testing.assert_array_equal(only, tracks[tracks["moving"] == 1])
    # World frame: the parked sedan (world (-3.5, 30)) stays put there while it approaches from
    # 27 m to 0 m in the radar frame, and is never moving.
    car = tracks[np.hypot(tracks["world_x"] + 3.5, tracks["world_y"] - 30.0) < 3.0]
    assert car.size > 50 and not car["moving"].any()
    assert np.ptp(car["y"]) > 20 and np.ptp(car["world_y"]) < 5 and np.ptp(car["world_x"]) < 2
    capsys.readouterr()
    # ego.csv that does not cover the detections: the error names the frames.
    write_ego(ego, r.ego[r.ego["frame"] >= 3])
    assert main(["track", str(det), "--ego", str(ego), "-o", str(out), "--interpolate-ego"]) == 2
    err = capsys.readouterr().err
    assert "ego.csv: detection frames 0, 1, 2 are outside the ego file's frames 3..159" in err
    # Ego from the detections alone.
    est = tmp_path / "est.csv"
    assert main(["track", str(det), "--estimate-ego", "-o", str(est), "--moving-only"]) == 0
    assert read_tracks(est).size > 0


# --- Without the simulator: a small point-level drive of our own -----------------------------


DET = np.dtype([("x", float), ("y", float), ("velocity", float), ("amplitude", float)])


def own_drive(rng, frames=40, speed=5.0):
    """A post at world (2, 20) and a pedestrian crossing at 1.2 m/s from world (-4, 12), four
    plots each per frame, seen from a radar driving along +y at ``speed`` (no yaw)."""
    out = []
    for k in range(frames):
        t = 0.05 * k
        rows = []
        for wx, wy, gvx, amp in ((2.0, 20.0, 0.0, 25.0), (-4.0 + 1.2 * t, 12.0, 1.2, 15.0)):
            x = wx + np.array([0, 0.15, 0, 0.15]) + rng.normal(0, 0.05, 4)
            y = wy - speed * t + np.array([0, 0, 0.15, 0.15]) + rng.normal(0, 0.05, 4)
            r = np.hypot(x, y)
            v = (gvx * x - speed * y) / r + rng.normal(0, 0.06, 4)
            rows += list(zip(x, y, v, np.full(4, amp), strict=True))
        out.append((t, np.array(rows, dtype=DET)))
    return out


def test_own_drive_static_radar_is_exact(rng):
    plain, ego = Tracker(), Tracker(ego_params=EgoParams())
    for t, det in own_drive(rng, speed=0.0):
        np.testing.assert_array_equal(plain.step(det, t), ego.step(det, t, ego=(0.0, 0.0, 0.0)))
        np.testing.assert_array_equal(plain.last["state"], ego.last["state"])


@pytest.mark.parametrize("filter_frame", ["world", "radar"])
def test_own_drive_moving_radar(rng, filter_frame):
    tr = Tracker(ego_params=EgoParams(filter_frame=filter_frame))
    for t, det in own_drive(rng):
        out = tr.step(det, t, ego=(0.0, 5.0, 0.0))
    assert tr.last["ego"]["pose"][1] == pytest.approx(5.0 * 0.05 * 39)
    post = out[np.hypot(out["world_x"] - 2.07, out["world_y"] - 20.07) < 0.5]
    ped = out[np.hypot(out["world_x"] - (-4 + 1.2 * 1.95 + 0.07), out["world_y"] - 12.07) < 0.6]
    assert len(post) == 1 and len(ped) == 1
    assert not post["moving"][0] and ped["moving"][0]
    assert post["y"][0] == pytest.approx(20.07 - 5.0 * 1.95, abs=0.5)  # radar frame
    assert abs(post["vy"][0]) < 0.5  # over the ground
    assert ped["vx"][0] == pytest.approx(1.2, abs=0.5)
    # Compensated velocities: the post's plots are ~0 m/s over the ground.
    assert np.abs(tr.last["compensated_velocity"][:4]).max() < 0.3
    assert not tr.last["plot_moving"][:4].any()


def test_own_drive_ego_estimated_from_the_plots(rng):
    tr = Tracker(ego_params=EgoParams(estimate_from_radar=True))
    for t, det in own_drive(rng, frames=20):  # both objects >= 7 m away: compact, < 2 deg wide
        tr.step(det, t)
        # Two compact objects alone are fitted exactly by a wrong ego velocity (two directions,
        # two unknowns): the fit says so, and the radar is then treated as static.
        assert tr.last["ego"]["unreliable"] and not tr.last["ego"]["valid"]
        assert tr.last["ego"]["vy"] == 0.0


def test_own_drive_bad_ego(rng):
    frames = own_drive(rng, frames=2)
    tr = Tracker(ego_params=EgoParams())
    with pytest.raises(ValueError, match="ego"):
        tr.step(frames[0][1], frames[0][0], ego=(np.nan, 5.0, 0.0))
    tr = Tracker()
    tr.step(frames[0][1], frames[0][0])
    with pytest.raises(FmcwtrackError, match="ego motion given after frames without it"):
        tr.step(frames[1][1], frames[1][0], ego=(0.0, 5.0, 0.0))
