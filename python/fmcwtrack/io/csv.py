"""Readers and writers for the CSV interchange schemas (see ``fmcwtrack.io.schema``).

Readers return structured numpy arrays with exactly the schema's dtype. They check the header
and every value: a missing column, a non-numeric value or a NaN/Inf in a required field raises
``FmcwtrackError`` naming the file, the line and the column. Extra columns are ignored. Writers
are atomic (temp file, then rename), so a failed write leaves nothing half-written.

Every reader takes ``skip_bad_rows``: with it, a row with a bad value (short, non-numeric,
non-finite, not an integer, empty, an unknown status) is skipped instead of raising, and the
reader returns ``(array, SkippedRows(count, first))``, ``first`` being the message of the first
skipped row (None when nothing was skipped). A bad header or a file that is not text is still an
error.
"""

from __future__ import annotations

import csv
import io
import math
import os
from typing import NamedTuple

import numpy as np

from ..errors import FmcwtrackError
from . import schema
from .atomic import atomic_write

# Columns that may be absent on input, with how they are filled.
_OPTIONAL = {
    "detections": {"x", "y", "range", "azimuth"},  # one of the pairs (x, y), (range, azimuth)
    "truth": {"world_x", "world_y"},  # default: the radar-frame x, y
    "tracks": {"world_x", "world_y", "motion"},  # motion default: from moving
    "ego": {"yaw_rate"},  # default 0
}


class SkippedRows(NamedTuple):
    """What a reader with ``skip_bad_rows=True`` left out."""

    count: int
    first: str | None  # the error message of the first skipped row


def _read(path, columns, kind, dtype, skip_bad_rows=False):
    path = os.fspath(path)
    try:
        # Undecodable bytes become lone surrogates: the row and column holding them are then
        # reported (a number does not parse, a text field is rejected) instead of "line 1".
        # utf-8-sig: a byte-order mark (Excel's "CSV UTF-8") is skipped.
        f = open(path, newline="", encoding="utf-8-sig", errors="surrogateescape")
    except OSError as e:
        raise FmcwtrackError(f"{path}: cannot open: {e.strerror or e}") from None
    with f:
        reader = csv.reader(f)
        try:
            header = next(reader)
        except StopIteration:
            raise FmcwtrackError(f"{path}: empty file, expected a header row") from None
        except (csv.Error, UnicodeDecodeError) as e:
            raise FmcwtrackError(f"{path}: line 1: not a CSV file ({e})") from None
        header = [h.strip() for h in header]
        index = {}
        for i, name in enumerate(header):  # column names match case-insensitively
            index.setdefault(name.lower(), i)
        optional = _OPTIONAL.get(kind, set())
        missing = [c for c in columns if c not in index and c not in optional]
        if missing:
            if len(header) == 1 and header[0].count(";") >= 1:
                raise FmcwtrackError(
                    f"{path}: line 1: the file looks semicolon-separated; fmcwtrack reads "
                    f"comma-separated CSV (header: {_printable(header)[:80]})"
                )
            raise FmcwtrackError(
                f"{path}: missing column '{missing[0]}' (header has: {_printable(header)})"
            )
        present = [c for c in columns if c in index]
        rest = f.read()
    fast = _read_fast(rest, present, index, dtype)
    if fast is not None:
        return fast, set(present), path, SkippedRows(0, None)
    # The exact row-by-row reader: every error names its line and column.
    rows = []
    line = 1
    skipped, first = 0, None
    try:
        for line, row in enumerate(csv.reader(io.StringIO(rest)), start=2):
            if not row or (len(row) == 1 and not row[0].strip()):
                continue
            try:
                rows.append(_parse_row(row, present, index, dtype, path, line))
            except FmcwtrackError as e:
                if not skip_bad_rows:
                    raise
                skipped += 1
                first = first or str(e)
    except (csv.Error, UnicodeDecodeError) as e:
        raise FmcwtrackError(f"{path}: line {line + 1}: not valid CSV ({e})") from None

    out = np.zeros(len(rows), dtype=dtype)
    if rows:
        sub = np.array(rows, dtype=[(c, dtype[c]) for c in present])
        for c in present:
            out[c] = sub[c]
    return out, set(present), path, SkippedRows(skipped, first)


