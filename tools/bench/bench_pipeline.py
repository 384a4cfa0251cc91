"""Benchmark of the composed stages, single thread, references in the same run.

Rows:
1. range + Doppler FFT with windows on the default AWR1642 cube (256 samples x 128 loops x 2 TX
   x 4 RX, complex64): our ``RangeDoppler`` stage (windows, both FFTs, integration; and the
   ``fmcwtrack.detect.range_doppler`` one-shot function, which also builds the plans and copies
   the spectrum out) against the windowed FFTW plans alone (``RangeDoppler.transform``, the
   "bare FFTW" number of bench_detect: pyfftw is not installed, so no other FFTW is reachable
   from Python), numpy.fft and scipy.fft doing the same windowed range + Doppler FFT into the
   same (range, element, Doppler) layout. Goals: within 1.3x of bare FFTW; >= 5x numpy.
2. tracker end to end (cluster + track): a point stream of 50 moving targets (3-6 plots each)
   plus 20 false alarms per frame. Ours: ``fmcwtrack.Tracker().step(detections, t)`` (C++
   clustering + tracking, one call). Reference: scikit-learn DBSCAN (our default eps_m,
   min_pts, on x, y) to centroids, then Stone Soup's ``MultiTargetTracker`` (GNN 2-D assignment,
   Mahalanobis distance hypothesiser, CV Kalman predictor/updater, simple measurement initiator,
   covariance-based deleter). Per-frame medians on the same frames. Goal >= 200x.
3. whole pipeline, raw cube to tracks: 20 precomputed AWR1642 cubes of 10 moving targets
   (a few scatterers each). Ours: ``Detector.process`` + ``to_detections_schema`` +
   ``Tracker.step``. Reference: bench_detect's OpenRadar chain + DBSCAN + Stone Soup, chained.
   Goals: <= 2 ms per frame and >= 30x.

A peer that fails to import or run is reported as failed (stderr and the row's note) and the row
falls back to our own numpy reference.

    python3 tools/bench/bench_pipeline.py [--quick] [--json OUT]
"""

from __future__ import annotations

import datetime
import os
import pathlib
import statistics
import sys
import time

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")  # one core, before numpy is imported

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import numpy as np  # noqa: E402
from _common import emit, parser, row  # noqa: E402
from bench_detect import interleaved, numpy_chain, openradar_chain  # noqa: E402

import fmcwtrack  # noqa: E402
from fmcwtrack import _core  # noqa: E402
from fmcwtrack.detect import range_doppler, to_detections_schema  # noqa: E402
from fmcwtrack.sim.adc import scatterers, synthesize_cube  # noqa: E402

DT = 0.05  # s between frames of the point streams


def failed(peer: str, e: BaseException) -> str:
    msg = f"{peer} failed ({type(e).__name__}: {e})"
    print(msg + "; falling back to the numpy reference", file=sys.stderr)
    return msg


# ---------------------------------------------------------------- 1. range + Doppler FFT
def fft_reference(fft_mod, cfg):
    """Windowed range FFT over samples, Doppler FFT over loops, in the (range, element, Doppler)
    layout of our spectrum, with ``fft_mod`` = numpy.fft or scipy.fft."""
    n_tx, n_rx = int(cfg.num_tx), int(cfg.num_rx)
    n_s, n_l = int(cfg.samples_per_chirp), int(cfg.loops_per_frame)
    w_r = np.hanning(n_s).astype(np.float32)
    w_d = np.hanning(n_l).astype(np.float32)[:, None, None]

    def run(cube):
        rc = fft_mod.fft(cube * w_r, axis=-1)  # (chirp, rx, range)
        x = rc.reshape(n_l, n_tx * n_rx, n_s) * w_d  # (loop, element, range)
        y = fft_mod.fft(x, axis=0)  # Doppler bins in FFT order, as our spectrum
        return np.ascontiguousarray(y.transpose(2, 1, 0))  # (range, element, Doppler)

    return run


