"""fmcwtrack track: cluster and track a detections file, write the tracks file."""

from __future__ import annotations

import sys

import numpy as np

from ._rows import add_skip_option, read

NAME = "track"
HELP = "cluster and track detections.csv (Algorithm 1 + weighted-similarity tracker)"
DESCRIPTION = (
    "Clusters each frame of detections (the [cluster] table of --params) and tracks the "
    "clusters (the [track] table), writing one row per track and frame in the tracks schema. "
    "With --ego, the radar's own motion (frame, time, vx, vy, yaw_rate) gives the world "
    "coordinates and the ground speed behind the moving flag."
    " A moving radar (docs/ego.md): --ego compensates the radial velocities before clustering and"
    " tracks in the world frame; a detection frame without an ego row is an error naming it, or,"
    " with --interpolate-ego, is interpolated between its neighbours; --estimate-ego estimates the"
    " ego velocity from the detections when there is no ego.csv; without either, a file whose"
    " plots mostly fit the Doppler of a moving platform gets a one-line warning; --moving-only"
    " writes only"
    " moving tracks. --preset NAME starts from a named parameter set shipped with fmcwtrack"
    " (e.g. indoor-people, docs/real_data.md); --params overrides it key by key."
)
ORDER = 40


def add_arguments(p):
    p.add_argument(
        "detections", metavar="detections.csv", help="detections (frame, time, x, y, ...)"
    )
    p.add_argument("--ego", metavar="ego.csv", help="radar ego motion per frame")
    p.add_argument(
        "--params",
        metavar="P.toml",
        help="parameter file ([cluster], [track] tables); with --preset, its keys override the "
        "preset's",
    )
    p.add_argument("--preset", metavar="NAME", help=_preset_help())
    p.add_argument("-o", "--output", metavar="tracks.csv", required=True, help="output tracks")
    p.add_argument(
        "--interpolate-ego",
        action="store_true",
        help="interpolate ego rows missing for some frames between their neighbours",
    )
    p.add_argument(
        "--estimate-ego",
        action="store_true",
        help="without --ego: estimate the radar's velocity from the detections (RANSAC)",
    )
    p.add_argument(
        "--no-moving-check",
        dest="quiet_moving_check",
        action="store_true",
        help="without ego motion: skip the check that warns when the detections look like a "
        "moving radar",
    )
    p.add_argument("--moving-only", action="store_true", help="write only moving tracks")
    p.add_argument(
        "--include-tentative",
        action="store_true",
        help="also write tentative (not yet confirmed) tracks",
    )
    add_skip_option(p)


def _preset_help() -> str:
    from ..presets import describe

    return (
        "start from a named parameter set shipped with fmcwtrack (the defaults are unchanged "
        f"without it); known: {describe()}"
    )


def _ego_by_frame(ego, det_frames, path):
    """ego rows keyed by frame; every detection frame needs one, at the same time."""
    from ..errors import FmcwtrackError

    by_frame = {int(r["frame"]): r for r in ego}
    missing = [f for f in det_frames if f not in by_frame]
    if missing:
        shown = ", ".join(str(f) for f in missing[:5]) + (" ..." if len(missing) > 5 else "")
        raise FmcwtrackError(f"{path}: no ego row for frame(s) {shown} of the detections")
    return by_frame


def _warn_if_moving(dets, path) -> None:
    """One line on stderr when a detections file given without ego motion looks like a
    recording from a moving radar (fmcwtrack.ego.check_moving_radar); the tracks are unchanged."""
    from ..ego import check_moving_radar

    check = check_moving_radar(dets)
    if check.moving:
        sys.stderr.write(
            f"fmcwtrack track: warning: {path} looks like a moving radar ({check.moving_frames} "
            f"of {check.frames} sampled frames fit a platform at {check.speed_mps:.1f} m/s) but "
            "is tracked as static: pass --ego ego.csv or --estimate-ego\n"
        )


