"""Shared by the tools/bench/bench_*.py scripts: timing, environment, rows, table, JSON.

A row sets our implementation beside a reference measured in the same run on the same input:
``{"stage", "input", "ours_ms", "ours_min_ms", "reference", "ref_ms", "ratio", "goal", "met",
"note"}``; ``ratio`` = reference time / our time (higher is better for us).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time

# Use the in-tree package when a development build put the extension there (tools/dev-build);
# otherwise the installed package (tools/setup), never a source tree without its extension.
_REPO_PY = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python")
if any(
    n.startswith("_core.") and n.endswith((".so", ".pyd"))
    for n in os.listdir(os.path.join(_REPO_PY, "fmcwtrack"))
):
    sys.path.insert(0, os.path.abspath(_REPO_PY))

# One core for numpy/scipy/sklearn peers, set before they are imported.
for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")


def parser(description: str) -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=description)
    p.add_argument(
        "--quick", action="store_true", help="few repeats, small inputs: proves the suite runs"
    )
    p.add_argument("--json", metavar="OUT", help="write the rows as JSON")
    return p


def measure(fn, repeat: int = 20, warmup: int = 3, min_time_s: float = 0.0) -> dict:
    """Median and minimum wall time of ``fn()`` in ms."""
    for _ in range(warmup):
        fn()
    times = []
    start = time.perf_counter()
    while len(times) < repeat or (time.perf_counter() - start) < min_time_s:
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1e3)
        if len(times) > 10 * repeat:
            break
    return {"median_ms": statistics.median(times), "min_ms": min(times), "n": len(times)}


def row(stage, input_desc, ours, reference=None, ref=None, goal="", met=None, note=""):
    ratio = (ref["median_ms"] / ours["median_ms"]) if ref and ours["median_ms"] > 0 else None
    return {
        "stage": stage,
        "input": input_desc,
        "ours_ms": round(ours["median_ms"], 4),
        "ours_min_ms": round(ours["min_ms"], 4),
        "reference": reference or "",
        "ref_ms": round(ref["median_ms"], 4) if ref else None,
        "ratio": round(ratio, 2) if ratio else None,
        "goal": goal,
        "met": met,
        "note": note,
    }


def environment() -> dict:
    import numpy

    info = {
        "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, {platform.processor() or platform.platform()}",
        "python": sys.version.split()[0],
        "numpy": numpy.__version__,
        "threads": "1 (OMP_NUM_THREADS=1; our core is single-threaded)",
    }
    if hasattr(os, "getloadavg"):  # the machine's load when the rows were taken (shared cores)
        info["load_average"] = " ".join(f"{x:.2f}" for x in os.getloadavg())
    try:
        import fmcwtrack

        info["fmcwtrack"] = f"{fmcwtrack.__version__} ({fmcwtrack._core.fft_backend} FFT)"
    except ImportError:
        pass
    return info


def table(rows) -> str:
    head = ["stage", "input", "ours ms", "reference", "ref ms", "ratio", "goal", "met"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        met = "" if r.get("met") is None else ("yes" if r["met"] else "**no**")
        lines.append(
            "| "
            + " | ".join(
                [
                    r["stage"],
                    r["input"],
                    f"{r['ours_ms']:.3f}",
                    r.get("reference") or "",
                    "" if r.get("ref_ms") is None else f"{r['ref_ms']:.3f}",
                    "" if r.get("ratio") is None else f"{r['ratio']:.1f}x",
                    r.get("goal", ""),
                    met,
                ]
            )
            + " |"
        )
        if r.get("note"):
            lines[-1] += f" {r['note']}"
    return "\n".join(lines)


def emit(rows, args, extra: dict | None = None) -> None:
    print(table(rows))
    if hasattr(os, "getloadavg"):
        print("load average (1, 5, 15 min): " + " ".join(f"{x:.2f}" for x in os.getloadavg()))
    if args.json:
        data = {"environment": environment(), "rows": rows, **(extra or {})}
        tmp = args.json + ".tmp"
        with open(tmp, "w") as f:
            json.dump(data, f, indent=2)
        os.replace(tmp, args.json)
