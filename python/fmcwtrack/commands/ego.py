"""fmcwtrack ego: estimate the radar's ego velocity from its detections, per frame, as ego.csv."""

from __future__ import annotations

import sys

NAME = "ego"
HELP = "estimate the radar's velocity over the ground from detections.csv (writes ego.csv)"
DESCRIPTION = (
    "Fits each frame's radial velocities to the static-scenery model V_r = -(vx sin az + vy cos az)"
    " with RANSAC and least squares, smooths the result over frames (unless --no-smooth), and "
    "writes ego.csv (frame, time, vx, vy, yaw_rate=0), usable as 'fmcwtrack track --ego'. Frames "
    "whose fit is unreliable are counted on stderr; before the first reliable fit vx = vy = 0."
)
ORDER = 45


def add_arguments(p):
    p.add_argument(
        "detections", metavar="detections.csv", help="detections of the moving radar (any frame)"
    )
    p.add_argument(
        "-o",
        "--output",
        metavar="ego.csv",
        required=True,
        help="output: frame, time, vx, vy, yaw_rate (0) per frame",
    )
    p.add_argument("--params", metavar="P.toml", help="parameter file (its [ego] table is used)")
    p.add_argument("--no-smooth", action="store_true", help="per-frame fits, no filter")


def run(args) -> int:
    import dataclasses

    import numpy as np

    from ..ego import EgoParams, estimate_ego_velocity
    from ..io.csv import read_detections, write_ego
    from ..params import load_params_file
    from ._rows import read

    table = load_params_file(args.params).get("ego", {})
    params = EgoParams.from_mapping(table, f"{args.params}: [ego]")
    if args.no_smooth:
        params = dataclasses.replace(params, smooth=False)
    det = read(read_detections, args.detections, args)
    est = estimate_ego_velocity(det, params)
    write_ego(args.output, est)
    n = est.size
    bad = int(est["unreliable"].sum())
    inl = float(np.median(est["inliers"])) if n else 0.0
    sys.stderr.write(
        f"fmcwtrack ego: {n} frames, {bad} unreliable fits, median {inl:.0f} inliers -> "
        f"{args.output}\n"
    )
    return 0
