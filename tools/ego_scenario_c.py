"""Measures the moving-radar acceptance numbers of docs/ego.md on the simulator's scenario C.

    PYTHONPATH=python python3 tools/ego_scenario_c.py [--seeds 1 2 3 4 5] [--json OUT]

Per configuration (filter frame world/radar; ego from ego.csv or estimated from the radar), the
means over the seeds of: static plots classified static, moving plots classified moving (and per
mover), static objects reported as moving tracks, the pedestrian's world-frame error, and the
median ego-velocity error. Each track belongs to the object that contributes most of its
clusters' plots over its life.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter, defaultdict

import numpy as np

from fmcwtrack import sim
from fmcwtrack.ego import EgoParams, align_ego
from fmcwtrack.io.csv import frames_of
from fmcwtrack.track import Tracker


def run(r, ego_params, use_ego):
    tr = Tracker(ego_params=ego_params)
    ego = align_ego(r.ego, r.detections)
    rows, lasts = [], []
    plot_moving = np.zeros(r.detections.size, bool)
    start = 0
    for k, (frame, time, det) in enumerate(frames_of(r.detections)):
        e = (ego["vx"][k], ego["vy"][k], ego["yaw_rate"][k]) if use_ego else None
        rows.append(tr.step(det, time, ego=e, frame=frame))
        lasts.append(dict(tr.last))
        plot_moving[start : start + det.size] = tr.last["plot_moving"]
        start += det.size
    return rows, lasts, plot_moving, ego


def metrics(r, rows, lasts, plot_moving, ego):
    truth, src = r.truth, r.detection_source
    cls = dict(zip(truth["id"].tolist(), truth["class"].tolist(), strict=False))
    moving_ids = set(truth["id"][truth["moving"] == 1].tolist())
    static_ids = set(cls) - moving_ids
    owner = defaultdict(Counter)
    start = 0
    for (_, _, det), last in zip(frames_of(r.detections), lasts, strict=True):
        s = src[start : start + det.size]
        for tid, c in zip(last["id"].tolist(), last["cluster"].tolist(), strict=True):
            if c >= 0:
                owner[tid][int(np.bincount(s[last["labels"] == c]).argmax())] += 1
        start += det.size
    obj = {t: c.most_common(1)[0][0] for t, c in owner.items()}
    tracks = np.concatenate(rows)
    bad = {
        int(t)
        for t, m in zip(tracks["track_id"], tracks["moving"], strict=True)
        if m and obj.get(int(t)) in static_ids
    }
    out = {
        "static_plots_static": float((~plot_moving[np.isin(src, list(static_ids))]).mean()),
        "moving_plots_moving": float(plot_moving[np.isin(src, list(moving_ids))].mean()),
        "static_objects_as_moving_tracks": len(bad),
    }
    for i in sorted(moving_ids):
        out[f"{cls[i]}_plots_moving"] = float(plot_moving[src == i].mean())
        t = truth[truth["id"] == i]
        errs = []
        for row in tracks:
            if obj.get(int(row["track_id"])) != i:
                continue
            tt = t[t["frame"] == row["frame"]]
            if tt.size:
                errs.append(
                    np.hypot(tt["world_x"][0] - row["world_x"], tt["world_y"][0] - row["world_y"])
                )
        out[f"{cls[i]}_world_error_m"] = float(np.mean(errs)) if errs else float("nan")
        out[f"{cls[i]}_track_rows"] = len(errs)
    est = np.array([(s["ego"]["vx"], s["ego"]["vy"]) for s in lasts])
    out["ego_error_median_mps"] = float(
        np.median(np.hypot(est[:, 0] - ego["vx"], est[:, 1] - ego["vy"]))
    )
    return out


def main() -> int:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--seeds", type=int, nargs="*", default=None)
    p.add_argument("--json", metavar="OUT")
    args = p.parse_args()
    sc = sim.load_scenario("C")
    seeds = args.seeds or list(sc.runs)
    runs = [sim.simulate_points(sc, s) for s in seeds]
    configs = [
        ("world frame, ego.csv", EgoParams(filter_frame="world"), True),
        ("radar frame, ego.csv", EgoParams(filter_frame="radar"), True),
        (
            "world frame, ego from radar",
            EgoParams(filter_frame="world", estimate_from_radar=True),
            False,
        ),
        (
            "radar frame, ego from radar",
            EgoParams(filter_frame="radar", estimate_from_radar=True),
            False,
        ),
    ]
    table = {}
    for name, ep, use in configs:
        per_seed = [metrics(r, *run(r, ep, use)) for r in runs]
        table[name] = {k: float(np.mean([m[k] for m in per_seed])) for k in per_seed[0]}
        table[name]["static_objects_as_moving_tracks_max"] = max(
            m["static_objects_as_moving_tracks"] for m in per_seed
        )
    keys = list(next(iter(table.values())))
    width = max(len(k) for k in keys)
    print(f"scenario C, seeds {seeds} (means over seeds)")
    print(" " * width + "".join(f" | {n:>28}" for n in table))
    for k in keys:
        print(f"{k:<{width}}" + "".join(f" | {table[n][k]:>28.3f}" for n in table))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"seeds": seeds, "results": table}, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
