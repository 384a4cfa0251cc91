"""fmcwtrack.ego: separation, ego velocity from the radar, poses, ego.csv alignment."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fmcwtrack import _core, conventions
from fmcwtrack.ego import (
    EGO_ESTIMATE_DTYPE,
    EgoParams,
    align_ego,
    estimate_ego_velocity,
    integrate_poses,
    separate_static,
    to_radar,
    to_world,
)
from fmcwtrack.errors import FmcwtrackError
from fmcwtrack.io import schema

DET = np.dtype(
    [
        ("frame", np.int64),
        ("time", np.float64),
        ("x", np.float64),
        ("y", np.float64),
        ("velocity", np.float64),
        ("amplitude", np.float64),
    ]
)


def drive(
    rng,
    frames=100,
    vx=0.0,
    vy=5.0,
    n_static=10,
    n_moving=3,
    n_false=5,
    dt=0.05,
    sigma_v=0.06,
    sigma_az_deg=1.2,
    fov=1.05,
):
    """A small point-level drive (independent of fmcwtrack.sim): per frame n_static static plots
    over the field of view, n_moving plots of targets moving over the ground, n_false false
    alarms; noise on range (0.06 m), azimuth and radial velocity. Returns (detections,
    is_static)."""
    rows, is_static = [], []
    for k in range(frames):
        n = n_static + n_moving + n_false
        az = rng.uniform(-fov, fov, n)
        r = rng.uniform(2.0, 40.0, n)
        vr = np.empty(n)
        vr[:n_static] = conventions.static_radial_velocity(vx, vy, az[:n_static])
        heading = rng.uniform(-np.pi, np.pi, n_moving)
        speed = rng.uniform(1.0, 6.0, n_moving)
        tvx, tvy = speed * np.sin(heading), speed * np.cos(heading)
        m = slice(n_static, n_static + n_moving)
        vr[m] = (tvx - vx) * np.sin(az[m]) + (tvy - vy) * np.cos(az[m])
        vr[n_static + n_moving :] = rng.uniform(-12, 12, n_false)
        azm = az + rng.normal(0, np.deg2rad(sigma_az_deg), n)
        rm = r + rng.normal(0, 0.06, n)
        d = np.zeros(n, DET)
        d["frame"] = k
        d["time"] = k * dt
        d["x"], d["y"] = conventions.polar_to_xy(rm, azm)
        d["velocity"] = vr + rng.normal(0, sigma_v, n)
        d["amplitude"] = 20.0
        rows.append(d)
        is_static.append(np.arange(n) < n_static)
    return np.concatenate(rows), np.concatenate(is_static)


# ------------------------------------------------------------------------------ parameters


def test_params_defaults_come_from_core():
    core = _core.EgoParams()
    p = EgoParams()
    for f in dataclasses.fields(p):
        ours, theirs = getattr(p, f.name), getattr(core, f.name)
        if isinstance(theirs, str):
            assert ours == theirs, f.name
        else:
            assert ours == pytest.approx(theirs, rel=1e-6), f.name
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.delta_v0_mps = 1.0  # type: ignore[misc]
    with pytest.raises(TypeError):
        EgoParams(0.3)  # type: ignore[misc]  # keyword-only


def test_params_from_mapping_and_errors():
    p = EgoParams.from_mapping({"delta_v0_mps": 0.3, "ransac_iterations": 50}, "p.toml: [ego]")
    assert p.delta_v0_mps == 0.3 and p.ransac_iterations == 50
    with pytest.raises(FmcwtrackError, match=r"p.toml: \[ego\]: unknown key 'delta_v'"):
        EgoParams.from_mapping({"delta_v": 0.3}, "p.toml: [ego]")
    with pytest.raises(FmcwtrackError, match="delta_v0_mps"):
        EgoParams.from_mapping({"delta_v0_mps": -1.0}, "p.toml: [ego]")
    with pytest.raises(FmcwtrackError, match="ransac_iterations: expected an integer"):
        EgoParams.from_mapping({"ransac_iterations": 1.5}, "p.toml: [ego]")
    with pytest.raises(_core.StatusError, match="min_inliers"):
        estimate_ego_velocity(
            drive(np.random.default_rng(0), frames=1)[0], EgoParams(min_inliers=1)
        )


# ------------------------------------------------------------------------------ separation


def test_static_radar_compensation_is_the_identity(rng):
    det, _ = drive(rng, frames=5, vx=0.0, vy=0.0)
    vc, moving = separate_static(det, {"vx": 0.0, "vy": 0.0})
    np.testing.assert_array_equal(vc, det["velocity"].astype(np.float32).astype(np.float64))
    np.testing.assert_array_equal(moving, np.abs(vc) > np.float32(EgoParams().delta_v0_mps))


def test_separation_matches_independent_numpy(rng):
    det, is_static = drive(rng, frames=50, vx=0.4, vy=5.0)
    p = EgoParams()
    vc, moving = separate_static(det, {"vx": 0.4, "vy": 5.0}, p)
    az = np.arctan2(det["x"], det["y"])
    expected = det["velocity"] - conventions.static_radial_velocity(0.4, 5.0, az)
    np.testing.assert_allclose(vc, expected, atol=2e-5)
    thr = (
        p.delta_v0_mps
        + p.delta_v_per_speed * np.hypot(0.4, 5.0)
        + p.delta_v_per_tangential * np.abs(0.4 * np.cos(az) - 5.0 * np.sin(az))
    )
    far = np.abs(np.abs(expected) - thr) > 1e-4  # away from the threshold's rounding
    np.testing.assert_array_equal(moving[far], (np.abs(expected) > thr)[far])
    assert (~moving[is_static]).mean() >= 0.98


def test_separation_with_ego_rows_per_frame(rng):
    d0, _ = drive(rng, frames=1, vx=0.0, vy=2.0)
    d1, _ = drive(rng, frames=1, vx=0.0, vy=6.0)
    d1["frame"] = 1
    d1["time"] = 0.05
    det = np.concatenate([d0, d1])
    ego = np.zeros(2, schema.EGO_DTYPE)
    ego["frame"] = [0, 1]
    ego["time"] = [0.0, 0.05]
    ego["vy"] = [2.0, 6.0]
    vc, _ = separate_static(det, ego)
    vc0, _ = separate_static(d0, {"vx": 0.0, "vy": 2.0})
    vc1, _ = separate_static(d1, {"vx": 0.0, "vy": 6.0})
    np.testing.assert_array_equal(vc, np.concatenate([vc0, vc1]))


def test_separation_bad_input(rng):
    det, _ = drive(rng, frames=1)
    with pytest.raises(FmcwtrackError, match="'vy': non-finite"):
        separate_static(det, {"vx": 0.0, "vy": np.nan})
    with pytest.raises(FmcwtrackError, match="missing field 'vy'"):
        separate_static(det, {"vx": 0.0})
    with pytest.raises(FmcwtrackError, match="missing field 'velocity'"):
        separate_static({"x": det["x"], "y": det["y"]}, {"vx": 0.0, "vy": 0.0})
    det["velocity"][0] = np.nan  # skipped: kept as is, not moving
    vc, moving = separate_static(det, {"vx": 0.0, "vy": 5.0})
    assert np.isnan(vc[0]) and not moving[0]


# ------------------------------------------------------------------------------ ego velocity


def test_ego_velocity_goal_on_simulated_drive(rng):
    """The issue's goal: <= 0.1 m/s at 5 m/s with >= 10 static plots (per-frame fit and filtered)."""
    det, _ = drive(rng, frames=300, vx=0.3, vy=5.0, n_static=10, n_moving=3, n_false=5)
    est = estimate_ego_velocity(det)
    assert est.dtype == EGO_ESTIMATE_DTYPE and est.size == 300
    fit_err = np.hypot(est["fit_vx"] - 0.3, est["fit_vy"] - 5.0)
    err = np.hypot(est["vx"] - 0.3, est["vy"] - 5.0)
    assert np.median(fit_err) <= 0.1
    assert np.median(err[10:]) <= 0.05
    assert est["valid"].all()
    assert (est["inliers"] >= 6).mean() > 0.95
    assert np.median(est["residual_rms"]) < 0.15