def _read_fast(text, present, index, dtype):
    """The whole body parsed by numpy when every row is plainly valid, else None.

    Valid means what the row-by-row reader accepts without an error: no quoting, every used
    column present on every row, integers as integers, finite floats within float32, known
    statuses. Anything else returns None and the exact reader runs, so the result is the same
    array and a bad file still gets its message naming the line and column."""
    if not text.strip():
        return np.zeros(0, dtype=dtype)
    if '"' in text or "\r" in text.replace("\r\n", ""):
        return None
    if not present:
        return None
    kinds = {"i": np.int64, "U": "U64"}
    parse_dtype = [(c, kinds.get(dtype[c].kind, np.float64)) for c in present]
    try:
        body = np.loadtxt(
            io.StringIO(text), delimiter=",", usecols=[index[c] for c in present],
            dtype=parse_dtype, comments=None, ndmin=1,
        )  # fmt: skip
    except (ValueError, OverflowError, IndexError, TypeError):
        return None
    for c in present:
        col = body[c]
        kind = dtype[c].kind
        if kind == "f" and not (np.isfinite(col).all() and (np.abs(col) <= _FLOAT32_MAX).all()):
            return None
        if kind == "U":
            if c == "status" and not np.isin(col, schema.TRACK_STATUSES).all():
                return None
            if c == "motion" and not np.isin(col, schema.TRACK_MOTIONS).all():
                return None
            if not all(v and v.isprintable() and v == v.strip() for v in col.tolist()):
                return None
    out = np.zeros(len(body), dtype=dtype)
    for c in present:
        out[c] = body[c]
    return out


def _parse_row(row, present, index, dtype, path, line):
    values = []
    for c in present:
        i = index[c]
        if i >= len(row):
            raise FmcwtrackError(f"{path}: line {line}: column '{c}' is missing (short row)")
        values.append(_parse(row[i].strip(), dtype[c], path, line, c))
    return tuple(values)


def _printable(header) -> str:
    """The header names for a one-line message (control characters escaped)."""
    text = ", ".join(header)
    if not text:
        return "nothing"
    return text if text.isprintable() else text.encode("unicode_escape").decode("ascii")


def _parse(text, dt, path, line, column):
    if dt.kind == "U":
        if not text:
            raise FmcwtrackError(f"{path}: line {line}: column '{column}' is empty")
        if not text.isprintable():  # control characters, or bytes that were not UTF-8
            raise FmcwtrackError(
                f"{path}: line {line}: column '{column}': not printable UTF-8 text: {text!r}"
            )
        if column == "status" and text not in schema.TRACK_STATUSES:
            raise FmcwtrackError(
                f"{path}: line {line}: column 'status': {text!r} is not one of "
                f"{', '.join(schema.TRACK_STATUSES)}"
            )
        if column == "motion" and text not in schema.TRACK_MOTIONS:
            raise FmcwtrackError(
                f"{path}: line {line}: column 'motion': {text!r} is not one of "
                f"{', '.join(schema.TRACK_MOTIONS)}"
            )
        return text
    if dt.kind == "i":
        try:
            v = int(text)  # exact, beyond 2**53 as well
        except ValueError:
            v = None
        if v is not None:
            return _in_int64(v, text, path, line, column)
    try:
        v = float(text)
    except ValueError:
        raise FmcwtrackError(
            f"{path}: line {line}: column '{column}': not a number: {text!r}"
        ) from None
    if not math.isfinite(v):
        raise FmcwtrackError(f"{path}: line {line}: column '{column}': non-finite value {text!r}")
    if dt.kind == "i":
        if v != int(v):
            raise FmcwtrackError(
                f"{path}: line {line}: column '{column}': not an integer: {text!r}"
            )
        return _in_int64(int(v), text, path, line, column)
    if abs(v) > _FLOAT32_MAX:
        raise FmcwtrackError(
            f"{path}: line {line}: column '{column}': non-finite value in float32 {text!r} "
            f"(the pipeline computes in float32: |value| must be <= 3.4e38)"
        )
    return v


