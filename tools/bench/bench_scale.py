"""Batch throughput on Dask: 24 simulated point-level recordings (the same units) run on a
LocalCluster of 1 and of 2 single-threaded worker processes, the clusters started before the
clock, and directly in this process (the per-unit overhead of the batch). Goal: 2 workers give at
least 1.7x the throughput of 1 on this 2-core machine.

    python3 tools/bench/bench_scale.py [--quick] [--json OUT]
"""

from __future__ import annotations

import os
import pathlib
import shutil
import statistics
import sys
import tempfile
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

from _common import emit, parser, row  # noqa: E402

SCENES = (
    "crossing",
    "B-pedestrian-radial",
    "B-bicycle-tangential",
    "B-sedan-radial",
    "C",
    "default",
)


def _recordings(root: str, n: int, frames: int) -> None:
    from fmcwtrack import sim
    from fmcwtrack.sim.output import write_run

    for i in range(n):
        scene = SCENES[i % len(SCENES)]
        scen = sim.load_scenario(scene).with_(frames=frames)
        write_run(
            sim.simulate_points(scen, seed=1 + i // len(SCENES)),
            os.path.join(root, f"{scene}-{i:02d}"),
            "points",
        )


def _timed_batch(client, units, repeat) -> list[float]:
    from fmcwtrack.scale import engine

    times = []
    for _ in range(repeat):
        parts = tempfile.mkdtemp(prefix="bench-scale-parts-")
        try:
            t0 = time.perf_counter()
            engine.run_units(client, units, parts, progress=False)
            times.append((time.perf_counter() - t0) * 1e3)
        finally:
            shutil.rmtree(parts, ignore_errors=True)
    return times


def _stat(times):
    return {"median_ms": statistics.median(times), "min_ms": min(times), "n": len(times)}


def main() -> int:
    from fmcwtrack.scale import discover, engine

    args = parser(__doc__).parse_args()
    n, frames, repeat = (8, 20, 1) if args.quick else (24, 120, 3)
    root = tempfile.mkdtemp(prefix="bench-scale-recs-")
    try:
        _recordings(root, n, frames)
        recs = discover([root])
        units = engine.make_units(recs, [("default", {}, {})], 2.0)
        direct = _timed_batch(None, units[:2], 1)  # warm the imports of this process
        direct = _timed_batch(None, units, repeat)
        by_workers = {}
        for w in (1, 2):
            client = engine.open_client(workers=w, quiet=True)
            try:
                _timed_batch(client, units[: 2 * w], 1)  # every worker imports once, untimed
                by_workers[w] = _timed_batch(client, units, repeat)
            finally:
                engine.close_client(client)
    finally:
        shutil.rmtree(root, ignore_errors=True)
    one, two, here = _stat(by_workers[1]), _stat(by_workers[2]), _stat(direct)
    speedup = one["median_ms"] / two["median_ms"]
    per = {
        k: {"median_ms": v["median_ms"] / n, "min_ms": v["min_ms"] / n}
        for k, v in (("one", one), ("here", here))
    }
    desc = f"{n} recordings x {frames} frames"
    rows = [
        row(
            "batch, 2 workers vs 1",
            desc,
            two,
            "same batch on 1 worker",
            one,
            goal=">= 1.7x",
            met=speedup >= 1.7,
            note=f"(ms per batch; {os.cpu_count()} cores)",
        ),
        row(
            "batch unit vs direct call",
            "one recording",
            per["one"],
            "run_task in this process",
            per["here"],
            note="(ms per recording on 1 worker; ratio < 1 is the batch's overhead per unit)",
        ),
    ]
    emit(rows, args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