def fft_rows(cfg, cube, repeat):
    params = fmcwtrack.DetectParams()
    stage = _core.RangeDoppler(cfg, params.to_core()[0])
    refs = {"numpy.fft": fft_reference(np.fft, cfg)}
    notes = []
    try:
        import scipy
        import scipy.fft

        refs[f"scipy.fft {scipy.__version__}"] = fft_reference(scipy.fft, cfg)
    except Exception as e:  # noqa: BLE001 - an optional peer that fails is reported
        notes.append(failed("scipy.fft", e))
    # Same work: the numpy spectrum equals ours (up to float32 rounding).
    stage.process(cube)
    ours_spec = np.array(stage.spectrum())
    ref_spec = refs["numpy.fft"](cube)
    same = ours_spec.shape == ref_spec.shape and bool(
        np.abs(ours_spec - ref_spec).max() <= 1e-4 * np.abs(ref_spec).max()
    )
    if not same:
        notes.append("spectrum layout differs from the numpy reference")
    t_bare, t_stage, t_oneshot, *t_refs = interleaved(
        [
            lambda: stage.transform(cube),
            lambda: stage.process(cube),
            lambda: range_doppler(cfg, cube, params),
        ]
        + [(lambda f=f: f(cube)) for f in refs.values()],
        repeat=repeat,
    )
    desc = "AWR1642 default cube 256 x 128 x 2 x 4 complex64"
    note = f"FFT backend: {_core.fft_backend}; same spectrum as numpy: {same}"
    if notes:
        note += "; " + "; ".join(notes)
    rows = [
        row(
            "range+Doppler FFT with windows (RangeDoppler.process)",
            desc,
            t_stage,
            "bare windowed FFTW plans (RangeDoppler.transform)",
            t_bare,
            goal="within 1.3x of bare FFTW (ratio >= 0.77)",
            met=t_bare["median_ms"] / t_stage["median_ms"] >= 1 / 1.3,
            note=note + "; ours adds the power integration over elements",
        ),
        row(
            "range+Doppler FFT one-shot (detect.range_doppler)",
            desc,
            t_oneshot,
            "bare windowed FFTW plans (RangeDoppler.transform)",
            t_bare,
            goal="(informative: plans + copies out per call)",
        ),
    ]
    for (name, _), t in zip(refs.items(), t_refs, strict=True):
        rows.append(
            row(
                "range+Doppler FFT with windows (RangeDoppler.process)",
                desc,
                t_stage,
                f"{name}, same windows and layout",
                t,
                goal="ratio >= 5" if name == "numpy.fft" else "",
                met=(t["median_ms"] / t_stage["median_ms"] >= 5) if name == "numpy.fft" else None,
            )
        )
    return rows


# ---------------------------------------------------------------- point streams
def point_stream(n_targets, n_false, n_frames, seed=0):
    """Frames of detections (DETECTIONS_DTYPE): moving targets of 3-6 plots, uniform clutter."""
    from fmcwtrack.io.schema import DETECTIONS_DTYPE

    rng = np.random.default_rng(seed)
    pos = np.stack([rng.uniform(-35, 35, n_targets), rng.uniform(5, 70, n_targets)], axis=1)
    vel = rng.normal(0, 3.0, (n_targets, 2))
    sizes = rng.integers(3, 7, n_targets)
    frames = []
    for k in range(n_frames):
        centre = pos + vel * k * DT
        xy = np.concatenate(
            [c + rng.normal(0, 0.35, (m, 2)) for c, m in zip(centre, sizes, strict=True)]
            + [np.stack([rng.uniform(-40, 40, n_false), rng.uniform(2, 75, n_false)], axis=1)]
        )
        v = np.concatenate(
            [np.repeat(vel, sizes, axis=0), rng.normal(0, 3.0, (n_false, 2))], axis=0
        )
        az = np.arctan2(xy[:, 0], xy[:, 1])
        out = np.zeros(len(xy), DETECTIONS_DTYPE)
        out["frame"], out["time"] = k, k * DT
        out["x"], out["y"] = xy[:, 0], xy[:, 1]
        out["range"], out["azimuth"] = np.hypot(xy[:, 0], xy[:, 1]), az
        out["velocity"] = v[:, 0] * np.sin(az) + v[:, 1] * np.cos(az)
        out["amplitude"] = np.concatenate(
            [rng.uniform(15, 30, sizes.sum()), rng.uniform(5, 15, n_false)]
        )
        frames.append(out[rng.permutation(len(out))])
    return frames


def cluster_defaults():
    p = fmcwtrack.ClusterParams()
    return float(p.eps_m), int(p.min_pts)


