"""Tracking acceptance scenarios on synthetic point streams (docs/track.md).

Each scenario generates plots per frame for moving objects (noise: range 0.06 m, azimuth 1.2 deg,
radial velocity 0.06 m/s, amplitude jitter), groups them into clusters by object (the clusters a
perfect clusterer would give: these tests isolate the tracker), and runs ``fmcwtrack.Tracker``.
py-motmetrics is the independent judge of identity switches.
"""

from __future__ import annotations

import dataclasses

import motmetrics as mm
import numpy as np
import pytest

import fmcwtrack
from fmcwtrack.track import Tracker, TrackParams

DT = 0.05
RANGE_SIGMA = 0.06
AZ_SIGMA = np.deg2rad(1.2)
VR_SIGMA = 0.06


@dataclasses.dataclass
class Obj:
    x: float
    y: float
    vx: float
    vy: float
    half_w: float = 0.25  # half extent along x
    half_l: float = 0.25  # half extent along y
    snr_db: float = 14.0
    plots: int = 4


def plots_of(obj: Obj, rng, pd=1.0):
    """Plots on the object's footprint: x, y, vr, amplitude (with measurement noise)."""
    if rng.random() > pd:
        return np.zeros((0, 4))
    k = max(1, rng.poisson(obj.plots))
    px = obj.x + rng.uniform(-obj.half_w, obj.half_w, k)
    py = obj.y + rng.uniform(-obj.half_l, obj.half_l, k)
    r = np.hypot(px, py) + rng.normal(0, RANGE_SIGMA, k)
    az = np.arctan2(px, py) + rng.normal(0, AZ_SIGMA, k)
    vr = obj.vx * np.sin(az) + obj.vy * np.cos(az) + rng.normal(0, VR_SIGMA, k)
    amp = obj.snr_db + rng.normal(0, 1.5, k)
    return np.stack([r * np.sin(az), r * np.cos(az), vr, amp], axis=1)


def cluster_of(p: np.ndarray, min_range=0.24, min_az=0.03) -> np.ndarray:
    """Features of one group of plots (eq. 1), with the clustering's minimum-extent box rule."""
    x, y = p[:, 0].mean(), p[:, 1].mean()
    r, az = np.hypot(x, y), np.arctan2(x, y)
    ex = min_range * abs(np.sin(az)) + r * min_az * abs(np.cos(az))
    ey = min_range * abs(np.cos(az)) + r * min_az * abs(np.sin(az))
    x0, x1, y0, y1 = p[:, 0].min(), p[:, 0].max(), p[:, 1].min(), p[:, 1].max()
    if x1 - x0 < ex:
        c = 0.5 * (x0 + x1)
        x0, x1 = c - ex / 2, c + ex / 2
    if y1 - y0 < ey:
        c = 0.5 * (y0 + y1)
        y0, y1 = c - ey / 2, c + ey / 2
    area = (x1 - x0) * (y1 - y0)
    return np.array([x, y, p[:, 2].mean(), area, p[:, 3].mean(), x1, x0, y1, y0, len(p), r, az])


def false_alarms(rng, rate, r_max=30.0, az_max=1.0472, v_max=8.8):
    n = rng.poisson(rate)
    r = np.sqrt(rng.uniform(2.0**2, r_max**2, n))
    az = rng.uniform(-az_max, az_max, n)
    out = np.zeros((n, 4))
    out[:, 0], out[:, 1] = r * np.sin(az), r * np.cos(az)
    out[:, 2] = rng.uniform(-v_max, v_max, n)
    out[:, 3] = rng.normal(12.0, 2.0, n)
    return out


def run(objs_per_frame, rng, params=None, fa_rate=0.0, pd=1.0, record=None):
    """Runs the tracker; returns per frame (truth positions, tracks array). With a list as
    ``record``, each frame's cluster features are appended to it."""
    tr = Tracker(params)
    frames = []
    for k, objs in enumerate(objs_per_frame):
        clusters = [cluster_of(p) for p in (plots_of(o, rng, pd) for o in objs) if len(p)]
        clusters += [cluster_of(p[None]) for p in false_alarms(rng, fa_rate)]
        feats = np.array(clusters).reshape(-1, 12)
        if record is not None:
            record.append(feats)
        frames.append((objs, tr.step_clusters(feats, k * DT), dict(tr.last)))
    return frames


