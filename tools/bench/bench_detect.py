"""Benchmark of the detection front end, single thread, on the default AWR1642 frame
(256 samples x 128 loops x 2 TX x 4 RX) holding point scatterers (range uniform in 1 m .. 0.95
max range, velocity in +-0.95 v_max, azimuth in +-60 deg, amplitude 10^U(-0.5, 1) with random
phase, noise std 1; seed 0). The issue's workload is "about 200 detections after CFAR": at the
current defaults (2-D SO-CFAR, 1 x 3 pooling for extended targets, min_snr_db 9) a point
scatterer gives ~4-5 detections (its main-lobe and range-sidelobe cells), so the cube holds 40
scatterers (~660 CFAR hits -> ~193 detections). The denser 270-scatterer cube of earlier runs
(~690 detections at these defaults, 244 at the old 3 x 3 pooling) is timed too, as an
informative row. The input column prints the counts.

Rows: process() with FFT beamforming (goal <= 1.5 ms, and within 2x of the bare windowed FFTW
range+Doppler FFT of the same cube, measured in the same run, round-robin in blocks of 10
calls; the note adds the minimum, the thread-CPU-time median, which leaves out descheduling on
a loaded machine, and the medians when the three alternate at every call); OpenRadar's chain
on the same cube (range FFT, Doppler FFT with clutter removal, CA-CFAR, Bartlett angles; goal:
process() >= 10x faster; a numpy stand-in is used and labelled if OpenRadar is missing);
process() with Capon on every detected range bin (goal <= 3 ms); the numpy cube synthesizer
with 50 scatterers (goal <= 50 ms).

    python3 tools/bench/bench_detect.py [--quick] [--json OUT]
"""

from __future__ import annotations

import os
import pathlib
import sys

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")  # one core, before numpy is imported

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import numpy as np  # noqa: E402
from _common import emit, measure, parser, row  # noqa: E402

import fmcwtrack  # noqa: E402
from fmcwtrack import _core  # noqa: E402
from fmcwtrack.sim.adc import scatterers, synthesize_cube  # noqa: E402


