"""Tracking: the assignment solver against scipy, the Kalman filter against filterpy, the
tracker's parameters, bad input, permutation invariance and diagnostics."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linear_sum_assignment as scipy_lsa

from fmcwtrack import _core
from fmcwtrack.errors import FmcwtrackError
from fmcwtrack.io import schema
from fmcwtrack.track import Tracker, TrackParams, features_array


def box_cluster(x, y, vr, amp=15.0, half=0.3, count=4):
    return [x, y, vr, 4 * half * half, amp, x + half, x - half, y + half, y - half, count, 0, 0]


# --- Assignment ------------------------------------------------------------------------------


@settings(max_examples=100, deadline=None)
@given(
    nr=st.integers(1, 12),
    nc=st.integers(1, 12),
    seed=st.integers(0, 2**31 - 1),
    maximize=st.booleans(),
)
def test_linear_sum_assignment_equals_scipy(nr, nc, seed, maximize):
    cost = np.random.default_rng(seed).normal(size=(nr, nc))
    r, c = _core.linear_sum_assignment(cost, maximize=maximize)
    rs, cs = scipy_lsa(cost, maximize=maximize)
    np.testing.assert_array_equal(r, rs)
    np.testing.assert_array_equal(c, cs)


@settings(max_examples=50, deadline=None)
@given(n=st.integers(2, 10), seed=st.integers(0, 2**31 - 1))
def test_linear_sum_assignment_with_forbidden_pairs_equals_scipy(n, seed):
    rng = np.random.default_rng(seed)
    cost = rng.integers(0, 5, size=(n, n + 2)).astype(float)  # ties too
    cost[rng.random(cost.shape) < 0.3] = np.inf
    try:
        rs, cs = scipy_lsa(cost)
    except ValueError:
        with pytest.raises(_core.StatusError, match="infeasible"):
            _core.linear_sum_assignment(cost)
        return
    r, c = _core.linear_sum_assignment(cost)
    np.testing.assert_array_equal(r, rs)
    assert cost[r, c].sum() == pytest.approx(cost[rs, cs].sum())


def test_linear_sum_assignment_edge_cases():
    r, c = _core.linear_sum_assignment(np.zeros((0, 3)))
    assert r.size == 0 and c.size == 0
    with pytest.raises(_core.StatusError, match="NaN"):
        _core.linear_sum_assignment(np.array([[np.nan, 1.0]]))
    with pytest.raises(_core.StatusError, match="2-D"):
        _core.linear_sum_assignment(np.zeros(3))


def test_linear_sum_assignment_large_equals_scipy():
    cost = np.random.default_rng(0).random((120, 200))
    r, c = _core.linear_sum_assignment(cost)
    rs, cs = scipy_lsa(cost)
    np.testing.assert_array_equal(c, cs)


# --- Kalman filter against filterpy ----------------------------------------------------------


def test_single_track_filter_matches_filterpy():
    """The same model run by filterpy's KalmanFilter (A, Q, H, R rebuilt here from the
    documented equations) gives the same state and covariance. The motion states off: one
    process noise (accel_psd_m2_per_s3) for the whole run."""
    from filterpy.kalman import KalmanFilter

    p = TrackParams(motion_enabled=False)
    dt = 0.05
    rng = np.random.default_rng(2)
    feats = []
    x, y, vx, vy = -2.0, 10.0, 1.0, 0.5
    for k in range(30):
        feats.append(box_cluster(x + vx * k * dt + rng.normal(0, 0.1), y + vy * k * dt, 0.3))
    feats = np.array(feats)
    tr = Tracker(p, include_tentative=True)
    for k in range(30):
        tr.step_clusters(feats[k : k + 1], k * dt)

    q = p.accel_psd_m2_per_s3
    A = np.eye(8)
    for i, v in ((0, 2), (1, 3), (4, 2), (5, 2), (6, 3), (7, 3)):
        A[i, v] = dt
    Q = np.zeros((8, 8))
    for pos, vel, edges in ((0, 2, (4, 5)), (1, 3, (6, 7))):
        g = (pos, *edges)
        for i in g:
            for j in g:
                Q[i, j] = q * dt**3 / 3
            Q[i, vel] = Q[vel, i] = q * dt**2 / 2
        Q[vel, vel] = q * dt
        for e in edges:
            Q[e, e] += p.shape_psd_m2_per_s * dt
    H = np.eye(8)
    H[4, 0] = H[5, 0] = H[6, 1] = H[7, 1] = -1

    def polar_cov(az, sr, stan):
        ur = np.array([np.sin(az), np.cos(az)])
        ut = np.array([np.cos(az), -np.sin(az)])
        return sr**2 * np.outer(ur, ur) + stan**2 * np.outer(ut, ut)

    f = KalmanFilter(dim_x=8, dim_z=8)
    c0 = feats[0]
    az0 = np.arctan2(c0[0], c0[1])
    f.x = np.array([c0[0], c0[1], c0[2] * np.sin(az0), c0[2] * np.cos(az0), *c0[5:9]])
    f.P = np.zeros((8, 8))
    f.P[0, 0] = f.P[1, 1] = p.init_pos_sigma_m**2
    f.P[2:4, 2:4] = polar_cov(az0, p.meas_vr_sigma_mps, p.tangential_prior_sigma_mps)
    for i in range(4, 8):
        f.P[i, i] = p.init_box_sigma_m**2
    f.F, f.Q, f.H = A, Q, H
    prev_r, prev_az = np.hypot(c0[0], c0[1]), az0
    for k in range(1, 30):
        c = feats[k]
        az = np.arctan2(c[0], c[1])
        vt = prev_r * np.sin(az - prev_az) / dt  # eq. (8)
        xi = p.xi
        z = np.array(
            [
                c[0],
                c[1],
                c[2] * np.sin(az) + xi * vt * np.cos(az),  # eq. (9)
                c[2] * np.cos(az) - xi * vt * np.sin(az),  # eq. (10), our signs
                c[5] - c[0],
                c[6] - c[0],
                c[7] - c[1],
                c[8] - c[1],
            ]
        )
        sig_t = np.hypot(xi * np.sqrt(2) * p.meas_pos_sigma_m / dt, (1 - xi) * 3.0)
        R = np.zeros((8, 8))
        R[0, 0] = R[1, 1] = p.meas_pos_sigma_m**2
        R[2:4, 2:4] = polar_cov(az, p.meas_vr_sigma_mps, sig_t)
        for i in range(4, 8):
            R[i, i] = p.meas_box_sigma_m**2
        f.predict()
        f.update(z, R=R)
        prev_r, prev_az = np.hypot(c[0], c[1]), az
    np.testing.assert_allclose(tr.last["state"][0], f.x, rtol=1e-3, atol=2e-4)
    np.testing.assert_allclose(tr.last["covariance"][0], f.P, rtol=2e-3, atol=1e-6)


# --- Parameters ------------------------------------------------------------------------------


def test_params_defaults_come_from_the_core():
    p = TrackParams()
    core = _core.TrackerParams()
    for name in ("d_thres_m", "acceptance_gate", "xi", "confirm_hits", "associator"):
        assert getattr(p, name) == pytest.approx(getattr(core, name))
    assert sum(
        getattr(p, w) for w in ("w_distance", "w_velocity", "w_area", "w_overlap", "w_amplitude")
    ) == pytest.approx(1.0)
    assert p.moving_speed_mps == pytest.approx(0.5)  # 0.5 m/s, with hysteresis (docs/track.md)
    assert p.moving_significance == pytest.approx(3.0)


def test_bad_weights_are_rejected_with_values_named():
    with pytest.raises(FmcwtrackError, match=r"sum to 1, got 1\.2 \(.*w_area=0\.3"):
        TrackParams(w_area=0.3)
    with pytest.raises(FmcwtrackError, match=r"w_overlap = -0\.1"):
        TrackParams(w_overlap=-0.1, w_amplitude=0.4)
    with pytest.raises(FmcwtrackError, match="associator"):
        TrackParams(associator="jpda")
    with pytest.raises(FmcwtrackError, match=r"xi = 2\.0"):
        TrackParams(xi=2.0)
    with pytest.raises(FmcwtrackError, match="confirm_window"):
        TrackParams(confirm_hits=5, confirm_window=3)
    with pytest.raises(FmcwtrackError, match=r"containment_weight = 1\.5"):
        TrackParams(containment_weight=1.5)
    assert TrackParams().containment_weight == 0.0  # off by default: the paper's eqs. (5)-(6)
    # The core checks on its own too (for C++ users), naming the field.
    core = _core.TrackerParams()
    core.w_velocity = 0.9
    with pytest.raises(_core.StatusError, match="sum to 1"):
        core.validate()


def test_params_from_toml(tmp_path):
    f = tmp_path / "p.toml"
    f.write_text('[track]\nd_thres_m = 3\nassociator = "mahalanobis_gnn"\nconfirm_hits = 2\n')
    p = TrackParams.from_file(f)
    assert p.d_thres_m == 3.0 and p.associator == "mahalanobis_gnn" and p.confirm_hits == 2
    f.write_text("[track]\nd_thres = 3\n")
    with pytest.raises(FmcwtrackError, match=r"\[track\]: unknown key 'd_thres'"):
        TrackParams.from_file(f)
    f.write_text('[track]\nconfirm_hits = "x"\n')
    with pytest.raises(FmcwtrackError, match="confirm_hits: expected an integer"):
        TrackParams.from_file(f)


# --- Bad input -------------------------------------------------------------------------------


def test_non_monotonic_time_and_nan_features_are_clear_errors():
    tr = Tracker(include_tentative=True)
    tr.step_clusters(np.array([box_cluster(0, 10, 0)]), 1.0)
    with pytest.raises(_core.StatusError, match="time_s: not after the previous frame"):
        tr.step_clusters(np.array([box_cluster(0, 10, 0)]), 0.9)
    bad = np.array([box_cluster(0, 10, np.nan)])
    with pytest.raises(_core.StatusError, match="clusters: non-finite"):
        tr.step_clusters(bad, 1.05)
    with pytest.raises(FmcwtrackError, match=r"\(n, 12\)"):
        tr.step_clusters(np.zeros((2, 5)), 1.1)
    with pytest.raises(FmcwtrackError, match="yaw_rate = nan"):
        tr.step_clusters(np.zeros((0, 12)), 1.1, ego=(0.0, 1.0, np.nan))
    out = tr.step_clusters(np.array([box_cluster(0, 10, 0)]), 1.05)  # state was untouched
    assert tr.last["hits"].tolist() == [2]
    assert out.dtype == schema.TRACKS_DTYPE


def test_structured_features_are_accepted():
    rows = np.array([box_cluster(1, 10, 0.5), box_cluster(-3, 20, -1)])
    names = ["x", "y", "velocity", "area", "amplitude", "xmax", "xmin", "ymax", "ymin"]
    st_arr = np.zeros(2, dtype=[(n, "f4") for n in names])
    for i, n in enumerate(names):
        st_arr[n] = rows[:, i]
    np.testing.assert_allclose(features_array(st_arr)[:, :9], rows[:, :9], rtol=1e-6)
    with pytest.raises(FmcwtrackError, match="missing field 'amplitude_db'"):
        features_array({"x": [1.0], "y": [2.0], "velocity": [0.0]})


# --- Properties ------------------------------------------------------------------------------


def random_stream(seed, n_frames=25):
    rng = np.random.default_rng(seed)
    n_obj = int(rng.integers(1, 6))
    pos = rng.uniform([-8, 5], [8, 25], size=(n_obj, 2))
    vel = rng.normal(0, 1.0, size=(n_obj, 2))
    frames = []
    for k in range(n_frames):
        cl = []
        for i in range(n_obj):
            if rng.random() < 0.9:
                x, y = pos[i] + vel[i] * k * 0.05 + rng.normal(0, 0.1, 2)
                az = np.arctan2(x, y)
                vr = vel[i] @ [np.sin(az), np.cos(az)]
                cl.append(box_cluster(x, y, vr, 15 + rng.normal(0, 1), 0.2 + 0.3 * rng.random()))
        for _ in range(int(rng.poisson(3))):
            cl.append(box_cluster(rng.uniform(-10, 10), rng.uniform(3, 30), rng.uniform(-5, 5)))
        frames.append(np.array(cl).reshape(-1, 12))
    return frames, rng


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    assoc=st.sampled_from(["weighted_similarity", "mahalanobis_gnn"]),
)
def test_permuting_clusters_does_not_change_the_result(seed, assoc):
    frames, rng = random_stream(seed)
    p = TrackParams(associator=assoc)
    a, b = Tracker(p, include_tentative=True), Tracker(p, include_tentative=True)
    for k, f in enumerate(frames):
        ra = a.step_clusters(f, k * 0.05)
        rb = b.step_clusters(f[rng.permutation(len(f))], k * 0.05)
        np.testing.assert_array_equal(ra, rb)
        np.testing.assert_array_equal(a.last["covariance"], b.last["covariance"])


def test_deterministic_and_greedy_agrees_when_unambiguous():
    frames, _ = random_stream(11)
    outs = []
    for solver in ("optimal", "optimal", "greedy"):
        tr = Tracker(TrackParams(solver=solver), include_tentative=True)
        outs.append([tr.step_clusters(f, k * 0.05) for k, f in enumerate(frames)])
    for x, y in zip(outs[0], outs[1], strict=True):
        np.testing.assert_array_equal(x, y)
    # Well-separated objects: greedy and optimal make the same choices.
    for x, y in zip(outs[0], outs[2], strict=True):
        np.testing.assert_array_equal(x["track_id"], y["track_id"])


# --- Diagnostics, output, ego ----------------------------------------------------------------


def test_diagnostics_split_similarity_by_term():
    p = TrackParams()
    tr = Tracker(p, include_tentative=True, diagnostics=True)
    tr.step_clusters(np.array([box_cluster(0, 10, 0.0, amp=20)]), 0.0)
    tr.step_clusters(np.array([box_cluster(0.5, 10, 0.3, amp=15), box_cluster(9, 10, 2)]), 0.05)
    d = tr.diagnostics()
    assert d["total"].shape == (1, 2)
    terms = np.array([d[k][0, 0] for k in ("distance", "velocity", "area", "overlap", "amplitude")])
    w = np.array([p.w_distance, p.w_velocity, p.w_area, p.w_overlap, p.w_amplitude])
    assert d["total"][0, 0] == pytest.approx(float(terms @ w), abs=1e-6)
    assert d["amplitude"][0, 0] == pytest.approx(1 - 5 / 20, abs=1e-3)  # eq. (7)
    assert d["gated"].tolist() == [[True, False]]
    assert d["track_reason"].tolist() == [0] and d["cluster_reason"].tolist() == [0, 1]
    with pytest.raises(_core.StatusError, match="diagnostics"):
        Tracker().diagnostics()


def test_tentative_tracks_hidden_by_default_and_ids_unique():
    tr = Tracker()
    f = np.array([box_cluster(0, 10, 0)])
    assert len(tr.step_clusters(f, 0.0)) == 0  # tentative
    for k in range(1, 6):
        out = tr.step_clusters(f, k * 0.05)
    assert out["status"].tolist() == ["confirmed"] and out["frame"].tolist() == [5]
    assert tr.last["age"].tolist() == [6] and tr.last["misses"].tolist() == [0]


def test_ego_motion_world_frame_and_moving_flag():
    """A static reflector seen from a radar driving at 5 m/s along +y: in the radar frame it
    approaches at 5 m/s, over the ground it is still; its world position stays put."""
    tr = Tracker()
    for k in range(40):
        t = k * 0.05
        y = 20.0 - 5.0 * t
        out = tr.step_clusters(
            np.array([box_cluster(2.0, y, -5.0 * np.cos(np.arctan2(2, y)))]), t, ego=(0.0, 5.0, 0.0)
        )
    assert len(out) == 1
    assert not out["moving"][0]
    assert out["world_x"][0] == pytest.approx(2.0, abs=0.2)
    assert out["world_y"][0] == pytest.approx(20.0, abs=0.3)
    assert out["vy"][0] == pytest.approx(-5.0, abs=0.2)


# --- Motion states and time constants in seconds ----------------------------------------------


def _stop_and_go_rows(params=None):
    """A walker at y = 12: 3 s at 1.5 m/s, 3 s standing, 3 s on; one step per 50 ms."""
    tr = Tracker(params)
    rows, x = [], -4.0
    for k in range(180):
        v = 0.0 if 60 <= k < 120 else 1.5
        x += v * 0.05
        vr = v * np.sin(np.arctan2(x, 12.0))
        rows.append(tr.step_clusters(np.array([box_cluster(x, 12.0, vr)]), 0.05 * k, frame=k))
    return tr, np.concatenate(rows)


def test_motion_column_follows_the_walker_through_its_stop(tmp_path):
    from fmcwtrack.io import csv as fcsv

    tr, rows = _stop_and_go_rows()
    assert set(np.unique(rows["track_id"])) == {1}  # one id through the stop
    states = [s for k, s in enumerate(rows["motion"]) if k == 0 or s != rows["motion"][k - 1]]
    assert states == ["static", "moving", "stopped", "moving"]
    # `moving` is the paper's flag: on whenever the state is moving (the state also needs travel).
    assert (rows["moving"][rows["motion"] == "moving"] == 1).all()
    assert tr.last["motion"].dtype == np.uint8 and tr.last["motion"][0] == 1
    # tracks.csv has the column next to `moving` and reads it back.
    p = tmp_path / "tracks.csv"
    fcsv.write_tracks(p, rows)
    header = p.read_text().splitlines()[0].split(",")
    assert header[header.index("moving") + 1] == "motion"
    back = fcsv.read_tracks(p)
    np.testing.assert_array_equal(back["motion"], rows["motion"])


def test_motion_column_is_optional_on_input_and_checked(tmp_path):
    from fmcwtrack.io import csv as fcsv

    _, rows = _stop_and_go_rows()
    p = tmp_path / "tracks.csv"
    fcsv.write_tracks(p, rows)
    lines = p.read_text().splitlines()
    col = lines[0].split(",").index("motion")
    drop = [",".join(c for i, c in enumerate(line.split(",")) if i != col) for line in lines]
    old = tmp_path / "old.csv"
    old.write_text("\n".join(drop) + "\n")
    back = fcsv.read_tracks(old)  # a file without the column: moving / static from `moving`
    np.testing.assert_array_equal(back["motion"] == "moving", rows["moving"] == 1)
    bad = tmp_path / "bad.csv"
    bad.write_text(p.read_text().replace(",stopped,", ",parked,", 1))
    with pytest.raises(FmcwtrackError, match=r"line \d+: column 'motion': 'parked' is not one of"):
        fcsv.read_tracks(bad)


def test_paper_preset_reports_the_moving_flag_as_its_motion():
    """No motion states in the paper: the motion column is the moving flag's (moving / static),
    never "stopped", and never "static" for a track flagged moving."""
    _, rows = _stop_and_go_rows(TrackParams.paper())
    assert rows["moving"].any() and not rows["moving"].all()
    assert list(rows["motion"]) == ["moving" if m else "static" for m in rows["moving"]]


@pytest.mark.parametrize(
    ("key", "new"), [("delete_misses", "max_coast_s"), ("amplitude_alpha", "amplitude_tau_s")]
)
def test_frame_counts_are_rejected_naming_the_key_in_seconds(tmp_path, key, new):
    p = tmp_path / "p.toml"
    p.write_text(f"[track]\n{key} = 6\n")
    with pytest.raises(FmcwtrackError, match=rf"'{key}' is no longer a key: .*{new} ="):
        TrackParams.from_file(p)
