"""TI IWR6843 3D people-counting recordings (Joybien "Batman" PC3/POS CSV files): point clouds,
TI's on-chip group tracker (gtrack) output and the point-to-track assignment.

File layout (one row per item, grouped by frame number; the header's names do not match):
column 1 wall-clock time, 2 frame number ``fN``, 3 row type, then values:

- ``v6`` point: 8 values, ``elevation, azimuth, range, doppler, snr, x, y, z`` (PC3_v2/v3) or
  ``elevation, azimuth, doppler, range, snr, x, y, z`` (POS). The order is detected per file by
  recomputing ``x = r cos(el) sin(az)``, ``y = r cos(el) cos(az)``, ``z = r sin(el)`` under both
  orders and keeping the one that matches the stored x, y, z.
- ``v7`` track: ``posX posY posZ velX velY velZ accX accY accZ ec0..ec15 g confidence tid``.
- ``v8`` assignment: ``"[id, ...]"``, the track id of each point of the *previous* frame
  (253 SNR too weak, 254 outside the boundary, 255 noise).

``load_pc3`` returns structured arrays; ``pc3_detections`` and ``pc3_tracks`` convert them to
our ``detections.csv`` / ``tracks.csv`` schemas (see ``docs/real_data.md`` for the mapping).
"""

from __future__ import annotations

import csv
import dataclasses
import datetime as _dt
import math
import os

import numpy as np

from ..errors import FmcwtrackError
from . import schema

ORDER_RANGE_DOPPLER = "range,doppler"  # PC3_v2 / PC3_v3
ORDER_DOPPLER_RANGE = "doppler,range"  # POS
ORDERS = (ORDER_RANGE_DOPPLER, ORDER_DOPPLER_RANGE)

#: v8 codes that are not track ids.
UNASSIGNED_CODES = {253: "snr_too_weak", 254: "outside_boundary", 255: "noise"}
NO_ASSOCIATION = -1  # no v8 list for this point (last frame, or a list of the wrong length)

POINT_DTYPE = np.dtype(
    [
        ("frame", np.int64),
        ("time", np.float64),
        ("elevation", np.float64),
        ("azimuth", np.float64),
        ("range", np.float64),
        ("doppler", np.float64),
        ("snr", np.float64),
        ("x", np.float64),
        ("y", np.float64),
        ("z", np.float64),
        ("track_id", np.int64),  # from v8: a gtrack id, 253/254/255, or -1 (unknown)
    ]
)

TRACK_DTYPE = np.dtype(
    [
        ("frame", np.int64),
        ("time", np.float64),
        ("tid", np.int64),
        ("pos", np.float64, (3,)),
        ("vel", np.float64, (3,)),
        ("acc", np.float64, (3,)),
        ("ec", np.float64, (16,)),  # 4x4 error covariance (range, azimuth, elevation, doppler)
        ("gating_gain", np.float64),
        ("confidence", np.float64),
    ]
)

FRAME_DTYPE = np.dtype(
    [
        ("frame", np.int64),
        ("time", np.float64),
        ("num_points", np.int64),
        ("num_tracks", np.int64),
        ("associated", np.bool_),  # the points of this frame have a v8 list of the right length
    ]
)


@dataclasses.dataclass
class Pc3Recording:
    path: str
    points: np.ndarray  # POINT_DTYPE, file order
    tracks: np.ndarray  # TRACK_DTYPE
    frames: np.ndarray  # FRAME_DTYPE, every frame number seen, file order
    column_order: str  # ORDER_RANGE_DOPPLER or ORDER_DOPPLER_RANGE
    order_errors: dict[str, float]  # max |xyz recomputed - xyz stored| (m) under each order
    order_ambiguous: bool  # both orders fit (e.g. no points): the default was kept
    start_time: _dt.datetime | None  # wall clock of the first frame


def _parse_time(text: str, where: str) -> _dt.datetime:
    try:
        return _dt.datetime.fromisoformat(text.strip())
    except ValueError:
        raise FmcwtrackError(f"{where}: column 1 (time): not a timestamp: {text!r}") from None


