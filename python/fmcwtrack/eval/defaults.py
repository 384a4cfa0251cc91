"""Quality of the default clustering + tracking parameters on the point-level simulator.

Runs ``fmcwtrack.sim.simulate_points`` over the scenes of the quality goal (docs/tuning.md)
(experiment B, every member and several seeds; crossing pedestrians; static targets A) plus
``default`` and ``dense``, tracks each run with ``fmcwtrack.Tracker`` (clustering inside, one C++
call per frame) and scores it with ``fmcwtrack.metrics.evaluate`` against the full truth (every
object, static clutter included, gate 2 m). Both associators: the paper's weighted feature
similarity (the default) and the Mahalanobis GNN baseline.

    python3 tools/tune/evaluate_defaults.py [--quick] [--json OUT] [--seeds 1 2 3]
        [--scenes A crossing B ...] [--associator weighted_similarity|mahalanobis_gnn|both]
        [--set track.KEY=VALUE ...] [--set cluster.KEY=VALUE ...]

``--set`` overrides a default (for tuning experiments); without it every parameter is the
default a user gets from ``fmcwtrack track detections.csv``. Single core, pure sequential.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

import fmcwtrack
from fmcwtrack import metrics, sim
from fmcwtrack.cluster import ClusterParams
from fmcwtrack.track import Tracker, TrackParams

#: The scenes of the quality goal (docs/tuning.md), then the ones reported besides.
GOAL_SCENES = ("A", "crossing", *sim.GROUPS["B"])
EXTRA_SCENES = ("default", "dense")
#: The goal: on every goal scene.
GOAL_MOTA = 0.85
GOAL_IDF1 = 0.90
KEYS = ("mota", "idf1", "id_switches", "f1", "precision", "recall", "cme", "bbor")


def _parse_value(text: str):
    low = text.lower()
    if low in ("true", "false"):
        return low == "true"
    for conv in (int, float):
        try:
            return conv(text)
        except ValueError:
            pass
    return text


def parse_overrides(items: list[str]) -> tuple[dict, dict]:
    track, cluster = {}, {}
    for item in items:
        key, _, value = item.partition("=")
        table, _, name = key.partition(".")
        if table not in ("track", "cluster") or not name or not value:
            raise SystemExit(f"--set {item!r}: expected track.KEY=VALUE or cluster.KEY=VALUE")
        (track if table == "track" else cluster)[name] = _parse_value(value)
    return track, cluster


def run_tracker(result, track_params: TrackParams, cluster_params: ClusterParams) -> np.ndarray:
    """Tracks one simulated run; every frame of the run is stepped (empty frames coast)."""
    tracker = Tracker(track_params, cluster_params)
    det = result.detections
    frames = result.ego["frame"]
    times = result.ego["time"]
    starts = np.searchsorted(det["frame"], frames, side="left")
    ends = np.searchsorted(det["frame"], frames, side="right")
    out = []
    for fr, t, a, b in zip(frames, times, starts, ends, strict=True):
        out.append(tracker.step(det[a:b], float(t), frame=int(fr)))
    return np.concatenate(out) if out else np.zeros(0, fmcwtrack.io.schema.TRACKS_DTYPE)


#: pool_runs: run k's frames and truth ids are offset by k * POOL_OFFSET, its track ids by
#: k * POOL_TRACK_OFFSET.
POOL_OFFSET = 1_000_000
POOL_TRACK_OFFSET = 1_000_000_000


def pool_runs(runs) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Several runs ``(tracks, truth, frames)`` as one long run, for metrics pooled over seeds:
    frames and ids are offset per run so that runs never mix. Returns (tracks, truth, frames)."""
    pooled_tracks, pooled_truth, pooled_frames = [], [], []
    for k, (tracks, truth, frames) in enumerate(runs):
        off_frame = k * POOL_OFFSET
        tr = tracks.copy()
        tr["frame"] += off_frame
        tr["track_id"] += k * POOL_TRACK_OFFSET
        gt = truth.copy()
        gt["frame"] += off_frame
        gt["id"] += k * POOL_OFFSET
        pooled_tracks.append(tr)
        pooled_truth.append(gt)
        pooled_frames.append(off_frame + np.asarray(frames, dtype=np.int64))
    return (
        np.concatenate(pooled_tracks),
        np.concatenate(pooled_truth),
        np.concatenate(pooled_frames),
    )


