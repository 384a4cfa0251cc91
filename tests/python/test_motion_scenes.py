"""The motion scenes (stops, standing people, parked objects), the route + speed-profile model,
the baseline preset and the motion acceptance harness (fmcwtrack.eval.motion)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from fmcwtrack import cluster_points, metrics, presets, sim
from fmcwtrack.cluster import ClusterParams
from fmcwtrack.errors import FmcwtrackError
from fmcwtrack.eval import motion
from fmcwtrack.eval.experiments import run_points_experiment
from fmcwtrack.io.schema import TRACKS_DTYPE, TRUTH_DTYPE
from fmcwtrack.sim.scenario import route_distance
from fmcwtrack.track import TrackParams

MOTION = ("stop_and_go", "stop_and_go-moving", "standing_people", "parked", "parked_pair")


def _truth(name, seed=1):
    return sim.simulate_points(sim.load_scenario(name), seed=seed)


def _standstills(t, dt):
    """Durations (s) and indices of the runs of rows with zero ground speed."""
    speed = np.hypot(t["vx"], t["vy"])
    still = speed < 1e-9
    out = []
    k = 0
    while k < len(still):
        if still[k]:
            j = k
            while j + 1 < len(still) and still[j + 1]:
                j += 1
            out.append(((j - k) * dt, k, j))
            k = j + 1
        else:
            k += 1
    return out


def test_motion_group_and_names():
    assert set(MOTION) <= set(sim.names())
    assert tuple(sim.expand("motion")) == MOTION


@pytest.mark.parametrize("name", ["stop_and_go", "stop_and_go-moving"])
def test_stop_and_go_stops(name):
    r = _truth(name)
    s = r.scenario
    dt = s.frame_period_s
    assert s.duration_s == pytest.approx(8.0)
    assert (s.ego.vy > 0) == name.endswith("-moving")
    by_cls = {o.cls: o for o in s.objects}
    want = {"sedan": (2.0, 3.0), "pedestrian": (2.9, 3.1), "bicycle": (2.0, 3.0)}
    for cls, (lo, hi) in want.items():
        t = r.truth[r.truth["id"] == by_cls[cls].id]
        stops = _standstills(t, dt)
        assert len(stops) == 1, cls  # one stop, moving before and after
        dur, a, b = stops[0]
        assert lo <= dur <= hi, (cls, dur)
        assert a > 0 and b < len(t) - 1  # it arrives and it leaves
        speed = np.hypot(t["vx"], t["vy"])
        assert speed[: a - 25].min() > 0.5 and speed[b + 30 :].min() > 0.5, cls
        # Smooth braking and acceleration: <= 2.5 m/s^2 between frames, no jump.
        assert np.abs(np.diff(speed)).max() <= 2.5 * dt + 1e-9, cls
        if cls == "sedan":
            rng_m = np.hypot(t["x"][a : b + 1], t["y"][a : b + 1])
            assert 20.0 <= rng_m.min() and rng_m.max() <= 30.0
            assert speed.max() == pytest.approx(6.0)


def test_standing_people_stand_5_to_10_s_at_different_times():
    r = _truth("standing_people")
    s = r.scenario
    assert 15.0 <= s.duration_s <= 20.0
    people = [o for o in s.objects if o.cls == "pedestrian"]
    assert 3 <= len(people) <= 4 and len(people) == len(s.objects)
    starts = []
    for o in people:
        t = r.truth[r.truth["id"] == o.id]
        stops = _standstills(t, s.frame_period_s)
        assert len(stops) == 1
        dur, a, b = stops[0]
        assert 5.0 <= dur <= 10.0, (o.id, dur)
        assert a > 0 and b < len(t) - 1  # walks in and walks on
        starts.append(round(float(t["time"][a]), 3))
        # Furniture within 1 m of where this person stands, for two of them.
    assert len(set(starts)) == len(starts)
    near = 0
    for o in people:
        t = r.truth[r.truth["id"] == o.id]
        _, a, _ = _standstills(t, s.frame_period_s)[0]
        p = np.array([t["x"][a], t["y"][a]])
        d = [math.dist(p, c.position) for c in s.clutter]
        near += min(d) <= 1.0
    assert near >= 2


@pytest.mark.parametrize("name", MOTION)
def test_static_world_objects_never_move(name):
    r = _truth(name)
    objs = r.objects
    assert set(objs["id"].tolist()) == {o.id for o in r.scenario.all_objects}
    static = objs["id"][objs["static"]]
    assert static.size >= 2
    for i in static:
        t = r.truth[r.truth["id"] == i]
        assert t.size and (t["moving"] == 0).all()
        assert np.ptp(t["world_x"]) < 1e-9 and np.ptp(t["world_y"]) < 1e-9
    for i in objs["id"][~objs["static"]]:  # every mover moves at some time
        assert (r.truth["moving"][r.truth["id"] == i] == 1).any()
    if name in ("parked", "parked_pair"):
        assert objs["static"].all() and r.scenario.num_frames == 60


def test_parked_car_is_seen_from_its_corner():
    s = sim.load_scenario("parked")
    car = next(o for o in s.all_objects if o.cls == "sedan")
    length, width = car.size
    h = math.radians(car.heading_deg)
    # The radar (at the origin) in the car's body frame: outside both slabs of its faces, so
    # the nearest point of the car is a corner and two faces look toward the radar.
    dx, dy = -car.position[0], -car.position[1]
    bx = dx * math.cos(h) + dy * math.sin(h)
    by = -dx * math.sin(h) + dy * math.cos(h)
    assert abs(bx) > width / 2 and abs(by) > length / 2
    assert 30.0 <= math.degrees(math.atan2(abs(bx), abs(by))) <= 60.0
    assert {o.cls for o in s.all_objects} == {"sedan", "bicycle", "pedestrian", "post"}


def test_parked_pair_gaps():
    s = sim.load_scenario("parked_pair")
    cars = [o for o in s.all_objects if o.cls == "sedan"]
    assert len(cars) == 2 and all(o.heading_deg == 0.0 for o in cars)
    gap = abs(cars[0].position[0] - cars[1].position[0]) - cars[0].size[1]
    assert gap == pytest.approx(1.0)
    ped = next(o for o in s.all_objects if o.cls == "pedestrian")
    post = next(o for o in s.all_objects if o.cls == "post")
    assert math.dist(ped.position, post.position) == pytest.approx(1.0)


def test_route_speed_profile_integrates_the_speed():
    prof = ((1.0, 4.0), (3.0, 0.0), (5.0, 0.0), (6.0, 2.0))
    t = np.linspace(0.0, 8.0, 8001)
    s, v = route_distance(prof, t)
    # Speed: 4 before t = 1, linear ramps between the knots, 2 after the last.
    np.testing.assert_allclose(v, np.interp(t, [1, 3, 5, 6], [4, 0, 0, 2]), atol=1e-12)
    # Distance: the integral of the speed (trapezoids on a fine grid), 0 at t = 0.
    ref = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
    np.testing.assert_allclose(s, ref, atol=1e-6)
    assert s[-1] == pytest.approx(4 + 4 + 0 + 1 + 4)


def test_route_object_follows_the_polyline_and_leaves_at_its_end():
    o = sim.ObjectSpec(
        cls="pedestrian", route=((0.0, 5.0), (2.0, 5.0), (2.0, 7.0)), speed_profile=((0.0, 1.0),)
    )
    s = sim.Scenario(objects=(o,), duration_s=6.0, noise=sim.NoiseSpec(false_alarm_rate=0.0))
    r = sim.simulate_points(s, seed=1)
    t = r.truth
    at = {
        round(float(x), 2): (float(a), float(b))
        for x, a, b in zip(t["time"], t["x"], t["y"], strict=True)
    }
    assert at[1.0] == pytest.approx((1.0, 5.0)) and at[3.0] == pytest.approx((2.0, 6.0))
    assert t["time"].max() == pytest.approx(4.0)  # 4 m of route at 1 m/s
    assert not o.is_static


def test_route_toml_round_trip_and_errors(tmp_path):
    s = sim.load_scenario("stop_and_go").with_(frames=30)
    p = tmp_path / "s.toml"
    p.write_text(sim.scenario_to_toml(s))
    s2 = sim.load_scenario(str(p))
    a, b = sim.simulate_points(s, seed=2), sim.simulate_points(s2, seed=2)
    np.testing.assert_array_equal(a.truth, b.truth)
    np.testing.assert_array_equal(a.detections, b.detections)
    bad = {
        "speed_profile = [[0.0, -1.0]]": "speed_profile: speeds must be >= 0",
        "speed_profile = [[1.0, 1.0], [0.5, 1.0]]": "speed_profile: times must be strictly",
        'speed_profile = "fast"': "speed_profile: expected a list",
    }
    for line, msg in bad.items():
        q = tmp_path / "bad.toml"
        q.write_text(f'[[objects]]\nclass = "sedan"\nroute = [[0.0, 5.0], [5.0, 5.0]]\n{line}\n')
        with pytest.raises(FmcwtrackError, match=msg) as e:
            sim.load_scenario(str(q))
        assert "objects[0]" in str(e.value) and "\n" not in str(e.value)
    q = tmp_path / "noprof.toml"
    q.write_text('[[objects]]\nclass = "sedan"\nroute = [[0.0, 5.0], [5.0, 5.0]]\n')
    with pytest.raises(FmcwtrackError, match="a route needs a speed profile"):
        sim.load_scenario(str(q))


# ---------------------------------------------------------------------------------------------
# The baseline preset


def test_baseline_preset_is_gnn_standard_dbscan_and_no_rules():
    assert "baseline" in presets.names()
    tables = presets.load_preset("baseline")
    assert set(tables) == {"cluster", "track"}
    tp = TrackParams.from_mapping(tables["track"], "baseline: [track]")
    cp = ClusterParams.from_mapping(tables["cluster"], "baseline: [cluster]")
    assert tp.associator == "mahalanobis_gnn"
    rules = [k for k in vars(tp) if k.endswith("_enabled")]
    assert rules and not any(getattr(tp, k) for k in rules)
    assert tp == TrackParams.paper(associator="mahalanobis_gnn")
    assert (cp.mode, cp.eps_m, cp.min_pts, cp.velocity_scale_s) == ("standard", 1.5, 2, None)
    assert "baseline" in presets.describe()


def test_track_preset_key_in_a_parameter_file(tmp_path):
    from fmcwtrack.params import load_params_file

    p = tmp_path / "p.toml"
    p.write_text('[track]\npreset = "paper"\nconfirm_hits = 3\n')
    tp = TrackParams.from_mapping(load_params_file(p)["track"])
    assert tp == TrackParams.paper(confirm_hits=3)
    p.write_text('[track]\npreset = "nope"\n')
    with pytest.raises(FmcwtrackError, match="preset = 'nope': must be one of paper"):
        TrackParams.from_mapping(load_params_file(p)["track"])
    p.write_text('[cluster]\npreset = "paper"\n')  # only [track] has named presets
    with pytest.raises(FmcwtrackError, match=r"\[cluster\]: unknown key 'preset'"):
        load_params_file(p)


def test_baseline_clustering_is_sklearn_dbscan_on_simulated_plots():
    from sklearn.cluster import DBSCAN

    cp = motion.baseline_variant().params()[1]
    r = _truth("stop_and_go")
    for k in (10, 80, 140):
        d = r.frame_detections(k)
        ours, _ = cluster_points(d, cp)
        X = np.column_stack([d["x"], d["y"]]).astype(np.float32).astype(np.float64)
        ref = DBSCAN(eps=1.5, min_samples=2).fit(X)
        core = np.zeros(len(d), bool)
        core[ref.core_sample_indices_] = True
        assert ((ours < 0) == (ref.labels_ < 0)).all()
        mapping = {}
        for i in np.flatnonzero(core):
            assert mapping.setdefault(ref.labels_[i], ours[i]) == ours[i]
        assert len(set(mapping.values())) == len(mapping)


# ---------------------------------------------------------------------------------------------
# The harness


def test_harness_numbers_equal_metrics_evaluate_on_the_same_run():
    base = motion.baseline_variant()
    for variant in (motion.defaults_variant(), base):
        row = motion.run_one("stop_and_go", 2, variant, "points", None)
        tp, cp = variant.params()
        ref = run_points_experiment("stop_and_go", seed=2, cluster_params=cp, track_params=tp)
        m = metrics.evaluate(ref["tracks"], ref["truth"], frames=ref["frames"])
        for key in ("mota", "idf1", "id_switches"):
            assert row[key] == m[key], key
        assert row["frames"] == 160
        # The distinct ids per object: from the CLEAR-MOT matches.
        ev = metrics.evaluate_detailed(ref["tracks"], ref["truth"], frames=ref["frames"])
        assert sum(o["tp"] for o in ev.per_object) == ev.matches.size
        assert row["max_ids"] >= 1 and row["max_ids"] == max(row["ids_per_object"].values())
    # One seed pooled is the run itself.
    res = motion.evaluate(["parked"], [1], [motion.defaults_variant(), base], ("points",))
    for v in ("defaults", "baseline"):
        run = next(r for r in res["runs"] if r["variant"] == v)
        pooled = next(p for p in res["pooled"] if p["variant"] == v and p["group"] == "all")
        for key in motion.KEYS:
            assert pooled[key] == run[key], (v, key)
        assert not [p for p in res["pooled"] if p["variant"] == v and p["group"] == "held_out"]


@pytest.mark.parametrize("level", ["points", "adc"])
def test_retracked_variants_equal_their_own_runs(level):
    # run_variants simulates (and detects) once and re-tracks for the second variant: the same
    # numbers as a run of its own.
    variants = [motion.defaults_variant(), motion.baseline_variant()]
    shared = motion.run_variants("parked_pair", 3, variants, level, 12)
    for v, row in zip(variants, shared, strict=True):
        own = motion.run_one("parked_pair", 3, v, level, 12)
        np.testing.assert_array_equal(row["_runs"][0], own["_runs"][0])
        for key in motion.KEYS:
            assert row[key] == own[key], (v.name, key)


def test_pooled_counts_are_the_sums_over_the_seeds():
    res = motion.evaluate(["stop_and_go"], [1, 4], [motion.defaults_variant()], ("points",))
    runs = res["runs"]
    pooled = {p["group"]: p for p in res["pooled"]}
    assert set(pooled) == {"train", "held_out", "all"}
    for key in ("id_switches", "static_as_moving", "split_objects", "missed_objects"):
        assert pooled["all"][key] == sum(r[key] for r in runs), key
    assert pooled["all"]["max_ids"] == max(r["max_ids"] for r in runs)
    assert pooled["train"]["idf1"] == runs[0]["idf1"] and pooled["held_out"]["seeds"] == [4]


def _rows(dtype, **cols):
    a = np.zeros(len(next(iter(cols.values()))), dtype)
    for k, v in cols.items():
        a[k] = v
    return a


def test_static_as_moving_counts_static_objects_matched_to_a_moving_track():
    # Truth: object 1 static at (0, 10), object 2 moving; 4 frames.
    f = np.array([0, 1, 2, 3] * 2)
    truth = _rows(
        TRUTH_DTYPE,
        frame=f,
        id=[1] * 4 + [2] * 4,
        x=[0.0] * 4 + [5.0, 5.5, 6.0, 6.5],
        y=[10.0] * 8,
        moving=[0] * 4 + [1] * 4,
    )
    # Tracks without a motion column: the moving flag decides.
    dt = np.dtype([(n, TRACKS_DTYPE[n]) for n in TRACKS_DTYPE.names if n != "motion"])
    trk = _rows(
        dt,
        frame=f,
        track_id=[7] * 4 + [8, 8, 9, 9],
        status=["confirmed"] * 8,
        moving=[0, 0, 1, 0, 1, 1, 1, 1],
        x=truth["x"] + 0.1,
        y=truth["y"],
    )
    s = motion.score(trk, truth, range(4), {1})
    assert s["static_as_moving"] == 1 and s["static_as_moving_ids"] == [1]
    assert s["ids_per_object"] == {1: 1, 2: 2} and s["max_ids"] == 2 and s["split_objects"] == 1
    assert s["id_switches"] == 1 and s["missed_objects"] == 0
    trk["moving"][:4] = 0
    assert motion.score(trk, truth, range(4), {1})["static_as_moving"] == 0
    # With the tracker's motion state column, the state decides instead of `moving`.
    trk2 = np.zeros(len(trk), TRACKS_DTYPE)
    for k in dt.names:
        trk2[k] = trk[k]
    trk2["motion"] = ["static", "stopped", "moving", "static"] + ["moving"] * 4
    assert "motion" in TRACKS_DTYPE.names
    assert motion.score(trk2, truth, range(4), {1})["static_as_moving"] == 1
    trk2["motion"][2] = "stopped"
    trk2["moving"][2] = 1  # the flag alone no longer counts
    assert motion.score(trk2, truth, range(4), {1})["static_as_moving"] == 0
    # With the motion states off, the moving flag decides again.
    trk2["motion"] = "static"
    assert motion.score(trk2, truth, range(4), {1}, motion_state=False)["static_as_moving"] == 1
    assert motion.score(trk2, truth, range(4), {1})["static_as_moving"] == 0


def test_each_variant_is_scored_by_its_own_motion_output():
    rows = motion.run_variants(
        "stop_and_go", 1, [motion.defaults_variant(), motion.baseline_variant()], "points"
    )
    assert [r["motion_state"] for r in rows] == [True, False]  # the baseline is paper()
    for r in rows:
        tr, gt, fr = r["_runs"]
        static = motion.static_ids(sim.load_scenario("stop_and_go"))
        assert (
            r["static_as_moving"]
            == motion.score(tr, gt, fr, static, r["motion_state"])["static_as_moving"]
        )
    # The baseline has no motion states: its motion column is its moving flag's.
    base_tracks = rows[1]["_runs"][0]
    assert base_tracks["moving"].any()
    assert list(base_tracks["motion"]) == [
        "moving" if m else "static" for m in base_tracks["moving"]
    ]


def test_acceptance_lists_the_failing_seeds():
    def run(variant, seed, **kw):
        base = {k: 0 for k in motion.KEYS}
        base.update(mota=0.95, idf1=0.96, max_ids=1)
        base.update(kw)
        return {"scene": "stop_and_go", "level": "points", "variant": variant, "seed": seed, **base}

    runs = [
        run("defaults", 1),
        run("defaults", 4, id_switches=3, idf1=0.90),
        run("baseline", 1, idf1=0.97),
        run("baseline", 4, idf1=0.80),
    ]
    rows = {r["check"]: r for r in motion.acceptance({"runs": runs})}
    assert rows["id_switches <= 1 per run"]["failing"] == [(4, 3)]
    assert rows["idf1 >= 0.95 per run"]["failing"] == [(4, 0.90)]
    assert rows["mota >= 0.9 per run"]["met"] and rows["static_as_moving <= 0 per run"]["met"]
    assert rows["IDF1 >= baseline's per run"]["failing"] == [(1, 0.96)]
    text = motion.format_acceptance(list(rows.values()))
    assert "| stop_and_go | points | id_switches <= 1 per run | no | 4 (3) |" in text


def test_main_writes_json_and_markdown(tmp_path, capsys):
    out = tmp_path / "m.json"
    rc = motion.main(
        ["--scenes", "parked_pair", "--seeds", "1", "4", "--json", str(out), "--quiet"]
    )
    assert rc == 0
    text = capsys.readouterr().out
    assert "parked_pair" in text and "pooled, held out" in text and "seed 4 (held out)" in text
    data = json.loads(out.read_text())
    assert data["train_seeds"] == [1, 2, 3] and data["held_out_seeds"] == [4, 5, 6]
    assert len(data["runs"]) == 4  # 2 seeds x {defaults, baseline}
    assert {r["variant"] for r in data["runs"]} == {"defaults", "baseline"}
    assert "## Acceptance (every seed)" in text
    assert {a["check"] for a in data["acceptance"]} == {
        "max_ids <= 1 per run",
        "missed_objects <= 0 per run",
        "IDF1 >= baseline's per run",
    }


def test_main_rejects_bad_options(capsys):
    assert motion.main(["--jobs", "0"]) == 2
    assert "--jobs" in capsys.readouterr().err
    assert motion.main(["--scenes", "nope"]) == 2
    assert "unknown scenario" in capsys.readouterr().err
    assert motion.main(["--set", "track.nope=1"]) == 2
    assert "nope" in capsys.readouterr().err
    assert motion.main(["--set", "nonsense"]) == 2
    err = capsys.readouterr().err
    assert "expected track.KEY=VALUE" in err and err.count("\n") == 1


@pytest.mark.parametrize("name", ["stop_and_go", "stop_and_go-moving"])
def test_demo_runs_a_motion_scene(tmp_path, name):
    import os
    import subprocess
    import sys

    import fmcwtrack

    env = dict(os.environ, PYTHONPATH=os.path.dirname(os.path.dirname(fmcwtrack.__file__)))
    out = tmp_path / "d"
    args = ["demo", "--scenario", name, "--frames", "30", "--no-plots", "--no-keep-capture"]
    p = subprocess.run(
        [sys.executable, "-m", "fmcwtrack", *args, "-o", str(out)],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert p.returncode == 0, p.stderr
    m = json.loads((out / "metrics.json").read_text())
    # The moving radar's ego motion reaches the tracker: its static posts are tracked too.
    assert m["mota"] > 0.7 and m["idf1"] > 0.8, m