def run(args) -> int:
    from ..errors import FmcwtrackError
    from ..io import csv as fcsv
    from ..io import schema
    from ..presets import load_params
    from ..presets import where as params_where
    from ..track import Tracker, TrackParams
    from . import _progress as progress

    table = load_params(args.params, args.preset)
    where = params_where(args.params, args.preset)
    track_params = TrackParams.from_mapping(table.get("track"), f"{where}: [track]")
    cluster_params = None
    if "cluster" in table:
        from ..cluster import ClusterParams

        cluster_params = ClusterParams.from_mapping(table.get("cluster"), f"{where}: [cluster]")

    dets = read(fcsv.read_detections, args.detections, args)
    frames = fcsv.frames_of(dets)
    det_frames = {f: (t, rows) for f, t, rows in frames}
    ego_rows = None
    order = [f for f, _, _ in frames]
    ego_params = None
    if args.ego or args.estimate_ego or "ego" in table:
        import dataclasses

        from ..ego import EgoParams, align_ego

        ego_params = EgoParams.from_mapping(table.get("ego"), f"{where}: [ego]")
        if args.estimate_ego and not args.ego:
            ego_params = dataclasses.replace(ego_params, estimate_from_radar=True)
    if args.ego:
        ego = read(fcsv.read_ego, args.ego, args)
        if args.interpolate_ego:
            # Detection frames missing from ego.csv, between two of its rows, are interpolated;
            # frames outside its range, or at other times, are errors naming the frames.
            try:
                aligned = align_ego(ego, dets, interpolate=True, time_tolerance_s=1e-6)
            except FmcwtrackError as e:
                raise FmcwtrackError(f"{args.ego}: {str(e).removeprefix('ego: ')}") from None
            ego = np.concatenate([ego[~np.isin(ego["frame"], aligned["frame"])], aligned])
            ego = ego[np.argsort(ego["frame"], kind="stable")]
        ego_rows = _ego_by_frame(ego, order, args.ego)
        # Frames with ego but no detections are still frames: the tracks coast through them.
        order = sorted(set(order) | set(ego_rows))
        for f in order:
            if f in det_frames and f in ego_rows:
                t_det, t_ego = det_frames[f][0], float(ego_rows[f]["time"])
                if abs(t_det - t_ego) > 1e-6:
                    raise FmcwtrackError(
                        f"{args.ego}: frame {f}: time {t_ego:.6f} does not match the "
                        f"detections' {t_det:.6f}"
                    )

    if ego_params is None and not args.quiet_moving_check:
        _warn_if_moving(dets, args.detections)

    tracker = Tracker(
        track_params,
        cluster_params,
        include_tentative=args.include_tentative,
        ego_params=ego_params,
    )
    empty = np.zeros(0, dtype=schema.DETECTIONS_DTYPE)
    out = []
    bar = progress.bar(args, total=len(order), desc="track")
    last_time = None
    for f in order:
        if f in det_frames:
            t, rows = det_frames[f]
        else:
            t, rows = float(ego_rows[f]["time"]), empty
        if last_time is not None and not t > last_time:
            raise FmcwtrackError(
                f"{args.detections}: frame {f}: time {t:.6f} is not after the previous "
                f"frame's {last_time:.6f}"
            )
        last_time = t
        ego = ego_rows[f] if ego_rows is not None else None
        out.append(tracker.step(rows, t, ego, frame=f))
        bar.update(1)
    bar.close()
    tracks = np.concatenate(out) if out else np.zeros(0, dtype=schema.TRACKS_DTYPE)
    if args.moving_only:
        tracks = tracks[tracks["moving"] == 1]
    with progress.status(
        args, f"writing {args.output} ({tracks.size} rows)", when=tracks.size >= 100_000
    ):
        fcsv.write_tracks(args.output, tracks)
    n_ids = len(np.unique(tracks["track_id"])) if tracks.size else 0
    sys.stderr.write(
        f"fmcwtrack track: {len(order)} frames, {n_ids} tracks, {tracks.size} rows -> "
        f"{args.output}\n"
    )
    return 0
