"""Ego-velocity fit per frame: ours (C++ RANSAC + least squares, 100 iterations) vs
scikit-learn's RANSACRegressor (max_trials=100, LinearRegression without intercept) on the same
frames, plus the accuracy of both. No speed goal in the issue: the table is for information.

    python3 tools/bench/bench_ego.py [--quick] [--json OUT]
"""

from __future__ import annotations

import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "python"))

from _common import emit, measure, parser, row  # noqa: E402


def frame(rng, n_static, n_out):
    import numpy as np

    n = n_static + n_out
    az = rng.uniform(-1.05, 1.05, n)
    r = rng.uniform(2, 40, n)
    v = -(0.3 * np.sin(az) + 5.0 * np.cos(az))
    v[n_static:] = rng.uniform(-12, 12, n_out)
    azm = az + rng.normal(0, np.deg2rad(1.2), n)
    d = np.zeros(n, [("x", float), ("y", float), ("velocity", float)])
    d["x"], d["y"] = r * np.sin(azm), r * np.cos(azm)
    d["velocity"] = v + rng.normal(0, 0.06, n)
    return d


def main() -> int:
    import numpy as np
    from sklearn.linear_model import LinearRegression, RANSACRegressor

    from fmcwtrack.ego import EgoParams, estimate_ego_velocity

    args = parser(__doc__).parse_args()
    rng = np.random.default_rng(0)
    sizes = [(10, 8), (100, 40)] if args.quick else [(10, 8), (100, 40), (1000, 400)]
    repeat = 5 if args.quick else 30
    params = EgoParams(smooth=False)
    rows = []
    for n_static, n_out in sizes:
        d = frame(rng, n_static, n_out)
        r = np.hypot(d["x"], d["y"])
        a = np.column_stack([d["x"] / r, d["y"] / r])
        ours = measure(lambda d=d: estimate_ego_velocity(d, params), repeat=repeat)
        ref_model = RANSACRegressor(
            LinearRegression(fit_intercept=False),
            residual_threshold=0.25,
            max_trials=100,
            random_state=0,
        )
        ref = measure(
            lambda m=ref_model, a=a, y=-d["velocity"]: m.fit(a, y), repeat=max(3, repeat // 5)
        )
        e = estimate_ego_velocity(d, params)[0]
        err_ours = float(np.hypot(e["fit_vx"] - 0.3, e["fit_vy"] - 5.0))
        coef = ref_model.fit(a, -d["velocity"]).estimator_.coef_
        err_ref = float(np.hypot(coef[0] - 0.3, coef[1] - 5.0))
        rows.append(
            row(
                "ego fit",
                f"{n_static} static + {n_out} outliers",
                ours,
                "sklearn RANSACRegressor",
                ref,
                note=f"error ours {err_ours:.3f} m/s, sklearn {err_ref:.3f} m/s",
            )
        )
    # Ego-motion pipeline overhead: a whole frame (ego stage + clustering + tracking) against the
    # tracker's own pipeline (clustering + tracking) on the same 60-plot frames.
    from fmcwtrack.track import Tracker

    frames = []
    for _ in range(40):
        d = frame(rng, 40, 20)
        full = np.zeros(
            d.size, [("x", float), ("y", float), ("velocity", float), ("amplitude", float)]
        )
        for c in ("x", "y", "velocity"):
            full[c] = d[c]
        full["amplitude"] = rng.uniform(10, 30, d.size)
        frames.append(full)

    def stream(ego):
        tr = Tracker(ego_params=EgoParams()) if ego else Tracker()
        for k, f in enumerate(frames):
            tr.step(f, 0.05 * k, ego=(0.3, 5.0, 0.0) if ego else None)

    ours = measure(lambda: stream(True), repeat=max(3, repeat // 5))
    ref = measure(lambda: stream(False), repeat=max(3, repeat // 5))
    for m in (ours, ref):
        m["median_ms"] /= len(frames)
        m["min_ms"] /= len(frames)
    rows.append(
        row(
            "ego pipeline",
            "60 plots/frame, per frame",
            ours,
            "Tracker.step without ego",
            ref,
            note="ratio < 1: the ego stage's cost",
        )
    )
    emit(rows, args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