def motmetrics_summary(frames, max_d2=1.0):
    acc = mm.MOTAccumulator(auto_id=True)
    for objs, tracks, _ in frames:
        truth = np.array([[o.x, o.y] for o in objs]).reshape(-1, 2)
        hyp = np.stack([tracks["x"], tracks["y"]], axis=1)
        d = mm.distances.norm2squared_matrix(truth, hyp, max_d2=max_d2)
        acc.update(list(range(len(objs))), tracks["track_id"].tolist(), d)
    mh = mm.metrics.create()
    return mh.compute(acc, metrics=["num_switches", "mota", "idf1", "num_fragmentations"])


def moved(o: Obj, t: float) -> Obj:
    return dataclasses.replace(o, x=o.x + o.vx * t, y=o.y + o.vy * t)


def crossing_pedestrians(n_frames=160, gap=1.0):
    """Two pedestrians on crossing straight paths, 1.0 and 1.6 m/s, `gap` m apart at closest."""
    a0 = Obj(-5.0, 8.0, 1.0 * np.cos(0.5), 1.0 * np.sin(0.5))
    b_dir = np.array([-np.cos(0.6), np.sin(0.6)])
    # Both reach the crossing point P of the two lines; B is delayed so the closest distance is
    # `gap`: scan the delay numerically.
    pa = np.array([a0.x, a0.y])
    va = np.array([a0.vx, a0.vy])
    t_cross = 4.0
    p_cross = pa + va * t_cross
    best = None
    for delay in np.linspace(0.0, 3.0, 3001):
        vb = 1.6 * b_dir
        pb0 = p_cross - vb * (t_cross + delay)
        ts = np.arange(n_frames) * DT
        d = np.linalg.norm((pa + va * ts[:, None]) - (pb0 + vb * ts[:, None]), axis=1)
        if best is None or abs(d.min() - gap) < abs(best[0] - gap):
            best = (d.min(), pb0, vb)
    _, pb0, vb = best
    b0 = Obj(pb0[0], pb0[1], vb[0], vb[1])
    return [[moved(a0, k * DT), moved(b0, k * DT)] for k in range(n_frames)], best[0]


@pytest.mark.parametrize("seed", range(5))
def test_crossing_pedestrians_keep_their_ids(seed):
    frames_truth, closest = crossing_pedestrians()
    assert abs(closest - 1.0) < 0.01
    rng = np.random.default_rng(seed)
    frames = run(frames_truth, rng, fa_rate=2.0, pd=0.95)
    s = motmetrics_summary(frames)
    assert int(s["num_switches"].iloc[0]) == 0
    # Each pedestrian's confirmed track carries one id through the crossing.
    ids = set()
    for objs, tracks, _ in frames[40:]:
        for o in objs:
            d = np.hypot(tracks["x"] - o.x, tracks["y"] - o.y)
            if d.size and d.min() < 0.7:
                ids.add(int(tracks["track_id"][d.argmin()]))
    assert len(ids) == 2, ids


def test_crossing_pedestrians_gnn_baseline_report(capsys):
    """Reports what the Mahalanobis GNN baseline does on the same streams (no assertion on the
    count: the evaluation issue compares the two)."""
    frames_truth, _ = crossing_pedestrians()
    counts = {}
    for assoc in ("weighted_similarity", "mahalanobis_gnn"):
        sw = []
        for seed in range(5):
            frames = run(
                frames_truth,
                np.random.default_rng(seed),
                TrackParams(associator=assoc),
                fa_rate=2.0,
                pd=0.95,
            )
            sw.append(int(motmetrics_summary(frames)["num_switches"].iloc[0]))
        counts[assoc] = sw
    with capsys.disabled():
        print(f"\ncrossing pedestrians, id switches over 5 seeds: {counts}")
    assert sum(counts["weighted_similarity"]) == 0


