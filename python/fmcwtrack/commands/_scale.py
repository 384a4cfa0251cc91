"""Options and steps shared by ``batch``, ``sweep`` and ``tune`` (fmcwtrack.scale)."""

from __future__ import annotations

import math
import os
import sys


def add_common(p, inputs_help: str = "recording folders, files, globs or manifests") -> None:
    p.add_argument("inputs", nargs="+", metavar="INPUT", help=inputs_help)
    p.add_argument("-o", "--out", required=True, metavar="DIR", help="output folder")
    p.add_argument(
        "--params",
        metavar="P.toml",
        help="base parameter file ([detect], [cluster], [track], [ego]); with --preset, on top",
    )
    p.add_argument("--preset", metavar="NAME", help="start from a named parameter set")
    p.add_argument(
        "--gate",
        type=float,
        default=2.0,
        metavar="M",
        help="evaluation match gate on centre distance, m (default: 2)",
    )
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="an existing Dask scheduler, e.g. tcp://host:8786 (default: a LocalCluster here)",
    )
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="N",
        help="LocalCluster worker processes (default: one per core)",
    )
    p.add_argument(
        "--retries",
        type=int,
        default=2,
        metavar="N",
        help="times a failed unit is retried on another worker (default: 2)",
    )
    p.add_argument(
        "--send-data",
        action="store_true",
        help="send the recordings' bytes to the workers (for workers that cannot read the paths)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar or Dask line")


def check_common(args) -> None:
    from ..errors import FmcwtrackError

    if not (math.isfinite(args.gate) and args.gate > 0):
        raise FmcwtrackError(f"--gate must be finite and > 0, got {args.gate}")
    if args.workers is not None and not 1 <= args.workers <= 512:
        raise FmcwtrackError(f"--workers must be between 1 and 512, got {args.workers}")
    if not 0 <= args.retries <= 100:
        raise FmcwtrackError(f"--retries must be between 0 and 100, got {args.retries}")


def base_table(args) -> tuple[dict, str]:
    from ..presets import load_params, where
    from ..scale.space import validate_table

    table = load_params(args.params, args.preset)
    w = where(args.params, args.preset)
    validate_table(table, w)
    return table, w


def recordings(args):
    from ..errors import FmcwtrackError
    from ..scale.recordings import discover

    recs = discover(args.inputs)
    if not recs:
        raise FmcwtrackError("no recordings found in the inputs")
    out = os.path.realpath(args.out)
    for r in recs:
        for p in r.files():
            rp = os.path.realpath(p)
            if rp == out or rp.startswith(out + os.sep):
                raise FmcwtrackError(
                    f"output folder {args.out} holds an input ({p}): choose another -o"
                )
    return recs


def prepare_out(path: str) -> None:
    from ..errors import FmcwtrackError

    if os.path.exists(path) and not os.path.isdir(path):
        raise FmcwtrackError(f"{path}: exists and is not a folder")
    os.makedirs(path, exist_ok=True)
    if not os.access(path, os.W_OK):
        raise FmcwtrackError(f"{path}: output folder is not writable")


def say(args, text: str) -> None:
    print(text)
    sys.stdout.flush()


def summary_line(rows: list[dict]) -> str:
    ok = [r for r in rows if r.get("error") is None]
    parts = [f"{len(rows)} runs", f"{len(rows) - len(ok)} failed"]
    for key in ("idf1", "mota"):
        vals = [r[key] for r in ok if r.get(key) is not None]
        if vals:
            parts.append(f"mean {key.upper()} {sum(vals) / len(vals):.3f}")
    return ", ".join(parts)