def test_ego_fit_is_least_squares_on_its_inliers(rng):
    """Cross-check with numpy: the fit equals lstsq on the inliers it reports."""
    det, _ = drive(rng, frames=60, vx=-0.5, vy=4.0, n_static=15, n_false=8)
    p = EgoParams(smooth=False)
    est = estimate_ego_velocity(det, p)
    agree = 0
    for k in range(60):
        d = det[det["frame"] == k]
        x, y, v = (d[c].astype(np.float32).astype(np.float64) for c in ("x", "y", "velocity"))
        r = np.hypot(x, y)
        a = np.column_stack([x / r, y / r])
        res = v + a @ np.array([est["fit_vx"][k], est["fit_vy"][k]])
        inl = np.abs(res) < p.ransac_inlier_threshold_mps
        assert inl.sum() == est["inliers"][k]
        sol = np.linalg.lstsq(a[inl], -v[inl], rcond=None)[0]
        agree += np.allclose(sol, [est["fit_vx"][k], est["fit_vy"][k]], atol=1e-4)
        assert est["residual_rms"][k] == pytest.approx(np.sqrt(np.mean(res[inl] ** 2)), abs=1e-4)
    assert agree >= 57  # the inlier set has converged after two rounds in nearly all frames


def test_ego_fit_agrees_with_sklearn_ransac(rng):
    from sklearn.linear_model import LinearRegression, RANSACRegressor

    det, _ = drive(rng, frames=1, vx=1.0, vy=5.0, n_static=40, n_moving=5, n_false=15)
    est = estimate_ego_velocity(det, EgoParams(smooth=False))
    r = np.hypot(det["x"], det["y"])
    a = np.column_stack([det["x"] / r, det["y"] / r])
    ref = RANSACRegressor(
        LinearRegression(fit_intercept=False), residual_threshold=0.25, random_state=0
    ).fit(a, -det["velocity"])
    np.testing.assert_allclose(
        [est["fit_vx"][0], est["fit_vy"][0]], ref.estimator_.coef_, atol=0.03
    )
    np.testing.assert_allclose([est["fit_vx"][0], est["fit_vy"][0]], [1.0, 5.0], atol=0.1)


