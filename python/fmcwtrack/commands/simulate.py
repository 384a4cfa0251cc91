"""fmcwtrack simulate: a scenario (built-in name or TOML file) to detections, truth and ego CSVs,
or to a raw DCA1000 capture with its TI .cfg."""

from __future__ import annotations

import os

NAME = "simulate"
HELP = "simulate a scenario (built-in name or TOML) to detections/truth/ego CSVs or a raw capture"
DESCRIPTION = (
    "Simulates SCENARIO (a built-in name such as A, B-sedan-radial, C, crossing, dense, default, "
    "the group B, or a scenario .toml file). --level points writes detections.csv; --level adc "
    "writes capture.bin (DCA1000) and radar.cfg. Both write truth.csv, ego.csv and scenario.toml. "
    "A group writes one sub-folder per member."
)
ORDER = 40
#: Output arguments (fmcwtrack.commands._paths).
OUTPUTS = ()
OUTPUT_DIRS = ("out",)
OUTPUT_NAMES = (
    "detections.csv",
    "capture.bin",
    "radar.cfg",
    "truth.csv",
    "ego.csv",
    "scenario.toml",
)
#: The point level is vectorised over frames: a bound keeps a typo from exhausting memory.
MAX_FRAMES = 1_000_000


def add_arguments(p):
    p.add_argument(
        "scenario", metavar="SCENARIO", help="built-in scenario name, group, or .toml file"
    )
    p.add_argument(
        "--level",
        choices=("points", "adc"),
        default="points",
        help="output level (default: points)",
    )
    p.add_argument("--seed", type=int, default=None, help="random seed (default: the scenario's)")
    p.add_argument(
        "--frames",
        type=int,
        default=None,
        help="number of frames (default: the scenario's duration)",
    )
    p.add_argument("-o", "--out", required=True, metavar="DIR", help="output folder")


def validate(args) -> None:
    """The numeric options, checked before any work (fmcwtrack.cli)."""
    from ..errors import FmcwtrackError

    if args.frames is not None and not 1 <= args.frames <= MAX_FRAMES:
        raise FmcwtrackError(f"--frames must be between 1 and {MAX_FRAMES}, got {args.frames}")
    if args.seed is not None and args.seed < 0:
        raise FmcwtrackError(f"--seed must be >= 0, got {args.seed}")


def _progress(args, total, desc):
    from . import _progress as progress

    def wrap(it):
        return progress.bar(args, it, total=total, desc=desc)

    return wrap


def run(args) -> int:
    from .. import sim
    from ..sim.output import write_run
    from . import _progress as progress

    name = args.scenario
    is_file = name.endswith(".toml") or os.path.sep in name or os.path.isfile(name)
    members = [name] if is_file else sim.expand(name)
    for member in members:
        scen = sim.load_scenario(member)
        if args.frames is not None:
            scen = scen.with_(frames=args.frames)
        out = args.out if len(members) == 1 else os.path.join(args.out, member)
        with progress.status(args, f"simulating {scen.name}: {scen.num_frames} frames"):
            result = sim.simulate_points(scen, seed=args.seed)
        paths = write_run(
            result, out, args.level, progress=_progress(args, scen.num_frames, scen.name)
        )
        what = f"{len(result.detections)} detections" if args.level == "points" else "raw capture"
        print(
            f"{scen.name}: {scen.num_frames} frames, {len(scen.all_objects)} objects, seed {result.seed}: "
            f"{what} -> {os.path.dirname(paths['truth']) or '.'}"
        )
    return 0