_FLOAT32_MAX = float(np.finfo(np.float32).max)
_INT64 = (-(2**63), 2**63 - 1)


def _in_int64(v, text, path, line, column):
    if not _INT64[0] <= v <= _INT64[1]:
        raise FmcwtrackError(
            f"{path}: line {line}: column '{column}': {text!r} is out of range for a 64-bit integer"
        )
    return v


def _result(out, skipped, skip_bad_rows):
    return (out, skipped) if skip_bad_rows else out


def _has_column(path, name: str) -> bool:
    try:
        with open(path, newline="", encoding="utf-8", errors="replace") as f:
            header = next(csv.reader(f), [])
    except (OSError, csv.Error):
        return False  # _read reports it
    return name in (h.strip() for h in header)


def read_detections(path, skip_bad_rows: bool = False):
    """detections.csv -> array of ``schema.DETECTIONS_DTYPE`` (``DETECTIONS_Z_DTYPE`` when the file
    has the optional ``z`` column); derives (x, y) or (range, azimuth).
    With ``skip_bad_rows``: ``(array, SkippedRows)``."""
    cols, dt = schema.DETECTIONS_COLUMNS, schema.DETECTIONS_DTYPE
    if _has_column(path, "z"):
        cols, dt = schema.DETECTIONS_Z_COLUMNS, schema.DETECTIONS_Z_DTYPE
    out, present, path, skipped = _read(path, cols, "detections", dt, skip_bad_rows)
    has_xy = {"x", "y"} <= present
    has_polar = {"range", "azimuth"} <= present
    if not has_xy and not has_polar:
        raise FmcwtrackError(f"{path}: needs columns x and y, or range and azimuth")
    if not has_xy:
        out["x"] = out["range"] * np.sin(out["azimuth"])
        out["y"] = out["range"] * np.cos(out["azimuth"])
    if not has_polar:
        out["range"] = np.hypot(out["x"], out["y"])
        out["azimuth"] = np.arctan2(out["x"], out["y"])
    _check_frames(out, path)
    return _result(out, skipped, skip_bad_rows)


def read_ego(path, skip_bad_rows: bool = False):
    """ego.csv -> array of ``schema.EGO_DTYPE`` (with ``skip_bad_rows``: ``(array, SkippedRows)``)."""
    out, present, path, skipped = _read(
        path, schema.EGO_COLUMNS, "ego", schema.EGO_DTYPE, skip_bad_rows
    )
    _check_frames(out, path)
    return _result(out, skipped, skip_bad_rows)


def read_truth(path, skip_bad_rows: bool = False):
    """truth.csv -> array of ``schema.TRUTH_DTYPE`` (with ``skip_bad_rows``: ``(array, SkippedRows)``)."""
    out, present, path, skipped = _read(
        path, schema.TRUTH_COLUMNS, "truth", schema.TRUTH_DTYPE, skip_bad_rows
    )
    _default_world(out, present)
    _check_frames(out, path)
    return _result(out, skipped, skip_bad_rows)


def read_tracks(path, skip_bad_rows: bool = False):
    """tracks.csv -> array of ``schema.TRACKS_DTYPE`` (with ``skip_bad_rows``: ``(array, SkippedRows)``)."""
    out, present, path, skipped = _read(
        path, schema.TRACKS_COLUMNS, "tracks", schema.TRACKS_DTYPE, skip_bad_rows
    )
    _default_world(out, present)
    if "motion" not in present:  # a file written without motion states: moving or static
        out["motion"] = np.where(out["moving"] != 0, "moving", "static")
    _check_frames(out, path)
    return _result(out, skipped, skip_bad_rows)