def interleaved(fns, repeat, block=1):
    """measure()-style dicts for each of ``fns``, timed round-robin: ``block`` consecutive calls
    of each function per round, ``repeat`` calls of each in all. Besides the wall time
    (median_ms, min_ms: what the goals are judged on) each dict has ``cpu_median_ms``, the
    median of the thread's CPU time (time.thread_time), which leaves out the time the thread
    was descheduled: on a shared, loaded machine it shows what the code itself costs.

    block=1 alternates every call, so each call of one object finds its buffers evicted by the
    others' (each detector touches ~6 MiB per frame, more than the 2 MiB L2); block > 1 keeps
    the round-robin against load drift while each object runs a few frames in a row, as a
    detector does in an application (one detector, frame after frame)."""
    import statistics
    import time

    for fn in fns:
        fn()
    times = [[] for _ in fns]
    cpu = [[] for _ in fns]
    for _ in range(max(1, repeat // block)):
        for fn, t, c in zip(fns, times, cpu, strict=True):
            for _ in range(block):
                c0 = time.thread_time()
                t0 = time.perf_counter()
                fn()
                t.append((time.perf_counter() - t0) * 1e3)
                c.append((time.thread_time() - c0) * 1e3)
    return [
        {
            "median_ms": statistics.median(t),
            "min_ms": min(t),
            "cpu_median_ms": statistics.median(c),
            "n": len(t),
        }
        for t, c in zip(times, cpu, strict=True)
    ]


def scene(cfg, count, seed=0):
    rng = np.random.default_rng(seed)
    vmax = cfg.max_velocity_m_per_s
    sc = scatterers(
        rng.uniform(1.0, 0.95 * cfg.max_range_m, count),
        rng.uniform(-0.95 * vmax, 0.95 * vmax, count),
        np.deg2rad(rng.uniform(-60, 60, count)),
        10 ** rng.uniform(-0.5, 1.0, count) * np.exp(2j * np.pi * rng.random(count)),
    )
    return synthesize_cube(cfg, sc, noise_std=1.0, rng=rng)


def openradar_chain():
    """OpenRadar (pip install openradar, imported as mmwave), as in its own demo."""
    np.complex = complex  # noqa: NPY001 - removed in NumPy 2; gen_steering_vec uses it
    import mmwave.dsp as dsp
    from mmwave.dsp.utils import Window

    _, steering = dsp.gen_steering_vec(90, 1, 8)

    def run(cube):
        rc = dsp.range_processing(cube, window_type_1d=Window.HANNING)
        det_matrix, aoa_input = dsp.doppler_processing(
            rc, num_tx_antennas=2, clutter_removal_enabled=True, window_type_2d=Window.HANNING
        )
        s = det_matrix.astype(np.int64)
        thr_d, _ = np.apply_along_axis(dsp.ca_, 0, s.T, l_bound=1.5, guard_len=4, noise_len=16)
        thr_r, _ = np.apply_along_axis(dsp.ca_, 0, s, l_bound=2.5, guard_len=4, noise_len=16)
        hits = (s > thr_d.T) & (s > thr_r)
        r_idx, d_idx = np.nonzero(hits)
        x = aoa_input[r_idx, :, d_idx]  # (detections, 8 virtual elements)
        spectrum = dsp.aoa_bartlett(steering, x.T, axis=0)
        return r_idx, d_idx, np.argmax(spectrum, axis=0)

    return run, "OpenRadar (mmwave.dsp) chain"


def numpy_chain():
    """Stand-in with the same steps in plain numpy/scipy (used only if OpenRadar is missing)."""
    from scipy.ndimage import convolve1d

    grid = np.deg2rad(np.arange(-90, 91))
    steering = np.exp(-1j * np.pi * np.arange(8)[None, :] * np.sin(grid)[:, None])

    def ca(x, axis, guard=4, noise=16):
        k = np.ones(1 + 2 * guard + 2 * noise) / (2 * noise)
        k[noise : noise + 2 * guard + 1] = 0
        return convolve1d(x, k, axis=axis, mode="wrap")

    def run(cube):
        n_c, n_r, n_s = cube.shape
        rc = np.fft.fft(cube * np.hanning(n_s), axis=2)
        x = rc.reshape(n_c // 2, 8, n_s)
        x = x - x.mean(axis=0, keepdims=True)
        y = np.fft.fft(x.transpose(2, 1, 0) * np.hanning(n_c // 2), axis=2)
        s = np.log2(np.abs(y)).sum(axis=1)
        hits = (s > ca(s, 1) + 1.5) & (s > ca(s, 0) + 2.5)
        r_idx, d_idx = np.nonzero(hits)
        spec = np.abs(np.conj(steering) @ y[r_idx, :, d_idx].T) ** 2
        return r_idx, d_idx, np.argmax(spec, axis=0)

    return run, "numpy stand-in chain (OpenRadar unavailable)"


def main() -> int:
    args = parser(__doc__).parse_args()
    repeat = 5 if args.quick else 200
    cfg = fmcwtrack.RadarConfig.default()
    cube = scene(cfg, 40)
    dense = scene(cfg, 270)
    det_fft = fmcwtrack.Detector(cfg, dict(angle_method="fft"))
    det_capon = fmcwtrack.Detector(cfg, dict(angle_method="capon"))
    bare = _core.RangeDoppler(cfg, _core.DetectorParams())
    det_fft.process(cube)
    stats = det_fft.stats
    det_capon.process(cube)
    cstats = det_capon.stats
    desc = (
        f"AWR1642 frame, {stats['cfar_hits']} CFAR hits -> {stats['peaks']} peaks -> "
        f"{stats['detections']} detections"
    )

    # Interleaved, so that the load of other jobs on a shared machine hits all three alike; in
    # blocks of 10 calls (see interleaved()); the strict call-by-call alternation (cold caches
    # at every call) is measured too and reported in the notes.
    fns = [
        lambda: bare.transform(cube),
        lambda: det_fft.process(cube),
        lambda: det_capon.process(cube),
    ]
    t_bare, t_fft, t_capon = interleaved(fns, repeat=repeat, block=1 if args.quick else 10)
    c_bare, c_fft, c_capon = interleaved(fns, repeat=repeat, block=1)
    try:
        chain, chain_name = openradar_chain()
        chain(cube)
    except Exception as e:  # noqa: BLE001 - any failure of the optional peer means "stand in"
        print(
            f"OpenRadar unavailable ({type(e).__name__}: {e}); using the numpy stand-in",
            file=sys.stderr,
        )
        chain, chain_name = numpy_chain()
    n_chain = len(chain(cube)[0])
    det_dense = fmcwtrack.Detector(cfg, dict(angle_method="fft"))
    det_dense.process(dense)
    dstats = det_dense.stats
    t_dense = measure(lambda: det_dense.process(dense), repeat=max(3, repeat // 4))
    t_chain = measure(lambda: chain(cube), repeat=max(3, repeat // 10))

    rng = np.random.default_rng(1)
    sc50 = scatterers(
        rng.uniform(1, 30, 50),
        rng.uniform(-8, 8, 50),
        rng.uniform(-1, 1, 50),
        rng.standard_normal(50) + 1j,
    )
    t_syn = measure(
        lambda: synthesize_cube(cfg, sc50, noise_std=1.0, rng=rng), repeat=max(3, repeat // 4)
    )

    rows = [
        row(
            "detect: process() FFT beamforming",
            desc,
            t_fft,
            "bare windowed FFTW range+Doppler FFT (same cube)",
            t_bare,
            goal="<= 1.5 ms and ratio >= 0.5 (within 2x)",
            met=t_fft["median_ms"] <= 1.5 and t_bare["median_ms"] / t_fft["median_ms"] >= 0.5,
            note=(
                f"FFT backend: {_core.fft_backend}; min {t_fft['min_ms']:.3f} ms; thread CPU "
                f"time median {t_fft['cpu_median_ms']:.3f} ms (bare FFT "
                f"{t_bare['cpu_median_ms']:.3f} ms); alternating every call (cold caches): "
                f"median {c_fft['median_ms']:.3f} ms, bare {c_bare['median_ms']:.3f} ms"
            ),
        ),
        row(
            "detect: process() vs OpenRadar",
            desc,
            t_fft,
            chain_name,
            t_chain,
            goal="ratio >= 10",
            met=t_chain["median_ms"] / t_fft["median_ms"] >= 10,
            note=f"{n_chain} CFAR detections in the reference chain",
        ),
        row(
            "detect: process() Capon on every detected range bin",
            f"same frame, {cstats['peaks']} peaks -> {cstats['detections']} detections",
            t_capon,
            goal="<= 3 ms",
            met=t_capon["median_ms"] <= 3.0,
            note=(
                f"min {t_capon['min_ms']:.3f} ms; thread CPU time median "
                f"{t_capon['cpu_median_ms']:.3f} ms; alternating every call: median "
                f"{c_capon['median_ms']:.3f} ms"
            ),
        ),
        row(
            "detect: process() FFT beamforming, dense cube",
            f"270 scatterers, {dstats['cfar_hits']} CFAR hits -> {dstats['peaks']} peaks -> "
            f"{dstats['detections']} detections",
            t_dense,
            goal="(informative: ~3.5x the issue's detection count)",
            note=f"min {t_dense['min_ms']:.3f} ms",
        ),
        row(
            "sim: synthesize_cube, 50 scatterers + noise",
            "AWR1642 frame",
            t_syn,
            goal="<= 50 ms",
            met=t_syn["median_ms"] <= 50.0,
        ),
    ]
    emit(rows, args, extra={"threads": os.environ.get("OMP_NUM_THREADS")})
    return 0


if __name__ == "__main__":
    sys.exit(main())
