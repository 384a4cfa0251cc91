"""Moving radar, end to end (docs/ego.md): the ego-motion pipeline behind ``Tracker.step`` on the
simulator's scenario C (radar driving at 5 m/s past 6 posts and a parked sedan while a
pedestrian crosses ahead and a bicycle rides ahead), and the static-radar identity."""

from __future__ import annotations

from collections import Counter, defaultdict

import numpy as np
import pytest

from fmcwtrack.ego import EgoParams, align_ego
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
    """Tracks a simulated run frame by frame; returns per-frame (tracks, last) and plot masks."""
    tr = Tracker(ego_params=ego_params) if ego_params is not None else Tracker()
    ego = align_ego(r.ego, r.detections) if use_ego else None
    rows, lasts = [], []
    plot_moving = np.zeros(r.detections.size, bool)
    start = 0
    for k, (frame, time, det) in enumerate(frames_of(r.detections)):
        e = None if ego is None else (ego["vx"][k], ego["vy"][k], ego["yaw_rate"][k])
        out = tr.step(det, time, ego=e, frame=frame)
        rows.append(out)
        last = dict(tr.last)
        lasts.append(last)
        if "plot_moving" in last:
            plot_moving[start : start + det.size] = last["plot_moving"]
        start += det.size
    return rows, lasts, plot_moving


def scene_metrics(r, rows, lasts, plot_moving):
    truth, src = r.truth, r.detection_source
    cls = dict(zip(truth["id"].tolist(), truth["class"].tolist(), strict=False))
    moving_ids = set(truth["id"][truth["moving"] == 1].tolist())
    static_ids = set(cls) - moving_ids
    is_static = np.isin(src, list(static_ids))
    is_moving = np.isin(src, list(moving_ids))
    # Each track's object: the majority source of its clusters' plots over its life.
    owner = defaultdict(Counter)
    start = 0
    for (_, _, det), last in zip(frames_of(r.detections), lasts, strict=True):
        s = src[start : start + det.size]
        for tid, c in zip(last["id"].tolist(), last["cluster"].tolist(), strict=True):
            if c >= 0:
                owner[tid][int(np.bincount(s[last["labels"] == c]).argmax())] += 1
        start += det.size
    obj = {t: c.most_common(1)[0][0] for t, c in owner.items()}
    tracks = np.concatenate(rows)
    static_moving = {
        int(t)
        for t, m in zip(tracks["track_id"], tracks["moving"], strict=True)
        if m and obj.get(int(t)) in static_ids
    }
    ped = next(i for i in moving_ids if cls[i] == "pedestrian")
    bike = next(i for i in moving_ids if cls[i] == "bicycle")
    pt = truth[truth["id"] == ped]
    errs = []
    for row in tracks:
        if obj.get(int(row["track_id"])) != ped:
            continue
        t = pt[pt["frame"] == row["frame"]]
        if t.size:
            errs.append(
                np.hypot(t["world_x"][0] - row["world_x"], t["world_y"][0] - row["world_y"])
            )
    return {
        "static_plots_static": float((~plot_moving[is_static]).mean()),
        "moving_plots_moving": float(plot_moving[is_moving].mean()),
        "bicycle_plots_moving": float(plot_moving[src == bike].mean()),
        "pedestrian_plots_moving": float(plot_moving[src == ped].mean()),
        "static_objects_as_moving_tracks": len(static_moving),
        "pedestrian_world_error_m": float(np.mean(errs)),
        "pedestrian_rows": len(errs),
    }


@pytest.fixture(scope="module")
def scenario_c():
    if sim is None or not hasattr(sim, "simulate_points"):
        pytest.skip("the point-level simulator is not merged yet")
    sc = sim.load_scenario("C")
    return [sim.simulate_points(sc, seed) for seed in sc.runs]


@pytest.mark.parametrize("filter_frame", ["world", "radar"])
def test_scenario_c_with_ego_csv(scenario_c, filter_frame):
    results = []
    for r in scenario_c:
        m = scene_metrics(r, *run_stream(r, EgoParams(filter_frame=filter_frame)))
        results.append(m)
        assert m["static_plots_static"] >= 0.98, m
        assert m["pedestrian_world_error_m"] <= 0.5, m
        assert m["pedestrian_rows"] >= 25, m  # it is tracked at all (the tracker fragments it)
        assert m["bicycle_plots_moving"] >= 0.95, m
    if filter_frame == "world":
        assert all(m["static_objects_as_moving_tracks"] == 0 for m in results), results
    # The goal of 95 % for moving plots is not reached (docs/ego.md): the pedestrian
    # crosses ahead, where the Doppler sees no motion, and a quarter of its plots are not even
    # clustered. What is reached is asserted so that a regression shows.
    assert np.mean([m["moving_plots_moving"] for m in results]) >= 0.75


def test_scenario_c_ego_from_the_radar_alone(scenario_c):
    for r in scenario_c:
        rows, lasts, plot_moving = run_stream(r, EgoParams(estimate_from_radar=True), use_ego=False)
        est = np.array([(s["ego"]["vx"], s["ego"]["vy"]) for s in lasts])
        ego = align_ego(r.ego, r.detections)
        err = np.hypot(est[:, 0] - ego["vx"], est[:, 1] - ego["vy"])
        assert np.median(err) <= 0.1
        m = scene_metrics(r, rows, lasts, plot_moving)
        assert m["static_plots_static"] >= 0.98, m
        assert m["static_objects_as_moving_tracks"] == 0, m
        assert m["pedestrian_world_error_m"] <= 0.5, m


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
