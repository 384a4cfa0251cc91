"""Running units of work on Dask, with part files for resumption and one merged table.

- :func:`open_client`: an embedded ``LocalCluster`` (one single-threaded worker process per
  core) or an existing scheduler (``tcp://host:8786``); the same code path follows either way.
  Worker *processes*, not threads: the units run the command-line layer, which writes to
  ``sys.stdout``/``sys.stderr`` (captured per unit) and is not thread-safe, even though the C++
  core releases the GIL.
- :func:`run_units`: submits every unit not already done (its part file exists), with Dask
  retries; a dead worker's units are rescheduled by the scheduler. Each finished row is written
  at once as ``parts/<key>.json`` (atomically), so an interrupted run loses at most the rows in
  flight, and a re-run skips the rest.
- :func:`write_table`: merges the rows, in input order, into ``<name>.parquet`` and a CSV twin,
  each written atomically. A key is recording hash × params hash, so no row is lost or
  duplicated whatever was retried.
"""

from __future__ import annotations

import csv
import json
import logging
import os
import sys
import zlib
from collections.abc import Callable

from ..errors import FmcwtrackError
from ..io.atomic import atomic_write
from .recordings import Recording
from .space import params_digest, to_toml
from .task import run_task

#: Columns first in every table, in this order; the rest follow sorted.
LEAD = ("recording", "config", "tags", "kind", "error")


