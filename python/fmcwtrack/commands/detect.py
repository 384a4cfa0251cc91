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
    p.add_argument(
        "capture", metavar="CAPTURE", help="DCA1000 raw capture (.bin) or packet capture (.pcap)"
    )
    p.add_argument(
        "--cfg", metavar="RADAR.cfg", help="TI mmWave SDK CLI config (default: built-in AWR1642)"
    )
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
    """Runs the detector over every frame of ``capture``; returns a DETECTIONS_DTYPE array."""
    import numpy as np
    from tqdm import tqdm

    from ..detect import Detector, to_detections_schema
    from ..io.schema import DETECTIONS_DTYPE

    det = Detector(config, params)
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
    for index, cube in enumerate(frames):
        parts.append(
            to_detections_schema(det.process(cube), index, index * config.frame_period_s, amplitude)
        )
    return np.concatenate(parts) if parts else np.zeros(0, DETECTIONS_DTYPE)


def run(args) -> int:
    from ..config import RadarConfig
    from ..detect import DetectParams
    from ..io import open_capture
    from ..io.csv import write_detections
    from . import _progress as progress

    config = RadarConfig.from_ti_cfg(args.cfg) if args.cfg else RadarConfig.default()
    params = DetectParams.from_toml(args.params) if args.params else DetectParams()
    capture = open_capture(args.capture, config, iq_swap=args.iq_swap)
    tail = getattr(capture, "tail_bytes", 0)
    if tail:
        sys.stderr.write(
            f"fmcwtrack: warning: {args.capture}: {tail} bytes after the last whole frame "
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
