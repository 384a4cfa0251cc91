"""Foxglove topics of a run, sent to a Foxglove WebSocket server and/or recorded to MCAP.

Every topic is stamped with the frame's time (seconds since the first frame, plus ``base_ns``)
in both the message timestamp and the MCAP log time, and every geometric message is in the
``radar`` frame (x right, y forward, z up; ``fmcwtrack.conventions``), so Foxglove's 3D panel
shows points and tracks of one frame together.

| topic | schema | content |
|---|---|---|
| ``/radar/points`` | ``foxglove.PointCloud`` | detections: x, y, z (0), velocity (m/s), amplitude (dB), float32 |
| ``/radar/tracks`` | ``foxglove.SceneUpdate`` | per track a box, an id/state label and a velocity arrow |
| ``/radar/truth`` | ``foxglove.SceneUpdate`` | ground-truth boxes (``export mcap --truth``) |
| ``/radar/range_doppler`` | ``foxglove.RawImage`` | range-Doppler power, mono8 (``--range-doppler``) |
| ``/fmcwtrack/detections`` | JSON ``fmcwtrack.Detections`` | the detections CSV rows of the frame, column-wise |
| ``/fmcwtrack/tracks`` | JSON ``fmcwtrack.Tracks`` | the tracks CSV rows of the frame, column-wise |
| ``/fmcwtrack/stats`` | JSON ``fmcwtrack.FrameStats`` | latency, lost bytes, incomplete flag, drops |
| ``/fmcwtrack/raw`` | ``fmcwtrack.dca1000`` binary | the raw DCA1000 frame (``--mcap-raw``) |

The JSON topics carry exactly what the CSV files hold, so ``fmcwtrack track run.mcap`` and
``fmcwtrack detect run.mcap`` read a recording back without loss.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import struct
import tempfile

import numpy as np

from ..errors import FmcwtrackError
from ..io import schema

FRAME_ID = "radar"
TOPIC_POINTS = "/radar/points"
TOPIC_TRACKS = "/radar/tracks"
TOPIC_TRUTH = "/radar/truth"
TOPIC_RD = "/radar/range_doppler"
TOPIC_DETECTIONS = "/fmcwtrack/detections"
TOPIC_TRACK_ROWS = "/fmcwtrack/tracks"
TOPIC_STATS = "/fmcwtrack/stats"
TOPIC_RAW = "/fmcwtrack/raw"
RAW_ENCODING = "fmcwtrack.dca1000"
RAW_SCHEMA = "fmcwtrack.Dca1000Frame"
# Raw frame message: int64 frame, float64 time, uint32 lost bytes, uint8 incomplete, then the
# frame's int16 LE words in the DCA1000 .bin layout.
RAW_HEADER = struct.Struct("<qdIB")

_POINT_FIELDS = ("x", "y", "z", "velocity", "amplitude")


def _require_foxglove():
    try:
        import foxglove  # noqa: F401
    except ImportError:
        raise FmcwtrackError(
            "the Foxglove SDK is not installed: python3 -m pip install 'fmcwtrack[live]' "
            "(or foxglove-sdk mcap)"
        ) from None


def _columns_json(rows: np.ndarray, frame: int, time: float) -> bytes:
    out: dict = {"frame": int(frame), "time": float(time)}
    for name in rows.dtype.names:
        if name in ("frame", "time"):
            continue
        out[name] = rows[name].tolist()
    return json.dumps(out).encode()


def _json_schema(title: str, columns) -> dict:
    props = {"frame": {"type": "integer"}, "time": {"type": "number"}}
    for c in columns:
        if c not in props:
            props[c] = {"type": "array"}
    return {"title": title, "type": "object", "properties": props}


class Publisher:
    """Creates the channels in their own ``foxglove.Context`` and fans each message out to the
    sinks attached: a WebSocket server (``serve``) and/or an MCAP file (``record``)."""

    def __init__(self, raw: bool = False, range_doppler: bool = False, truth: bool = False):
        _require_foxglove()
        import foxglove
        from foxglove import channels as ch

        self._fg = foxglove
        self.ctx = foxglove.Context()
        c = self.ctx
        self.points = ch.PointCloudChannel(TOPIC_POINTS, context=c)
        self.tracks = ch.SceneUpdateChannel(TOPIC_TRACKS, context=c)
        self.truth = ch.SceneUpdateChannel(TOPIC_TRUTH, context=c) if truth else None
        self.rd = ch.RawImageChannel(TOPIC_RD, context=c) if range_doppler else None
        self.det_rows = foxglove.Channel(
            TOPIC_DETECTIONS,
            schema=_json_schema("fmcwtrack.Detections", schema.DETECTIONS_COLUMNS),
            context=c,
        )
        self.track_rows = foxglove.Channel(
            TOPIC_TRACK_ROWS,
            schema=_json_schema("fmcwtrack.Tracks", schema.TRACKS_COLUMNS),
            context=c,
        )
        self.stats = foxglove.Channel(
            TOPIC_STATS, schema={"title": "fmcwtrack.FrameStats", "type": "object"}, context=c
        )
        self.raw = None
        self._raw_wanted = raw
        self.server = None
        self._mcap = None
        self._mcap_tmp = None
        self._mcap_path = None
        self.base_ns = 0

    # -- sinks ---------------------------------------------------------------------------------
    def serve(self, url: str = "ws://127.0.0.1:8765"):
        host, port = parse_ws_url(url)
        try:
            self.server = self._fg.start_server(
                name="fmcwtrack", host=host, port=port, context=self.ctx
            )
        except Exception as e:  # the SDK raises its own error type for a port in use
            raise FmcwtrackError(f"cannot start the Foxglove server on {url}: {e}") from None
        return self.server

    def record(self, path: str | os.PathLike, raw_metadata: dict[str, str] | None = None):
        """Records to ``path``, atomically: written beside it under a temporary name and renamed
        by ``close()``."""
        path = os.fspath(path)
        directory = os.path.dirname(os.path.abspath(path))
        if os.path.isdir(path):
            raise FmcwtrackError(f"{path}: is a directory, expected an output .mcap file")
        fd, tmp = tempfile.mkstemp(prefix=".", suffix=".mcap.tmp", dir=directory)
        os.close(fd)
        self._mcap = self._fg.open_mcap(tmp, allow_overwrite=True, context=self.ctx)
        self._mcap_tmp, self._mcap_path = tmp, path
        if self._raw_wanted:
            self.raw = self._fg.Channel(
                TOPIC_RAW,
                message_encoding=RAW_ENCODING,
                schema=self._fg.Schema(name=RAW_SCHEMA, encoding="", data=b""),
                metadata=raw_metadata or {},
                context=self.ctx,
            )

    def close(self, keep_recording: bool = True) -> None:
        if self._mcap is not None:
            self._mcap.close()
            self._mcap = None
            if keep_recording:
                os.replace(self._mcap_tmp, self._mcap_path)
            else:
                with contextlib.suppress(OSError):
                    os.unlink(self._mcap_tmp)
        if self.server is not None:
            self.server.stop()
            self.server = None

    # -- messages ------------------------------------------------------------------------------
    def _ns(self, time: float) -> int:
        return self.base_ns + int(round(time * 1e9))

    def _ts(self, ns: int):
        from foxglove.messages import Timestamp

        return Timestamp(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)

    def frame(
        self,
        frame: int,
        time: float,
        detections: np.ndarray,
        tracks: np.ndarray,
        stats: dict | None = None,
        rd_power_db: np.ndarray | None = None,
        raw: tuple[bytes, int, bool] | None = None,
    ) -> None:
        """Publishes one frame: detections and tracks in the schema dtypes (as in the CSVs)."""
        ns = self._ns(time)
        ts = self._ts(ns)
        self.points.log(point_cloud(detections, ts), log_time=ns)
        self.det_rows.log(_columns_json(detections, frame, time), log_time=ns)
        self.tracks.log(scene_update(tracks, ts), log_time=ns)
        self.track_rows.log(_columns_json(tracks, frame, time), log_time=ns)
        if stats is not None:
            self.stats.log(json.dumps({"frame": int(frame), **stats}).encode(), log_time=ns)
        if self.rd is not None and rd_power_db is not None:
            self.rd.log(range_doppler_image(rd_power_db, ts), log_time=ns)
        if self.raw is not None and raw is not None:
            data, lost, incomplete = raw
            head = RAW_HEADER.pack(int(frame), float(time), int(lost), int(bool(incomplete)))
            self.raw.log(head + data, log_time=ns)

    def truth_frame(self, time: float, truth: np.ndarray) -> None:
        ns = self._ns(time)
        self.truth.log(scene_update(truth, self._ts(ns), kind="truth"), log_time=ns)


def parse_ws_url(url: str) -> tuple[str, int]:
    """``ws://HOST:PORT`` -> (host, port)."""
    rest = url.removeprefix("ws://")
    if rest == url or ":" not in rest:
        raise FmcwtrackError(f"--foxglove: {url!r} is not ws://HOST:PORT")
    host, _, port = rest.rstrip("/").rpartition(":")
    try:
        p = int(port)
    except ValueError:
        raise FmcwtrackError(f"--foxglove: port {port!r} of {url!r} is not a number") from None
    if not 0 <= p <= 65535:
        raise FmcwtrackError(f"--foxglove: port {p} of {url!r} is out of range")
    return host, p