def _floats(row: list[str], start: int, count: int, where: str) -> list[float]:
    if len(row) < start + count:
        raise FmcwtrackError(
            f"{where}: {row[2]} row has {len(row)} columns, expected at least {start + count}"
        )
    out = []
    for j in range(start, start + count):
        try:
            v = float(row[j])
        except ValueError:
            raise FmcwtrackError(f"{where}: column {j + 1}: not a number: {row[j]!r}") from None
        if not math.isfinite(v):
            raise FmcwtrackError(f"{where}: column {j + 1}: non-finite value {row[j]!r}")
        out.append(v)
    return out


def _ids(text: str, where: str) -> list[int]:
    t = text.strip()
    if not (t.startswith("[") and t.endswith("]")):
        raise FmcwtrackError(f"{where}: column 4: v8 list must look like [id, ...], got {t[:40]!r}")
    body = t[1:-1].strip()
    if not body:
        return []
    try:
        return [int(v) for v in body.split(",")]
    except ValueError:
        raise FmcwtrackError(f"{where}: column 4: v8 list has a non-integer id") from None


def _geometry_error(vals: np.ndarray, order: str) -> float:
    el, az = vals[:, 0], vals[:, 1]
    r = vals[:, 2] if order == ORDER_RANGE_DOPPLER else vals[:, 3]
    pred = np.stack([r * np.cos(el) * np.sin(az), r * np.cos(el) * np.cos(az), r * np.sin(el)], 1)
    return float(np.max(np.abs(pred - vals[:, 5:8]))) if len(vals) else 0.0


def detect_column_order(values: np.ndarray, tolerance_m: float = 1e-3) -> tuple[str, dict, bool]:
    """Chooses the v6 column order whose (el, az, range) reproduces the stored x, y, z.

    ``values`` is ``(N, 8)`` of the raw v6 values. Returns (order, max error per order,
    ambiguous). Raises when neither order fits within ``tolerance_m``.
    """
    errors = {o: _geometry_error(values, o) for o in ORDERS}
    fits = [o for o in ORDERS if errors[o] <= tolerance_m]
    if not fits:
        raise FmcwtrackError(
            "v6 points: neither column order reproduces x, y, z from (elevation, azimuth, range) "
            f"(max error {errors[ORDER_RANGE_DOPPLER]:.3g} m as range,doppler; "
            f"{errors[ORDER_DOPPLER_RANGE]:.3g} m as doppler,range)"
        )
    if len(fits) == 2:
        return ORDER_RANGE_DOPPLER, errors, True
    return fits[0], errors, False


