"""Streaming CSV output of a live run (bounded memory) and the CSV rounding of live values."""

from __future__ import annotations

import contextlib
import os

import numpy as np

from ..io import schema
from ..io.atomic import atomic_write
from ..io.csv import format_rows


def quantize_rows(rows: np.ndarray) -> np.ndarray:
    """The rows as the CSV holds them: float fields rounded to 9 significant digits (the CSV
    writer's ``{:.9g}``), so a value read back from the CSV is bit-identical."""
    if rows.size == 0:
        return rows
    out = rows.copy()
    for name in rows.dtype.names:
        if rows.dtype[name].kind == "f":
            out[name] = np.char.mod("%.9g", rows[name]).astype(np.float64)
    return out


class CsvWriters:
    """Writes detections and/or tracks rows frame by frame; each file appears (atomically)
    only when ``close()`` succeeds. ``close(keep=False)`` leaves nothing."""

    def __init__(self, detections_path=None, tracks_path=None):
        self._stack = contextlib.ExitStack()
        self._files = {}
        for key, path, columns in (
            ("det", detections_path, schema.DETECTIONS_COLUMNS),
            ("trk", tracks_path, schema.TRACKS_COLUMNS),
        ):
            if path is None:
                continue
            f = self._stack.enter_context(atomic_write(os.fspath(path), "w", newline=""))
            f.write(",".join(columns) + "\n")
            self._files[key] = (f, columns)

    def write(self, detections: np.ndarray, tracks: np.ndarray) -> None:
        for key, rows in (("det", detections), ("trk", tracks)):
            if key in self._files and rows.size:
                f, columns = self._files[key]
                f.writelines(line + "\n" for line in format_rows(rows, columns))

    def close(self, keep: bool = True) -> None:
        if keep:
            self._stack.close()
        else:
            self._stack.__exit__(KeyboardInterrupt, KeyboardInterrupt(), None)
