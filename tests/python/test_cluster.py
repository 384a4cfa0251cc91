"""fmcwtrack.cluster: the acceptance cases of Algorithm 1, bad input, capacity, TOML, CLI."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import fmcwtrack
from fmcwtrack import _core
from fmcwtrack.cluster import FEATURES_DTYPE, Clusterer, compute_features
from fmcwtrack.errors import FmcwtrackError

EXPECTED_FIELDS = (
    "px", "py", "vr", "area", "amplitude", "bx_max", "bx_min", "by_max", "by_min",
    "count", "range", "azimuth",
)  # fmt: skip


def points(x, y, velocity, amplitude):
    n = len(x)
    arr = np.zeros(n, dtype=[(f, "f8") for f in ("x", "y", "velocity", "amplitude")])
    arr["x"], arr["y"], arr["velocity"], arr["amplitude"] = x, y, velocity, amplitude
    return arr


def standard(**kw):
    # Plain DBSCAN on (x, y) unless velocity_scale_s is given.
    return fmcwtrack.ClusterParams(mode="standard", **kw)


def two_targets():
    # Two 3-plot targets whose nearest plots are 0.8 m apart, radial velocities 2 m/s apart.
    x = [0.0, 0.2, 0.4, 1.2, 1.4, 1.6]
    return points(x, [10.0] * 6, [1.0] * 3 + [3.0] * 3, [20.0] * 6)


def test_features_dtype_has_the_documented_fields():
    assert FEATURES_DTYPE.names == EXPECTED_FIELDS
    assert FEATURES_DTYPE.itemsize == 48


def test_two_targets_standard_merges_and_paper_separates():
    p = two_targets()
    labels, feats = fmcwtrack.cluster_points(p, standard(eps_m=1.0, min_pts=3))
    assert labels.dtype == np.int32
    assert labels.tolist() == [0] * 6 and len(feats) == 1
    labels, feats = fmcwtrack.cluster_points(p, fmcwtrack.ClusterParams(eps_m=1.0, min_pts=3))
    assert labels.tolist() == [0, 0, 0, 1, 1, 1]
    np.testing.assert_allclose(feats["vr"], [1.0, 3.0])
    np.testing.assert_allclose(feats["px"], [0.2, 1.4], rtol=1e-6)
    assert feats["count"].tolist() == [3, 3]


def test_strong_two_plot_obstacle_dropped_by_standard_kept_by_paper():
    x = [0.0, 0.1, 0.2, 0.3, 0.4, 5.0, 5.3, -6.0]
    y = [8.0] * 5 + [12.0, 12.0, 20.0]
    a = [10.0] * 5 + [30.0, 31.0, 5.0]
    p = points(x, y, [0.5] * 5 + [0.0] * 3, a)
    labels, _ = fmcwtrack.cluster_points(p, standard(eps_m=1.0, min_pts=3))
    assert labels.tolist() == [0] * 5 + [-1, -1, -1]
    labels, feats = fmcwtrack.cluster_points(p, fmcwtrack.ClusterParams(eps_m=1.0, min_pts=3))
    assert labels.tolist() == [0] * 5 + [1, 1, -1]
    assert feats[1]["count"] == 2
    assert feats[1]["amplitude"] == pytest.approx(30.5)


def test_amplitude_noise_rule_switch_turns_paper_obstacle_into_noise():
    p = points([5.0, 5.3], [12.0, 12.0], [0.0, 0.0], [30.0, 31.0])
    params = fmcwtrack.ClusterParams(amplitude_noise_rule=False)
    assert fmcwtrack.cluster_points(p, params)[0].tolist() == [-1, -1]


def test_gate_reference_seed_stops_velocity_drift():
    # Core plots along a line whose velocity drifts by 0.6 m/s per plot: reaching-neighbour
    # gates chain them into one cluster, seed gates cannot (0.6 * 2 > V_thres = 1).
    x = np.arange(8) * 0.3
    p = points(x, np.full(8, 10.0), np.arange(8) * 0.6, np.full(8, 20.0))
    # Distance on (x, y) only (the default alpha = 4 s would cut the drift by itself).
    reach, _ = fmcwtrack.cluster_points(p, fmcwtrack.ClusterParams(velocity_scale_s=0.0))
    seed, _ = fmcwtrack.cluster_points(
        p, fmcwtrack.ClusterParams(gate_reference="seed", velocity_scale_s=0.0)
    )
    assert len(set(reach.tolist())) == 1
    assert len(set(seed.tolist()) - {-1}) > 1


def test_velocity_scaled_distance_separates_in_standard_mode():
    p = two_targets()
    labels, _ = fmcwtrack.cluster_points(p, standard(eps_m=1.0, min_pts=3, velocity_scale_s=0.5))
    assert labels.tolist() == [0, 0, 0, 1, 1, 1]


def test_empty_frame_gives_zero_clusters():
    labels, feats = fmcwtrack.cluster_points(points([], [], [], []))
    assert labels.shape == (0,) and labels.dtype == np.int32
    assert feats.shape == (0,) and feats.dtype == FEATURES_DTYPE


def test_dict_input_and_extra_fields():
    p = two_targets()
    d = {name: p[name] for name in p.dtype.names} | {"frame": np.zeros(6)}
    assert fmcwtrack.cluster_points(d)[0].tolist() == fmcwtrack.cluster_points(p)[0].tolist()


@pytest.mark.parametrize(
    "bad, message",
    [
        ({"x": [1.0], "y": [1.0], "velocity": [1.0]}, "missing field 'amplitude'"),
        ({"x": [1.0], "y": [1.0, 2.0], "velocity": [1.0], "amplitude": [1.0]}, "field 'y'"),
        ([1.0, 2.0], "structured array or a dict"),
        ({"x": ["a"], "y": [1.0], "velocity": [1.0], "amplitude": [1.0]}, "must be numeric"),
    ],
)
def test_bad_points_are_one_line_errors(bad, message):
    with pytest.raises(FmcwtrackError, match=message):
        fmcwtrack.cluster_points(bad)


@pytest.mark.parametrize(
    "kw, field",
    [
        ({"eps_m": 0.0}, "eps_m"),
        ({"eps_m": -1.0}, "eps_m"),
        ({"eps_m": math.nan}, "eps_m"),
        ({"min_pts": 0}, "min_pts"),
        ({"amplitude_threshold_db": -1.0}, "amplitude_threshold_db"),
        ({"velocity_threshold_mps": -0.1}, "velocity_threshold_mps"),
        ({"min_strong_cluster_size": 0}, "min_strong_cluster_size"),
        ({"velocity_scale_s": -1.0}, "velocity_scale_s"),
        ({"min_box_range_m": -1.0}, "min_box_range_m"),
        ({"mode": "fancy"}, "mode"),
        ({"gate_reference": "both"}, "gate_reference"),
    ],
)
def test_bad_params_are_rejected_naming_the_field(kw, field):
    with pytest.raises(_core.StatusError, match=field):
        fmcwtrack.ClusterParams(**kw)
    core = fmcwtrack.ClusterParams().to_core()
    with pytest.raises(_core.StatusError, match=field):
        for k, v in kw.items():
            setattr(core, k, v)
        _core.Clusterer(10, 10, core)


def test_defaults_come_from_the_core_struct():
    core = _core.ClusterParams()
    py = fmcwtrack.ClusterParams()
    for name in ("eps_m", "min_pts", "amplitude_threshold_db", "velocity_threshold_mps",
                 "min_strong_cluster_size", "min_box_range_m", "min_box_azimuth_rad"):  # fmt: skip
        assert np.float32(getattr(py, name)) == np.float32(getattr(core, name)), name
    assert (py.mode, py.gate_reference) == (core.mode, core.gate_reference)


def test_params_from_toml_table(tmp_path):
    from fmcwtrack.params import from_mapping, load_params_file

    f = tmp_path / "p.toml"
    f.write_text('[cluster]\neps_m = 0.8\nmin_pts = 4\nmode = "standard"\n')
    params = from_mapping(fmcwtrack.ClusterParams, load_params_file(f)["cluster"], "[cluster]")
    assert params == fmcwtrack.ClusterParams(eps_m=0.8, min_pts=4, mode="standard")
    with pytest.raises(FmcwtrackError, match="unknown key 'epsilon'"):
        from_mapping(fmcwtrack.ClusterParams, {"epsilon": 1.0}, "[cluster]")
    with pytest.raises(FmcwtrackError, match=r"\[cluster\]: eps_m"):
        fmcwtrack.ClusterParams.from_mapping({"eps_m": -2.0})


def test_non_finite_plots_are_skipped_and_counted():
    p = two_targets()
    bad = points([np.nan, 0.1, 0.1], [10.0, np.inf, 10.0], [1.0, 1.0, -np.inf], [20.0] * 3)
    all_p = np.concatenate([p, bad])
    c = Clusterer()
    labels, feats = c.process(all_p)
    assert labels.tolist() == [0, 0, 0, 1, 1, 1, -1, -1, -1]
    assert c.stats.skipped_nonfinite == 3
    assert feats["count"].tolist() == [3, 3]


def test_capacity_overflow_is_flagged_never_overrun():
    x = np.arange(50) * 0.05
    p = points(x, np.full(50, 5.0), np.zeros(50), np.full(50, 10.0))
    c = Clusterer(standard(eps_m=0.5, min_pts=2), max_plots=20, max_clusters=4)
    labels, feats = c.process(p)
    assert c.stats.plot_overflow and c.stats.plots_dropped == 30
    assert labels.shape == (50,) and (labels[20:] == -1).all() and (labels[:20] == 0).all()
    assert feats["count"].tolist() == [20]
    # Too many clusters: the first 4 (in input order) are kept, the rest become -1.
    x = np.repeat(np.arange(10) * 5.0, 3) + np.tile([0.0, 0.1, 0.2], 10)
    p = points(x, np.full(30, 5.0), np.zeros(30), np.full(30, 10.0))
    c = Clusterer(standard(eps_m=0.5, min_pts=2), max_plots=100, max_clusters=4)
    labels, feats = c.process(p)
    assert c.stats.cluster_overflow and c.stats.clusters_dropped == 6
    assert len(feats) == 4 and (labels[12:] == -1).all()
    assert labels[:12].tolist() == np.repeat(np.arange(4), 3).tolist()


def test_growing_clusterer_matches_one_shot(rng):
    c = Clusterer()
    for n in (10, 3000, 50, 9000):
        p = points(rng.uniform(-20, 20, n), rng.uniform(0, 40, n), rng.normal(0, 3, n),
                   rng.uniform(0, 30, n))  # fmt: skip
        labels, feats = c.process(p)
        ref_labels, ref_feats = fmcwtrack.cluster_points(p)
        np.testing.assert_array_equal(labels, ref_labels)
        np.testing.assert_array_equal(feats, ref_feats)
        assert c.max_plots >= n


def test_single_plot_box_rule():
    p = points([0.0, 0.05], [20.0, 20.0], [0.0, 0.0], [30.0, 30.0])
    _, feats = fmcwtrack.cluster_points(p, fmcwtrack.ClusterParams())
    f = feats[0]
    r, az = math.hypot(0.025, 20.0), math.atan2(0.025, 20.0)
    ex = 0.24 * math.sin(az) + r * 0.03 * math.cos(az)  # the resolution cell, rotated to az
    ey = 0.24 * math.cos(az) + r * 0.03 * math.sin(az)
    assert f["bx_max"] - f["bx_min"] == pytest.approx(ex, rel=1e-5)
    assert f["by_max"] - f["by_min"] == pytest.approx(ey, rel=1e-5)
    assert (f["bx_max"] + f["bx_min"]) / 2 == pytest.approx(0.025, abs=1e-6)
    assert f["area"] == pytest.approx(ex * ey, rel=1e-5)
    assert f["px"] == pytest.approx(0.025)
    assert f["range"] == pytest.approx(math.hypot(0.025, 20.0), rel=1e-6)
    assert f["azimuth"] == pytest.approx(math.atan2(0.025, 20.0), rel=1e-5)


def test_compute_features_ignores_noise():
    p = two_targets()
    feats = compute_features(p, np.array([0, 0, -1, 1, 1, -1]))
    assert feats["count"].tolist() == [2, 2]
    np.testing.assert_allclose(feats["px"], [0.1, 1.3], rtol=1e-6)


# ---- command line --------------------------------------------------------------------------


def _write_detections(path, rows):
    from fmcwtrack.io.csv import write_detections
    from fmcwtrack.io.schema import DETECTIONS_DTYPE

    arr = np.zeros(len(rows), dtype=DETECTIONS_DTYPE)
    for i, (frame, x, y, v, a) in enumerate(rows):
        arr[i] = (frame, 0.05 * frame, x, y, math.hypot(x, y), math.atan2(x, y), v, a)
    write_detections(path, arr)


def test_cli_cluster_writes_one_row_per_cluster_per_frame(tmp_path):
    import csv

    from fmcwtrack.cli import main

    rows = []
    for frame in (0, 1, 3):
        for x in (0.0, 0.2, 0.4):
            rows.append((frame, x, 10.0, 1.0, 20.0))
        if frame != 1:
            for x in (1.2, 1.4, 1.6):
                rows.append((frame, x, 10.0, 3.0, 20.0))
    det = tmp_path / "det.csv"
    _write_detections(det, rows)
    out = tmp_path / "clusters.csv"
    assert main(["cluster", str(det), "-o", str(out)]) == 0
    with open(out, newline="") as f:
        got = list(csv.DictReader(f))
    assert list(got[0].keys()) == ["frame", "time", "cluster", *EXPECTED_FIELDS]
    assert [(int(r["frame"]), int(r["cluster"])) for r in got] == [
        (0, 0), (0, 1), (1, 0), (3, 0), (3, 1)
    ]  # fmt: skip
    assert float(got[1]["vr"]) == pytest.approx(3.0)
    assert float(got[3]["time"]) == pytest.approx(0.15)
    # Standard mode from a parameter file merges the two targets.
    params = tmp_path / "p.toml"
    params.write_text('[cluster]\nmode = "standard"\nvelocity_scale_s = 0.0\n')
    assert main(["cluster", str(det), "--params", str(params), "-o", str(out)]) == 0
    with open(out, newline="") as f:
        assert len(list(csv.DictReader(f))) == 3


def test_cli_cluster_bad_params_is_a_one_line_error(tmp_path, capsys):
    from fmcwtrack.cli import main

    det = tmp_path / "det.csv"
    _write_detections(det, [(0, 0.0, 10.0, 1.0, 20.0)])
    params = tmp_path / "p.toml"
    params.write_text("[cluster]\neps_m = -1.0\n")
    assert main(["cluster", str(det), "--params", str(params), "-o", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("fmcwtrack: error: ") and "eps_m" in err and str(params) in err
    assert not (tmp_path / "o").exists()


def test_cli_cluster_missing_input_is_a_one_line_error(tmp_path, capsys):
    from fmcwtrack.cli import main

    missing = tmp_path / "nope.csv"
    assert main(["cluster", str(missing), "-o", str(tmp_path / "o.csv")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("fmcwtrack: error: ") and str(missing) in err
    assert err.count("\n") == 1


def test_module_and_function_have_distinct_names():
    import types

    import fmcwtrack.cluster as module

    assert isinstance(fmcwtrack.cluster, types.ModuleType) and fmcwtrack.cluster is module
    assert fmcwtrack.cluster_points is module.cluster_points
    assert not hasattr(module, "cluster")
    p = points([0.0, 0.1, 0.2], [5.0, 5.0, 5.0], [0.0, 0.0, 0.0], [20.0, 20.0, 20.0])
    with pytest.raises(TypeError, match="fmcwtrack.cluster_points"):
        fmcwtrack.cluster(p)


def test_velocity_scale_unset_follows_the_mode_and_set_applies_in_both():
    # Two plots 1.5 m apart whose radial velocities differ by 2 m/s, eps 2 m, MinPts 2.
    p = points([0.0, 1.5], [10.0, 10.0], [0.0, 2.0], [20.0, 20.0])
    assert fmcwtrack.ClusterParams().velocity_scale_s is None
    assert standard(eps_m=2.0, min_pts=2).to_core().velocity_scale_s is None
    one = fmcwtrack.cluster_points(p, standard(eps_m=2.0, min_pts=2))[0]
    assert one.tolist() == [0, 0]  # (x, y) only: one cluster
    apart = fmcwtrack.cluster_points(p, standard(eps_m=2.0, min_pts=2, velocity_scale_s=4.0))[0]
    assert apart.tolist() == [-1, -1]  # on (x, y, 4 V): 8.1 m apart
    paper = fmcwtrack.ClusterParams(eps_m=2.0, min_pts=2, velocity_gate=False, amplitude_gate=False)
    split = fmcwtrack.cluster_points(p, paper)[0]  # paper default 4 s: not one cluster
    assert split[0] < 0 or split[0] != split[1]
    flat = dataclasses.replace(paper, velocity_scale_s=0.0)
    assert fmcwtrack.cluster_points(p, flat)[0].tolist() == [0, 0]
    table = fmcwtrack.ClusterParams.from_mapping({"mode": "standard", "velocity_scale_s": 2})
    assert table.velocity_scale_s == 2.0
    with pytest.raises(fmcwtrack.FmcwtrackError, match="velocity_scale_s"):
        fmcwtrack.ClusterParams.from_mapping({"velocity_scale_s": "fast"})