def cv_velocity_errors(o: Obj, az_sigma: float, params=None, seeds=range(6), n=100):
    """|v estimate - v| of a constant-velocity target, (seeds, frames 20..n-1), and the same for
    the least-squares straight-line fit (numpy) through the points the tracker measures (the box
    centres, box_centre_weight = 1) of frames 0..20: the minimum-variance unbiased estimate of a
    constant velocity from those points, i.e. what the data of the first 20 frames allow."""
    global AZ_SIGMA
    saved, AZ_SIGMA = AZ_SIGMA, az_sigma
    try:
        errs, ls = [], []
        for seed in seeds:
            feats = []
            frames = run(
                [[moved(o, k * DT)] for k in range(n)],
                np.random.default_rng(seed),
                params,
                record=feats,
            )
            e = []
            for _, _, last in frames[20:]:
                assert len(last["id"]) == 1
                e.append(np.hypot(last["state"][0, 2] - o.vx, last["state"][0, 3] - o.vy))
            errs.append(e)
            f = np.concatenate(feats[:21])
            t = np.arange(21) * DT
            vx = np.polyfit(t, 0.5 * (f[:, 5] + f[:, 6]), 1)[0]
            vy = np.polyfit(t, 0.5 * (f[:, 7] + f[:, 8]), 1)[0]
            ls.append(np.hypot(vx - o.vx, vy - o.vy))
        return np.array(errs), np.array(ls)
    finally:
        AZ_SIGMA = saved


def rms(e, axis=0):
    return np.sqrt(np.mean(np.square(e), axis=axis))


@pytest.mark.parametrize(
    "obj",
    [Obj(1.5, 14.0, -0.2, -1.5, plots=6), Obj(-2.0, 8.0, 1.0, 1.0), Obj(-3.0, 12.0, 1.2, 1.5)],
    ids=["radial-14m", "diagonal-8m", "diagonal-12m"],
)
def test_constant_velocity_target_velocity_within_0p1_after_20_frames(obj, capsys):
    """ "Within 0.1 m/s after 20 frames", stated precisely: the root-mean-square velocity error
    over independent runs is <= 0.1 m/s in every frame from the 20th on, wherever the first 20
    frames hold that much information (the least-squares fit through the same points reaches
    0.1 m/s). The error is essentially tangential: it comes from the cross-range noise of the
    centroid (azimuth noise times range, plus which parts of the footprint the plots hit)."""
    # Precise azimuth (0.3 deg), defaults: RMS <= 0.1 m/s in every frame from frame 20 on.
    precise, _ = cv_velocity_errors(obj, np.deg2rad(0.3))
    assert rms(precise).max() <= 0.1
    # The quality noise (1.2 deg): one plot's cross-range sigma is 0.17-0.29 m here, and
    # at frame 20 even the least-squares fit of frames 0..20 has an RMS error of 0.14-0.21 m/s:
    # no estimator reaches 0.1 m/s by frame 20. The filter does as well as that fit (it also
    # has the Doppler radial velocity), ...
    realistic, ls = cv_velocity_errors(obj, AZ_SIGMA)
    assert rms(ls) > 0.1
    assert rms(realistic[:, 0]) <= 1.1 * rms(ls)
    assert realistic.mean() < 0.1
    # ... and with process and measurement noise that describe this target (a constant velocity:
    # accel_psd 0.01; the azimuth noise as cross-range noise, meas_azimuth_sigma_rad) the RMS is
    # within 0.1 m/s in every frame from frame 40 (2 s) on. The defaults keep accel_psd 0.05 for
    # manoeuvring targets and the cross-range model off (docs/tuning.md: both trade MOTA on some
    # goal scenes for others).
    cv = TrackParams(accel_psd_m2_per_s3=0.01, meas_azimuth_sigma_rad=float(AZ_SIGMA))
    matched, _ = cv_velocity_errors(obj, AZ_SIGMA, cv)
    assert rms(matched[:, 20:]).max() <= 0.1
    with capsys.disabled():
        print(
            f"\nCV velocity RMS over runs, frames 20+: az 0.3 deg max {rms(precise).max():.3f}; "
            f"az 1.2 deg frame 20 {rms(realistic[:, 0]):.3f} (least squares {rms(ls):.3f}), "
            f"frames 40+ max {rms(realistic[:, 20:]).max():.3f} (defaults), "
            f"{rms(matched[:, 20:]).max():.3f} (CV noise model); single-frame max "
            f"{precise.max():.3f} / {realistic.max():.3f} m/s"
        )


