"""fmcwtrack import: convert point clouds recorded from TI boards into our CSV schemas."""

from __future__ import annotations

NAME = "import"
HELP = "convert TI point-cloud recordings (people-counting CSV, demo UART TLV) to detections.csv"
DESCRIPTION = (
    "Convert point clouds recorded from TI boards into fmcwtrack's CSV schemas. "
    "'ti-pc3' reads an IWR6843 people-counting CSV (Joybien PC3/POS) and writes detections.csv "
    "plus TI's own tracker output as ti_tracks.csv (tracks schema); 'ti-tlv' reads a recorded "
    "mmWave SDK out-of-box demo UART stream (binary TLV frames, SDK 2.x or 3.x) and writes "
    "detections.csv. The outputs feed `fmcwtrack track` directly."
)
ORDER = 40
#: Output arguments (fmcwtrack.commands._paths).
OUTPUTS = ()
OUTPUT_DIRS = ("output",)
OUTPUT_NAMES = ("detections.csv", "ti_tracks.csv")


def add_arguments(p):
    sub = p.add_subparsers(dest="format", metavar="FORMAT", required=True)

    pc3 = sub.add_parser("ti-pc3", help="IWR6843 people-counting CSV (v6/v7/v8 rows)")
    pc3.add_argument(
        "input", metavar="FILE.csv", help="TI people-counting CSV (Joybien PC3 / POS recording)"
    )
    pc3.add_argument("-o", "--output", metavar="DIR", required=True, help="output folder")
    pc3.add_argument(
        "--snr",
        choices=("linear", "db"),
        default="linear",
        help="how TI's point snr is scaled (default linear: amplitude = 10 log10(snr))",
    )
    pc3.add_argument(
        "--column-order",
        choices=("auto", "range,doppler", "doppler,range"),
        default="auto",
        metavar="ORDER",
        help="order of the range and Doppler columns of a v6 point record: 'range,doppler', "
        "'doppler,range', or 'auto' (default: told apart by which column fits the geometry)",
    )
    pc3.add_argument(
        "--inside-boundary",
        action="store_true",
        help="drop the points TI's tracker labelled outside its scene boundary (v8 code 254)",
    )
    pc3.add_argument(
        "--drop-static",
        action="store_true",
        help="drop the zero-Doppler (static) points; gtrack tracks only the moving ones",
    )
    pc3.add_argument(
        "--moving-speed",
        type=float,
        default=0.5,
        metavar="M_PER_S",
        help="a TI track is 'moving' above this ground speed (default 0.5)",
    )
    pc3.add_argument(
        "--box",
        type=float,
        default=0.5,
        metavar="M",
        help="box side for TI tracks with fewer than two assigned points (default 0.5)",
    )

    tlv = sub.add_parser("ti-tlv", help="TI mmWave demo UART output (binary TLV frames)")
    tlv.add_argument(
        "input", metavar="FILE.bin", help="recorded UART stream of the mmWave SDK demo"
    )
    tlv.add_argument("-o", "--output", metavar="DIR", required=True, help="output folder")
    tlv.add_argument(
        "--sdk",
        choices=("auto", "2", "3"),
        default="auto",
        help="frame header layout (default: detected per frame from the header)",
    )
    tlv.add_argument(
        "--frame-period",
        type=float,
        default=None,
        metavar="S",
        help="seconds per frame for the time column (default: from the CPU-cycle timestamps "
        "at --cpu-clock, else 0.1 s)",
    )
    tlv.add_argument(
        "--cpu-clock",
        type=float,
        default=None,
        metavar="HZ",
        help="clock of the header's timeCpuCycles (e.g. 200e6 for the xWR16xx/18xx R4F, "
        "600e6 for the IWR6843 C674x); used for the time column if given",
    )
    tlv.add_argument(
        "--cfg",
        metavar="RADAR.cfg",
        help="the board's TI .cfg: gives SDK 2.x points their velocity (Doppler index x "
        "resolution); SDK 3.x points carry it already",
    )
    tlv.add_argument(
        "--strict",
        action="store_true",
        help="stop at the first damaged frame instead of resynchronising on the magic word",
    )


def run(args) -> int:
    import os

    from ..errors import FmcwtrackError

    if args.format == "ti-pc3":
        from ..io.ti_pc3 import import_pc3

        if args.moving_speed < 0 or args.box <= 0:
            raise FmcwtrackError("--moving-speed must be >= 0 and --box > 0")
        s = import_pc3(
            args.input,
            args.output,
            snr_scale=args.snr,
            column_order=None if args.column_order == "auto" else args.column_order,
            moving_speed_m_per_s=args.moving_speed,
            default_box_m=args.box,
            drop_outside_boundary=args.inside_boundary,
            drop_static=args.drop_static,
        )
        print(
            f"{args.input}: {s['frames']} frames ({s['duration_s']:.2f} s), {s['points']} points "
            f"(mean {s['points_per_frame_mean']:.1f}/frame), v6 column order {s['column_order']}"
        )
        print(
            f"  TI tracks: {s['track_rows']} rows, ids {s['track_ids']}, "
            f"{s['track_boxes_from_points']} boxes from assigned points"
        )
        print(
            f"  wrote {os.path.join(args.output, 'detections.csv')} "
            f"({s['detections_written']} detections)"
        )
        print(f"  wrote {os.path.join(args.output, 'ti_tracks.csv')}")
        return 0

    from ..io.ti_tlv import doppler_resolution_from_config, import_tlv

    vres = None
    if args.cfg:
        from ..config import RadarConfig

        vres = doppler_resolution_from_config(RadarConfig.from_ti_cfg(args.cfg))
    s = import_tlv(
        args.input,
        args.output,
        sdk=None if args.sdk == "auto" else int(args.sdk),
        frame_period_s=args.frame_period,
        cpu_clock_hz=args.cpu_clock,
        velocity_resolution_m_per_s=vres,
        strict=args.strict,
    )
    print(
        f"{args.input}: {s['frames']} frames, {s['points']} points, "
        f"SDK layouts {s['sdk_versions']}, {s['skipped_bytes']} bytes skipped, "
        f"{s['bad_frames']} damaged frames"
    )
    if s["unknown_velocity_points"]:
        print(
            f"  note: {s['unknown_velocity_points']} SDK 2.x points have no velocity (written as 0);"
            " pass --cfg to convert their Doppler indices"
        )
    print(f"  wrote {os.path.join(args.output, 'detections.csv')}")
    return 0
