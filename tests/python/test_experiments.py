"""The experiment runner (scenario -> cubes -> detections -> tracks -> metrics) and the paper's
table. Fast tests use a few frames; one slow test runs a whole scene."""

from __future__ import annotations

import math

import numpy as np
import pytest

import fmcwtrack
from fmcwtrack import experiments as E
from fmcwtrack import sim
from fmcwtrack.detect import Detector, to_detections_schema
from fmcwtrack.io.schema import DETECTIONS_DTYPE, TRACKS_DTYPE
from fmcwtrack.metrics.evaluate import METRIC_KEYS

FRAMES = 8


def _check_metrics(m):
    assert tuple(m) == METRIC_KEYS
    for k in ("precision", "recall", "f1", "idf1"):
        assert 0.0 <= m[k] <= 1.0, k
    assert m["mota"] <= 1.0 and m["id_switches"] >= 0 and m["gospa"] >= 0.0
    if m["bbor"] is not None:
        assert 0.0 <= m["bbor"] <= 1.0 and m["cme"] >= 0.0


@pytest.fixture(scope="module")
def adc_run():
    return E.run_adc_experiment("default", seed=2, frames=FRAMES)


def test_adc_run_has_every_stage_and_metrics_in_range(adc_run):
    r = adc_run
    assert r["scenario"] == "default" and r["seed"] == 2 and r["level"] == "adc"
    assert r["detections"].dtype == DETECTIONS_DTYPE and r["tracks"].dtype == TRACKS_DTYPE
    assert set(np.unique(r["detections"]["frame"])) <= set(range(FRAMES))
    assert r["detections"].size > 0 and r["truth"].size > 0 and r["ego"].size == FRAMES
    _check_metrics(r["metrics"])
    _check_metrics(r["metrics_moving"])
    t = r["timings"]
    for k in ("simulate_s", "synthesize_s", "detect_s", "track_s", "evaluate_s"):
        assert t[k] >= 0.0
    assert t["frames"] == FRAMES and t["per_frame_ms"] > 0.0
    assert r["detect_stats"]["detections_per_frame"] == pytest.approx(r["detections"].size / FRAMES)
    assert r["detections_per_frame"] == pytest.approx(r["detections"].size / FRAMES)


def test_adc_detections_equal_the_cubes_of_simulate_through_the_detector(adc_run):
    # Independent path: sim.adc_cubes (what `fmcwtrack simulate --level adc` writes) + Detector.
    scen = sim.load_scenario("default").with_(frames=FRAMES)
    res = sim.simulate_points(scen, seed=2)
    det = Detector(scen.radar)
    rows = [
        to_detections_schema(det.process(c), k, k * scen.radar.frame_period_s)
        for k, c in enumerate(sim.adc_cubes(res))
    ]
    np.testing.assert_array_equal(np.concatenate(rows), adc_run["detections"])
    np.testing.assert_array_equal(res.truth, adc_run["truth"])


def test_adc_run_is_deterministic(adc_run):
    again = E.run_adc_experiment("default", seed=2, frames=FRAMES)
    np.testing.assert_array_equal(again["detections"], adc_run["detections"])
    np.testing.assert_array_equal(again["tracks"], adc_run["tracks"])
    assert again["metrics"] == adc_run["metrics"]


def test_points_run_tracks_the_simulated_detections():
    r = E.run_points_experiment("crossing", seed=1, frames=30)
    res = sim.simulate_points(sim.load_scenario("crossing").with_(frames=30), seed=1)
    np.testing.assert_array_equal(r["detections"], res.detections)
    tr = fmcwtrack.Tracker()
    parts = [
        tr.step(res.frame_detections(k), k * res.scenario.radar.frame_period_s, None, k)
        for k in range(30)
    ]
    np.testing.assert_array_equal(np.concatenate(parts), r["tracks"])
    assert r["level"] == "points" and "detect_stats" not in r
    _check_metrics(r["metrics"])


def test_parameters_and_associator_reach_the_stages():
    base = E.run_points_experiment("crossing", seed=1, frames=30)
    gnn = E.run_points_experiment("crossing", seed=1, frames=30, associator="mahalanobis_gnn")
    assert gnn["tracks"].size > 0 and base["tracks"].size > 0
    strict = E.run_points_experiment(
        "crossing", seed=1, frames=30, cluster_params={"min_strong_cluster_size": 4}
    )
    assert not np.array_equal(strict["tracks"], base["tracks"])
    one = E.run_adc_experiment(
        "default", seed=2, frames=2, detect_params={"pool_range": 1, "pool_doppler": 1}
    )
    dflt = E.run_adc_experiment("default", seed=2, frames=2)
    assert one["detect_stats"]["peaks_per_frame"] > dflt["detect_stats"]["peaks_per_frame"]
    with pytest.raises(ValueError, match="associator"):
        E.run_points_experiment("crossing", frames=2, associator="nearest")
    with pytest.raises(fmcwtrack.FmcwtrackError, match="known"):
        E.run_points_experiment("no-such-scene", frames=2)


