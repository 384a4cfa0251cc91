"""fmcwtrack plot: pictures of captures and results (range-Doppler map, bird's-eye view, GIF)."""

from __future__ import annotations

import os

NAME = "plot"
HELP = "plot a range-Doppler map of a capture, or a bird's-eye view of detections/tracks/truth"
DESCRIPTION = (
    "rd: range-Doppler map (dB) of one frame of a capture (.bin, .pcap, or an OpenRadar .npy "
    "array) with the detector's detections circled. bev: bird's-eye view of detections, tracks "
    "and truth CSVs (one frame or all), optionally an animated GIF."
)
ORDER = 60
#: Output arguments (fmcwtrack.commands._paths).
OUTPUTS = ("output", "gif")


def add_arguments(p):
    sub = p.add_subparsers(dest="kind", metavar="KIND", required=True)
    rd = sub.add_parser(
        "rd",
        help="range-Doppler map of one frame of a capture",
        description="Range-Doppler map (dB) of one frame of CAPTURE, with the detector's "
        "detections marked beside them.",
    )
    rd.add_argument("capture", metavar="CAPTURE", help=".bin / .pcap capture, or OpenRadar .npy")
    rd.add_argument(
        "--cfg",
        metavar="RADAR.cfg",
        help="TI config (default: built-in, or the OpenRadar AWR1642 config for .npy files)",
    )
    rd.add_argument("--params", metavar="P.toml", help="detector parameters ([detect] table)")
    rd.add_argument("--frame", type=int, default=0, help="frame index (default 0)")
    rd.add_argument(
        "--max-range",
        type=float,
        default=None,
        metavar="M",
        help="show ranges up to M metres (default: the radar's maximum range)",
    )
    rd.add_argument("-o", "--output", required=True, metavar="rd.png", help="output PNG")
    bev = sub.add_parser(
        "bev",
        help="bird's-eye view of detections / tracks / truth",
        description="Bird's-eye view: detections coloured by amplitude (with a colour bar), "
        "tracks coloured by id and labelled with the truth's class where the truth gives one, a "
        "reference tracker's tracks (crimson, ids R...), and the truth in black on top.",
    )
    bev.add_argument("--detections", metavar="detections.csv", help="detections to draw")
    bev.add_argument("--tracks", metavar="tracks.csv", help="our tracks (tracks schema)")
    bev.add_argument("--truth", metavar="truth.csv", help="ground truth: black trails (and boxes)")
    bev.add_argument(
        "--reference",
        metavar="tracks.csv",
        help="a reference tracker's tracks, drawn beside ours (e.g. ti_tracks.csv from "
        "'fmcwtrack import ti-pc3')",
    )
    bev.add_argument(
        "--reference-name",
        default="reference",
        metavar="NAME",
        help="legend name of the reference tracker (default: reference)",
    )
    for axis in ("x", "y"):
        bev.add_argument(
            f"--{axis}lim",
            type=float,
            nargs=2,
            metavar=("MIN", "MAX"),
            default=None,
            help=f"{axis} range of the picture in metres (default: the data's extent)",
        )
    bev.add_argument("--frame", type=int, default=None, help="one frame (default: all frames)")
    bev.add_argument("--world", action="store_true", help="world frame (tracks/truth)")
    bev.add_argument(
        "--gif",
        metavar="OUT.gif",
        help="also write an animated GIF (every 2nd frame at 10 images per second)",
    )
    bev.add_argument("-o", "--output", required=True, metavar="bev.png", help="output PNG")


def _load_cube(path, cfg_path, frame):
    from ..config import RadarConfig
    from ..errors import FmcwtrackError
    from ..io import open_capture

    if path.lower().endswith(".npy"):
        from ..io.openradar_npy import load_openradar_cube, openradar_awr1642_config

        cube = load_openradar_cube(path)
        config = (
            RadarConfig.from_ti_cfg(cfg_path)
            if cfg_path
            else openradar_awr1642_config(single_antenna=cube.shape[1] == 1)
        )
        if frame != 0:
            raise FmcwtrackError(f"{path}: an OpenRadar array holds one frame (--frame 0)")
        return cube, config
    config = RadarConfig.from_ti_cfg(cfg_path) if cfg_path else RadarConfig.default()
    capture = open_capture(path, config)
    if not 0 <= frame < len(capture):
        raise FmcwtrackError(f"{path}: --frame {frame} out of range (capture has {len(capture)})")
    for i, cube in enumerate(capture):
        if i == frame:
            return cube, config
    raise FmcwtrackError(f"{path}: frame {frame} not found")


def run(args) -> int:
    from .. import plot
    from ..errors import FmcwtrackError
    from ..io import csv as fcsv

    if args.kind == "rd":
        from ..detect import Detector, DetectParams
        from ..plot.range_doppler import check_max_range

        check_max_range(args.max_range)
        cube, config = _load_cube(args.capture, args.cfg, args.frame)
        params = DetectParams.from_toml(args.params) if args.params else DetectParams()
        det = Detector(config, params)
        d = det.process(cube)
        title = f"{os.path.basename(args.capture)} frame {args.frame}: {len(d)} detections"
        plot.range_doppler_png(
            args.output, det.range_doppler_map(), config, d, title=title, max_range_m=args.max_range
        )
        print(f"fmcwtrack plot: {title} -> {args.output}")
        return 0
    if not (args.detections or args.tracks or args.truth):
        raise FmcwtrackError("plot bev needs --detections, --tracks or --truth")
    if args.gif and not args.detections:
        raise FmcwtrackError("--gif needs --detections")
    d = fcsv.read_detections(args.detections) if args.detections else None
    t = fcsv.read_tracks(args.tracks) if args.tracks else None
    g = fcsv.read_truth(args.truth) if args.truth else None
    r = fcsv.read_tracks(args.reference) if args.reference else None
    plot.bev_png(
        args.output,
        d,
        t,
        g,
        frame=args.frame,
        world=args.world,
        reference=r,
        reference_name=args.reference_name,
        title=_bev_title(args),
        xlim=_limits(args.xlim, "--xlim"),
        ylim=_limits(args.ylim, "--ylim"),
    )
    print(f"fmcwtrack plot: bird's-eye view -> {args.output}")
    if args.gif:
        from . import _progress as progress

        with progress.bar(args, desc=os.path.basename(args.gif)) as gif_bar:

            def tick(i, total):
                gif_bar.total = total
                gif_bar.n = i
                gif_bar.refresh()

            plot.animate_bev(
                args.gif, d, t, g, world=args.world, step=2, reference=r, on_frame=tick
            )
        print(f"fmcwtrack plot: animation -> {args.gif}")
    return 0


def _limits(pair, name):
    import math

    from ..errors import FmcwtrackError

    if pair is None:
        return None
    lo, hi = pair
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise FmcwtrackError(
            f"{name}: MIN and MAX must be finite with MIN < MAX, got {lo:g} {hi:g}"
        )
    return lo, hi


def _bev_title(args) -> str:
    """What the picture shows, with the colours of its layers."""
    parts = []
    if args.detections:
        parts.append("detections (colour: amplitude)")
    if args.reference:
        parts.append(f"{args.reference_name} tracks (crimson)")
    if args.tracks:
        parts.append("tracks (colour: id)")
    if args.truth:
        parts.append("truth (black, on top)")
    return ", ".join(parts)
