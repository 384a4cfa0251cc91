"""fmcwtrack detect: raw capture -> detections CSV (the detection front end, frame by frame)."""

from __future__ import annotations

import sys

NAME = "detect"
HELP = (
    "detect points in a raw capture (.bin, .pcap or a numpy .npy cube) and write a detections CSV"
)
DESCRIPTION = (
    "Runs the detection chain (range/Doppler FFT, CFAR, max pooling, TDM-MIMO phase "
    "compensation, FFT or Capon beamforming) on every frame of CAPTURE and writes the "
    "detections schema (frame, time, x, y, range, azimuth, velocity, amplitude) to -o. "
    "time = frame index * frame period. Parameters come from the [detect] table of --params; "
    "the .cfg's clutterRemoval and calibDcRangeSig are honoured unless the table sets them. "
    "A .npy file is a numpy I/Q cube (chirp, rx, sample) or (loop, virtual, sample), one frame "
    "or with a leading frame axis, checked against --cfg (default for .npy: the OpenRadar "
    "AWR1642 config). The first frame's I/Q order is checked once (docs/detect.md)."
)
ORDER = 20


def add_arguments(p):
    from ._radar import add_board_arguments, add_iq_swap_arguments

    p.add_argument(
        "capture",
        metavar="CAPTURE",
        nargs="+",
        help="DCA1000 raw capture (.bin), packet capture (.pcap), live --mcap-raw recording "
        "(.mcap) or numpy I/Q cube (.npy); a directory or a quoted glob of .bin files, or mmWave "
        "Studio's adc_data_Raw_0.bin (its _Raw_1, _Raw_2... parts follow), is read as one stream",
    )
    add_board_arguments(p)
    p.add_argument("--params", metavar="P.toml", help="parameter file; its [detect] table is used")
    p.add_argument("-o", "--output", metavar="detections.csv", required=True, help="output CSV")
    add_iq_swap_arguments(p)
    clutter = p.add_mutually_exclusive_group()
    clutter.add_argument(
        "--static-clutter-removal",
        dest="static_clutter_removal",
        action="store_true",
        default=None,
        help="subtract the mean over chirps of every range bin: a STATIC radar watching movers "
        "only; never on a moving radar, whose ego-motion estimate needs the static world "
        "(overrides --params and the .cfg's clutterRemoval)",
    )
    clutter.add_argument(
        "--no-static-clutter-removal",
        dest="static_clutter_removal",
        action="store_false",
        help="keep static returns (overrides --params and the .cfg)",
    )
    p.add_argument(
        "--amplitude",
        choices=("snr", "power"),
        default="snr",
        help="what the amplitude column holds: SNR in dB (default) or integrated power in dB",
    )


def detect_capture(
    capture,
    config,
    params=None,
    progress: bool = False,
    amplitude: str = "snr",
    source: str | None = None,
):
    """Runs the detector over every frame of ``capture``; returns a DETECTIONS_DTYPE array
    (DETECTIONS_Z_DTYPE, with z, when the board has an elevated antenna row). With ``source``
    (the capture's name) the first frame's I/Q order is checked once."""
    import numpy as np
    from tqdm import tqdm

    from ..detect import Detector, to_detections_schema
    from ..io.iq_check import warn_if_swapped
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
        if index == 0 and source is not None:
            warn_if_swapped(cube, source)
        if numbers is not None:
            index = numbers[index]
        parts.append(
            to_detections_schema(
                det.process(cube), index, index * config.frame_period_s, amplitude, with_z
            )
        )
    empty = DETECTIONS_Z_DTYPE if with_z else DETECTIONS_DTYPE
    return np.concatenate(parts) if parts else np.zeros(0, empty)


def _npy_capture(path, cfg_path, iq_swap):
    """(list of cubes, config) of a numpy I/Q file; the OpenRadar AWR1642 config by default."""
    import numpy as np

    from ..config import RadarConfig
    from ..errors import FmcwtrackError
    from ..io.openradar_npy import load_npy_cubes, openradar_awr1642_config

    if cfg_path:
        config = RadarConfig.from_ti_cfg(cfg_path)
    else:
        try:
            shape = np.load(path, mmap_mode="r", allow_pickle=False).shape
        except (OSError, ValueError) as e:
            raise FmcwtrackError(f"{path}: cannot load numpy array: {e}") from None
        config = openradar_awr1642_config(single_antenna=len(shape) == 2)
    cubes = load_npy_cubes(path, config)
    if iq_swap:
        cubes = [np.ascontiguousarray(c.imag + 1j * c.real, dtype=np.complex64) for c in cubes]
    return cubes, config


def run(args) -> int:
    from ..detect import params_for_run
    from ..io import open_capture
    from ..io.csv import write_detections
    from . import _progress as progress
    from ._radar import load_radar

    params = params_for_run(args.params, args.cfg, args.static_clutter_removal)
    if len(args.capture) == 1 and args.capture[0].lower().endswith(".npy"):
        capture, config = _npy_capture(args.capture[0], args.cfg, args.iq_swap)
    else:
        if not args.cfg and len(args.capture) == 1 and args.capture[0].lower().endswith(".mcap"):
            from ..io.mcap import mcap_config

            config = load_radar(args, default=mcap_config(args.capture[0]))  # the recorded .cfg
        else:
            config = load_radar(args)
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
        capture,
        config,
        params,
        progress=progress.enabled(args),
        amplitude=args.amplitude,
        source=source,
    )
    with progress.status(
        args, f"writing {args.output} ({detections.size} rows)", when=detections.size >= 100_000
    ):
        write_detections(args.output, detections)
    n_frames = len(capture)
    print(f"{args.output}: {detections.size} detections in {n_frames} frames", file=sys.stderr)
    return 0