def test_ego_fit_is_deterministic_and_flags_bad_frames(rng):
    det, _ = drive(rng, frames=20)
    a = estimate_ego_velocity(det)
    b = estimate_ego_velocity(det.copy())
    np.testing.assert_array_equal(a, b)
    narrow, _ = drive(rng, frames=1, n_static=30, n_moving=0, n_false=0, fov=0.01, sigma_az_deg=0.0)
    e = estimate_ego_velocity(narrow, EgoParams(smooth=False))
    assert e["unreliable"][0] and e["flags"][0] & 8
    few, _ = drive(rng, frames=1, n_static=3, n_moving=0, n_false=0)
    e = estimate_ego_velocity(few)
    assert e["unreliable"][0] and e["flags"][0] & 2 and not e["valid"][0]
    assert e["vx"][0] == 0.0 and e["vy"][0] == 0.0
    empty = estimate_ego_velocity(np.zeros(0, DET))
    assert empty.size == 0


# ------------------------------------------------------------------------------ poses


def _ego_rows(times, vx, vy, w):
    rows = np.zeros(len(times), schema.EGO_DTYPE)
    rows["frame"] = np.arange(len(times))
    rows["time"] = times
    rows["vx"], rows["vy"], rows["yaw_rate"] = vx, vy, w
    return rows


