"""Benchmark: association + Kalman update per frame, T tracks x C clusters.

    python3 tools/bench/bench_track.py [--quick] [--json OUT]

Scene: T targets on straight lines spread over a 80 m x 60 m area, each giving one cluster per
frame, plus C - T clutter clusters uniform over the area. The tracker first runs 30 frames so that
the T tracks exist and are confirmed; then every frame is timed, and the run is repeated
(``--repeats``, default 3, fresh tracker each time: the median pools every timed frame of every
repeat, so one burst of load on a shared machine moves it little): "ours" is the C++
``Tracker::step`` alone (timed inside the binding: predict, similarity, gating, components,
Jonker-Volgenant, update, management), "ours+py" the whole Python call. The reference does the
same work with common Python tools, in the same run: the similarity matrix of eqs. (2)-(7)
vectorised in numpy, ``scipy.optimize.linear_sum_assignment`` on it, and a filterpy
``KalmanFilter`` predict + update for each track.
"""

from __future__ import annotations

import pathlib
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

import numpy as np  # noqa: E402
from _common import emit, parser, row  # noqa: E402

DT = 0.05


def scene(n_tracks, n_clusters, n_frames, seed=0):
    rng = np.random.default_rng(seed)
    pos = np.stack([rng.uniform(-40, 40, n_tracks), rng.uniform(2, 62, n_tracks)], axis=1)
    vel = rng.normal(0, 1.5, (n_tracks, 2))
    frames = []
    for k in range(n_frames):
        p = pos + vel * k * DT + rng.normal(0, 0.08, pos.shape)
        clutter = np.stack(
            [
                rng.uniform(-40, 40, n_clusters - n_tracks),
                rng.uniform(2, 62, n_clusters - n_tracks),
            ],
            axis=1,
        )
        xy = np.concatenate([p, clutter])
        az = np.arctan2(xy[:, 0], xy[:, 1])
        v = np.concatenate([vel, rng.normal(0, 3, (n_clusters - n_tracks, 2))])
        vr = v[:, 0] * np.sin(az) + v[:, 1] * np.cos(az)
        h = 0.3
        f = np.zeros((n_clusters, 12))
        f[:, 0], f[:, 1], f[:, 2] = xy[:, 0], xy[:, 1], vr
        f[:, 3] = 4 * h * h
        f[:, 4] = np.concatenate([np.full(n_tracks, 18.0), np.full(n_clusters - n_tracks, 10.0)])
        f[:, 5], f[:, 6], f[:, 7], f[:, 8] = xy[:, 0] + h, xy[:, 0] - h, xy[:, 1] + h, xy[:, 1] - h
        f[:, 9] = 4
        f[:, 10], f[:, 11] = np.hypot(xy[:, 0], xy[:, 1]), az
        frames.append(f[rng.permutation(n_clusters)])
    return frames


def run_ours(frames, warm, n_tracks, n_clusters):
    from fmcwtrack.track import Tracker, TrackParams

    tr = Tracker(TrackParams(max_tracks=2 * n_clusters, max_clusters=n_clusters))
    core_ns, py_s = [], []
    for k, f in enumerate(frames):
        t0 = time.perf_counter()
        tr.step_clusters(f, k * DT)
        dt = time.perf_counter() - t0
        if k >= warm:
            core_ns.append(tr._core.last_step_ns)
            py_s.append(dt)
    n_live = len(tr.last["id"])
    return np.array(core_ns) * 1e-6, np.array(py_s) * 1e3, n_live


def reference_frame(tracks, f, p, kf_cls):
    """Similarity matrix (numpy), scipy LSA, filterpy predict+update per track."""
    from scipy.optimize import linear_sum_assignment

    for kf in tracks:
        kf.predict()
    X = np.array([kf.x for kf in tracks])
    px, py = X[:, 0, None], X[:, 1, None]
    az = np.arctan2(px, py)
    vr = X[:, 2, None] * np.sin(az) + X[:, 3, None] * np.cos(az)
    d = np.hypot(px - f[None, :, 0], py - f[None, :, 1])
    s_d = np.clip(1 - d / p.d_thres_m, 0, 1)
    s_v = np.clip(1 - np.abs(vr - f[None, :, 2]) / p.v_thres_mps, 0, 1)
    bx1, bx0, by1, by0 = (X[:, i, None] for i in (4, 5, 6, 7))
    area = (bx1 - bx0) * (by1 - by0)
    s_a = np.clip(1 - np.abs(area - f[None, :, 3]) / p.area_thres_m2, 0, 1)
    ix = np.clip(np.minimum(bx1, f[None, :, 5]) - np.maximum(bx0, f[None, :, 6]), 0, None)
    iy = np.clip(np.minimum(by1, f[None, :, 7]) - np.maximum(by0, f[None, :, 8]), 0, None)
    inter = ix * iy
    s_o = inter / (area + f[None, :, 3] - inter)
    amp = np.full((len(tracks), 1), 15.0)
    s_m = np.clip(1 - np.abs(amp - f[None, :, 4]) / np.maximum(amp, f[None, :, 4]), 0, 1)
    sim = (
        p.w_distance * s_d
        + p.w_velocity * s_v
        + p.w_area * s_a
        + p.w_overlap * s_o
        + p.w_amplitude * s_m
    )
    r, c = linear_sum_assignment(sim, maximize=True)
    R = np.eye(8) * 0.0625
    H = np.eye(8)
    for i, j in zip(r, c, strict=True):
        if sim[i, j] >= p.acceptance_gate:
            cl = f[j]
            tracks[i].update(np.array([cl[0], cl[1], 0, 0, cl[5], cl[6], cl[7], cl[8]]), R=R, H=H)