def tangential_velocity_error(xi: float, seeds=range(5)):
    """Mean speed error over frames 20-60 of a target crossing the boresight at 10 m."""
    errs = []
    for seed in seeds:
        o = Obj(-3.0, 10.0, 1.5, 0.0)
        truth = [[moved(o, k * DT)] for k in range(60)]
        frames = run(truth, np.random.default_rng(seed), TrackParams(xi=xi))
        errs += [
            np.hypot(last["state"][0, 2] - o.vx, last["state"][0, 3] - o.vy)
            for _, _, last in frames[20:]
        ]
    return float(np.mean(errs))


def test_effect_of_xi_on_tangential_motion(capsys):
    table = {xi: tangential_velocity_error(xi) for xi in (0.0, 0.25, 0.5, 0.75, 1.0)}
    with capsys.disabled():
        print("\ntangential target, mean |v error| frames 20-60 by xi:", table)
    # Damping the tangential speed (xi < 1) biases the velocity toward the line of sight.
    assert table[1.0] < table[0.0]
    assert len(set(round(v, 4) for v in table.values())) == len(table)


def test_single_clean_target_one_confirmed_track_for_its_whole_life():
    p = TrackParams()
    o = Obj(5.0, 25.0, -0.8, -1.5, half_w=0.9, half_l=2.2, snr_db=25.0, plots=8)
    truth = [[moved(o, k * DT)] for k in range(300)]
    tr = Tracker(p, include_tentative=True)
    rng = np.random.default_rng(1)
    ids, statuses = set(), []
    for k, objs in enumerate(truth):
        feats = cluster_of(plots_of(objs[0], rng))[None]
        out = tr.step_clusters(feats, k * DT)
        assert len(out) == 1
        ids.add(int(out["track_id"][0]))
        statuses.append(str(out["status"][0]))
    assert len(ids) == 1
    first_confirmed = statuses.index("confirmed")
    assert first_confirmed <= p.confirm_window - 1
    # Confirmed for the rest of its life; a frame whose cluster jumps (plots spread over a car's
    # 4.4 m footprint) may fail the gate, and the track coasts through it without a new id.
    life = statuses[first_confirmed:]
    assert all(s in ("confirmed", "coasting") for s in life)
    assert life.count("coasting") <= 0.01 * len(life)


def test_false_alarms_alone_rarely_confirm():
    """10 Poisson false alarms per frame over the field of view, no target: confirmed (or
    coasting) tracks exist in at most 1 % of frames."""
    rng = np.random.default_rng(7)
    tr = Tracker()
    n_frames, with_false = 2000, 0
    for k in range(n_frames):
        fa = false_alarms(rng, 10.0)
        feats = np.array([cluster_of(p[None]) for p in fa]).reshape(-1, 12)
        out = tr.step_clusters(feats, k * DT)
        with_false += len(out) > 0
    assert with_false / n_frames <= 0.01, with_false


def test_covariance_stays_symmetric_positive_definite_on_a_long_stream():
    rng = np.random.default_rng(3)
    tr = Tracker(TrackParams())
    o = Obj(0.0, 15.0, 0.7, -0.3)
    for k in range(3000):
        t = k * DT
        if k % 500 == 0:
            o = Obj(rng.uniform(-5, 5), rng.uniform(8, 20), rng.normal(0, 1), rng.normal(0, 1))
            t0 = t
        p = plots_of(moved(o, t - t0), rng, pd=0.9)
        feats = cluster_of(p)[None] if len(p) else np.zeros((0, 12))
        tr.step_clusters(feats, t)
        for P in tr.last["covariance"]:
            assert np.array_equal(P, P.T)
            assert np.linalg.eigvalsh(P.astype(np.float64)).min() > 0


def test_static_radar_world_frame_is_radar_frame():
    o = Obj(2.0, 10.0, 0.5, 0.5)
    frames = run([[moved(o, k * DT)] for k in range(30)], np.random.default_rng(0))
    tracks = frames[-1][1]
    assert np.array_equal(tracks["world_x"], tracks["x"])
    assert np.array_equal(tracks["world_y"], tracks["y"])
    assert tracks["moving"].all()


def test_exports():
    assert fmcwtrack.Tracker is Tracker
    assert fmcwtrack.TrackParams is TrackParams