def point_cloud(det: np.ndarray, ts):
    from foxglove.messages import (
        PackedElementField,
        PackedElementFieldNumericType,
        PointCloud,
        Pose,
        Quaternion,
        Vector3,
    )

    pts = np.zeros((det.size, len(_POINT_FIELDS)), dtype="<f4")
    pts[:, 0], pts[:, 1] = det["x"], det["y"]
    pts[:, 3], pts[:, 4] = det["velocity"], det["amplitude"]
    f32 = PackedElementFieldNumericType.Float32
    return PointCloud(
        timestamp=ts,
        frame_id=FRAME_ID,
        pose=Pose(position=Vector3(x=0, y=0, z=0), orientation=Quaternion(x=0, y=0, z=0, w=1)),
        point_stride=4 * len(_POINT_FIELDS),
        fields=[
            PackedElementField(name=n, offset=4 * i, type=f32) for i, n in enumerate(_POINT_FIELDS)
        ],
        data=pts.tobytes(),
    )


def _yaw_quaternion(yaw: float):
    from foxglove.messages import Quaternion

    return Quaternion(x=0, y=0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))


def scene_update(rows: np.ndarray, ts, kind: str = "track"):
    """One entity per row (a track, or a truth object): a box from xmin..ymax, a label with id
    and motion state (the ``motion`` column: moving, stopped or static), and for moving objects an arrow along the velocity (length = 1 s of
    travel). All entities of the previous update are deleted first."""
    from foxglove.messages import (
        ArrowPrimitive,
        Color,
        CubePrimitive,
        KeyValuePair,
        Pose,
        SceneEntity,
        SceneEntityDeletion,
        SceneEntityDeletionType,
        SceneUpdate,
        TextPrimitive,
        Vector3,
    )

    ident = _yaw_quaternion(0.0)
    entities = []
    id_field = "track_id" if kind == "track" else "id"
    for r in rows:
        oid = int(r[id_field])
        moving = bool(r["moving"])
        status = str(r["status"]) if kind == "track" else "truth"
        if kind == "truth":
            color = Color(r=0.1, g=0.8, b=0.2, a=0.35)
        elif moving:
            color = Color(r=0.95, g=0.3, b=0.1, a=0.45 if status != "coasting" else 0.2)
        else:
            color = Color(r=0.2, g=0.5, b=0.95, a=0.45 if status != "coasting" else 0.2)
        cx = 0.5 * (float(r["xmin"]) + float(r["xmax"]))
        cy = 0.5 * (float(r["ymin"]) + float(r["ymax"]))
        sx = max(float(r["xmax"]) - float(r["xmin"]), 0.1)
        sy = max(float(r["ymax"]) - float(r["ymin"]), 0.1)
        vx, vy = float(r["vx"]), float(r["vy"])
        speed = math.hypot(vx, vy)
        names = r.dtype.names or ()
        # The track's motion state (moving / stopped / static) when the rows carry one.
        motion = str(r["motion"]) if "motion" in names else ""
        state = motion or ("moving" if moving else "static")
        label = f"{oid} {state}" + ("" if kind == "truth" else f" {status}")
        if speed > 0:
            label += f" {speed:.1f} m/s"
        arrows = []
        if moving and speed > 0:
            arrows.append(
                ArrowPrimitive(
                    pose=Pose(
                        position=Vector3(x=float(r["x"]), y=float(r["y"]), z=0.0),
                        orientation=_yaw_quaternion(math.atan2(vy, vx)),
                    ),
                    shaft_length=max(speed - 0.3, 0.05),
                    shaft_diameter=0.08,
                    head_length=0.3,
                    head_diameter=0.25,
                    color=Color(r=1, g=1, b=0.2, a=1),
                )
            )
        entities.append(
            SceneEntity(
                timestamp=ts,
                frame_id=FRAME_ID,
                id=f"{kind}/{oid}",
                frame_locked=False,
                metadata=[
                    KeyValuePair(key="id", value=str(oid)),
                    KeyValuePair(key="status", value=status),
                    KeyValuePair(key="motion", value=state),
                ],
                cubes=[
                    CubePrimitive(
                        pose=Pose(position=Vector3(x=cx, y=cy, z=0.5), orientation=ident),
                        size=Vector3(x=sx, y=sy, z=1.0),
                        color=color,
                    )
                ],
                arrows=arrows,
                texts=[
                    TextPrimitive(
                        pose=Pose(position=Vector3(x=cx, y=cy, z=1.3), orientation=ident),
                        billboard=True,
                        font_size=14,
                        scale_invariant=True,
                        color=Color(r=1, g=1, b=1, a=1),
                        text=label,
                    )
                ],
            )
        )
    return SceneUpdate(
        deletions=[SceneEntityDeletion(timestamp=ts, type=SceneEntityDeletionType.All, id="")],
        entities=entities,
    )


def range_doppler_image(power_db: np.ndarray, ts):
    """Range-Doppler power (range x Doppler, dB) as a mono8 image: rows = range bins (far at
    the top), columns = Doppler bins, 60 dB below the peak at black."""
    from foxglove.messages import RawImage

    p = np.asarray(power_db, dtype=np.float64)
    top = float(np.max(p)) if p.size else 0.0
    img = np.clip((p - (top - 60.0)) * (255.0 / 60.0), 0, 255).astype(np.uint8)[::-1]
    img = np.ascontiguousarray(img)
    return RawImage(
        timestamp=ts,
        frame_id=FRAME_ID,
        width=int(img.shape[1]),
        height=int(img.shape[0]),
        encoding="mono8",
        step=int(img.shape[1]),
        data=img.tobytes(),
    )
