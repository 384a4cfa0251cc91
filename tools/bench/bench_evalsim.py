"""Point-level simulator and metrics speed.

Rows: simulate_points on the named scenarios (whole run, per frame in the note); evaluate()
(all ten metrics) on noisy tracks of the dense scene, against py-motmetrics computing only
MOTA, MOTP, IDF1 and ID switches on the same input (the reference).
"""

from __future__ import annotations

import pathlib
import sys

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from _common import emit, measure, parser, row  # noqa: E402


def noisy_tracks(truth, rng):
    import numpy as np

    from fmcwtrack.io.schema import TRACKS_DTYPE, TRUTH_TRACK_COLUMNS

    tr = np.zeros(len(truth), TRACKS_DTYPE)
    for k in TRUTH_TRACK_COLUMNS:
        tr[k] = truth[k]
    tr["x"] += rng.normal(0, 0.3, len(tr))
    tr["y"] += rng.normal(0, 0.3, len(tr))
    tr["track_id"] = truth["id"] + 100
    tr["status"] = "confirmed"
    return tr[rng.random(len(tr)) > 0.1]


def motmetrics_run(tracks, truth, gate):
    import motmetrics as mm
    import numpy as np

    acc = mm.MOTAccumulator(auto_id=False)
    for f in np.unique(truth["frame"]):
        g = truth[truth["frame"] == f]
        h = tracks[tracks["frame"] == f]
        d = np.hypot(g["x"][:, None] - h["x"][None, :], g["y"][:, None] - h["y"][None, :])
        d[d > gate] = np.nan
        acc.update(g["id"].tolist(), h["track_id"].tolist(), d, frameid=int(f))
    return mm.metrics.create().compute(
        acc, metrics=["mota", "motp", "idf1", "num_switches"], name="x"
    )


def main() -> int:
    args = parser(__doc__).parse_args()
    import numpy as np

    from fmcwtrack import metrics, sim

    repeat = 3 if args.quick else 15
    rows = []
    for name in ("default", "B-sedan-tangential", "C", "crossing", "dense"):
        s = sim.load_scenario(name)
        if args.quick:
            s = s.with_(frames=40)
        r = measure(lambda s=s: sim.simulate_points(s), repeat=repeat, warmup=1)
        n_obj = len(s.all_objects)
        rows.append(
            row(
                "sim points",
                f"{name}: {s.num_frames} frames, {n_obj} objects",
                r,
                note=f"{r['median_ms'] / s.num_frames:.3f} ms/frame",
            )
        )
    s = sim.load_scenario("dense")
    if args.quick:
        s = s.with_(frames=40)
    res = sim.simulate_points(s)
    tracks = noisy_tracks(res.truth, np.random.default_rng(0))
    run = range(res.num_frames)
    ours = measure(lambda: metrics.evaluate(tracks, res.truth, frames=run), repeat=repeat, warmup=1)
    ref = measure(
        lambda: motmetrics_run(tracks, res.truth, 2.0), repeat=max(2, repeat // 3), warmup=1
    )
    a = metrics.evaluate(tracks, res.truth, frames=run)
    b = motmetrics_run(tracks, res.truth, 2.0)
    same = (
        abs(a["mota"] - float(b["mota"].iloc[0])) < 1e-12
        and abs(a["idf1"] - float(b["idf1"].iloc[0])) < 1e-12
    )
    rows.append(
        row(
            "evaluate (10 metrics)",
            f"dense: {s.num_frames} frames, {len(res.truth)} truth rows",
            ours,
            reference="py-motmetrics (MOTA/MOTP/IDF1/IDSW)",
            ref=ref,
            note="" if same else "MISMATCH with motmetrics",
        )
    )
    emit(rows, args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