def load_pc3(path: str | os.PathLike, column_order: str | None = None) -> Pc3Recording:
    """Reads a people-counting CSV. ``column_order`` forces the v6 order (one of ``ORDERS``);
    by default it is detected from the geometry."""
    path = os.fspath(path)
    if column_order is not None and column_order not in ORDERS:
        raise FmcwtrackError(
            f"column_order must be one of {', '.join(ORDERS)}, got {column_order!r}"
        )
    try:
        f = open(path, newline="", encoding="utf-8")
    except OSError as e:
        raise FmcwtrackError(f"{path}: cannot open: {e.strerror or e}") from None
    frame_order: list[int] = []
    frame_time: dict[int, _dt.datetime] = {}
    point_rows: list[tuple[int, list[float]]] = []
    track_rows: list[tuple[int, list[float]]] = []
    assoc: dict[int, list[int]] = {}
    with f:
        reader = csv.reader(f)
        line = 0
        try:
            for line, row in enumerate(reader, start=1):
                if len(row) < 3 or row[2].strip() not in ("v6", "v7", "v8"):
                    if line > 1 and len(row) >= 3 and row[2].strip():
                        raise FmcwtrackError(
                            f"{path}: line {line}: column 3: unknown row type {row[2]!r} "
                            "(expected v6, v7 or v8)"
                        )
                    continue  # header, blank lines
                where = f"{path}: line {line}"
                kind = row[2].strip()
                try:
                    fn = int(row[1])
                except ValueError:
                    raise FmcwtrackError(
                        f"{where}: column 2 (frame): not an integer: {row[1]!r}"
                    ) from None
                if fn not in frame_time:
                    frame_order.append(fn)
                    frame_time[fn] = _parse_time(row[0], where)
                if kind == "v6":
                    point_rows.append((fn, _floats(row, 3, 8, where)))
                elif kind == "v7":
                    track_rows.append((fn, _floats(row, 3, 28, where)))
                else:
                    if len(row) < 4:
                        raise FmcwtrackError(f"{where}: v8 row has no id list")
                    assoc[fn] = _ids(row[3], where)
        except (csv.Error, UnicodeDecodeError) as e:
            raise FmcwtrackError(f"{path}: line {line + 1}: not valid CSV ({e})") from None
    if not frame_order:
        raise FmcwtrackError(f"{path}: no v6/v7/v8 rows: not a people-counting recording")
    if len(set(frame_order)) != len(frame_order) or any(
        b < a for a, b in zip(frame_order, frame_order[1:], strict=False)
    ):
        raise FmcwtrackError(f"{path}: frame numbers are not increasing")

    t0 = frame_time[frame_order[0]]
    rel = {fn: (frame_time[fn] - t0).total_seconds() for fn in frame_order}

    vals = np.array([v for _, v in point_rows], dtype=np.float64).reshape(-1, 8)
    try:
        order, errors, ambiguous = detect_column_order(vals)
    except FmcwtrackError as e:
        if column_order is None:
            raise FmcwtrackError(f"{path}: {e}") from None
        errors = {o: _geometry_error(vals, o) for o in ORDERS}
        order, ambiguous = column_order, False
    if column_order is not None:
        order = column_order

    pts = np.zeros(len(point_rows), dtype=POINT_DTYPE)
    pts["frame"] = [fn for fn, _ in point_rows]
    pts["time"] = [rel[fn] for fn, _ in point_rows]
    ri, di = (2, 3) if order == ORDER_RANGE_DOPPLER else (3, 2)
    for name, col in (("elevation", 0), ("azimuth", 1), ("range", ri), ("doppler", di)):
        pts[name] = vals[:, col]
    for name, col in (("snr", 4), ("x", 5), ("y", 6), ("z", 7)):
        pts[name] = vals[:, col]
    pts["track_id"] = NO_ASSOCIATION

    counts = {fn: 0 for fn in frame_order}
    for fn, _ in point_rows:
        counts[fn] += 1
    # v8 of frame k assigns the points of the frame before it (in file order).
    associated = dict.fromkeys(frame_order, False)
    starts = {}
    pos = 0
    for fn in frame_order:
        starts[fn] = pos
        pos += counts[fn]
    for prev, cur in zip(frame_order, frame_order[1:], strict=False):
        ids = assoc.get(cur)
        if ids is not None and len(ids) == counts[prev]:
            pts["track_id"][starts[prev] : starts[prev] + counts[prev]] = ids
            associated[prev] = True

    trk = np.zeros(len(track_rows), dtype=TRACK_DTYPE)
    if track_rows:
        tv = np.array([v for _, v in track_rows], dtype=np.float64)
        trk["frame"] = [fn for fn, _ in track_rows]
        trk["time"] = [rel[fn] for fn, _ in track_rows]
        trk["pos"], trk["vel"], trk["acc"] = tv[:, 0:3], tv[:, 3:6], tv[:, 6:9]
        trk["ec"] = tv[:, 9:25]
        trk["gating_gain"], trk["confidence"] = tv[:, 25], tv[:, 26]
        if np.any(tv[:, 27] != np.round(tv[:, 27])):
            raise FmcwtrackError(f"{path}: v7 column 31 (tid): not an integer track id")
        trk["tid"] = tv[:, 27].astype(np.int64)

    ntracks = {fn: 0 for fn in frame_order}
    for fn, _ in track_rows:
        ntracks[fn] += 1
    frames = np.zeros(len(frame_order), dtype=FRAME_DTYPE)
    frames["frame"] = frame_order
    frames["time"] = [rel[fn] for fn in frame_order]
    frames["num_points"] = [counts[fn] for fn in frame_order]
    frames["num_tracks"] = [ntracks[fn] for fn in frame_order]
    frames["associated"] = [associated[fn] for fn in frame_order]
    return Pc3Recording(path, pts, trk, frames, order, errors, ambiguous, t0)