def dbscan_centroids(eps, min_pts):
    """sklearn DBSCAN on (x, y) -> cluster centroids; numpy-only fallback if sklearn fails."""
    try:
        from sklearn.cluster import DBSCAN

        db = DBSCAN(eps=eps, min_samples=min_pts, n_jobs=1)

        def run(xy):
            labels = db.fit_predict(xy) if len(xy) else np.zeros(0, int)
            keep = labels >= 0
            if not keep.any():
                return np.zeros((0, 2))
            lab = labels[keep]
            n = lab.max() + 1
            cnt = np.bincount(lab, minlength=n)
            return np.stack(
                [np.bincount(lab, xy[keep, 0], n) / cnt, np.bincount(lab, xy[keep, 1], n) / cnt],
                axis=1,
            )

        return run, "sklearn DBSCAN", None
    except Exception as e:  # noqa: BLE001
        note = failed("scikit-learn", e)
        from scipy.sparse.csgraph import connected_components
        from scipy.spatial import cKDTree

        def run(xy):  # DBSCAN core points + border attachment with scipy, as a stand-in
            if not len(xy):
                return np.zeros((0, 2))
            tree = cKDTree(xy)
            nb = tree.query_ball_point(xy, eps)
            core = np.array([len(n) >= min_pts for n in nb])
            pairs = tree.query_pairs(eps, output_type="ndarray")
            cc = pairs[core[pairs[:, 0]] & core[pairs[:, 1]]]
            from scipy.sparse import coo_matrix

            g = coo_matrix((np.ones(len(cc)), (cc[:, 0], cc[:, 1])), shape=(len(xy),) * 2)
            _, lab = connected_components(g, directed=False)
            ids = np.unique(lab[core])
            return np.array([xy[core & (lab == i)].mean(axis=0) for i in ids]).reshape(-1, 2)

        return run, "scipy DBSCAN stand-in", note


def stonesoup_tracker(frames_source, q=1.0, r=0.3):
    """A Stone Soup MultiTargetTracker over ``frames_source`` (an iterable of
    (datetime, set of Detection)); returns the tracker, iterated frame by frame by the caller."""
    from stonesoup.dataassociator.neighbour import GNNWith2DAssignment
    from stonesoup.deleter.error import CovarianceBasedDeleter
    from stonesoup.hypothesiser.distance import DistanceHypothesiser
    from stonesoup.initiator.simple import SimpleMeasurementInitiator
    from stonesoup.measures import Mahalanobis
    from stonesoup.models.measurement.linear import LinearGaussian
    from stonesoup.models.transition.linear import (
        CombinedLinearGaussianTransitionModel,
        ConstantVelocity,
    )
    from stonesoup.predictor.kalman import KalmanPredictor
    from stonesoup.tracker.simple import MultiTargetTracker
    from stonesoup.types.state import GaussianState

    transition = CombinedLinearGaussianTransitionModel([ConstantVelocity(q), ConstantVelocity(q)])
    measurement = LinearGaussian(ndim_state=4, mapping=(0, 2), noise_covar=np.eye(2) * r * r)
    predictor = KalmanPredictor(transition)
    from stonesoup.updater.kalman import KalmanUpdater

    updater = KalmanUpdater(measurement)
    hypothesiser = DistanceHypothesiser(predictor, updater, Mahalanobis(), missed_distance=3)
    associator = GNNWith2DAssignment(hypothesiser)
    initiator = SimpleMeasurementInitiator(
        GaussianState(np.zeros((4, 1)), np.diag([1.0, 25.0, 1.0, 25.0])), measurement
    )
    deleter = CovarianceBasedDeleter(covar_trace_thresh=60.0)
    return MultiTargetTracker(
        initiator=initiator,
        deleter=deleter,
        detector=frames_source,
        data_associator=associator,
        updater=updater,
    )


class Feeder:
    """The iterable Stone Soup's tracker reads: (datetime, set of Detection) per frame, made by
    ``centroids(frame)`` (the clustering, so that its time is inside the tracker's step)."""

    def __init__(self, frames, centroids):
        self.frames, self.centroids = frames, centroids
        self.t0 = datetime.datetime(2026, 1, 1)

    def __iter__(self):
        from stonesoup.types.detection import Detection

        for k, f in enumerate(self.frames):
            when = self.t0 + datetime.timedelta(seconds=k * DT)
            c = self.centroids(f)
            yield when, {Detection(p.reshape(2, 1), timestamp=when) for p in c}


