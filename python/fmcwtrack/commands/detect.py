"""fmcwtrack detect: raw capture -> detections CSV (the detection front end, frame by frame)."""

from __future__ import annotations

import sys

NAME = "detect"
HELP = "detect points in a raw DCA1000 capture (.bin or .pcap) and write a detections CSV"
DESCRIPTION = (
    "Runs the detection chain (range/Doppler FFT, CFAR, max pooling, TDM-MIMO phase "
    "compensation, FFT or Capon beamforming) on every frame of CAPTURE and writes the "
    "detections schema (frame, time, x, y, range, azimuth, velocity, amplitude) to -o. "
    "time = frame index * frame period. Parameters come from the [detect] table of --params."
)
ORDER = 20


def add_arguments(p):
    from ._radar import add_board_arguments

    p.add_argument(
        "capture",
        metavar="CAPTURE",
        nargs="+",
        help="DCA1000 raw capture (.bin), packet capture (.pcap) or live --mcap-raw recording "
        "(.mcap); a directory or a quoted glob of .bin files, or mmWave Studio's "
        "adc_data_Raw_0.bin (its _Raw_1, _Raw_2... parts follow), is read as one stream",
    )
    add_board_arguments(p)
    p.add_argument("--params", metavar="P.toml", help="parameter file; its [detect] table is used")
    p.add_argument("-o", "--output", metavar="detections.csv", required=True, help="output CSV")
    swap = p.add_mutually_exclusive_group()
    swap.add_argument(
        "--iq-swap",
        dest="iq_swap",
        action="store_true",
        default=None,
        help="samples are Q before I (overrides the config)",
    )
    p.add_argument(
        "--amplitude",
        choices=("snr", "power"),
        default="snr",
        help="what the amplitude column holds: SNR in dB (default) or integrated power in dB",
    )
    swap.add_argument(
        "--no-iq-swap",
        dest="iq_swap",
        action="store_false",
        help="samples are I before Q (overrides the config)",
    )


def detect_capture(capture, config, params=None, progress: bool = False, amplitude: str = "snr"):
    """Runs the detector over every frame of ``capture``; returns a DETECTIONS_DTYPE array
    (DETECTIONS_Z_DTYPE, with z, when the board has an elevated antenna row)."""
    import numpy as np
    from tqdm import tqdm

    from ..detect import Detector, to_detections_schema
    from ..io.schema import DETECTIONS_DTYPE, DETECTIONS_Z_DTYPE

    det = Detector(config, params)
    with_z = bool(config.virtual_array()["has_elevation"])
    parts = []
    frames = tqdm(
        capture,
        total=len(capture),
        unit="frame",
        file=sys.stderr,
        disable=not progress,
        desc="detect",
        leave=False,
        dynamic_ncols=True,
    )
    numbers = getattr(capture, "frame_numbers", None)  # recorded frame numbers (MCAP)
    for index, cube in enumerate(frames):
        if numbers is not None:
            index = numbers[index]
        parts.append(
            to_detections_schema(
                det.process(cube), index, index * config.frame_period_s, amplitude, with_z
            )
        )
    empty = DETECTIONS_Z_DTYPE if with_z else DETECTIONS_DTYPE
    return np.concatenate(parts) if parts else np.zeros(0, empty)


def run(args) -> int:
    from ..detect import DetectParams
    from ..io import open_capture
    from ..io.csv import write_detections
    from . import _progress as progress
    from ._radar import load_radar

    if not args.cfg and len(args.capture) == 1 and args.capture[0].lower().endswith(".mcap"):
        from ..io.mcap import mcap_config

        config = load_radar(args, default=mcap_config(args.capture[0]))  # the recorded .cfg
    else:
        config = load_radar(args)
    params = DetectParams.from_toml(args.params) if args.params else DetectParams()
    if len(args.capture) == 1:
        capture = open_capture(args.capture[0], config, iq_swap=args.iq_swap)
    else:  # a glob the shell expanded: one stream, in natural order
        from ..io.mmwave_studio import MultiFileCapture, _natural_key

        capture = MultiFileCapture(
            sorted(args.capture, key=_natural_key), config, iq_swap=args.iq_swap
        )
    source = (
        args.capture[0]
        if len(args.capture) == 1
        else f"{args.capture[0]} (+{len(args.capture) - 1} files)"
    )
    tail = getattr(capture, "tail_bytes", 0)
    if tail:
        sys.stderr.write(
            f"fmcwtrack: warning: {source}: {tail} bytes after the last whole frame "
            f"(truncated capture?) are ignored\n"
        )
    detections = detect_capture(
        capture, config, params, progress=progress.enabled(args), amplitude=args.amplitude
    )
    with progress.status(
        args, f"writing {args.output} ({detections.size} rows)", when=detections.size >= 100_000
    ):
        write_detections(args.output, detections)
    n_frames = len(capture)
    print(f"{args.output}: {detections.size} detections in {n_frames} frames", file=sys.stderr)
    return 0