def evaluate_scene(name: str, seeds, track_params, cluster_params) -> dict:
    scenario = sim.load_scenario(name)
    per_seed = []
    runs = []
    for seed in seeds:
        r = sim.simulate_points(scenario, seed=int(seed))
        tracks = run_tracker(r, track_params, cluster_params)
        m = metrics.evaluate(tracks, r.truth, frames=range(r.num_frames))
        per_seed.append({"seed": int(seed), **{key: m[key] for key in KEYS}})
        runs.append((tracks, r.truth, np.arange(r.num_frames)))
    tracks, truth, frames = pool_runs(runs)
    pooled = metrics.evaluate(tracks, truth, frames=frames)
    return {
        "scene": name,
        "seeds": [int(s) for s in seeds],
        **{key: pooled[key] for key in KEYS},
        "min_mota": min(p["mota"] for p in per_seed),
        "min_idf1": min(p["idf1"] for p in per_seed),
        "per_seed": per_seed,
    }


def _fmt(v, spec=".3f"):
    if v is None:
        return "n/a"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    return format(float(v), spec)


def print_table(label: str, rows: list[dict]) -> None:
    print(f"\n## {label}\n")
    head = (
        "| scene | seeds | MOTA | IDF1 | ID sw | F1 | CME m | BBOR | min MOTA | min IDF1 | goal |"
    )
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    for r in rows:
        if r["scene"] in GOAL_SCENES:
            ok = r["mota"] >= GOAL_MOTA and r["idf1"] >= GOAL_IDF1
            goal = "met" if ok else "missed"
        else:
            goal = "(report)"
        print(
            f"| {r['scene']} | {len(r['seeds'])} | {_fmt(r['mota'])} | {_fmt(r['idf1'])} | "
            f"{_fmt(r['id_switches'])} | {_fmt(r['f1'])} | {_fmt(r['cme'])} | {_fmt(r['bbor'])} | "
            f"{_fmt(r['min_mota'])} | {_fmt(r['min_idf1'])} | {goal} |"
        )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="1 seed per scene (about 10 s)")
    ap.add_argument("--seeds", type=int, nargs="+", help="seeds (default 1..5; --quick: 1)")
    ap.add_argument("--scenes", nargs="+", help="scene names or groups (default: all)")
    ap.add_argument(
        "--associator",
        default="both",
        choices=("weighted_similarity", "mahalanobis_gnn", "both"),
    )
    ap.add_argument("--set", action="append", default=[], metavar="TABLE.KEY=VALUE")
    ap.add_argument("--json", metavar="OUT", help="write the results as JSON")
    args = ap.parse_args(argv)

    seeds = args.seeds or ([1] if args.quick else [1, 2, 3, 4, 5])
    names = []
    for n in args.scenes or [*GOAL_SCENES, *EXTRA_SCENES]:
        names.extend(sim.expand(n))
    track_over, cluster_over = parse_overrides(args.set)
    cluster_params = ClusterParams(**cluster_over)
    associators = (
        ("weighted_similarity", "mahalanobis_gnn")
        if args.associator == "both"
        else (args.associator,)
    )
    t0 = time.perf_counter()
    results = {}
    for assoc in associators:
        tp = TrackParams(**{**track_over, "associator": assoc})
        rows = [evaluate_scene(n, seeds, tp, cluster_params) for n in names]
        results[assoc] = rows
        print_table(f"{assoc} (MOTA/IDF1/F1/CME/BBOR pooled over seeds {seeds})", rows)
    elapsed = time.perf_counter() - t0
    print(
        f"\n{len(names)} scenes x {len(seeds)} seeds x {len(associators)} associators "
        f"in {elapsed:.1f} s"
    )
    goal_rows = [r for r in results.get("weighted_similarity", []) if r["scene"] in GOAL_SCENES]
    if goal_rows:
        met = [r["scene"] for r in goal_rows if r["mota"] >= GOAL_MOTA and r["idf1"] >= GOAL_IDF1]
        print(
            f"goal (MOTA >= {GOAL_MOTA}, IDF1 >= {GOAL_IDF1}, weighted similarity): "
            f"met on {len(met)}/{len(goal_rows)} scenes"
        )
    if args.json:
        payload = {
            "seeds": seeds,
            "overrides": {"track": track_over, "cluster": cluster_over},
            "goal": {"mota": GOAL_MOTA, "idf1": GOAL_IDF1, "scenes": list(GOAL_SCENES)},
            "elapsed_s": elapsed,
            "results": results,
        }
        from fmcwtrack.io.atomic import atomic_write

        with atomic_write(args.json) as f:
            f.write(json.dumps(payload, indent=2, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())
