"""fmcwtrack evaluate: tracks.csv against truth.csv: MOTA, MOTP, IDF1, ID switches, precision,
recall, F1, CME, BBOR and GOSPA."""

from __future__ import annotations

import json
import math

from ._rows import add_skip_option, read

NAME = "evaluate"
HELP = "score tracks against ground truth (MOTA, IDF1, F1, CME, BBOR, GOSPA, ...)"
DESCRIPTION = (
    "Scores confirmed and coasting tracks against truth, frame by frame, with a distance gate "
    "on centres, over every frame of the run: by default from the first to the last frame of "
    "the truth and tracks files, or those of --detections, or --frames A:B. A frame without "
    "truth counts its tracks as false positives; an empty truth file is valid. One matching, "
    "CLEAR-MOT's, gives MOTA, MOTP, ID switches, precision, recall, F1, CME and BBOR; IDF1 uses "
    "the global identity matching; GOSPA uses c = gate, p = 2, alpha = 2 (docs/metrics.md)."
)
ORDER = 60
#: Output arguments (fmcwtrack.commands._paths).
OUTPUTS = ("json",)


def add_arguments(p):
    p.add_argument("--tracks", required=True, metavar="T.csv", help="tracks (tracks.csv schema)")
    p.add_argument(
        "--truth", required=True, metavar="G.csv", help="ground truth (truth.csv schema)"
    )
    p.add_argument("--moving-only", action="store_true", help="only moving tracks and moving truth")
    p.add_argument(
        "--world", action="store_true", help="compare world-frame positions (world_x, world_y)"
    )
    p.add_argument(
        "--gate",
        type=float,
        default=2.0,
        metavar="M",
        help="match gate on centre distance, m (default: 2)",
    )
    run = p.add_mutually_exclusive_group()
    run.add_argument(
        "--detections",
        metavar="D.csv",
        help="the run is every frame from the first to the last frame of this detections file",
    )
    run.add_argument(
        "--frames",
        metavar="A:B",
        help="the run is frames A to B-1 (as Python's range(A, B)); rows outside are ignored",
    )
    p.add_argument("--json", metavar="OUT", help="also write the metrics as JSON")
    add_skip_option(p)


def parse_frames(text: str) -> range:
    """``A:B`` -> range(A, B): whole numbers, A < B."""
    from ..errors import FmcwtrackError

    a, sep, b = text.partition(":")
    try:
        if not sep:
            raise ValueError
        start, stop = int(a), int(b)
    except ValueError:
        raise FmcwtrackError(f"--frames: expected A:B with whole numbers, got {text!r}") from None
    if not 0 <= start < stop:
        raise FmcwtrackError(f"--frames: need 0 <= A < B, got {text!r}")
    return range(start, stop)


def run(args) -> int:
    from ..errors import FmcwtrackError
    from ..io import csv as csvio
    from ..io.atomic import atomic_write
    from ..metrics import evaluate_detailed, format_table

    if not math.isfinite(args.gate):
        raise FmcwtrackError(f"--gate must be finite, got {args.gate}")
    if not args.gate > 0:
        raise FmcwtrackError(f"--gate must be > 0, got {args.gate}")
    frames = parse_frames(args.frames) if args.frames is not None else None
    tracks = read(csvio.read_tracks, args.tracks, args)
    truth = read(csvio.read_truth, args.truth, args)
    if args.detections:
        dets = read(csvio.read_detections, args.detections, args)
        if len(dets) == 0:
            raise FmcwtrackError(f"{args.detections}: no detection rows: no frame to evaluate")
        frames = range(int(dets["frame"].min()), int(dets["frame"].max()) + 1)
    try:
        ev = evaluate_detailed(
            tracks,
            truth,
            gate=args.gate,
            moving_only=args.moving_only,
            world=args.world,
            frames=frames,
        )
    except FmcwtrackError as e:
        raise FmcwtrackError(f"{args.tracks} vs {args.truth}: {e}") from None
    scope = ("moving objects" if args.moving_only else "all objects") + (
        ", world frame" if args.world else ""
    )
    print(f"Tracks {args.tracks} vs truth {args.truth} ({scope}):")
    print(format_table(ev.metrics, ev.counts))
    if args.json:
        with atomic_write(args.json) as f:
            json.dump(ev.metrics, f, indent=2)
            f.write("\n")
    return 0
