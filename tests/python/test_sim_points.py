"""Point-level simulation: determinism, geometry, noise and false-alarm statistics, truth, CLI."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy import stats

from fmcwtrack import sim
from fmcwtrack.cli import main
from fmcwtrack.conventions import static_radial_velocity
from fmcwtrack.io import csv as csvio
from fmcwtrack.io.schema import DETECTIONS_DTYPE, EGO_DTYPE, TRUTH_DTYPE
from fmcwtrack.sim import DetectionSpec, EgoSpec, NoiseSpec, ObjectSpec, Scenario

QUIET = NoiseSpec(false_alarm_rate=0.0, position_jitter_m=0.0, rcs_fluctuation="none")


def one(obj, frames=50, noise=QUIET, detection=None, ego=None):
    return Scenario(
        frames=frames,
        objects=() if obj is None else (obj,),
        noise=noise,
        detection=detection or DetectionSpec(),
        ego=ego or EgoSpec(),
    )


def test_seed_determinism():
    s = sim.load_scenario("default").with_(frames=60)
    a, b = sim.simulate_points(s, seed=11), sim.simulate_points(s, seed=11)
    for k in ("detections", "truth", "ego", "scatterers", "detection_source"):
        np.testing.assert_array_equal(getattr(a, k), getattr(b, k))
    c = sim.simulate_points(s, seed=12)
    assert len(c.detections) != len(a.detections) or not np.array_equal(c.detections, a.detections)
    np.testing.assert_array_equal(a.truth, c.truth)  # truth does not depend on the noise
    assert sim.simulate_points(s).seed == s.seed


def test_output_dtypes_and_conventions():
    r = sim.simulate_points(sim.load_scenario("C").with_(frames=40))
    d = r.detections
    assert d.dtype == DETECTIONS_DTYPE and r.truth.dtype == TRUTH_DTYPE and r.ego.dtype == EGO_DTYPE
    np.testing.assert_allclose(d["x"], d["range"] * np.sin(d["azimuth"]))
    np.testing.assert_allclose(d["y"], d["range"] * np.cos(d["azimuth"]))
    assert (np.diff(d["frame"]) >= 0).all() and (np.diff(r.truth["frame"]) >= 0).all()
    np.testing.assert_allclose(d["time"], d["frame"] * 0.05)
    vmax = r.scenario.radar.max_velocity_m_per_s
    assert (np.abs(d["velocity"]) <= vmax).all()
    assert (np.abs(d["azimuth"]) <= math.radians(60) + 0.1).all()


def test_sedan_seen_from_the_front_shows_no_rear_or_side_scatterers():
    # Sedan centred 15 m ahead, driving toward the radar: its front faces the radar.
    car = ObjectSpec(cls="sedan", position=(0.0, 15.0), velocity=(0.0, -1e-3))
    r = sim.simulate_points(one(car, frames=40), seed=2)
    sc = r.scatterers
    y = sc["range"] * np.cos(sc["azimuth"])
    x = sc["range"] * np.sin(sc["azimuth"])
    front = 15.0 - 2.25
    assert len(sc) > 40
    assert y.max() < front + 0.2  # nothing from the rear or the middle of the sides
    assert np.abs(x).max() <= 0.9 + 0.05
    # Seen from behind on the left (car at x = 8 heading +y): the rear and the near (left)
    # side are visible; the far (right) side and the front are hidden.
    side = ObjectSpec(cls="sedan", position=(8.0, 12.0), heading_deg=0.0)
    sc = sim.simulate_points(one(side, frames=40), seed=2).scatterers
    x = sc["range"] * np.sin(sc["azimuth"])
    y = sc["range"] * np.cos(sc["azimuth"])
    far_side = (x > 8.9 - 0.2) & (y > 9.75 + 0.4)
    assert not far_side.any()
    assert not ((y > 14.25 - 0.2) & (x > 7.3)).any()  # the front face (its near corner is seen)
    assert ((x < 7.3) & (y > 11)).sum() > 20  # the near side
    assert ((y < 9.95) & (x > 7.5)).sum() > 20  # the rear


def test_scatterers_are_redrawn_each_frame():
    car = ObjectSpec(cls="sedan", position=(-3.0, 12.0), heading_deg=0.0)
    r = sim.simulate_points(one(car, frames=3, noise=NoiseSpec(false_alarm_rate=0)), seed=5)
    f0, f1 = r.frame_scatterers(0), r.frame_scatterers(1)
    assert len(f0) > 10 and len(f1) > 10
    assert not np.array_equal(np.sort(f0["range"])[:10], np.sort(f1["range"])[:10])


def test_radar_equation_and_adc_amplitude():
    det = DetectionSpec(merge_cells=False)
    for r_m in (5.0, 20.0):
        post = ObjectSpec(cls="post", position=(0.0, r_m + 0.075))
        res = sim.simulate_points(one(post, frames=20, detection=det), seed=1)
        sc = res.scatterers
        np.testing.assert_allclose(sc["range"], r_m, atol=1e-9)
        np.testing.assert_allclose(
            sc["snr_db"], det.radar_constant_db + 10 * math.log10(1.0) - 40 * math.log10(r_m)
        )
        assert sim.processing_gain_db(res.scenario.radar) == pytest.approx(
            10 * math.log10(256 * 128 * 8)
        )
        # The ADC amplitude: SNR on the detector's map = per-sample SNR + range and Doppler FFT
        # gains less the Hann windows' SNR losses (2/3 each for large N: -1.76 dB).
        gain = sim.map_gain_db(res.scenario.radar)
        w_s, w_l = np.hanning(256), np.hanning(128)
        ref = 10 * math.log10((w_s.sum() ** 2 / (w_s**2).sum()) * (w_l.sum() ** 2 / (w_l**2).sum()))
        assert gain == pytest.approx(ref) and gain == pytest.approx(45.15 - 3.52, abs=0.05)
        np.testing.assert_allclose(sc["amplitude"], 32.0 * 10 ** ((sc["snr_db"] - gain) / 20))


def test_measurement_noise_statistics():
    # One post, every scatterer detected, no merging: detections minus true scatterer values
    # are the measurement noise.
    det = DetectionSpec(merge_cells=False, snr50_db=-50.0, pd_max=1.0)
    post = ObjectSpec(cls="post", position=(3.0, 12.0))
    r = sim.simulate_points(one(post, frames=3000, detection=det), seed=3)
    d, sc = r.detections, r.scatterers
    np.testing.assert_array_equal(d["frame"], sc["frame"])
    dr, daz, dv = (
        d["range"] - sc["range"],
        d["azimuth"] - sc["azimuth"],
        d["velocity"] - sc["velocity"],
    )
    n = len(d)
    for err, sigma in ((dr, 0.06), (daz, math.radians(1.2)), (dv, 0.06)):
        assert abs(err.mean()) < 4 * sigma / math.sqrt(n)
        assert err.std() == pytest.approx(sigma, rel=0.06)
        assert stats.normaltest(err).pvalue > 1e-3
    # Amplitude is Rician around the SNR (high SNR: std ~ 4.34 / sqrt(SNR) dB... ~0.1 dB).
    snr = sc["snr_db"][0]
    assert abs(np.median(d["amplitude"]) - snr) < 0.2


def test_false_alarm_statistics():
    noise = NoiseSpec(false_alarm_rate=8.0)
    r = sim.simulate_points(one(None, frames=4000, noise=noise), seed=9)
    d = r.detections
    assert (r.detection_source == 0).all() and len(r.truth) == 0
    counts = np.bincount(d["frame"], minlength=4000)
    assert counts.mean() == pytest.approx(8.0, abs=4 * math.sqrt(8 / 4000))
    assert counts.var() / counts.mean() == pytest.approx(1.0, abs=0.1)  # Poisson dispersion
    s = r.scenario
    lo, hi = s.detection.min_range_m, s.max_range_m
    assert stats.kstest(d["range"], stats.uniform(lo, hi - lo).cdf).pvalue > 1e-3
    sfov = math.sin(math.radians(60))
    assert stats.kstest(np.sin(d["azimuth"]), stats.uniform(-sfov, 2 * sfov).cdf).pvalue > 1e-3
    vmax = s.radar.max_velocity_m_per_s
    assert stats.kstest(d["velocity"], stats.uniform(-vmax, 2 * vmax).cdf).pvalue > 1e-3
    # False alarms are weak: just above the 50 % detection SNR.
    assert np.median(d["amplitude"]) < s.detection.snr50_db + 1.0


def test_detection_probability_falls_with_snr():
    det = DetectionSpec(merge_cells=False)
    measured, expected = [], []
    for rcs in (0.0005, 0.002, 0.01, 0.05):
        post = ObjectSpec(cls="post", position=(0.0, 20.075), rcs_scale=rcs)
        r = sim.simulate_points(one(post, frames=1500, detection=det), seed=4)
        snr = 80 + 10 * math.log10(rcs) - 40 * math.log10(20.0)
        pd = 0.99 / (1 + math.exp(-(snr - 12.0) / 1.5))
        expected.append(0.98 * pd)  # the post reflects in 98 % of frames
        measured.append(len(r.detections) / 1500)
    assert np.all(np.diff(measured) > 0)
    np.testing.assert_allclose(measured, expected, atol=0.04)


def test_static_reflector_radial_velocity_from_a_moving_radar():
    ego = EgoSpec(vx=0.8, vy=5.0)
    posts = tuple(
        ObjectSpec(cls="post", position=(x, y)) for x, y in ((3.0, 12.0), (-6.0, 20.0), (8.0, 9.0))
    )
    s = Scenario(frames=30, clutter=posts, noise=QUIET, ego=ego)
    sc = sim.simulate_points(s, seed=1).scatterers
    np.testing.assert_allclose(
        sc["velocity"], static_radial_velocity(0.8, 5.0, sc["azimuth"]), atol=1e-9
    )


def test_truth_world_frame_and_boxes_with_turning_radar():
    ego = EgoSpec(vy=4.0, yaw_rate_dps=5.0, heading_deg=15.0, x=2.0, y=-3.0)
    post = ObjectSpec(cls="post", position=(4.0, 15.0))
    car = ObjectSpec(cls="sedan", position=(-2.0, 18.0), heading_deg=0.0)
    walker = ObjectSpec(cls="pedestrian", position=(-3.0, 10.0), velocity=(1.0, 0.0))
    s = Scenario(frames=40, objects=(walker,), clutter=(post, car), noise=QUIET, ego=ego)
    r = sim.simulate_points(s, seed=1)
    t = r.truth
    for oid in (2, 3):  # static objects: constant world position, moving flag 0
        rows = t[t["id"] == oid]
        assert len(rows) == 40
        np.testing.assert_allclose(rows["world_x"], rows["world_x"][0], atol=1e-9)
        np.testing.assert_allclose(rows["world_y"], rows["world_y"][0], atol=1e-9)
        assert (rows["moving"] == 0).all()
    first = t[t["frame"] == 0]
    np.testing.assert_allclose(first["world_x"], first["x"])
    np.testing.assert_allclose(first["world_y"], first["y"])
    assert (t["xmin"] <= t["x"]).all() and (t["x"] <= t["xmax"]).all()
    assert (t["ymin"] <= t["y"]).all() and (t["y"] <= t["ymax"]).all()
    # The sedan's box: 1.8 x 4.5 rotated by the radar's heading (15 degrees at frame 0).
    c0 = first[first["id"] == 3][0]
    h = math.radians(15.0)
    assert c0["xmax"] - c0["xmin"] == pytest.approx(1.8 * math.cos(h) + 4.5 * math.sin(h))
    assert c0["ymax"] - c0["ymin"] == pytest.approx(4.5 * math.cos(h) + 1.8 * math.sin(h))
    w = t[t["id"] == 1]
    assert (w["moving"] == 1).all()
    # The walker's ground speed is 1 m/s in any frame.
    np.testing.assert_allclose(np.hypot(w["vx"], w["vy"]), 1.0)
    np.testing.assert_allclose(r.ego["vy"], 4.0)
    np.testing.assert_allclose(r.ego["yaw_rate"], math.radians(5.0))


def test_truth_only_inside_field_of_view():
    s = sim.load_scenario("C")
    r = sim.simulate_points(s)
    t = r.truth
    assert (np.hypot(t["x"], t["y"]) <= s.max_range_m).all()
    assert (np.abs(np.arctan2(t["x"], t["y"])) <= math.radians(60) + 1e-9).all()
    first_post = t[t["id"] == 3]  # the nearest post leaves the field of view as the radar passes
    assert 0 < len(first_post) < s.num_frames


def test_pedestrian_micro_doppler():
    walker = ObjectSpec(cls="pedestrian", position=(0.0, 25.0), velocity=(0.0, -1.4))
    det = DetectionSpec(merge_cells=False)
    r = sim.simulate_points(one(walker, frames=200, detection=det), seed=6)
    v = r.scatterers["velocity"]
    assert np.median(v) == pytest.approx(-1.4, abs=0.1)  # the torso and the mean of the limbs
    assert np.percentile(v, 2) < -2.3 and np.percentile(v, 98) > -0.5  # legs: 0 .. 2 v
    standing = ObjectSpec(cls="pedestrian", position=(0.0, 10.0))
    v = sim.simulate_points(one(standing, frames=50, detection=det), seed=6).scatterers["velocity"]
    np.testing.assert_allclose(v, 0.0, atol=1e-12)


def test_extended_targets_give_several_plots():
    r = sim.simulate_points(sim.load_scenario("A"), seed=1)
    per_frame = {}
    for o in r.scenario.all_objects:
        per_frame[o.cls] = np.sum(r.detection_source == o.id) / r.scenario.num_frames
    assert per_frame["sedan"] >= 5 and per_frame["bicycle"] >= 2 and per_frame["pedestrian"] >= 1.5
    assert per_frame["post"] <= 1.0


def test_all_named_scenarios_simulate():
    for name in sim.names():
        r = sim.simulate_points(sim.load_scenario(name).with_(frames=10))
        assert len(r.detections) > 0 and len(r.truth) > 0, name


def test_cli_simulate_writes_readable_files(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["simulate", "crossing", "--seed", "5", "--frames", "30", "-o", str(out)]) == 0
    d = csvio.read_detections(out / "detections.csv")
    t = csvio.read_truth(out / "truth.csv")
    e = csvio.read_ego(out / "ego.csv")
    ref = sim.simulate_points(sim.load_scenario("crossing").with_(frames=30), seed=5)
    assert len(d) == len(ref.detections) and len(e) == 30
    np.testing.assert_allclose(d["range"], ref.detections["range"], rtol=1e-8)
    np.testing.assert_array_equal(t["id"], ref.truth["id"])
    # The scenario copy reproduces the run (seed and frames included).
    again = sim.simulate_points(sim.load_scenario(out / "scenario.toml"))
    np.testing.assert_array_equal(again.detections, ref.detections)
    assert "crossing: 30 frames" in capsys.readouterr().out


def test_cli_simulate_group_and_file(tmp_path):
    assert main(["simulate", "B", "--frames", "5", "-o", str(tmp_path / "b")]) == 0
    assert sorted(p.name for p in (tmp_path / "b").iterdir()) == sorted(sim.expand("B"))
    toml = tmp_path / "s.toml"
    toml.write_text('duration_s = 1.0\n[[objects]]\nclass = "bicycle"\nposition = [0.0, 9.0]\n')
    assert main(["simulate", str(toml), "-o", str(tmp_path / "f")]) == 0
    assert len(csvio.read_truth(tmp_path / "f" / "truth.csv")) == 20


def test_cli_simulate_errors(tmp_path, capsys):
    assert main(["simulate", "nope", "-o", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("fmcwtrack: error: unknown scenario 'nope'") and "crossing" in err
    assert main(["simulate", "A", "--seed", "-1", "-o", str(tmp_path / "n")]) == 2
    assert "seed must be >= 0" in capsys.readouterr().err
    assert main(["simulate", "A", "--frames", "0", "-o", str(tmp_path / "n")]) == 2
    assert "--frames" in capsys.readouterr().err
    bad = tmp_path / "bad.toml"
    bad.write_text('[[objects]]\nclass = "sedan"\nspeed = 3\n')
    assert main(["simulate", str(bad), "-o", str(tmp_path / "o")]) == 2
    assert "objects[0].speed: unknown key" in capsys.readouterr().err


def test_cli_simulate_adc_level(tmp_path, capsys):
    try:
        import fmcwtrack.sim.adc  # noqa: F401
    except ImportError:
        assert main(["simulate", "default", "--level", "adc", "-o", str(tmp_path / "a")]) == 2
        assert "adc level needs fmcwtrack.sim.adc" in capsys.readouterr().err
        assert not (tmp_path / "a" / "truth.csv").exists()
        return
    import fmcwtrack
    from fmcwtrack.io import read_dca1000

    assert (
        main(["simulate", "default", "--level", "adc", "--frames", "2", "-o", str(tmp_path / "a")])
        == 0
    )
    cfg = fmcwtrack.RadarConfig.from_ti_cfg(tmp_path / "a" / "radar.cfg")
    assert len(read_dca1000(tmp_path / "a" / "capture.bin", cfg)) == 2
    json.dumps({})  # keep json imported for symmetry with the metrics tests


def test_adc_plumbing_with_a_stand_in_synthesizer(tmp_path, monkeypatch):
    """The ADC level hands each frame's scatterers to sim.adc.synthesize_cube and writes the
    cubes with write_dca1000 plus a TI .cfg that parses back (a stand-in synthesizer records
    the calls; the real one belongs to the detection issue)."""
    import sys
    import types

    import fmcwtrack
    from fmcwtrack.io import read_dca1000
    from fmcwtrack.sim.output import write_run

    calls = []

    def synthesize_cube(config, scatterers, noise_std, rng):
        calls.append((scatterers.copy(), noise_std))
        cube = np.zeros(
            (config.chirps_per_frame, config.num_rx, config.samples_per_chirp), np.complex64
        )
        cube[0, 0, 0] = len(scatterers)
        cube[0, 0, 1] = rng.integers(0, 100)
        return cube

    fake = types.ModuleType("fmcwtrack.sim.adc")
    fake.synthesize_cube = synthesize_cube
    monkeypatch.setitem(sys.modules, "fmcwtrack.sim.adc", fake)
    monkeypatch.setattr(sim, "adc", fake, raising=False)
    s = sim.load_scenario("default").with_(frames=3)
    r = sim.simulate_points(s, seed=2)
    paths = write_run(r, tmp_path / "adc", level="adc")
    assert len(calls) == 3
    for k, (sc, noise_std) in enumerate(calls):
        assert sc.dtype.names == ("range", "velocity", "azimuth", "amplitude")
        ref = r.frame_scatterers(k)
        np.testing.assert_array_equal(sc["range"], ref["range"])
        np.testing.assert_array_equal(sc["amplitude"], ref["amplitude"])
        assert noise_std == 32.0
    cfg = fmcwtrack.RadarConfig.from_ti_cfg(paths["cfg"])
    cubes = list(read_dca1000(paths["capture"], cfg))
    assert [int(c[0, 0, 0].real) for c in cubes] == [len(r.frame_scatterers(k)) for k in range(3)]
    assert (tmp_path / "adc" / "truth.csv").exists() and not (
        tmp_path / "adc" / "detections.csv"
    ).exists()