@settings(max_examples=60, deadline=None)
@given(
    vx=st.floats(-3, 3),
    vy=st.floats(-10, 10),
    w=st.floats(-1.5, 1.5),
    dt=st.floats(0.01, 0.5),
    n=st.integers(2, 40),
)
def test_poses_match_scipy_ode_for_constant_twist(vx, vy, w, dt, n):
    from scipy.integrate import solve_ivp

    vx, vy, w = (float(np.float32(a)) for a in (vx, vy, w))
    times = np.arange(n) * dt
    poses = integrate_poses(_ego_rows(times, vx, vy, w))

    def rhs(_t, s):
        c, si = np.cos(s[2]), np.sin(s[2])
        return [c * vx - si * vy, si * vx + c * vy, w]

    ref = solve_ivp(rhs, (0, times[-1]), [0, 0, 0], t_eval=times, rtol=1e-11, atol=1e-11)
    np.testing.assert_allclose(poses["x"], ref.y[0], atol=1e-6)
    np.testing.assert_allclose(poses["y"], ref.y[1], atol=1e-6)
    np.testing.assert_allclose(poses["yaw"], ref.y[2], atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(
    x=st.floats(-50, 50),
    y=st.floats(-50, 50),
    px=st.floats(-100, 100),
    py=st.floats(-100, 100),
    yaw=st.floats(-7, 7),
)
def test_to_world_and_to_radar_are_inverse(x, y, px, py, yaw):
    pose = np.array([(0, 0.0, px, py, yaw)], dtype=integrate_poses(_ego_rows([0], 0, 0, 0)).dtype)
    wx, wy = to_world(x, y, pose[0])
    bx, by = to_radar(wx, wy, pose[0])
    assert bx[0] == pytest.approx(np.float32(x), abs=1e-4)
    assert by[0] == pytest.approx(np.float32(y), abs=1e-4)
    c, s = np.cos(yaw), np.sin(yaw)
    assert wx[0] == pytest.approx(px + c * x - s * y, abs=2e-4)
    assert wy[0] == pytest.approx(py + s * x + c * y, abs=2e-4)


def test_poses_bad_input():
    rows = _ego_rows([0.0, 0.05, 0.1], 0.0, 5.0, 0.0)
    rows["vx"][1] = np.inf
    with pytest.raises(FmcwtrackError, match=r"row 2 \(frame 1\): column 'vx': non-finite"):
        integrate_poses(rows)
    rows = _ego_rows([0.0, 0.05, 0.01], 0.0, 5.0, 0.0)
    with pytest.raises(FmcwtrackError, match="row 3: column 'time' goes backwards"):
        integrate_poses(rows)


# ------------------------------------------------------------------------------ ego.csv


def _det_frames(frames, dt=0.05):
    d = np.zeros(len(frames), DET)
    d["frame"] = frames
    d["time"] = np.asarray(frames) * dt
    return d


def test_align_exact_and_interpolated():
    ego = _ego_rows(np.arange(6) * 0.05, np.arange(6) * 0.1, 5.0, 0.01)
    ego = ego[[0, 1, 2, 4, 5]]  # frame 3 missing
    out = align_ego(ego, _det_frames([0, 1, 1, 2, 3, 5]), interpolate=True)
    np.testing.assert_array_equal(out["frame"], [0, 1, 2, 3, 5])
    np.testing.assert_allclose(out["vx"], [0.0, 0.1, 0.2, 0.3, 0.5])
    np.testing.assert_allclose(out["time"], [0.0, 0.05, 0.1, 0.15, 0.25])
    # Without detection times it interpolates in frame number.
    out = align_ego(ego, np.array([3, 4]), interpolate=True)
    np.testing.assert_allclose(out["vx"], [0.3, 0.4])
    with pytest.raises(FmcwtrackError, match=r"no rows for detection frames 3$"):
        align_ego(ego, _det_frames([2, 3]))  # the default: no interpolation


def test_align_errors_name_the_frames():
    ego = _ego_rows(np.arange(10, 20) * 0.05, 0.0, 5.0, 0.0)
    ego["frame"] = np.arange(10, 20)
    with pytest.raises(
        FmcwtrackError,
        match=r"frames 8, 9, 20 are outside the ego file's "
        r"frames 10\.\.19",
    ):
        align_ego(ego, _det_frames([8, 9, 10, 20]), interpolate=True)
    wrong_time = _det_frames([10, 11, 12])
    wrong_time["time"] += 0.5
    with pytest.raises(
        FmcwtrackError, match="times do not match the detections for frames 10, 11, 12"
    ):
        align_ego(ego, wrong_time)
    dup = np.concatenate([ego, ego[3:4]])
    with pytest.raises(FmcwtrackError, match="duplicate rows for frames 13"):
        align_ego(dup, _det_frames([10]))
    bad = ego.copy()
    bad["vy"][2] = np.nan
    with pytest.raises(FmcwtrackError, match=r"row 3 \(frame 12\): column 'vy': non-finite"):
        align_ego(bad, _det_frames([10]))


def test_read_ego_then_align(tmp_path):
    from fmcwtrack.io.csv import read_ego, write_ego

    path = tmp_path / "ego.csv"
    write_ego(path, _ego_rows(np.arange(4) * 0.05, 0.0, 5.0, 0.0))
    out = align_ego(read_ego(path), _det_frames([0, 1, 2, 3]))
    np.testing.assert_allclose(out["vy"], 5.0)
    path.write_text("frame,time,vx,vy,yaw_rate\n0,0,0,nan,0\n")
    with pytest.raises(FmcwtrackError, match="ego.csv: line 2: column 'vy': non-finite"):
        read_ego(path)


def test_cli_ego_writes_ego_csv(tmp_path, rng, capsys):
    from fmcwtrack.cli import main
    from fmcwtrack.io.csv import read_ego, write_detections

    det, _ = drive(rng, frames=40, vx=0.0, vy=5.0)
    full = np.zeros(det.size, schema.DETECTIONS_DTYPE)
    for c in ("frame", "time", "x", "y", "velocity", "amplitude"):
        full[c] = det[c]
    full["range"], full["azimuth"] = conventions.xy_to_polar(det["x"], det["y"])
    write_detections(tmp_path / "det.csv", full)
    assert main(["ego", str(tmp_path / "det.csv"), "-o", str(tmp_path / "ego.csv")]) == 0
    ego = read_ego(tmp_path / "ego.csv")
    assert ego.size == 40
    assert np.median(np.hypot(ego["vx"], ego["vy"] - 5.0)) < 0.1
    assert "40 frames" in capsys.readouterr().err
    (tmp_path / "p.toml").write_text("[ego]\nransac_iterations = 0\n")
    code = main(
        [
            "ego",
            str(tmp_path / "det.csv"),
            "-o",
            str(tmp_path / "e2.csv"),
            "--params",
            str(tmp_path / "p.toml"),
        ]
    )
    assert code == 2
    assert "ransac_iterations" in capsys.readouterr().err


def test_params_filter_frame_and_moving_fields():
    p = EgoParams.from_mapping({"filter_frame": "radar", "moving_alpha": 0.5}, "p.toml: [ego]")
    assert p.to_core().filter_frame == "radar"
    assert EgoParams().filter_frame == "world"
    with pytest.raises(FmcwtrackError, match="filter_frame: must be 'world' or 'radar'"):
        EgoParams.from_mapping({"filter_frame": "car"}, "p.toml: [ego]")
    with pytest.raises(FmcwtrackError, match="moving_off_fraction"):
        EgoParams.from_mapping({"moving_off_fraction": 0.9}, "p.toml: [ego]")
    # The mean-Doppler evidence and the veto hysteresis (docs/ego.md).
    d = EgoParams()
    assert (d.doppler_veto_moving, d.doppler_mean_significance) == (16.0, 16.0)
    p = EgoParams.from_mapping({"doppler_mean_significance": 0.0}, "p.toml: [ego]")
    assert p.to_core().doppler_mean_significance == 0.0
    for key, bad in (
        ("doppler_veto_moving", 1.0),
        ("doppler_mean_alpha", 0.0),
        ("doppler_mean_significance", -1.0),
        ("doppler_mean_min_mps", -0.1),
    ):
        with pytest.raises(FmcwtrackError, match=key):
            EgoParams.from_mapping({key: bad}, "p.toml: [ego]")
