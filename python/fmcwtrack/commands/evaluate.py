"""fmcwtrack evaluate: tracks.csv against truth.csv: MOTA, MOTP, IDF1, ID switches, precision,
recall, F1, CME, BBOR and GOSPA."""

from __future__ import annotations

import json

from ._rows import add_skip_option, read

NAME = "evaluate"
HELP = "score tracks against ground truth (MOTA, IDF1, F1, CME, BBOR, GOSPA, ...)"
DESCRIPTION = (
    "Scores confirmed and coasting tracks against truth, frame by frame, with a distance gate "
    "on centres. F1/CME/BBOR use a per-frame one-to-one matching; MOTA/MOTP/ID switches follow "
    "CLEAR-MOT; IDF1 the global identity matching; GOSPA uses c = gate, p = 2, alpha = 2."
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
    p.add_argument("--json", metavar="OUT", help="also write the metrics as JSON")
    add_skip_option(p)


def run(args) -> int:
    from ..errors import FmcwtrackError
    from ..io import csv as csvio
    from ..io.atomic import atomic_write
    from ..metrics import evaluate_detailed, format_table

    if not args.gate > 0:
        raise FmcwtrackError(f"--gate must be > 0, got {args.gate}")
    tracks = read(csvio.read_tracks, args.tracks, args)
    truth = read(csvio.read_truth, args.truth, args)
    try:
        ev = evaluate_detailed(
            tracks, truth, gate=args.gate, moving_only=args.moving_only, world=args.world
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
