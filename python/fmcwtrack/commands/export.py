"""fmcwtrack export mcap: an offline run (detections, tracks, truth CSVs) as a Foxglove MCAP."""

from __future__ import annotations

import os
import sys

from ._rows import add_skip_option, read

NAME = "export"
HELP = "export an offline run to another format (mcap: Foxglove topics)"
DESCRIPTION = (
    "export mcap --detections D.csv --tracks T.csv [--truth truth.csv] -o run.mcap writes the "
    "same Foxglove topics as `live --mcap` (point cloud, track boxes/arrows/labels, truth "
    "boxes, the CSV rows as JSON), one message per frame stamped with the frame's time, so the "
    "run can be scrubbed through in Foxglove. docs/live.md lists the topics."
)
ORDER = 94


def add_arguments(p):
    sub = p.add_subparsers(dest="format", metavar="FORMAT", required=True)
    m = sub.add_parser("mcap", help="Foxglove MCAP", description=DESCRIPTION)
    m.add_argument("--detections", metavar="D.csv", help="detections CSV")
    m.add_argument("--tracks", metavar="T.csv", help="tracks CSV")
    m.add_argument("--truth", metavar="truth.csv", help="ground-truth CSV")
    m.add_argument("-o", "--output", metavar="run.mcap", required=True, help="output MCAP")
    add_skip_option(m)


def run(args) -> int:
    from ..errors import FmcwtrackError
    from ..io import csv as fcsv
    from ..io.mcap import export_mcap

    ins = [x for x in (args.detections, args.tracks, args.truth) if x]
    if not ins:
        raise FmcwtrackError("export mcap: give at least one of --detections, --tracks, --truth")
    for i in ins:
        if os.path.exists(args.output) and os.path.exists(i) and os.path.samefile(i, args.output):
            raise FmcwtrackError(f"{args.output}: output would overwrite the input {i}")
    det = read(fcsv.read_detections, args.detections, args) if args.detections else None
    trk = read(fcsv.read_tracks, args.tracks, args) if args.tracks else None
    truth = read(fcsv.read_truth, args.truth, args) if args.truth else None
    s = export_mcap(args.output, det, trk, truth)
    sys.stderr.write(f"fmcwtrack export: {s['frames']} frames -> {args.output}\n")
    return 0