def snr_to_db(snr: np.ndarray, scale: str = "linear") -> np.ndarray:
    """TI's point SNR -> dB. ``linear``: the value is a power ratio, ``10*log10(max(snr, 1))``
    (ratios <= 1, including the rare non-positive values, map to 0 dB); ``db``: passed through."""
    snr = np.asarray(snr, dtype=np.float64)
    if scale == "linear":
        return 10.0 * np.log10(np.maximum(snr, 1.0))
    if scale == "db":
        return snr.copy()
    raise FmcwtrackError(f"snr scale must be 'linear' or 'db', got {scale!r}")


def pc3_detections(
    rec: Pc3Recording,
    snr_scale: str = "linear",
    drop_outside_boundary: bool = False,
    drop_static: bool = False,
) -> np.ndarray:
    """The points as ``detections.csv`` rows: x, y as stored (the 3-D point projected on the
    ground plane; elevation dropped), range and azimuth of that 2-D point (so that
    x = range sin(azimuth), y = range cos(azimuth) hold), velocity = TI's radial (doppler)
    velocity, amplitude = SNR in dB (``snr_to_db``). ``drop_outside_boundary`` leaves out the
    points that TI's tracker labelled 254 (outside its scene boundary box): a region-of-interest
    filter taken from the vendor's scene configuration (points without a label are kept).
    ``drop_static`` leaves out the points with a Doppler of exactly 0 (the zero-Doppler bin:
    static reflectors, which some firmware versions stream with the moving points; gtrack never
    assigns one to a track in these recordings, see docs/real_data.md)."""
    p = rec.points
    if drop_outside_boundary:
        p = p[p["track_id"] != 254]
    if drop_static:
        p = p[p["doppler"] != 0]
    out = np.zeros(p.size, dtype=schema.DETECTIONS_DTYPE)
    out["frame"], out["time"] = p["frame"], p["time"]
    out["x"], out["y"] = p["x"], p["y"]
    out["range"] = np.hypot(p["x"], p["y"])
    out["azimuth"] = np.arctan2(p["x"], p["y"])
    out["velocity"] = p["doppler"]
    out["amplitude"] = snr_to_db(p["snr"], snr_scale)
    return out


def pc3_tracks(
    rec: Pc3Recording, moving_speed_m_per_s: float = 0.5, default_box_m: float = 0.5
) -> np.ndarray:
    """TI's gtrack output as ``tracks.csv`` rows: status ``confirmed`` (gtrack reports only
    its active tracks), moving = ground speed > ``moving_speed_m_per_s``, x, y, vx, vy from
    posX/Y, velX/Y, world = radar frame. The box is the bounding box of the points assigned to
    that track (v8 of the same frame, which lists the previous frame's points: the points gtrack
    used for this output) when there are at least two; otherwise a ``default_box_m`` square
    centred on the track."""
    return _tracks_and_box_mask(rec, moving_speed_m_per_s, default_box_m)[0]


