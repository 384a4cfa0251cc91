#!/usr/bin/env python3
"""Writes the Joybien PC3 recordings (TI IWR6843 people counting, ../shared/data/real/) as
recording folders with TI gtrack's tracks as the reference, and a manifest that tags some files
`train` and the others `test`, for `fmcwtrack tune` / `batch` (docs/real_data.md, section 5).

    python3 tools/tune/pc3_recordings.py OUT [--shared ../shared] [--test pos]

Each folder is `fmcwtrack import ti-pc3 FILE --drop-static -o OUT/NAME` plus `truth.csv`: gtrack's
tracks as truth rows, each gtrack frame k written as our frame k - 1 (gtrack's output of frame k
used the points of frame k - 1; docs/real_data.md, `reference_lag`). gtrack is a reference, not
ground truth. Then, for example (the `indoor-people` preset was tuned so):

    fmcwtrack tune OUT/manifest.csv --preset indoor-people --space tools/tune/indoor_people.toml \\
        --gate 0.5 --aggregate worst-group --trials 200 -o tune-pc3/
"""

from __future__ import annotations

import argparse
import os
import pathlib
import sys

import numpy as np

REPO = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "python"))

from fmcwtrack.io import csv as fcsv  # noqa: E402
from fmcwtrack.io import schema  # noqa: E402
from fmcwtrack.io.ti_pc3 import import_pc3  # noqa: E402
from fmcwtrack.scale.recordings import write_manifest  # noqa: E402

FOLDER = "joybien-pc3-iwr6843"
#: short name -> file
FILES = {
    "pc3_v2": "pc3_v2_2023-06-21-12-27-01.csv",
    "pc3_v3": "pc3_v3_2025-02-13-13-40-12.csv",
    "pos": "pos_pc3Aop2021-04-07-23-52-34.csv",
}
LAG = 1  # gtrack's output of frame k used the points of frame k - 1


def gtrack_truth(ti: np.ndarray, det: np.ndarray) -> np.ndarray:
    """gtrack's rows as truth rows on our frames (frame k -> k - LAG, our frame's time)."""
    times = dict(zip(det["frame"].tolist(), det["time"].tolist(), strict=True))
    rows = [r for r in ti if int(r["frame"]) - LAG in times]
    out = np.zeros(len(rows), schema.TRUTH_DTYPE)
    for i, r in enumerate(rows):
        f = int(r["frame"]) - LAG
        out[i]["frame"], out[i]["time"], out[i]["id"] = f, times[f], r["track_id"]
        out[i]["class"] = "pedestrian"
        for c in ("x", "y", "vx", "vy", "xmin", "xmax", "ymin", "ymax", "moving"):
            out[i][c] = r[c]
        out[i]["world_x"], out[i]["world_y"] = r["x"], r["y"]
    return out


def main() -> int:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("out", help="output folder")
    p.add_argument(
        "--shared",
        default=os.environ.get("FMCWTRACK_SHARED", str(REPO.parent / "shared")),
        help="the shared folder holding data/real/ (default: ../shared)",
    )
    p.add_argument(
        "--test",
        nargs="+",
        choices=sorted(FILES),
        default=["pos"],
        help="recordings held out for reporting (default: pos)",
    )
    args = p.parse_args()
    folder = pathlib.Path(args.shared) / "data" / "real" / FOLDER
    if not folder.is_dir():
        sys.stderr.write(f"pc3_recordings: {folder} is absent\n")
        return 2
    rows = []
    for name, file in FILES.items():
        out = os.path.join(args.out, name)
        import_pc3(folder / file, out, drop_static=True)
        det = fcsv.read_detections(os.path.join(out, "detections.csv"))
        ti = fcsv.read_tracks(os.path.join(out, "ti_tracks.csv"))
        fcsv.write_truth(os.path.join(out, "truth.csv"), gtrack_truth(ti, det))
        tag = "test" if name in args.test else "train"
        rows.append({"recording": name, "name": name, "tags": f"{tag} {name}"})
    write_manifest(args.out, rows)
    print(f"{len(rows)} recordings -> {args.out}/manifest.csv")
    return 0


if __name__ == "__main__":
    sys.exit(main())