def numpy_gnn_tracker(frames_source, q=1.0, r=0.3):
    """Stand-in for Stone Soup (numpy CV Kalman + scipy linear_sum_assignment on Mahalanobis)."""
    from scipy.optimize import linear_sum_assignment

    F = np.eye(4)
    F[0, 1] = F[2, 3] = DT
    g = np.array([[DT**3 / 3, DT**2 / 2], [DT**2 / 2, DT]]) * q
    Q = np.kron(np.eye(2), g)
    H = np.zeros((2, 4))
    H[0, 0] = H[1, 2] = 1
    R = np.eye(2) * r * r

    def gen():
        xs, Ps = np.zeros((0, 4)), np.zeros((0, 4, 4))
        for _, dets in frames_source:
            z = np.array([d.ravel() for d in dets]).reshape(-1, 2)
            xs = xs @ F.T
            Ps = F @ Ps @ F.T + Q
            S = H @ Ps @ H.T + R
            Si = np.linalg.inv(S)
            d = z[None, :, :] - (xs @ H.T)[:, None, :]
            m2 = np.einsum("tci,tij,tcj->tc", d, Si, d)
            cost = np.where(m2 < 9, m2, 1e6)
            ti, ci = linear_sum_assignment(cost) if cost.size else ([], [])
            used = np.zeros(len(z), bool)
            for t, c in zip(ti, ci, strict=True):
                if cost[t, c] < 1e6:
                    K = Ps[t] @ H.T @ Si[t]
                    xs[t] = xs[t] + K @ d[t, c]
                    Ps[t] = (np.eye(4) - K @ H) @ Ps[t]
                    used[c] = True
            new = z[~used]
            xs = np.concatenate(
                [xs, np.stack([new[:, 0], 0 * new[:, 0], new[:, 1], 0 * new[:, 0]], 1)]
            )
            Ps = np.concatenate([Ps, np.repeat(np.diag([r * r, 25, r * r, 25])[None], len(new), 0)])
            keep = np.trace(Ps, axis1=1, axis2=2) < 60
            xs, Ps = xs[keep], Ps[keep]
            yield len(xs)

    return gen()


def reference_tracker(frames, centroids):
    """Stone Soup over ``frames`` via ``centroids``; a numpy GNN stand-in if Stone Soup fails."""

    class Raw:  # frames as (when, arrays) for the numpy stand-in
        def __init__(self, fr):
            self.fr = fr

        def __iter__(self):
            for f in self.fr:
                yield None, list(centroids(f))

    try:
        import stonesoup

        tracker = stonesoup_tracker(Feeder(frames, centroids))
        it = iter(tracker)
        next(it)  # imports and first frame
        return it, f"Stone Soup {stonesoup.__version__} MultiTargetTracker (GNN 2D, CV KF)", None
    except Exception as e:  # noqa: BLE001
        note = failed("Stone Soup", e)
        it = numpy_gnn_tracker(Raw(frames))
        next(it)
        return it, "numpy CV KF + scipy LSA stand-in", note


def per_frame(step, n):
    times = []
    for k in range(n):
        t0 = time.perf_counter()
        step(k)
        times.append((time.perf_counter() - t0) * 1e3)
    return {"median_ms": statistics.median(times), "min_ms": min(times), "n": n}


# ---------------------------------------------------------------- 2. tracker end to end
def tracker_row(quick):
    n_frames = 15 if quick else 60
    warm = 5 if quick else 10
    frames = point_stream(50, 20, n_frames + warm + 1)
    eps, min_pts = cluster_defaults()

    def plots_xy(f):
        return np.stack([f["x"], f["y"]], axis=1).astype(np.float64)

    centroids, db_name, db_note = dbscan_centroids(eps, min_pts)
    # Ours: every frame through one Tracker, after warm frames (tracks exist and are confirmed).
    tr = fmcwtrack.Tracker()
    for k in range(warm + 1):
        tr.step(frames[k], k * DT)
    t_ours = per_frame(lambda k: tr.step(frames[warm + 1 + k], (warm + 1 + k) * DT), n_frames)
    n_tracks = len(tr.last["id"])
    it, ref_name, ref_note = reference_tracker(frames, lambda f: centroids(plots_xy(f)))
    for _ in range(warm):
        next(it)
    t_ref = per_frame(lambda k: next(it), n_frames)
    notes = [n for n in (db_note, ref_note) if n]
    n_plots = int(np.mean([len(f) for f in frames]))
    return row(
        "tracker end to end (cluster + track)",
        f"50 moving targets x 3-6 plots + 20 false alarms/frame (~{n_plots} plots), per frame",
        t_ours,
        f"{db_name} (eps={eps:g} m, min_samples={min_pts}) + {ref_name}",
        t_ref,
        goal="ratio >= 200",
        met=t_ref["median_ms"] / t_ours["median_ms"] >= 200,
        note="; ".join([f"{n_tracks} live tracks (ours)"] + notes),
    )


