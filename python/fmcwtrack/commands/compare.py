"""fmcwtrack compare: our tracks against a reference tracker's (e.g. TI gtrack's ti_tracks.csv)."""

from __future__ import annotations

import json

from ._rows import add_skip_option, read

NAME = "compare"
HELP = "compare tracks with a reference tracker's (coverage, distance, ids, fragmentation)"
DESCRIPTION = (
    "Compares confirmed and coasting tracks of two tracks.csv files frame by frame, with no "
    "ground truth: typically ours against TI gtrack's ti_tracks.csv from 'fmcwtrack import "
    "ti-pc3'. Pairs are matched per frame (CLEAR-MOT rule: a reference track keeps its last "
    "match when still within --gate, the rest by an optimal assignment within --gate). Reports "
    "the frames where both have a track, the mean distance of matched pairs, the number of ids "
    "on each side, id switches and fragmentations (docs/real_data.md)."
)
ORDER = 65
#: Output arguments (fmcwtrack.commands._paths).
OUTPUTS = ("json",)


def add_arguments(p):
    p.add_argument("--tracks", required=True, metavar="T.csv", help="our tracks (tracks schema)")
    p.add_argument(
        "--reference",
        required=True,
        metavar="R.csv",
        help="the reference tracker's tracks (tracks schema, e.g. ti_tracks.csv)",
    )
    p.add_argument(
        "--detections",
        metavar="D.csv",
        help="evaluate exactly the frames of this detections file (the frames the tracker ran "
        "on; frames of it with no track count as such; default: every frame with a track row)",
    )
    p.add_argument(
        "--gate",
        type=float,
        default=1.0,
        metavar="M",
        help="largest centre distance of a matched pair, m (default: 1)",
    )
    p.add_argument(
        "--reference-lag",
        type=int,
        default=0,
        metavar="N",
        help="compare the reference's frame f+N with our frame f (TI gtrack: 1, it reports the "
        "previous frame's points; default: 0)",
    )
    p.add_argument(
        "--world", action="store_true", help="compare world-frame positions (world_x, world_y)"
    )
    p.add_argument(
        "--json", metavar="OUT", help="also write the summary and per-track rows as JSON"
    )
    add_skip_option(p)


def run(args) -> int:
    import math

    import numpy as np

    from ..compare import compare_tracks, format_comparison
    from ..errors import FmcwtrackError
    from ..io import csv as csvio
    from ..io.atomic import atomic_write

    if not math.isfinite(args.gate):
        raise FmcwtrackError(f"--gate must be finite, got {args.gate}")
    if not args.gate > 0:
        raise FmcwtrackError(f"--gate must be > 0, got {args.gate}")
    tracks = read(csvio.read_tracks, args.tracks, args)
    reference = read(csvio.read_tracks, args.reference, args)
    if len(reference) == 0:
        raise FmcwtrackError(f"{args.reference}: no track rows: nothing to compare against")
    frames = None
    if args.detections:
        dets = read(csvio.read_detections, args.detections, args)
        if len(dets) == 0:
            raise FmcwtrackError(f"{args.detections}: no detection rows: no frame to evaluate")
        frames = np.unique(dets["frame"])
    try:
        c = compare_tracks(
            tracks,
            reference,
            gate_m=args.gate,
            frames=frames,
            reference_lag=args.reference_lag,
            world=args.world,
        )
    except FmcwtrackError as e:
        raise FmcwtrackError(f"{args.tracks} vs {args.reference}: {e}") from None
    print(f"Tracks {args.tracks} vs reference {args.reference}:")
    print(format_comparison(c))
    if args.json:
        with atomic_write(args.json) as f:
            json.dump({"summary": c.summary, "per_reference": c.per_reference}, f, indent=2)
            f.write("\n")
    return 0
