"""MCAP files written by fmcwtrack (``live --mcap``, ``export mcap``): reading them back.

The JSON topics ``/fmcwtrack/detections`` and ``/fmcwtrack/tracks`` hold the CSV rows of each
frame column-wise (exact values), ``/fmcwtrack/raw`` the raw DCA1000 frames (``live
--mcap-raw``) with the radar config in its channel metadata. Topic list and schemas:
``fmcwtrack.live.publish`` and docs/live.md.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterator

import numpy as np

from ..errors import FmcwtrackError
from . import schema

TOPIC_DETECTIONS = "/fmcwtrack/detections"
TOPIC_TRACKS = "/fmcwtrack/tracks"
TOPIC_RAW = "/fmcwtrack/raw"


def is_mcap(path: str | os.PathLike) -> bool:
    return os.fspath(path).lower().endswith(".mcap")


def _reader(f, path):
    try:
        from mcap.reader import make_reader
    except ImportError:
        raise FmcwtrackError(
            "the mcap package is not installed: python3 -m pip install 'fmcwtrack[live]'"
        ) from None
    head = f.read(8)
    f.seek(0)
    if head != b"\x89MCAP0\r\n":
        raise FmcwtrackError(f"{path}: not an MCAP file (magic {head[:8].hex()})")
    return make_reader(f)


def _messages(path, topic: str) -> Iterator[tuple[object, bytes]]:
    path = os.fspath(path)
    try:
        f = open(path, "rb")
    except OSError as e:
        raise FmcwtrackError(f"{path}: cannot open: {e.strerror or e}") from None
    with f:
        reader = _reader(f, path)
        try:
            for _, channel, message in reader.iter_messages(topics=[topic]):
                yield channel, message.data
        except FmcwtrackError:
            raise
        except Exception as e:  # the mcap package's own errors for damaged files
            raise FmcwtrackError(f"{path}: damaged MCAP file: {e}") from None


def _read_rows(path, topic: str, dtype: np.dtype) -> np.ndarray:
    parts = []
    seen = False
    for _, data in _messages(path, topic):
        seen = True
        try:
            msg = json.loads(data)
            frame, time = int(msg["frame"]), float(msg["time"])
            # ``motion`` is absent from files written before the motion states: from ``moving``.
            cols = {
                k: msg[k]
                for k in dtype.names
                if k not in ("frame", "time") and (k != "motion" or k in msg)
            }
        except (ValueError, KeyError, TypeError) as e:
            raise FmcwtrackError(f"{os.fspath(path)}: {topic}: bad message: {e}") from None
        n = len(next(iter(cols.values()))) if cols else 0
        if not n:
            continue
        rows = np.zeros(n, dtype=dtype)
        rows["frame"], rows["time"] = frame, time
        for k, v in cols.items():
            if len(v) != n:
                raise FmcwtrackError(f"{os.fspath(path)}: {topic}: frame {frame}: ragged '{k}'")
            rows[k] = v
        if "motion" in dtype.names and "motion" not in cols:
            rows["motion"] = np.where(rows["moving"] != 0, "moving", "static")
        parts.append(rows)
    if not seen:
        raise FmcwtrackError(f"{os.fspath(path)}: no {topic} messages (not made by fmcwtrack?)")
    return np.concatenate(parts) if parts else np.zeros(0, dtype=dtype)


def read_mcap_detections(path) -> np.ndarray:
    """The detections (``schema.DETECTIONS_DTYPE``) of an fmcwtrack MCAP, in frame order."""
    return _read_rows(path, TOPIC_DETECTIONS, schema.DETECTIONS_DTYPE)


def read_mcap_tracks(path) -> np.ndarray:
    return _read_rows(path, TOPIC_TRACKS, schema.TRACKS_DTYPE)


def mcap_config(path):
    """The RadarConfig recorded with the raw frames (the .cfg text in the channel metadata)."""
    from ..config import RadarConfig

    for channel, _ in _messages(path, TOPIC_RAW):
        text = channel.metadata.get("cfg", "")
        if text:
            return RadarConfig.from_ti_cfg_text(text, f"{os.fspath(path)}: {TOPIC_RAW} cfg")
        return RadarConfig.default()
    raise FmcwtrackError(
        f"{os.fspath(path)}: no raw frames ({TOPIC_RAW}; record with live --mcap-raw)"
    )


class McapRawCapture:
    """The raw frames of an fmcwtrack MCAP as complex64 cubes ``(chirp, rx, sample)``, one
    message at a time. ``frame_numbers`` are the frame numbers recorded with them."""

    def __init__(self, path, config, iq_swap: bool | None = None):
        from ..live.publish import RAW_HEADER

        self.path = os.fspath(path)
        self.config = config
        config.validate()
        self.iq_swap = bool(config.iq_swap if iq_swap is None else iq_swap)
        self.shape = (config.chirps_per_frame, config.num_rx, config.samples_per_chirp)
        self.frame_bytes = int(config.frame_bytes)
        self._header = RAW_HEADER
        self.frame_numbers: list[int] = []
        self.incomplete: list[int] = []
        for _, data in _messages(self.path, TOPIC_RAW):
            frame, _, _, incomplete = self._check(data)
            self.frame_numbers.append(frame)
            if incomplete:
                self.incomplete.append(frame)
        if not self.frame_numbers:
            raise FmcwtrackError(f"{self.path}: no raw frames ({TOPIC_RAW}; live --mcap-raw)")

    def _check(self, data: bytes):
        h = self._header
        if len(data) != h.size + self.frame_bytes:
            raise FmcwtrackError(
                f"{self.path}: raw frame of {len(data) - h.size} bytes, the config's frames have "
                f"{self.frame_bytes} (wrong --cfg?)"
            )
        return h.unpack_from(data, 0)

    def __len__(self) -> int:
        return len(self.frame_numbers)

    def __iter__(self):
        from .. import _core

        for _, data in _messages(self.path, TOPIC_RAW):
            self._check(data)
            raw = np.frombuffer(data, dtype="<i2", offset=self._header.size)
            yield _core.decode_dca1000_frame(raw, *self.shape, self.iq_swap)


def export_mcap(out, detections=None, tracks=None, truth=None) -> dict:
    """Writes the Foxglove topics of an offline run (any of the three arrays) to ``out``."""
    from ..live.publish import Publisher

    pub = Publisher(truth=truth is not None)
    by = {}
    for key, arr in (("det", detections), ("trk", tracks), ("truth", truth)):
        if arr is None:
            continue
        if arr.size and (np.diff(arr["frame"]) < 0).any():
            order = np.argsort(arr["frame"], kind="stable")
            arr = arr[order]
        cuts = np.flatnonzero(np.diff(arr["frame"])) + 1 if arr.size else []
        for part in np.split(arr, cuts) if arr.size else []:
            by.setdefault(int(part["frame"][0]), {})[key] = part
    empty_det = np.zeros(0, schema.DETECTIONS_DTYPE)
    empty_trk = np.zeros(0, schema.TRACKS_DTYPE)
    pub.record(out)
    ok = False
    try:
        for frame in sorted(by):
            parts = by[frame]
            t = float(next(iter(parts.values()))["time"][0])
            pub.frame(frame, t, parts.get("det", empty_det), parts.get("trk", empty_trk))
            if truth is not None:
                pub.truth_frame(t, parts.get("truth", np.zeros(0, schema.TRUTH_DTYPE)))
        ok = True
    finally:
        pub.close(keep_recording=ok)
    return {"frames": len(by)}