# ---------------------------------------------------------------- 3. whole pipeline
def cube_frames(cfg, n_targets, n_frames, seed=2):
    rng = np.random.default_rng(seed)
    dt = float(cfg.frame_period_s) if cfg.frame_period_s > 0 else DT
    pos = np.stack([rng.uniform(-15, 15, n_targets), rng.uniform(8, 40, n_targets)], axis=1)
    vel = rng.normal(0, 2.0, (n_targets, 2))
    offsets = rng.normal(0, 0.4, (n_targets, 4, 2))  # 4 scatterers per target
    amps = 10 ** rng.uniform(0.3, 1.0, (n_targets, 4))
    cubes = []
    for k in range(n_frames):
        xy = (pos + vel * k * dt)[:, None, :] + offsets
        xy = xy.reshape(-1, 2)
        rr = np.hypot(xy[:, 0], xy[:, 1])
        az = np.arctan2(xy[:, 0], xy[:, 1])
        v = np.repeat(vel, 4, axis=0)
        vr = v[:, 0] * np.sin(az) + v[:, 1] * np.cos(az)
        sc = scatterers(rr, vr, az, amps.ravel() * np.exp(2j * np.pi * rng.random(rr.size)))
        cubes.append(synthesize_cube(cfg, sc, noise_std=1.0, rng=rng))
    return cubes, dt


def pipeline_row(quick):
    cfg = fmcwtrack.RadarConfig.default()
    n_frames = 8 if quick else 20
    cubes, dt = cube_frames(cfg, 10, n_frames + 1)
    eps, min_pts = cluster_defaults()

    det = fmcwtrack.Detector(cfg)
    tr = fmcwtrack.Tracker()

    split = {"detect": [], "schema": [], "track": []}  # where the time goes, per frame

    def ours(k):
        t0 = time.perf_counter()
        d = det.process(cubes[k])
        t1 = time.perf_counter()
        rows = to_detections_schema(d, k, k * dt)
        t2 = time.perf_counter()
        tr.step(rows, k * dt)
        t3 = time.perf_counter()
        for name, a, b in (("detect", t0, t1), ("schema", t1, t2), ("track", t2, t3)):
            split[name].append((b - a) * 1e3)

    ours(0)
    for v in split.values():
        v.clear()
    t_ours = per_frame(lambda k: ours(k + 1), n_frames)
    breakdown = ", ".join(f"{n} {statistics.median(v):.3f}" for n, v in split.items())
    notes = []
    try:
        chain, chain_name = openradar_chain()
        chain(cubes[0])
        angles = np.deg2rad(np.arange(-90, 91, 1.0))  # gen_steering_vec(90, 1, 8)
    except Exception as e:  # noqa: BLE001
        notes.append(failed("OpenRadar", e))
        chain, chain_name = numpy_chain()
        angles = np.deg2rad(np.arange(-90, 91))
    n_l = int(cfg.loops_per_frame)
    res = float(cfg.range_resolution_m)
    vmax = float(cfg.max_velocity_m_per_s)
    centroids, db_name, db_note = dbscan_centroids(eps, min_pts)

    def to_xy(cube):
        r_idx, d_idx, a_idx = chain(cube)
        r = r_idx * res
        az = angles[np.clip(a_idx, 0, len(angles) - 1)]
        _ = (d_idx - n_l // 2) * (2 * vmax / n_l)  # velocity, not used by the 2-D reference
        return np.stack([r * np.sin(az), r * np.cos(az)], axis=1)

    it, ref_name, ref_note = reference_tracker(cubes, lambda c: centroids(to_xy(c)))
    t_ref = per_frame(lambda k: next(it), n_frames)
    notes += [n for n in (db_note, ref_note) if n]
    ratio = t_ref["median_ms"] / t_ours["median_ms"]
    return row(
        "whole pipeline, raw cube to tracks",
        f"AWR1642 default cube, 10 moving targets x 4 scatterers, {n_frames} frames, per frame",
        t_ours,
        f"{chain_name} + {db_name} + {ref_name}",
        t_ref,
        goal="<= 2 ms and ratio >= 30",
        met=t_ours["median_ms"] <= 2.0 and ratio >= 30,
        note="; ".join(
            [f"{len(tr.last['id'])} live tracks (ours); ours split (median ms): {breakdown}"]
            + notes
        ),
    )


def main() -> int:
    args = parser(__doc__).parse_args()
    cfg = fmcwtrack.RadarConfig.default()
    rng = np.random.default_rng(0)
    sc = scatterers(
        rng.uniform(1, 30, 50), rng.uniform(-5, 5, 50), rng.uniform(-1, 1, 50), 1.0 + 0j
    )
    cube = synthesize_cube(cfg, sc, noise_std=1.0, rng=rng)
    rows = fft_rows(cfg, cube, repeat=10 if args.quick else 200)
    rows.append(tracker_row(args.quick))
    rows.append(pipeline_row(args.quick))
    emit(rows, args, extra={"threads": os.environ.get("OMP_NUM_THREADS")})
    return 0


if __name__ == "__main__":
    sys.exit(main())
