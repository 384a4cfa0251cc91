"""One unit of batch work: one recording × one configuration, run as a user would run it.

The unit runs the package's own commands in-process, in a private scratch folder:
``detect`` (raw capture) or ``import`` (TI logs) to a detections file, then ``track`` with the
configuration's parameter file, then ``evaluate`` when the recording has truth. Their one-line
errors become the row's ``error``; nothing a recording does stops the batch. The row holds every
metric ``evaluate`` computes (with truth) or the counts (tracks, ids, coverage) without it, and,
when asked, the tracks file's bytes, so a worker needs no write access to the output folder.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import os
import shutil
import tempfile
import time
import zlib
from typing import Any

from ..metrics.evaluate import METRIC_KEYS as METRICS

#: Every row has the METRICS columns (None without truth or when the run failed) and these.
COUNTS = ("frames", "detections", "tracks", "track_rows", "coverage")


_PARSER = None


def _cli(argv: list[str]) -> tuple[int, str]:
    """Runs ``fmcwtrack ARGV`` in this process; (exit code, its last stderr line)."""
    from ..cli import build_parser, main

    global _PARSER
    if _PARSER is None:  # one parser per worker process: building it costs more than a run
        _PARSER = build_parser()
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = main(argv, _PARSER)
        except SystemExit as e:  # argparse usage errors
            rc = int(e.code or 0) if not isinstance(e.code, str) else 2
    lines = [ln for ln in err.getvalue().splitlines() if ln.strip()]
    last = lines[-1] if lines else ""
    return rc, last.removeprefix("fmcwtrack: error: ").strip()


def _materialise(task: dict, scratch: str) -> dict:
    """The recording's paths; with data sent in the task, written into ``scratch`` first."""
    rec = dict(task["recording"])
    for role, blob in (task.get("payload") or {}).items():
        name = os.path.basename(rec[role]) or role
        path = os.path.join(scratch, f"in-{role}-{name}")
        with open(path, "wb") as f:
            f.write(zlib.decompress(blob))
        rec[role] = path
    return rec


def _detections(rec: dict, params: str, scratch: str) -> tuple[str, str | None]:
    """(detections path, error) for the recording's kind."""
    kind, path = rec["kind"], rec["path"]
    if kind in ("detections", "mcap"):
        return path, None
    if kind == "capture":
        det = os.path.join(scratch, "detections.csv")
        argv = ["detect", path, "--cfg", rec["cfg"], "--params", params, "-o", det]
        if rec.get("board"):
            argv += ["--board", rec["board"]]
        rc, err = _cli(argv)
        return det, (None if rc == 0 else f"detect: {err}")
    if kind in ("ti-pc3", "ti-tlv"):
        folder = os.path.join(scratch, "import")
        argv = ["import", kind, path, "-o", folder]
        if kind == "ti-tlv" and rec.get("cfg"):
            argv += ["--cfg", rec["cfg"]]
        rc, err = _cli(argv)
        return os.path.join(folder, "detections.csv"), (None if rc == 0 else f"import: {err}")
    return path, f"unknown recording kind {kind!r}"


def _counts(det_path: str, tracks_path: str) -> dict[str, Any]:
    import numpy as np

    from ..io import csv as fcsv

    out: dict[str, Any] = {}
    if det_path.lower().endswith(".csv"):
        dets = fcsv.read_detections(det_path)
        det_frames = np.unique(dets["frame"])
        out["detections"] = int(dets.size)
    else:
        det_frames = None
        out["detections"] = None
    tracks = fcsv.read_tracks(tracks_path)
    out["tracks"] = int(np.unique(tracks["track_id"]).size) if tracks.size else 0
    out["track_rows"] = int(tracks.size)
    covered = np.unique(tracks["frame"]) if tracks.size else np.zeros(0, np.int64)
    frames = det_frames if det_frames is not None else covered
    out["frames"] = int(frames.size)
    out["coverage"] = float(np.isin(frames, covered).mean()) if frames.size else None
    return out


def _clean(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def run_task(task: dict) -> dict:
    """Runs one recording × configuration; always returns a row (``error`` set on failure)."""
    t0 = time.perf_counter()
    rec = task["recording"]
    row: dict[str, Any] = {
        "key": task["key"],
        "recording": rec["name"],
        "config": task["config"],
        "tags": " ".join(rec.get("tags") or ()),
        "kind": rec["kind"],
        "recording_hash": task["recording_hash"],
        "params_hash": task["params_hash"],
        "error": None,
    }
    row.update({k: None for k in COUNTS + METRICS})
    row.update({f"param.{k}": v for k, v in (task.get("overrides") or {}).items()})
    scratch = tempfile.mkdtemp(prefix="fmcwtrack-batch-", dir=task.get("scratch_dir"))
    try:
        rec = _materialise(task, scratch)
        params = os.path.join(scratch, "params.toml")
        with open(params, "w", encoding="utf-8") as f:
            f.write(task["params_toml"])
        det, err = _detections(rec, params, scratch)
        if err is None:
            tracks = os.path.join(scratch, "tracks.csv")
            argv = ["track", det, "--params", params, "-o", tracks]
            if rec.get("ego"):
                argv += ["--ego", rec["ego"]]
            rc, msg = _cli(argv)
            err = None if rc == 0 else f"track: {msg}"
        if err is None:
            row.update(_counts(det, tracks))
            if rec.get("truth"):
                mjson = os.path.join(scratch, "metrics.json")
                argv = ["evaluate", "--tracks", tracks, "--truth", rec["truth"], "--json", mjson]
                argv += ["--gate", repr(float(task.get("gate", 2.0)))]
                if det.lower().endswith(".csv"):  # every frame of the run is scored
                    argv += ["--detections", det]
                rc, msg = _cli(argv)
                if rc == 0:
                    with open(mjson, encoding="utf-8") as f:
                        metrics = json.load(f)
                    row.update({k: _clean(metrics.get(k)) for k in METRICS})
                else:
                    err = f"evaluate: {msg}"
            if task.get("return_tracks"):
                with open(tracks, "rb") as f:
                    row["_tracks_csv"] = zlib.compress(f.read())
        row["error"] = err
    except Exception as e:  # a bad recording gives a row, never a stopped batch
        row["error"] = f"{type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}"
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    row["seconds"] = round(time.perf_counter() - t0, 4)
    return row
