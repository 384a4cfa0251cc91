"""Scenario descriptions: TOML loading and errors, the named library, TI .cfg writing."""

from __future__ import annotations

import math

import numpy as np
import pytest

import fmcwtrack
from fmcwtrack import sim
from fmcwtrack.errors import FmcwtrackError
from fmcwtrack.sim.scenario import ego_poses, object_states

GOOD = """
name = "toy"
duration_s = 2.0
seed = 4

[ego]
vy = 2.0

[[objects]]
class = "sedan"
position = [1.0, 12.0]
velocity = [0.0, 1.5]

[[objects]]
class = "pedestrian"
waypoints = [[0.0, -2.0, 8.0], [1.0, -1.0, 8.0], [2.0, -1.0, 9.0]]

[[clutter]]
class = "post"
position = [3.0, 6.0]
"""


def write(tmp_path, text, name="s.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_toml_loads_all_parts(tmp_path):
    s = sim.load_scenario(write(tmp_path, GOOD + "[noise]\nfalse_alarm_rate = 3.0\n"))
    assert s.name == "toy" and s.seed == 4 and s.num_frames == 40
    assert s.ego.vy == 2.0 and s.noise.false_alarm_rate == 3.0
    assert [o.cls for o in s.all_objects] == ["sedan", "pedestrian", "post"]
    assert [o.id for o in s.all_objects] == [1, 2, 3]
    assert s.objects[1].waypoints[1] == (1.0, -1.0, 8.0)
    assert s.clutter[0].size == (0.15, 0.15)


@pytest.mark.parametrize(
    "patch, key, reason",
    [
        ("[noise]\nrange_std = 0.1\n", "noise.range_std", "unknown key"),
        ('[noise]\nrange_std_m = "big"\n', "noise.range_std_m", "expected a number"),
        ("[noise]\nrange_std_m = -1.0\n", "noise.range_std_m", ">= 0"),
        ('[[objects]]\nclass = "truck"\n', "objects[2].class", "unknown class"),
        ("[[objects]]\nposition = [1.0, 2.0]\n", "objects[2].class", "missing"),
        (
            '[[objects]]\nclass = "sedan"\nposition = [1.0]\n',
            "objects[2].position",
            "expected [x, y]",
        ),
        (
            '[[objects]]\nclass = "sedan"\nwaypoints = [[1.0, 0.0, 5.0], [0.5, 1.0, 5.0]]\n',
            "objects[2].waypoints",
            "increasing",
        ),
        ('[[objects]]\nclass = "sedan"\ncolour = "red"\n', "objects[2].colour", "unknown key"),
        ('[[clutter]]\nclass = "post"\nvelocity = [1.0, 0.0]\n', "clutter[1].velocity", "static"),
        ("[detection]\npd_max = 1.5\n", "detection.pd_max", "(0, 1]"),
        ("[detection]\nsnr50_db = nan\n", "detection.snr50_db", "finite"),
        ("[detection]\nradar_constant_db = inf\n", "detection.radar_constant_db", "finite"),
        ("[radar]\nnum_rx = 0\n", "radar", "num_rx"),
        ("[radar]\nwarp = 9\n", "radar.warp", "unknown key"),
        ("colour = 3\n", "colour", "unknown key"),
    ],
)
def test_toml_errors_name_key_and_reason(tmp_path, patch, key, reason):
    # Append tables at the end (top-level keys must come first in TOML: put those at the top).
    text = patch + GOOD if not patch.startswith("[") else GOOD + patch
    path = write(tmp_path, text)
    with pytest.raises(FmcwtrackError) as e:
        sim.load_scenario(path)
    msg = str(e.value)
    assert str(path) in msg and key in msg and reason in msg, msg
    assert "\n" not in msg


def test_malformed_toml_syntax_names_file_and_line(tmp_path):
    path = write(tmp_path, GOOD + "\n[noise\n")
    with pytest.raises(FmcwtrackError, match=r"malformed TOML.*line"):
        sim.load_scenario(path)


def test_missing_file(tmp_path):
    with pytest.raises(FmcwtrackError, match="cannot read scenario"):
        sim.load_scenario(tmp_path / "nope.toml")


def test_unknown_name_lists_known_ones():
    with pytest.raises(FmcwtrackError) as e:
        sim.load_scenario("B-truck-radial")
    msg = str(e.value)
    for n in ("A", "B-sedan-radial", "C", "crossing", "dense", "default"):
        assert n in msg
    with pytest.raises(FmcwtrackError, match="group"):
        sim.load_scenario("B")


def test_toml_round_trip_reproduces_the_run(tmp_path):
    for name in ("C", "crossing"):
        s = sim.load_scenario(name).with_(frames=30)
        path = write(tmp_path, sim.scenario_to_toml(s), f"{name}.toml")
        s2 = sim.load_scenario(path)
        a, b = sim.simulate_points(s, seed=3), sim.simulate_points(s2, seed=3)
        np.testing.assert_array_equal(a.detections, b.detections)
        np.testing.assert_array_equal(a.truth, b.truth)


def test_library_contents():
    names = sim.names()
    assert {"A", "C", "crossing", "dense", "default"} <= set(names)
    b = sim.expand("B")
    assert len(b) == 6 and "B-pedestrian-radial" in b and "B-sedan-tangential" in b
    for n in b:
        s = sim.load_scenario(n)
        assert len(s.runs) == 5 and len(s.clutter) == 3
        assert all(not o.is_static for o in s.objects)
    assert len(sim.load_scenario("dense").all_objects) >= 20
    d = sim.load_scenario("default")
    assert d.num_frames == 200 and d.frame_period_s == pytest.approx(0.05) and d.ego.vy == 0
    c = sim.load_scenario("C")
    assert math.hypot(c.ego.vx, c.ego.vy) == pytest.approx(5.0)
    assert sum(o.cls == "post" for o in c.clutter) == 6 and any(o.cls == "sedan" for o in c.clutter)
    assert {o.cls for o in c.objects} == {"pedestrian", "bicycle"}
    a = sim.load_scenario("A")
    assert all(o.is_static for o in a.all_objects) and a.ego.vx == a.ego.vy == 0


def test_crossing_pedestrians_come_within_about_a_metre():
    s = sim.load_scenario("crossing")
    t = np.arange(0, s.duration_s, 0.01)
    p = [object_states(o, t) for o in s.objects]
    gap = np.hypot(p[0][1] - p[1][1], p[0][2] - p[1][2])
    assert gap.min() == pytest.approx(1.0, abs=0.01)
    assert s.noise.false_alarm_rate >= 20


def test_ego_pose_integration_matches_numerical():
    e = sim.EgoSpec(x=1.0, y=-2.0, heading_deg=20.0, vx=0.5, vy=6.0, yaw_rate_dps=15.0)
    t = np.linspace(0, 4, 4001)
    x, y, h, vxs, vys = ego_poses(e, t)
    dt = t[1] - t[0]
    xn = e.x + np.concatenate([[0], np.cumsum((vxs[1:] + vxs[:-1]) / 2 * dt)])
    yn = e.y + np.concatenate([[0], np.cumsum((vys[1:] + vys[:-1]) / 2 * dt)])
    np.testing.assert_allclose(x, xn, atol=1e-5)
    np.testing.assert_allclose(y, yn, atol=1e-5)
    np.testing.assert_allclose(np.hypot(vxs, vys), math.hypot(0.5, 6.0))
    assert h[-1] == pytest.approx(math.radians(20 + 60))


def test_ti_cfg_round_trip():
    cfg = fmcwtrack.RadarConfig.default()
    cfg.frame_period_s = 0.1
    back = fmcwtrack.RadarConfig.from_ti_cfg_text(sim.radar_to_ti_cfg(cfg))
    for k in (
        "start_freq_hz",
        "slope_hz_per_s",
        "idle_time_s",
        "adc_start_time_s",
        "ramp_end_time_s",
        "samples_per_chirp",
        "sample_rate_hz",
        "loops_per_frame",
        "num_rx",
        "frame_period_s",
        "iq_swap",
    ):
        assert getattr(back, k) == pytest.approx(getattr(cfg, k)), k
    assert list(back.tx_order) == list(cfg.tx_order)
    assert back.range_resolution_m == pytest.approx(0.1220, abs=1e-4)


def test_python_builder():
    s = sim.Scenario(
        name="mine",
        duration_s=1.0,
        objects=(sim.ObjectSpec(cls="bicycle", position=(0.0, 10.0), velocity=(2.0, 0.0)),),
        clutter=(sim.ObjectSpec(cls="guard_rail", position=(5.0, 15.0), length=8.0),),
    )
    r = sim.simulate_points(s, seed=1)
    assert set(np.unique(r.truth["id"])) == {1, 2}
    with pytest.raises(FmcwtrackError, match=r"objects\[0\]\.class"):
        sim.Scenario(objects=(sim.ObjectSpec(cls="tram"),))


def test_docs_example_toml_loads(tmp_path):
    import pathlib
    import re

    doc = pathlib.Path(__file__).resolve().parents[2] / "docs" / "sim.md"
    block = re.search(r"```toml\n(.*?)```", doc.read_text(), re.S).group(1)
    s = sim.load_scenario(write(tmp_path, block, "example.toml"))
    assert s.name == "example" and len(s.objects) == 3 and len(s.clutter) == 2
    assert s.objects[2].speed_profile[1] == (3.5, 0.0)
    r = sim.simulate_points(s)
    assert r.num_frames == 120 and len(r.detections) > 0


def test_radar_from_ti_cfg_relative_to_the_scenario(tmp_path):
    cfg = fmcwtrack.RadarConfig.default()
    cfg.frame_period_s = 0.1
    (tmp_path / "radar.cfg").write_text(sim.radar_to_ti_cfg(cfg))
    s = sim.load_scenario(
        write(tmp_path, 'duration_s = 3.0\n[radar]\ncfg = "radar.cfg"\nnum_rx = 4\n')
    )
    assert s.frame_period_s == pytest.approx(0.1) and s.num_frames == 30
    with pytest.raises(FmcwtrackError, match="missing.cfg"):
        sim.load_scenario(write(tmp_path, '[radar]\ncfg = "missing.cfg"\n', "m.toml"))
