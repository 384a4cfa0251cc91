"""fmcwtrack demo: the whole chain on a built-in scenario, no user data needed.

Simulates a built-in scenario (``--scenario``; by default ``default``: a static radar; a
pedestrian, a bicycle and a sedan moving, a parked sedan and two posts; 200 frames at 20 Hz; or
e.g. ``stop_and_go``, ``standing_people``, ``parked``, docs/sim.md) at the raw-ADC level into a
DCA1000 capture (about 200 MB for the default scenario; --no-keep-capture deletes it at the
end), then runs detect -> cluster -> track -> evaluate -> plot on it, and writes everything to
``out/``. A moving radar's ego motion (``C``, ``stop_and_go-moving``) goes to the tracker.
"""

from __future__ import annotations

import argparse
import json
import os
import time

NAME = "demo"
HELP = "run the whole chain on a built-in simulated scene (no user data needed)"
DESCRIPTION = __doc__
ORDER = 0
#: Output arguments (fmcwtrack.commands._paths).
OUTPUTS = ()
OUTPUT_DIRS = ("out",)


def add_arguments(p):
    p.add_argument("-o", "--out", default="out", help="output folder (default: out)")
    from .. import sim

    p.add_argument(
        "--scenario",
        default="default",
        help=f"built-in scenario name: {', '.join(sim.names())} (default: default)",
    )
    p.add_argument("--frames", type=int, default=None, help="simulate only the first N frames")
    p.add_argument(
        "--seed", type=int, default=None, help="simulation seed (default: the scenario's)"
    )
    p.add_argument("--no-plots", action="store_true", help="skip the PNG/GIF figures")
    from ._radar import add_board_arguments

    add_board_arguments(p, cfg=False)
    p.add_argument(
        "--keep-capture",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="keep the raw capture out/capture.bin (2 MB per frame of the default radar) after "
        "the run (default: keep)",
    )


def validate(args) -> None:
    """The numeric options, checked before any work (fmcwtrack.cli)."""
    from ..errors import FmcwtrackError

    if args.frames is not None and not 1 <= args.frames <= 100_000:
        raise FmcwtrackError(f"--frames must be in [1, 100000], got {args.frames}")
    if args.seed is not None and args.seed < 0:
        raise FmcwtrackError(f"--seed must be >= 0, got {args.seed}")


def _mb(n_bytes: int) -> str:
    return f"{n_bytes / 1e6:.0f} MB" if n_bytes >= 1e6 else f"{n_bytes / 1e3:.0f} kB"


