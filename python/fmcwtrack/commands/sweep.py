"""fmcwtrack sweep: every configuration of a parameter space over a set of recordings."""

from __future__ import annotations

import os

from . import _scale

NAME = "sweep"
HELP = (
    "run a parameter grid or random search over recordings (Dask), one row per config x recording"
)
DESCRIPTION = (
    "Builds configurations from the space file (TOML tables like a parameter file; a list is a "
    "set of values, {low, high, log, step} a range): the full grid (--grid, every dimension a "
    "list or a stepped range) or --random N samples. Each configuration is the base parameters "
    "(--params/--preset) with the space's values on top; the base itself runs too, as config "
    "'base'. Writes OUT/sweep.parquet and OUT/sweep.csv, one row per configuration x recording, "
    "with param.<table>.<key> columns, and OUT/configs/<config>.toml. Guide: docs/scale.md."
)
OUTPUTS = ()
OUTPUT_DIRS = ("out",)
OUTPUT_NAMES = ("sweep.parquet", "sweep.csv")
ORDER = 71
MAX_CONFIGS = 100_000


def add_arguments(p):
    p.add_argument("--space", required=True, metavar="SPACE.toml", help="the parameter space")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--grid", action="store_true", help="every combination (the default)")
    mode.add_argument("--random", type=int, metavar="N", help="N random configurations")
    p.add_argument("--seed", type=int, default=0, help="seed of --random (default: 0)")
    _scale.add_common(p)


def validate(args) -> None:
    """The numeric options, checked before any work (fmcwtrack.cli)."""
    from ..errors import FmcwtrackError

    _scale.check_common(args)
    if args.random is not None and not 1 <= args.random <= MAX_CONFIGS:
        raise FmcwtrackError(f"--random must be between 1 and {MAX_CONFIGS}, got {args.random}")


def run(args) -> int:
    from ..errors import FmcwtrackError
    from ..io.atomic import atomic_write
    from ..scale import engine
    from ..scale.space import load_space, to_toml, with_overrides

    table, _ = _scale.base_table(args)
    space = load_space(args.space)
    space.check(table)
    if args.random is not None:
        points = space.random(args.random, args.seed)
    else:
        n = 1
        for d in space.dims:
            n *= len(d.grid_values())
            if n > MAX_CONFIGS:
                raise FmcwtrackError(
                    f"{args.space}: the grid has more than {MAX_CONFIGS} configurations"
                )
        points = space.grid()
    width = len(str(len(points)))
    configs = [("base", table, {})] + [
        (f"c{i + 1:0{width}d}", with_overrides(table, pt), pt) for i, pt in enumerate(points)
    ]
    recs = _scale.recordings(args)
    _scale.prepare_out(args.out)
    os.makedirs(os.path.join(args.out, "configs"), exist_ok=True)
    for name, tab, _ in configs:
        with atomic_write(os.path.join(args.out, "configs", f"{name}.toml")) as f:
            f.write(to_toml(tab, f"configuration {name} of {args.space}"))
    units = engine.make_units(recs, configs, args.gate, send_data=args.send_data)
    print(f"{len(configs)} configurations x {len(recs)} recordings = {len(units)} runs")
    client = engine.open_client(args.scheduler, args.workers, args.quiet)
    try:
        rows, skipped = engine.run_units(
            client,
            units,
            os.path.join(args.out, "parts"),
            progress=not args.quiet,
            retries=args.retries,
            desc="runs",
        )
    finally:
        engine.close_client(client)
    pq_path, csv_path = engine.write_table(rows, os.path.join(args.out, "sweep"))
    if skipped:
        print(f"skipped {skipped} of {len(units)} runs already done in {args.out}")
    print(f"{_scale.summary_line(rows)} -> {pq_path}, {csv_path}")
    return 0