def _default_world(out, present):
    if "world_x" not in present:
        out["world_x"] = out["x"]
    if "world_y" not in present:
        out["world_y"] = out["y"]


def _check_frames(out, path):
    if out.size and (np.diff(out["frame"]) < 0).any():
        i = int(np.flatnonzero(np.diff(out["frame"]) < 0)[0]) + 1
        raise FmcwtrackError(f"{path}: row {i + 1}: column 'frame': frames must not decrease")
    if out.size and (out["frame"] < 0).any():
        raise FmcwtrackError(f"{path}: column 'frame': negative frame number")
    if out.size > 1:
        same = out["frame"][1:] == out["frame"][:-1]
        t = out["time"]
        tol = 1e-9 * np.maximum(1.0, np.abs(t[:-1]))
        bad = np.flatnonzero(same & (np.abs(t[1:] - t[:-1]) > tol))
        if bad.size:
            i = int(bad[0]) + 1
            raise FmcwtrackError(
                f"{path}: row {i + 1}: column 'time': {t[i]:.9g} conflicts with {t[i - 1]:.9g} "
                f"of the rows before it in frame {int(out['frame'][i])} (one time per frame)"
            )


def _write(path, arr, columns):
    arr = np.asarray(arr)
    names = arr.dtype.names or ()
    missing = [c for c in columns if c not in names]
    if missing:
        raise FmcwtrackError(f"{path}: cannot write: array lacks field '{missing[0]}'")
    with atomic_write(path, "w", newline="") as f:
        f.write(",".join(columns) + "\n")
        for line in format_rows(arr, columns):
            f.write(line + "\n")


def format_rows(arr, columns):
    """The CSV lines (without newline) of ``arr``'s rows: integers as integers, strings as they
    are, floats with 9 significant digits."""
    formats = []
    for c in columns:
        kind = arr.dtype[c].kind
        formats.append("{:d}" if kind in "iub" else "{}" if kind == "U" else "{:.9g}")
    cols = [arr[c].tolist() for c in columns]
    for row in zip(*cols, strict=True):
        yield ",".join(fmt.format(v) for fmt, v in zip(formats, row, strict=True))


def write_detections(path, arr, with_z: bool | None = None) -> None:
    """Writes detections.csv; the ``z`` column only when ``with_z`` (default: when the array has
    a z field, i.e. it came from a board with an elevated row)."""
    arr = np.asarray(arr)
    if with_z is None:
        with_z = "z" in (arr.dtype.names or ())
    _write(path, arr, schema.DETECTIONS_Z_COLUMNS if with_z else schema.DETECTIONS_COLUMNS)


def write_ego(path, arr) -> None:
    _write(path, arr, schema.EGO_COLUMNS)


def write_truth(path, arr) -> None:
    _write(path, arr, schema.TRUTH_COLUMNS)


def write_tracks(path, arr) -> None:
    """Writes tracks.csv. Rows without a ``motion`` state (no such field, or empty) get the one
    their ``moving`` flag gives: moving or static."""
    arr = np.asarray(arr)
    names = arr.dtype.names or ()
    others = all(c in names for c in schema.TRACKS_COLUMNS if c != "motion")
    if others and ("motion" not in names or (arr["motion"] == "").any()):
        full = np.zeros(arr.shape, schema.TRACKS_DTYPE)
        for c in names:
            if c in full.dtype.names:
                full[c] = arr[c]
        empty = full["motion"] == ""
        full["motion"][empty] = np.where(full["moving"][empty] != 0, "moving", "static")
        arr = full
    _write(path, arr, schema.TRACKS_COLUMNS)


def frames_of(arr) -> list[tuple[int, float, np.ndarray]]:
    """Splits a frame-sorted array into [(frame, time, rows)]."""
    if arr.size == 0:
        return []
    cuts = np.flatnonzero(np.diff(arr["frame"])) + 1
    return [(int(p["frame"][0]), float(p["time"][0]), p) for p in np.split(arr, cuts)]