def open_client(scheduler: str | None = None, workers: int | None = None, quiet: bool = False):
    """A ``distributed.Client``: to ``scheduler`` when given, else to a new LocalCluster."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:  # pragma: no cover - an extra
        raise FmcwtrackError(
            "batch work needs dask.distributed: pip install 'fmcwtrack[scale]'"
        ) from None
    if scheduler:
        try:
            client = Client(scheduler, timeout="15s")
        except (OSError, TimeoutError) as e:
            raise FmcwtrackError(f"cannot reach the Dask scheduler {scheduler}: {e}") from None
    else:
        n = workers if workers is not None else (os.cpu_count() or 1)
        if n < 1:
            raise FmcwtrackError(f"--workers must be >= 1, got {n}")
        cluster = LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            dashboard_address="127.0.0.1:0",
            silence_logs=logging.ERROR,
        )
        client = Client(cluster)
    if not quiet:
        link = getattr(client, "dashboard_link", None)
        n_workers = len(client.scheduler_info().get("workers", {}))
        sys.stderr.write(
            f"fmcwtrack: Dask {'scheduler ' + scheduler if scheduler else 'LocalCluster'}, "
            f"{n_workers} workers" + (f", dashboard {link}" if link else "") + "\n"
        )
    return client


def close_client(client) -> None:
    cluster = getattr(client, "cluster", None)
    client.close()
    if cluster is not None:
        cluster.close()


def make_units(
    recordings: list[Recording],
    configs: list[tuple[str, dict, dict]],
    gate: float = 2.0,
    return_tracks: bool = False,
    send_data: bool = False,
) -> list[dict]:
    """One unit per (configuration, recording): configs are (name, table, overrides)."""
    rec_hash = {r.name: r.digest() for r in recordings}
    units = []
    for cname, table, overrides in configs:
        phash = params_digest({"params": table, "gate": gate})
        text = to_toml(table, f"configuration {cname}")
        for r in recordings:
            payload = None
            if send_data:
                payload = {}
                for role in ("path", "cfg", "ego", "truth"):
                    p = getattr(r, role)
                    if p:
                        with open(p, "rb") as f:
                            payload[role] = zlib.compress(f.read())
            units.append(
                {
                    "key": f"{rec_hash[r.name]}-{phash}",
                    "recording": {
                        "name": r.name,
                        "path": r.path,
                        "kind": r.kind,
                        "cfg": r.cfg,
                        "board": r.board,
                        "ego": r.ego,
                        "truth": r.truth,
                        "tags": list(r.tags),
                    },
                    "config": cname,
                    "overrides": overrides,
                    "params_toml": text,
                    "recording_hash": rec_hash[r.name],
                    "params_hash": phash,
                    "gate": gate,
                    "return_tracks": return_tracks,
                    "payload": payload,
                }
            )
    return units


def _part_path(parts: str, key: str) -> str:
    return os.path.join(parts, f"{key}.json")


def load_part(parts: str, key: str) -> dict | None:
    try:
        with open(_part_path(parts, key), encoding="utf-8") as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def _save(parts: str, row: dict, tracks_dir: str | None) -> dict:
    blob = row.pop("_tracks_csv", None)
    if blob is not None and tracks_dir is not None:
        path = os.path.join(tracks_dir, f"{row['recording']}.csv")
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with atomic_write(path, "wb") as f:
            f.write(zlib.decompress(blob))
    with atomic_write(_part_path(parts, row["key"])) as f:
        json.dump(row, f, sort_keys=True)
    return row


def run_units(
    client,
    units: list[dict],
    parts: str,
    tracks_dir: str | None = None,
    progress: bool = True,
    retries: int = 2,
    on_row: Callable[[dict], None] | None = None,
    desc: str = "recordings",
) -> tuple[list[dict], int]:
    """Every unit's row in input order, and how many were skipped as already done.

    ``client`` None runs the units here, one after the other (the serial reference)."""
    os.makedirs(parts, exist_ok=True)
    done: dict[str, dict] = {}
    todo = []
    for u in units:
        row = load_part(parts, u["key"])
        if row is not None and (
            tracks_dir is None or not u["return_tracks"] or _has_tracks(tracks_dir, row)
        ):
            done[u["key"]] = row
        else:
            todo.append(u)
    skipped = len(done)
    from tqdm import tqdm

    bar = tqdm(
        total=len(todo),
        desc=desc,
        unit="run",
        file=sys.stderr,
        disable=not (progress and sys.stderr.isatty()),
    )
    try:
        if client is None:
            for u in todo:
                row = _save(parts, run_task(u), tracks_dir)
                done[row["key"]] = row
                bar.update(1)
                if on_row:
                    on_row(row)
        elif todo:
            from distributed import as_completed

            futures = client.map(
                run_task,
                todo,
                key=[f"fmcwtrack-unit-{u['key']}" for u in todo],
                retries=retries,
                pure=False,
            )
            by_key = {f.key: u for f, u in zip(futures, todo, strict=True)}
            try:
                for fut in as_completed(futures):
                    try:
                        row = fut.result()
                    except Exception as e:  # the unit could not run at all (e.g. killed workers)
                        u = by_key[fut.key]
                        row = _failed_row(u, f"{type(e).__name__}: {e}")
                    row = _save(parts, row, tracks_dir)
                    done[row["key"]] = row
                    bar.update(1)
                    if on_row:
                        on_row(row)
            finally:
                for f in futures:
                    f.cancel()
    finally:
        bar.close()
    # A unit whose parameters equal another's shares its row, under its own config name.
    return [{**done[u["key"]], "config": u["config"]} for u in units], skipped


def _has_tracks(tracks_dir: str, row: dict) -> bool:
    return row.get("error") is not None or os.path.isfile(
        os.path.join(tracks_dir, f"{row['recording']}.csv")
    )


def _failed_row(unit: dict, message: str) -> dict:
    rec = unit["recording"]
    return {
        "key": unit["key"],
        "recording": rec["name"],
        "config": unit["config"],
        "tags": " ".join(rec.get("tags") or ()),
        "kind": rec["kind"],
        "recording_hash": unit["recording_hash"],
        "params_hash": unit["params_hash"],
        "error": message.splitlines()[0] if message else "failed",
        **{f"param.{k}": v for k, v in (unit.get("overrides") or {}).items()},
    }


def columns(rows: list[dict]) -> list[str]:
    keys = set().union(*(r.keys() for r in rows)) if rows else set(LEAD)
    params = sorted(k for k in keys if k.startswith("param."))
    rest = sorted(k for k in keys if k not in LEAD and not k.startswith("param."))
    return list(LEAD) + params + rest


def write_table(rows: list[dict], base: str) -> tuple[str, str]:
    """``base.parquet`` and ``base.csv`` (both atomic), results columns first; their paths."""
    return write_table_rows(rows, base, columns(rows))


def write_table_rows(rows: list[dict], base: str, cols: list[str] | None = None) -> tuple[str, str]:
    """Any rows as ``base.parquet`` and ``base.csv`` (both atomic); returns their paths."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    if cols is None:
        cols = list(dict.fromkeys(k for r in rows for k in r))
    data = {c: [r.get(c) for r in rows] for c in cols}
    table = pa.table({c: pa.array(v) for c, v in data.items()})
    pq_path, csv_path = f"{base}.parquet", f"{base}.csv"
    with atomic_write(pq_path, "wb") as f:
        pq.write_table(table, f)
    with atomic_write(csv_path, newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for r in rows:
            w.writerow(["" if r.get(c) is None else r.get(c) for c in cols])
    return pq_path, csv_path


def read_table(path: str) -> list[dict]:
    """The rows of a results table (Parquet, or its CSV twin)."""
    if path.lower().endswith(".parquet"):
        import pyarrow.parquet as pq

        try:
            return pq.read_table(path).to_pylist()
        except (OSError, ValueError) as e:
            raise FmcwtrackError(f"{path}: not a results table: {e}") from None
    with open(path, newline="", encoding="utf-8") as f:
        out = []
        for r in csv.DictReader(f):
            out.append({k: _number(v) for k, v in r.items()})
        return out


def _number(v: str):
    if v == "":
        return None
    for conv in (int, float):
        try:
            return conv(v)
        except ValueError:
            pass
    return v
