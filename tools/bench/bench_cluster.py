"""Clustering speed: fmcwtrack (Algorithm 1 and standard DBSCAN, C++ core, one thread) against
scikit-learn's DBSCAN(n_jobs=1) on the same frames, in the same run.

    python3 tools/bench/bench_cluster.py [--quick] [--json OUT]

Frames of 1k, 10k and 100k plots: radar-like blobs (3-30 plots of 0.3 m spread, each with its
own radial velocity and amplitude) plus 20 % uniform clutter, over an area that grows with n so
the plot density (and so the work per plot) is the same at every size. Times are medians of
repeated calls of one frame, Python overhead included (structured array in, labels and features
out). Goal: >= 20x sklearn at 1k and 10k plots; 10k -> 100k close to linear (time ratio ~10).
"""

from __future__ import annotations

import os
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

import numpy as np  # noqa: E402
from _common import emit, measure, parser, row  # noqa: E402


def scene(n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    side = np.sqrt(n / 0.5)  # 0.5 plots per m^2 on average
    dt = [(f, "f8") for f in ("x", "y", "velocity", "amplitude")]
    out = np.zeros(n, dtype=dt)
    n_clutter = n // 5
    parts, total = [], 0
    while total < n - n_clutter:
        k = int(rng.integers(3, 31))
        c = rng.uniform([-side / 2, 1.0], [side / 2, side + 1.0])
        blob = np.zeros(k, dtype=dt)
        blob["x"] = c[0] + rng.normal(0, 0.3, k)
        blob["y"] = c[1] + rng.normal(0, 0.3, k)
        blob["velocity"] = rng.normal(0, 5) + rng.normal(0, 0.2, k)
        blob["amplitude"] = rng.uniform(15, 35) + rng.normal(0, 3, k)
        parts.append(blob)
        total += k
    blobs = np.concatenate(parts)[: n - n_clutter]
    clutter = np.zeros(n_clutter, dtype=dt)
    clutter["x"] = rng.uniform(-side / 2, side / 2, n_clutter)
    clutter["y"] = rng.uniform(1.0, side + 1.0, n_clutter)
    clutter["velocity"] = rng.normal(0, 5, n_clutter)
    clutter["amplitude"] = rng.uniform(5, 25, n_clutter)
    out[: len(blobs)] = blobs
    out[len(blobs) :] = clutter
    return out[rng.permutation(n)]


def cpu_median_ms(fn, repeat: int) -> float:
    """Median CPU time of the calling thread (robust to other processes on shared cores)."""
    import statistics
    import time

    times = []
    for _ in range(repeat):
        t0 = time.thread_time()
        fn()
        times.append((time.thread_time() - t0) * 1e3)
    return statistics.median(times)


def main() -> int:
    args = parser(__doc__).parse_args()
    from sklearn.cluster import DBSCAN

    import fmcwtrack
    from fmcwtrack.cluster import Clusterer

    sizes = (1000, 10000, 100000)
    # Plain DBSCAN on (x, y), the same work as scikit-learn: no velocity-scaled distance.
    standard = fmcwtrack.ClusterParams(mode="standard", eps_m=1.0, min_pts=3)
    paper = fmcwtrack.ClusterParams()
    rows, times, cpu = [], {}, {}
    for n in sizes:
        pts = scene(n)
        X = np.column_stack([pts["x"], pts["y"]])
        big = n >= 100000
        rep = 3 if args.quick else (10 if big else 30)
        ref_rep = 1 if args.quick else (3 if big else 5)
        db = DBSCAN(eps=1.0, min_samples=3, n_jobs=1)
        ref = measure(lambda X=X, db=db: db.fit(X), repeat=ref_rep, warmup=1)
        ours_labels = fmcwtrack.cluster_points(pts, standard)[0]
        sk = db.fit(X).labels_
        agree = bool(((ours_labels < 0) == (sk < 0)).all())
        c_std = Clusterer(standard)
        c_pap = Clusterer(paper)
        one_shot = measure(
            lambda p=pts: fmcwtrack.cluster_points(p, standard), repeat=rep, warmup=1
        )
        std = measure(lambda p=pts, c=c_std: c.process(p), repeat=rep, warmup=1)
        pap = measure(lambda p=pts, c=c_pap: c.process(p), repeat=rep, warmup=1)
        times[n] = std
        cpu[n] = cpu_median_ms(lambda p=pts, c=c_std: c.process(p), rep)
        goal = "" if big else ">= 20x"
        met = None if big else ref["median_ms"] / std["median_ms"] >= 20
        label = f"{n // 1000}k plots"
        k_std = int(ours_labels.max()) + 1
        rows.append(row("cluster standard (Clusterer)", label, std, "sklearn DBSCAN n_jobs=1",
                        ref, goal, met, note=f"{k_std} clusters; noise set equal to sklearn: {agree}"))  # fmt: skip
        rows.append(row("cluster standard (cluster_points())", label, one_shot, "sklearn DBSCAN n_jobs=1",
                        ref))  # fmt: skip
        rows.append(row("cluster paper (Clusterer)", label, pap, "sklearn DBSCAN n_jobs=1", ref,
                        note=f"{len(c_pap.process(pts)[1])} clusters"))  # fmt: skip
    scaling = times[100000]["median_ms"] / times[10000]["median_ms"]
    scaling_min = times[100000]["min_ms"] / times[10000]["min_ms"]
    scaling_cpu = cpu[100000] / cpu[10000]
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    rows.append({
        "stage": "cluster scaling", "input": "10k -> 100k plots",
        "ours_ms": round(times[100000]["median_ms"], 4),
        "ours_min_ms": round(times[100000]["min_ms"], 4), "reference": "linear: 10.0x",
        "ref_ms": None, "ratio": None, "goal": "time x ~10 (linear)",
        "met": scaling_cpu <= 13.0,
        "note": f"thread CPU time ratio {scaling_cpu:.1f}x (judged); wall-clock median "
                f"{scaling:.1f}x, min {scaling_min:.1f}x (load average {load:.1f} on "
                f"{os.cpu_count()} cores: a long call is preempted more often)",
    })  # fmt: skip
    emit(
        rows,
        args,
        {
            "scaling_wall_median_10k_to_100k": scaling,
            "scaling_wall_min_10k_to_100k": scaling_min,
            "scaling_cpu_10k_to_100k": scaling_cpu,
            "cpu_ms": {str(k): v for k, v in cpu.items()},
        },
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