def _tracks_and_box_mask(rec, moving_speed_m_per_s, default_box_m):
    t = rec.tracks
    from_points = np.zeros(t.size, dtype=bool)
    out = np.zeros(t.size, dtype=schema.TRACKS_DTYPE)
    out["frame"], out["time"], out["track_id"] = t["frame"], t["time"], t["tid"]
    out["status"] = "confirmed"
    out["x"], out["y"] = t["pos"][:, 0], t["pos"][:, 1]
    out["vx"], out["vy"] = t["vel"][:, 0], t["vel"][:, 1]
    out["moving"] = (np.hypot(out["vx"], out["vy"]) > moving_speed_m_per_s).astype(np.int64)
    out["motion"] = np.where(out["moving"] != 0, "moving", "static")
    out["world_x"], out["world_y"] = out["x"], out["y"]
    half = default_box_m / 2
    out["xmin"], out["xmax"] = out["x"] - half, out["x"] + half
    out["ymin"], out["ymax"] = out["y"] - half, out["y"] + half
    # Points assigned by the v8 list of frame k are those of the frame before k.
    fr = rec.frames["frame"]
    prev_of = dict(zip(fr[1:].tolist(), fr[:-1].tolist(), strict=False))
    p = rec.points
    by_frame = {}
    if p.size:
        cuts = np.flatnonzero(np.diff(p["frame"])) + 1
        for chunk in np.split(p, cuts):
            by_frame[int(chunk["frame"][0])] = chunk
    for i in range(t.size):
        prev = prev_of.get(int(t["frame"][i]))
        pts = by_frame.get(prev) if prev is not None else None
        if pts is None:
            continue
        m = pts["track_id"] == t["tid"][i]
        if m.sum() >= 2:
            out["xmin"][i], out["xmax"][i] = pts["x"][m].min(), pts["x"][m].max()
            out["ymin"][i], out["ymax"][i] = pts["y"][m].min(), pts["y"][m].max()
            from_points[i] = True
    return out, from_points


def summarize(rec: Pc3Recording) -> dict:
    """Counts a user (or the docs) wants to see about a recording."""
    fr = rec.frames
    n = rec.points.size
    tid = rec.points["track_id"]
    return {
        "frames": int(fr.size),
        "first_frame": int(fr["frame"][0]),
        "last_frame": int(fr["frame"][-1]),
        "missing_frame_numbers": int(fr["frame"][-1] - fr["frame"][0] + 1 - fr.size),
        "duration_s": float(fr["time"][-1]),
        "points": int(n),
        "points_per_frame_mean": float(fr["num_points"].mean()),
        "points_per_frame_max": int(fr["num_points"].max()),
        "column_order": rec.column_order,
        "order_errors_m": {k: float(v) for k, v in rec.order_errors.items()},
        "track_rows": int(rec.tracks.size),
        "track_boxes_from_points": int(_tracks_and_box_mask(rec, 0.5, 0.5)[1].sum()),
        "track_ids": sorted({int(v) for v in rec.tracks["tid"]}),
        "frames_with_tracks": int(np.count_nonzero(fr["num_tracks"])),
        "associated_frames": int(fr["associated"].sum()),
        "points_assigned_to_tracks": int(np.count_nonzero((tid >= 0) & (tid < 253))),
        "points_unassigned": {
            name: int(np.count_nonzero(tid == code)) for code, name in UNASSIGNED_CODES.items()
        },
    }


def import_pc3(
    path: str | os.PathLike,
    out_dir: str | os.PathLike,
    snr_scale: str = "linear",
    column_order: str | None = None,
    moving_speed_m_per_s: float = 0.5,
    default_box_m: float = 0.5,
    drop_outside_boundary: bool = False,
    drop_static: bool = False,
) -> dict:
    """Writes ``detections.csv`` and ``ti_tracks.csv`` into ``out_dir``; returns ``summarize``
    plus ``detections_written``."""
    from .csv import write_detections, write_tracks

    rec = load_pc3(path, column_order)
    det = pc3_detections(rec, snr_scale, drop_outside_boundary, drop_static)
    os.makedirs(out_dir, exist_ok=True)
    write_detections(os.path.join(out_dir, "detections.csv"), det)
    write_tracks(
        os.path.join(out_dir, "ti_tracks.csv"),
        pc3_tracks(rec, moving_speed_m_per_s, default_box_m),
    )
    out = summarize(rec)
    out["detections_written"] = int(det.size)
    return out
