#!/usr/bin/env python3
"""How the ``indoor-people`` preset was chosen (steps 2-3 of docs/real_data.md, section 5).

    python3 tools/tune_indoor_people.py [--shared ../shared] [--sets 900] [--seed 11] [--top 8]

On PC3_v2 imported with ``--drop-static``: random parameter sets on a grid, each tracked and
compared with gtrack (lag 1, gate 1 m); the sets meeting the goal (one id of ours for gtrack's
person, no fragmentation, mean distance < 0.3 m, no more ids than gtrack's + 1) are ranked by
frames matched, then by how many one-at-a-time x0.8 / x1.25 changes of a key still meet it.
Prints the ranking. Tuning file only: PC3_v3 and POS are not looked at here.
"""

from __future__ import annotations

import argparse
import os
import pathlib
import sys
import tempfile

import numpy as np

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "python"))

from fmcwtrack.cluster import ClusterParams  # noqa: E402
from fmcwtrack.errors import FmcwtrackError  # noqa: E402
from fmcwtrack.eval.compare import compare_tracks  # noqa: E402
from fmcwtrack.io import csv as fcsv  # noqa: E402
from fmcwtrack.io.ti_pc3 import import_pc3  # noqa: E402
from fmcwtrack.track import Tracker, TrackParams  # noqa: E402

FILE = "joybien-pc3-iwr6843/pc3_v2_2023-06-21-12-27-01.csv"
PERSON = 0  # gtrack's id of the person
CLUSTER_GRID = dict(
    eps_m=[0.4, 0.5, 0.6, 0.75],
    min_pts=[3, 4, 5],
    velocity_scale_s=[0.5, 1.0, 2.0],
    min_strong_cluster_size=[2, 3],
    amplitude_threshold_db=[10.0, 20.0],
    velocity_threshold_mps=[1.0, 2.0],
)
TRACK_GRID = dict(
    d_thres_m=[1.0, 1.5],
    acceptance_gate=[0.3, 0.4, 0.5],
    max_coast_s=[1.0, 2.0, 3.0],
    birth_exclusion_m=[1.0, 1.5],
    fragment_margin_m=[0.5, 0.75],
    area_thres_m2=[2.0, 8.0],
    box_centre_weight=[0.0, 0.5, 1.0],
    meas_pos_sigma_m=[0.1, 0.15, 0.25],
    accel_psd_m2_per_s3=[0.05, 0.1, 0.2],
    confirm_hits=[2, 3, 4],
    v_thres_mps=[1.0, 1.5],
    extent_memory_s=[0.0, 0.5],
)


def evaluate(det, ti, cp: dict, tp: dict):
    tr = Tracker(TrackParams(**tp), ClusterParams(**cp))
    ours = np.concatenate([tr.step(r, t, frame=f) for f, t, r in fcsv.frames_of(det)])
    c = compare_tracks(ours, ti, gate_m=1.0, frames=np.unique(det["frame"]), reference_lag=1)
    person = next(r for r in c.per_reference if r["reference_id"] == PERSON)
    s = c.summary
    ok = (
        len(person["track_ids"]) == 1
        and person["fragmentations"] == 0
        and (person["mean_distance_m"] or 9.0) < 0.3
        and s["track_ids"] <= s["reference_ids"] + 1
    )
    return ok, person, s


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--shared", default=os.environ.get("FMCWTRACK_SHARED", REPO.parent / "shared"))
    ap.add_argument("--sets", type=int, default=900)
    ap.add_argument("--seed", type=int, default=11)
    ap.add_argument("--top", type=int, default=8)
    args = ap.parse_args(argv)
    path = pathlib.Path(args.shared) / "data" / "real" / FILE
    if not path.is_file():
        sys.stderr.write(f"tune_indoor_people: {path} is absent\n")
        return 2
    with tempfile.TemporaryDirectory() as work:
        import_pc3(path, work, drop_static=True)
        det = fcsv.read_detections(os.path.join(work, "detections.csv"))
        ti = fcsv.read_tracks(os.path.join(work, "ti_tracks.csv"))
    rng = np.random.default_rng(args.seed)
    found = []
    for _ in range(args.sets):
        cp = {k: v[rng.integers(len(v))] for k, v in CLUSTER_GRID.items()}
        tp = {k: v[rng.integers(len(v))] for k, v in TRACK_GRID.items()}
        tp["confirm_window"] = max(tp["confirm_hits"], 3) if rng.random() < 0.5 else 5
        try:
            ok, person, s = evaluate(det, ti, cp, tp)
        except (FmcwtrackError, ValueError):  # an invalid combination
            continue
        if ok:
            found.append((person["matched_frames"], person["mean_distance_m"], s, cp, tp))
    found.sort(key=lambda r: (-r[0], r[1]))
    print(f"{len(found)} of {args.sets} sets meet the goal; the best {args.top} by frames matched:")
    for matched, dist, s, cp, tp in found[: args.top]:
        kept = tried = 0
        for table in (cp, tp):
            for key, value in table.items():
                for factor in (0.8, 1.25):
                    changed = dict(table)
                    changed[key] = (
                        max(1, round(value * factor)) if isinstance(value, int) else value * factor
                    )
                    if "confirm_hits" in changed:
                        changed["confirm_window"] = max(
                            changed["confirm_window"], changed["confirm_hits"]
                        )
                    try:
                        ok, _, _ = evaluate(
                            det, ti, changed if table is cp else cp, changed if table is tp else tp
                        )
                    except (FmcwtrackError, ValueError):
                        continue
                    tried += 1
                    kept += ok
        print(
            f"matched {matched}, {dist:.3f} m, ids {s['track_ids']}, robust {kept}/{tried}: "
            f"[cluster] {cp} [track] {tp}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