def run_reference(frames, warm, n_tracks):
    from filterpy.common import Q_discrete_white_noise  # noqa: F401  (same package family)
    from filterpy.kalman import KalmanFilter

    from fmcwtrack.track import TrackParams

    p = TrackParams()
    A = np.eye(8)
    for i, v in ((0, 2), (1, 3), (4, 2), (5, 2), (6, 3), (7, 3)):
        A[i, v] = DT
    # Start from the truth of the first frame's target clusters (the reference skips births).
    tracks = []
    f0 = frames[0]
    order = np.argsort(-f0[:, 4], kind="stable")[:n_tracks]
    for j in order:
        kf = KalmanFilter(dim_x=8, dim_z=8)
        kf.x = np.array([f0[j, 0], f0[j, 1], 0, 0, f0[j, 5], f0[j, 6], f0[j, 7], f0[j, 8]])
        kf.F = A
        kf.Q = np.eye(8) * 1e-3
        kf.P = np.eye(8)
        tracks.append(kf)
    times = []
    for k, f in enumerate(frames[1:], start=1):
        t0 = time.perf_counter()
        reference_frame(tracks, f, p, KalmanFilter)
        if k >= warm:
            times.append((time.perf_counter() - t0) * 1e3)
    return np.array(times)


def stats(ms):
    return {"median_ms": float(np.median(ms)), "min_ms": float(np.min(ms)), "n": len(ms)}


def main() -> int:
    ap = parser(__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3, help="runs of our tracker per size")
    args = ap.parse_args()
    repeats = 1 if args.quick else max(1, args.repeats)
    sizes = [(50, 100), (100, 200), (200, 400), (500, 1000)]
    n_frames = 60 if args.quick else 130
    warm = 30
    rows, scaling = [], []
    for n_tracks, n_clusters in sizes:
        frames = scene(n_tracks, n_clusters, n_frames)
        runs = [run_ours(frames, warm, n_tracks, n_clusters) for _ in range(repeats)]
        core_ms = np.concatenate([r[0] for r in runs])
        py_ms = np.concatenate([r[1] for r in runs])
        live = runs[0][2]
        ref_frames = frames if not args.quick or n_tracks <= 100 else frames[: warm + 10]
        ref_ms = run_reference(ref_frames, warm, n_tracks)
        goal = "<= 0.1 ms" if n_tracks == 50 else ""
        met = bool(np.median(core_ms) <= 0.1) if n_tracks == 50 else None
        inp = f"{n_tracks} tracks x {n_clusters} clusters ({live} live)"
        rows.append(
            row(
                "track step (C++)",
                inp,
                stats(core_ms),
                "numpy sim + scipy LSA + filterpy KF",
                stats(ref_ms),
                goal,
                met,
            )
        )
        rows.append(row("track step (Python call)", inp, stats(py_ms)))
        scaling.append(
            {"tracks": n_tracks, "clusters": n_clusters, "ms": float(np.median(core_ms))}
        )
    base = scaling[0]["ms"]
    for s in scaling:
        s["x_vs_50x100"] = round(s["ms"] / base, 2)
        s["cubic_would_be"] = (s["tracks"] / 50) ** 2 * (s["clusters"] / 100)
    emit(rows, args, {"scaling": scaling})
    print("scaling (C++ step, median):")
    for s in scaling:
        print(
            f"  {s['tracks']:4d} x {s['clusters']:5d}: {s['ms']:.4f} ms "
            f"({s['x_vs_50x100']}x of 50x100; a dense cubic solver would be "
            f"{s['cubic_would_be']:.0f}x)"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