def test_default_detection_gives_several_plots_per_extended_target_and_few_false_alarms():
    # A sedan seen at an angle at 12 m (both visible faces spread in range) and noise-only
    # cubes, through the detection defaults: the old 5 x 5 CA defaults gave 1-2 plots here,
    # cross-mode SO with 3 x 3 pooling 3-5, the 2d / 1 x 3 defaults 23-29 (docs/experiments.md).
    s = sim.Scenario(
        name="sedan",
        frames=6,
        objects=(sim.ObjectSpec(cls="sedan", position=(-3.0, 12.0), heading_deg=45.0),),
    )
    res = sim.simulate_points(s, seed=4)
    det = Detector(s.radar)
    counts = [det.process(c).size for c in sim.adc_cubes(res)]
    assert np.mean(counts) >= 15.0, counts
    rng = np.random.default_rng(5)
    empty = {f: np.zeros(0) for f in ("range", "velocity", "azimuth", "amplitude")}
    from fmcwtrack.sim.adc import synthesize_cube

    fa = [
        det.process(synthesize_cube(s.radar, empty, res.adc_noise_std, rng)).size for _ in range(8)
    ]
    assert np.mean(fa) <= 0.5, fa


def _fake(name, seed, f1, cme=0.2, bbor=0.5, moving=True):
    m = dict.fromkeys(METRIC_KEYS, 0.0)
    m.update(f1=f1, cme=cme, bbor=bbor, mota=f1, idf1=f1)
    return {
        "scenario": name,
        "seed": seed,
        "level": "adc",
        "metrics": dict(m, f1=0.0),
        "metrics_moving": m if moving else None,
    }


def test_paper_table_groups_runs_and_shows_the_papers_figures():
    results = [
        _fake("B-sedan-radial", 1, 0.9),
        _fake("B-sedan-radial", 2, 1.0, cme=0.4),
        {**_fake("A", 1, 0.0, moving=False), "metrics": dict(_fake("A", 1, 0.7)["metrics_moving"])},
        _fake("crossing", 1, 0.5),
    ]
    rows = {(r["class"], r["direction"]): r for r in E.paper_table(results)}
    sedan = rows[("sedan", "radial")]
    # B rows score the moving target (metrics_moving), averaged over seeds.
    assert sedan["runs"] == 2 and sedan["f1"] == pytest.approx(0.95) and sedan["f1_min"] == 0.9
    assert sedan["cme"] == pytest.approx(0.3) and sedan["paper_cme"] is None
    a = rows[("A", "static")]
    assert a["f1"] == pytest.approx(0.7) and a["paper_cme"] == 0.193 and a["paper_bbor"] == 0.788
    assert rows[("crossing", "")]["f1"] == 0.0  # all objects for the other scenes
    text = E.format_paper_table(E.paper_table(results))
    assert "Fig. 5 only" in text and "0.193" in text and text.count("\n") == 2 + 3


@pytest.mark.slow
def test_pedestrian_tangential_keeps_its_measured_f1_on_one_seed():
    # The level reached with the library defaults (0.853 measured on seed 1, docs/experiments.md;
    # the goal of 0.85 is met on this seed, not on every seed):
    # a regression guard for the whole raw-ADC chain.
    r = E.run_adc_experiment("B-pedestrian-tangential", seed=1)
    m = r["metrics_moving"]
    assert m["f1"] >= 0.80, m
    assert m["cme"] is not None and m["cme"] < 1.0 and not math.isnan(m["cme"])


@pytest.mark.slow
def test_static_scene_a_meets_the_centroid_goal_at_the_raw_adc_level():
    # The CME goal (<= 0.15 m) on experiment A, seed 1, the whole run (measured 0.125 m,
    # F1 0.979, recall 0.965).
    r = E.run_adc_experiment("A", seed=1)
    m = r["metrics"]
    assert m["cme"] <= 0.15, m
    assert m["f1"] >= 0.95 and m["recall"] >= 0.9, m
    assert r["detect_stats"]["detections_per_frame"] >= 30.0