def run(args) -> int:
    import numpy as np

    from .. import sim
    from ..detect import Detector, to_detections_schema
    from ..errors import FmcwtrackError
    from ..eval import experiments
    from ..io import csv as fcsv
    from ..io import open_capture, write_dca1000
    from ..io.atomic import atomic_write
    from ..metrics.evaluate import evaluate_detailed, format_table
    from ..track import Tracker
    from . import _progress as progress
    from .info import describe

    t_start = time.perf_counter()
    scenario = sim.load_scenario(args.scenario)
    if args.frames is not None:
        scenario = scenario.with_(frames=args.frames)
    if args.board is not None or args.antenna is not None:
        scenario = scenario.with_(
            radar=sim.radar_for_board(scenario.radar, board=args.board, antenna=args.antenna)
        )
    result = sim.simulate_points(scenario, seed=args.seed)
    config = scenario.radar
    n = result.num_frames
    out = args.out
    if os.path.exists(out) and not os.path.isdir(out):
        raise FmcwtrackError(f"{out}: exists and is not a folder")
    os.makedirs(out, exist_ok=True)
    print(
        f"fmcwtrack demo: scenario '{scenario.name}', {n} frames at "
        f"{1 / config.frame_period_s:.0f} Hz, seed {result.seed}"
    )
    print(describe(config))
    timings = {}
    capture_bytes = n * config.frame_bytes
    print(
        f"writing the raw capture {os.path.join(out, 'capture.bin')}: {_mb(capture_bytes)} "
        f"({n} frames x {config.frame_bytes} bytes)"
        + ("" if args.keep_capture else "; deleted at the end (--no-keep-capture)")
    )

    # 1. Raw ADC: the reference signal model, written as a DCA1000 capture + TI .cfg.
    t0 = time.perf_counter()
    capture_path = os.path.join(out, "capture.bin")
    with progress.bar(args, total=n, desc="simulate ADC") as bar:

        def cubes():
            for cube in sim.adc_cubes(result):
                bar.update()
                yield cube

        write_dca1000(capture_path, cubes(), config)
    with atomic_write(os.path.join(out, "radar.cfg")) as f:
        f.write(sim.radar_to_ti_cfg(config))
    fcsv.write_truth(os.path.join(out, "truth.csv"), result.truth)
    fcsv.write_ego(os.path.join(out, "ego.csv"), result.ego)
    timings["simulate"] = time.perf_counter() - t0

    # 2. Detect, 3. cluster + track, frame by frame from the capture file.
    det = Detector(config)
    with_z = bool(config.virtual_array()["has_elevation"])
    tracker = Tracker()
    # A moving radar (C, stop_and_go-moving): the tracker gets the ego motion (docs/ego.md).
    radar_moves = experiments.radar_moves(result.ego)
    detections, tracks = [], []
    rd_frame, rd_map, rd_dets = n // 2, None, None
    t_detect = t_track = 0.0
    with progress.bar(args, total=n, desc="detect + track") as bar:
        for k, cube in enumerate(open_capture(capture_path, config)):
            t = k * config.frame_period_s
            a = time.perf_counter()
            d = to_detections_schema(det.process(cube), k, t, with_z=with_z)
            if k == rd_frame:
                rd_map, rd_dets = np.array(det.range_doppler_map()), d.copy()
            b = time.perf_counter()
            ego = result.ego[k] if radar_moves else None
            tracks.append(tracker.step(d, t, ego=ego, frame=k))
            t_track += time.perf_counter() - b
            t_detect += b - a
            detections.append(d)
            bar.update()
    detections = np.concatenate(detections)
    tracks = np.concatenate(tracks)
    timings["detect"], timings["track"] = t_detect, t_track
    fcsv.write_detections(os.path.join(out, "detections.csv"), detections)
    fcsv.write_tracks(os.path.join(out, "tracks.csv"), tracks)

    # 4. Evaluate against the simulator's truth.
    ev = evaluate_detailed(tracks, result.truth, frames=range(n))
    with atomic_write(os.path.join(out, "metrics.json")) as f:
        json.dump(ev.metrics, f, indent=2)
    print(
        f"\n{len(detections)} detections, {len(np.unique(tracks['track_id']))} tracks "
        f"(confirmed/coasting rows: {len(tracks)}); metrics against truth (gate 2 m):"
    )
    print(format_table(ev.metrics))

    # 5. Plots.
    written = [
        f"capture.bin ({_mb(os.path.getsize(capture_path))})",
        "radar.cfg",
        "truth.csv",
        "ego.csv",
        "detections.csv",
        "tracks.csv",
        "metrics.json",
    ]
    if not args.no_plots:
        from .. import plot

        t0 = time.perf_counter()
        plot.bev_png(
            os.path.join(out, "bev.png"),
            detections,
            tracks,
            result.truth,
            title=f"{scenario.name}: {plot.bev.DEFAULT_TITLE}",
        )
        plot.range_doppler_png(
            os.path.join(out, "range_doppler.png"),
            rd_map,
            config,
            rd_dets,
            title=f"frame {rd_frame}: range-Doppler map and detections",
            max_range_m=40.0,
        )
        gif_step = 4
        with progress.bar(args, desc="demo.gif") as gif_bar:

            def tick(i, total):
                gif_bar.total = total
                gif_bar.n = i
                gif_bar.refresh()

            plot.animate_bev(
                os.path.join(out, "demo.gif"),
                detections,
                tracks,
                result.truth,
                step=gif_step,
                title=scenario.name,
                frame_period_s=config.frame_period_s,
                on_frame=tick,
            )
        plot.metric_bars(
            os.path.join(out, "metrics.png"),
            {scenario.name: ev.metrics},
            metrics=("mota", "idf1", "precision", "recall", "f1", "bbor"),
        )
        timings["plot"] = time.perf_counter() - t0
        written += ["bev.png", "range_doppler.png", "demo.gif", "metrics.png"]
    if not args.keep_capture:
        os.unlink(capture_path)
        written[0] = "capture.bin deleted (--no-keep-capture)"
    total = time.perf_counter() - t_start
    stages = ", ".join(f"{k} {v:.1f} s" for k, v in timings.items())
    print(
        f"\nper frame: detect {1e3 * t_detect / n:.2f} ms, cluster+track {1e3 * t_track / n:.2f} ms"
        f" (incl. Python calls)"
    )
    print(f"wrote {out}/: {', '.join(written)}")
    print(f"fmcwtrack demo: done in {total:.1f} s ({stages})")
    return 0
