"""fmcwtrack batch: the chain on every recording, one results row each, on Dask."""

from __future__ import annotations

import os

from . import _scale

NAME = "batch"
HELP = "run detect/track/evaluate on many recordings (Dask), one results row per recording"
DESCRIPTION = (
    "Runs the chain on every recording given (folders as fmcwtrack simulate/import write them, "
    "files, globs, or a CSV/TOML manifest with recording, cfg, board, ego, truth, tags): raw "
    "captures are detected first, TI logs imported, then everything is tracked with the same "
    "parameters and evaluated where there is truth. Writes OUT/results.parquet and "
    "OUT/results.csv (one row per recording: every evaluate metric, or the counts), "
    "OUT/tracks/<recording>.csv, and OUT/parts/ (one file per finished row: a re-run skips "
    "them). Runs on an embedded Dask LocalCluster, or on --scheduler. Guide: docs/scale.md."
)
OUTPUTS = ()
OUTPUT_DIRS = ("out",)
OUTPUT_NAMES = ("results.parquet", "results.csv")
ORDER = 70


def add_arguments(p):
    _scale.add_common(p)


def validate(args) -> None:
    """The numeric options, checked before any work (fmcwtrack.cli)."""
    _scale.check_common(args)


def run(args) -> int:
    from ..scale import engine

    table, _ = _scale.base_table(args)
    recs = _scale.recordings(args)
    _scale.prepare_out(args.out)
    units = engine.make_units(
        recs, [("default", table, {})], args.gate, return_tracks=True, send_data=args.send_data
    )
    client = engine.open_client(args.scheduler, args.workers, args.quiet)
    try:
        rows, skipped = engine.run_units(
            client,
            units,
            os.path.join(args.out, "parts"),
            os.path.join(args.out, "tracks"),
            progress=not args.quiet,
            retries=args.retries,
        )
    finally:
        engine.close_client(client)
    pq_path, csv_path = engine.write_table(rows, os.path.join(args.out, "results"))
    if skipped:
        print(f"skipped {skipped} of {len(units)} recordings already done in {args.out}")
    for r in rows:
        if r.get("error"):
            print(f"  {r['recording']}: {r['error']}")
    print(f"{_scale.summary_line(rows)} -> {pq_path}, {csv_path}")
    return 0
