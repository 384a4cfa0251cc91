"""fmcwtrack cluster: detections.csv -> one row of eq. (1) features per cluster per frame."""

from __future__ import annotations

import sys

from ._rows import add_skip_option, read

NAME = "cluster"
HELP = "cluster detections (Algorithm 1 or DBSCAN) and write cluster features per frame"
DESCRIPTION = (
    "Reads detections.csv (frame, time, x, y, range, azimuth, velocity, amplitude), clusters "
    "each frame with the [cluster] parameters (default: the paper's Algorithm 1) and writes one "
    "row per cluster: frame, time, cluster, px, py, vr, area, amplitude, bx_max, bx_min, "
    "by_max, by_min, count, range, azimuth."
)
ORDER = 30


def add_arguments(p):
    p.add_argument("detections", metavar="detections.csv", help="input detections")
    p.add_argument("--params", metavar="P.toml", help="parameter file; its [cluster] table is used")
    p.add_argument("-o", "--output", metavar="clusters.csv", required=True, help="output file")
    add_skip_option(p)


def run(args) -> int:
    from ..cluster import FEATURE_FIELDS, Clusterer, ClusterParams
    from ..io.atomic import atomic_write
    from ..io.csv import frames_of, read_detections
    from ..params import load_params_file
    from . import _progress as progress

    table = load_params_file(args.params).get("cluster", {})
    params = ClusterParams.from_mapping(table, f"{args.params}: [cluster]")
    detections = read(read_detections, args.detections, args)
    clusterer = Clusterer(params)  # grows to fit every frame: no overflow
    frames = frames_of(detections)
    ints = {"count"}
    columns = ("frame", "time", "cluster", *FEATURE_FIELDS)
    with atomic_write(args.output, "w", newline="") as f:
        f.write(",".join(columns) + "\n")
        n_clusters = 0
        for frame, time, rows in progress.bar(args, frames, desc="cluster"):
            _, feats = clusterer.process(rows)
            cols = [
                feats[c].tolist() if c in ints else [str(v) for v in feats[c]]
                for c in FEATURE_FIELDS
            ]
            n_clusters += len(feats)
            head = f"{frame:d},{time:.9g},"
            for k, values in enumerate(zip(*cols, strict=True)):
                f.write(head + f"{k:d}," + ",".join(str(v) for v in values) + "\n")
    sys.stderr.write(
        f"fmcwtrack cluster: {len(frames)} frames, {detections.size} detections, {n_clusters} "
        f"clusters -> {args.output}\n"
    )
    return 0
