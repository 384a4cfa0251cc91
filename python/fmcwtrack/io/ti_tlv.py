"""TI mmWave SDK out-of-box demo UART output: binary frames of a header and TLV items.

Format (TI, "Understanding the out of box demo data output" / ``MmwDemo_output_message_header``;
all little-endian):

- magic word: uint16 ``0x0102, 0x0304, 0x0506, 0x0708`` (bytes ``02 01 04 03 06 05 08 07``);
- header, uint32 fields: ``version`` (major << 24 | minor << 16 | bugfix << 8 | build),
  ``totalPacketLen`` (bytes including the header and the padding to a multiple of 32),
  ``platform`` (e.g. 0xA1642), ``frameNumber``, ``timeCpuCycles``, ``numDetectedObj``,
  ``numTLVs`` and, except in the oldest (xWR14xx SDK 1.x/2.x) layout, ``subFrameNumber``.
  So the header is 40 bytes (SDK 3.x, and SDK 2.x on xWR16xx/18xx) or 36 bytes.
- ``numTLVs`` items: uint32 ``type``, uint32 ``length`` (of the payload, header excluded), payload.
  - type 1, detected points. SDK 3.x: per point float32 ``x, y, z`` (m) and ``velocity`` (m/s).
    SDK 2.x and older: a descriptor uint16 ``numDetetedObj``, uint16 ``xyzQFormat`` then per
    point uint16 ``rangeIdx``, int16 ``dopplerIdx``, uint16 ``peakVal``, int16 ``x, y, z``
    (metres * 2^xyzQFormat).
  - type 7, side info (SDK 3.x): per point int16 ``snr`` and ``noise`` in 0.1 dB.
  - other types (range profile, heat maps, statistics, ...) are skipped and counted.

The layout is chosen per frame from the version's major number (>= 3: SDK 3.x), unless forced.
For older versions the 40-byte header is tried first and the 36-byte one if the TLV chain does
not fit.

Robustness: bytes before a magic word are skipped and counted (``skipped_bytes``); a frame whose
header or TLV chain is inconsistent (bad lengths, point count mismatch, runs past
``totalPacketLen``, or a magic word inside the packet, i.e. a frame cut short) is dropped and
counted in ``bad_frames``, and parsing resynchronises on the next magic word after its start; a
truncated last frame is counted in ``truncated_bytes``.
``strict=True`` raises ``FmcwtrackError`` at the first problem instead, naming the byte offset
and the field.
"""

from __future__ import annotations

import dataclasses
import os
import struct
from collections.abc import Iterable, Iterator

import numpy as np

from ..errors import FmcwtrackError
from . import schema

MAGIC = b"\x02\x01\x04\x03\x06\x05\x08\x07"
TLV_DETECTED_POINTS = 1
TLV_SIDE_INFO = 7
MAX_PACKET_BYTES = 1 << 20  # larger totalPacketLen values are treated as corrupt

POINT_DTYPE = np.dtype(
    [
        ("x", np.float64),  # m
        ("y", np.float64),
        ("z", np.float64),
        ("velocity", np.float64),  # m/s radial; SDK 2.x: doppler_idx * resolution, else NaN
        ("range_idx", np.int64),  # SDK 2.x only (-1 otherwise)
        ("doppler_idx", np.int64),  # SDK 2.x only (0 otherwise)
        ("peak_val", np.float64),  # SDK 2.x only (NaN otherwise), linear
        ("snr_db", np.float64),  # side info (NaN without)
        ("noise_db", np.float64),
    ]
)


@dataclasses.dataclass(frozen=True)
class TlvFrame:
    offset: int  # byte offset of the magic word in the stream
    sdk: int  # 3 (float points, 40-byte header) or 2 (Q-format points)
    header_bytes: int  # 40 or 36
    version: int
    total_packet_len: int
    platform: int
    frame_number: int
    time_cpu_cycles: int
    num_detected_obj: int
    num_tlvs: int
    sub_frame_number: int  # -1 in the 36-byte layout
    points: np.ndarray  # POINT_DTYPE
    has_side_info: bool
    skipped_tlv_types: tuple[int, ...]

    @property
    def version_string(self) -> str:
        v = self.version
        return f"{v >> 24 & 0xFF}.{v >> 16 & 0xFF}.{v >> 8 & 0xFF}.{v & 0xFF}"


@dataclasses.dataclass
class TlvReport:
    frames: int = 0
    points: int = 0
    skipped_bytes: int = 0  # bytes outside frames (garbage before a magic word, resyncs)
    bad_frames: int = 0
    truncated_bytes: int = 0  # an incomplete frame at the end of the stream
    skipped_tlvs: int = 0
    problems: list[str] = dataclasses.field(default_factory=list)  # first few, for the user


class _BadFrame(Exception):
    pass


def _parse_points_v3(payload: bytes, n: int) -> np.ndarray:
    if len(payload) != 16 * n:
        raise _BadFrame(f"detected-points TLV has {len(payload)} bytes, expected 16 x {n}")
    raw = np.frombuffer(payload, dtype="<f4").reshape(n, 4)
    pts = np.zeros(n, dtype=POINT_DTYPE)
    pts["x"], pts["y"], pts["z"], pts["velocity"] = raw[:, 0], raw[:, 1], raw[:, 2], raw[:, 3]
    pts["range_idx"] = -1
    pts["peak_val"] = np.nan
    pts["snr_db"] = np.nan
    pts["noise_db"] = np.nan
    return pts


_V2_OBJ = np.dtype(
    [
        ("range_idx", "<u2"),
        ("doppler_idx", "<i2"),
        ("peak_val", "<u2"),
        ("x", "<i2"),
        ("y", "<i2"),
        ("z", "<i2"),
    ]
)


def _parse_points_v2(payload: bytes, n: int, velocity_resolution: float | None) -> np.ndarray:
    if len(payload) < 4:
        raise _BadFrame("detected-points TLV shorter than its 4-byte descriptor")
    count, q = struct.unpack_from("<HH", payload, 0)
    if count != n:
        raise _BadFrame(f"detected-points descriptor says {count} points, header says {n}")
    if len(payload) != 4 + 12 * n:
        raise _BadFrame(f"detected-points TLV has {len(payload)} bytes, expected 4 + 12 x {n}")
    if q > 15:
        raise _BadFrame(f"xyzQFormat {q} is out of range (0..15)")
    raw = np.frombuffer(payload, dtype=_V2_OBJ, offset=4, count=n)
    pts = np.zeros(n, dtype=POINT_DTYPE)
    scale = 1.0 / (1 << q)
    pts["x"], pts["y"], pts["z"] = raw["x"] * scale, raw["y"] * scale, raw["z"] * scale
    pts["range_idx"] = raw["range_idx"]
    pts["doppler_idx"] = raw["doppler_idx"]
    pts["peak_val"] = raw["peak_val"]
    pts["velocity"] = (
        raw["doppler_idx"] * velocity_resolution if velocity_resolution is not None else np.nan
    )
    pts["snr_db"] = np.nan
    pts["noise_db"] = np.nan
    return pts


def _parse_frame(buf, start: int, sdk: int | None, velocity_resolution: float | None) -> TlvFrame:
    """Parses the frame whose magic word is at ``start``; ``buf`` holds at least its
    ``totalPacketLen`` bytes (checked by the caller)."""
    version, total = struct.unpack_from("<II", buf, start + 8)
    layout = sdk if sdk is not None else (3 if (version >> 24) >= 3 else 2)
    errors = []
    for header_bytes in (40, 36) if layout == 2 else (40,):
        try:
            return _parse_body(buf, start, layout, header_bytes, velocity_resolution)
        except _BadFrame as e:
            errors.append(str(e))
    raise _BadFrame(errors[0])


def _parse_body(buf, start, layout, header_bytes, velocity_resolution) -> TlvFrame:
    fields = struct.unpack_from("<7I", buf, start + 8)
    version, total, platform, frame_number, cycles, n_obj, n_tlv = fields
    sub = struct.unpack_from("<I", buf, start + 36)[0] if header_bytes == 40 else -1
    if total < header_bytes:
        raise _BadFrame(f"totalPacketLen {total} is shorter than the {header_bytes}-byte header")
    end = start + total
    pos = start + header_bytes
    points = None
    side = None
    skipped = []
    for k in range(n_tlv):
        if pos + 8 > end:
            raise _BadFrame(f"TLV {k} header runs past totalPacketLen ({total})")
        ttype, tlen = struct.unpack_from("<II", buf, pos)
        pos += 8
        if tlen > end - pos:
            raise _BadFrame(f"TLV {k} (type {ttype}) length {tlen} runs past totalPacketLen")
        payload = bytes(buf[pos : pos + tlen])
        pos += tlen
        if ttype == TLV_DETECTED_POINTS:
            if points is not None:
                raise _BadFrame("two detected-points TLVs in one frame")
            points = (
                _parse_points_v3(payload, n_obj)
                if layout == 3
                else _parse_points_v2(payload, n_obj, velocity_resolution)
            )
        elif ttype == TLV_SIDE_INFO:
            if len(payload) != 4 * n_obj:
                raise _BadFrame(f"side-info TLV has {len(payload)} bytes, expected 4 x {n_obj}")
            side = np.frombuffer(payload, dtype="<i2").reshape(n_obj, 2)
        elif ttype == 0 or ttype > 0xFFFF:
            raise _BadFrame(f"TLV {k}: implausible type {ttype}")
        else:
            skipped.append(int(ttype))
    if points is None:
        if n_obj:
            raise _BadFrame(f"header says {n_obj} points but there is no detected-points TLV")
        points = np.zeros(0, dtype=POINT_DTYPE)
    if side is not None:
        points["snr_db"] = side[:, 0] * 0.1
        points["noise_db"] = side[:, 1] * 0.1
    return TlvFrame(
        offset=start,
        sdk=layout,
        header_bytes=header_bytes,
        version=version,
        total_packet_len=total,
        platform=platform,
        frame_number=frame_number,
        time_cpu_cycles=cycles,
        num_detected_obj=n_obj,
        num_tlvs=n_tlv,
        sub_frame_number=sub,
        points=points,
        has_side_info=side is not None,
        skipped_tlv_types=tuple(skipped),
    )


class TlvStreamParser:
    """Incremental parser for a UART byte stream: ``feed(chunk)`` returns the frames completed
    by that chunk, ``finish()`` accounts for a truncated last frame. ``report`` accumulates a
    ``TlvReport``. ``sdk`` forces the layout (2 or 3); ``velocity_resolution_m_per_s`` converts
    SDK 2.x Doppler indices to m/s."""

    def __init__(
        self,
        sdk: int | None = None,
        velocity_resolution_m_per_s: float | None = None,
        strict: bool = False,
        source: str = "<stream>",
    ):
        if sdk not in (None, 2, 3):
            raise FmcwtrackError(f"sdk must be 2, 3 or None (auto), got {sdk!r}")
        self.sdk = sdk
        self.velocity_resolution = velocity_resolution_m_per_s
        self.strict = strict
        self.source = source
        self.report = TlvReport()
        self._buf = bytearray()
        self._base = 0  # stream offset of _buf[0]

    def _problem(self, offset: int, message: str) -> None:
        if self.strict:
            raise FmcwtrackError(f"{self.source}: byte {offset}: {message}")
        if len(self.report.problems) < 20:
            self.report.problems.append(f"byte {offset}: {message}")

    def _drop(self, n: int) -> None:
        del self._buf[:n]
        self._base += n

    def feed(self, chunk: bytes) -> list[TlvFrame]:
        self._buf += chunk
        out: list[TlvFrame] = []
        rep = self.report
        while True:
            i = self._buf.find(MAGIC)
            if i < 0:
                # Keep a possible partial magic word at the end.
                keep = len(MAGIC) - 1
                n = max(0, len(self._buf) - keep)
                if n:
                    if self.strict:
                        self._problem(self._base, f"{n} bytes without a magic word")
                    rep.skipped_bytes += n
                    self._drop(n)
                return out
            if i:
                if self.strict:
                    self._problem(self._base, f"{i} bytes before the magic word")
                rep.skipped_bytes += i
                self._drop(i)
            if len(self._buf) < 16:
                return out
            total = struct.unpack_from("<I", self._buf, 12)[0]
            if not 36 <= total <= MAX_PACKET_BYTES:
                rep.bad_frames += 1
                self._problem(self._base, f"implausible totalPacketLen {total}")
                rep.skipped_bytes += len(MAGIC)
                self._drop(len(MAGIC))
                continue
            j = self._buf.find(MAGIC, len(MAGIC), total)
            if j >= 0:
                # A magic word inside the packet: this frame was cut short (UART dropout).
                rep.bad_frames += 1
                self._problem(self._base, f"frame cut short: next magic word after {j} bytes")
                rep.skipped_bytes += j
                self._drop(j)
                continue
            if len(self._buf) < total:
                return out
            try:
                frame = _parse_frame(self._buf, 0, self.sdk, self.velocity_resolution)
            except _BadFrame as e:
                rep.bad_frames += 1
                self._problem(self._base, f"bad frame: {e}")
                rep.skipped_bytes += len(MAGIC)
                self._drop(len(MAGIC))  # resync on the next magic word
                continue
            frame = dataclasses.replace(frame, offset=self._base)
            rep.frames += 1
            rep.points += frame.points.size
            rep.skipped_tlvs += len(frame.skipped_tlv_types)
            out.append(frame)
            self._drop(total)

    def finish(self) -> list[TlvFrame]:
        """End of stream: any bytes left are a truncated frame (or garbage)."""
        out: list[TlvFrame] = []
        if self._buf:
            if self._buf.startswith(MAGIC):
                self.report.truncated_bytes += len(self._buf)
                self._problem(self._base, f"truncated frame ({len(self._buf)} bytes at the end)")
            else:
                self.report.skipped_bytes += len(self._buf)
            self._drop(len(self._buf))
        return out


def iter_tlv_frames(
    chunks: Iterable[bytes],
    sdk: int | None = None,
    velocity_resolution_m_per_s: float | None = None,
    strict: bool = False,
    report: TlvReport | None = None,
) -> Iterator[TlvFrame]:
    """Frames from an iterable of byte chunks (e.g. reads from a serial port)."""
    p = TlvStreamParser(sdk, velocity_resolution_m_per_s, strict)
    if report is not None:
        p.report = report
    for c in chunks:
        yield from p.feed(c)
    yield from p.finish()


def read_tlv_file(
    path: str | os.PathLike,
    sdk: int | None = None,
    velocity_resolution_m_per_s: float | None = None,
    strict: bool = False,
    chunk_bytes: int = 1 << 16,
) -> tuple[list[TlvFrame], TlvReport]:
    """All frames of a recorded UART stream and the parse report."""
    path = os.fspath(path)
    try:
        f = open(path, "rb")
    except OSError as e:
        raise FmcwtrackError(f"{path}: cannot open: {e.strerror or e}") from None
    p = TlvStreamParser(sdk, velocity_resolution_m_per_s, strict, source=path)
    frames: list[TlvFrame] = []
    with f:
        while True:
            c = f.read(chunk_bytes)
            if not c:
                break
            frames.extend(p.feed(c))
    frames.extend(p.finish())
    if not frames:
        raise FmcwtrackError(
            f"{path}: no valid TI demo frame (magic word 02 01 04 03 06 05 08 07) found"
        )
    return frames, p.report


def frame_times(
    frames: list[TlvFrame], frame_period_s: float | None = None, cpu_clock_hz: float | None = None
) -> np.ndarray:
    """Seconds since the first frame: from ``timeCpuCycles`` at ``cpu_clock_hz`` (unwrapping the
    32-bit counter) if given, else ``(frameNumber - first) * frame_period_s`` (default 0.1 s)."""
    if not frames:
        return np.zeros(0)
    if cpu_clock_hz is not None:
        if not cpu_clock_hz > 0:
            raise FmcwtrackError(f"cpu_clock_hz must be positive, got {cpu_clock_hz}")
        c = np.array([f.time_cpu_cycles for f in frames], dtype=np.int64)
        d = np.diff(c) % (1 << 32)
        return np.concatenate([[0.0], np.cumsum(d) / cpu_clock_hz])
    period = 0.1 if frame_period_s is None else frame_period_s
    if not period > 0:
        raise FmcwtrackError(f"frame_period_s must be positive, got {period}")
    n = np.array([f.frame_number for f in frames], dtype=np.int64)
    return (n - n[0]) * period


def tlv_detections(
    frames: list[TlvFrame], frame_period_s: float | None = None, cpu_clock_hz: float | None = None
) -> np.ndarray:
    """Points as ``detections.csv`` rows: frame = frameNumber, time from ``frame_times``, x, y
    from the TLV (z dropped), range = hypot(x, y), azimuth = atan2(x, y), velocity = the
    point's radial velocity (0 where unknown: SDK 2.x without a resolution), amplitude = side
    info SNR in dB, else 0 dB."""
    times = frame_times(frames, frame_period_s, cpu_clock_hz)
    n = sum(f.points.size for f in frames)
    out = np.zeros(n, dtype=schema.DETECTIONS_DTYPE)
    i = 0
    for f, t in zip(frames, times, strict=True):
        p = f.points
        k = p.size
        if not k:
            continue
        sl = slice(i, i + k)
        out["frame"][sl] = f.frame_number
        out["time"][sl] = t
        out["x"][sl], out["y"][sl] = p["x"], p["y"]
        out["velocity"][sl] = np.nan_to_num(p["velocity"], nan=0.0)
        out["amplitude"][sl] = np.nan_to_num(p["snr_db"], nan=0.0)
        i += k
    out["range"] = np.hypot(out["x"], out["y"])
    out["azimuth"] = np.arctan2(out["x"], out["y"])
    return out


def doppler_resolution_from_config(config) -> float:
    """m/s per Doppler index of the SDK 2.x demo: its Doppler FFT has the next power of two
    of the loop count as length, so the step is lambda / (2 * nextpow2(loops) * loop period)."""
    n = 1
    while n < config.loops_per_frame:
        n *= 2
    return config.wavelength_m / (2.0 * n * config.loop_period_s)


def import_tlv(
    path: str | os.PathLike,
    out_dir: str | os.PathLike,
    sdk: int | None = None,
    frame_period_s: float | None = None,
    cpu_clock_hz: float | None = None,
    velocity_resolution_m_per_s: float | None = None,
    strict: bool = False,
) -> dict:
    """Writes ``detections.csv`` into ``out_dir``; returns a summary."""
    from .csv import write_detections

    frames, rep = read_tlv_file(path, sdk, velocity_resolution_m_per_s, strict)
    numbers = [f.frame_number for f in frames]
    if any(b < a for a, b in zip(numbers, numbers[1:], strict=False)):
        raise FmcwtrackError(
            f"{os.fspath(path)}: frame numbers go backwards (device reset?): split the recording"
        )
    det = tlv_detections(frames, frame_period_s, cpu_clock_hz)
    os.makedirs(out_dir, exist_ok=True)
    write_detections(os.path.join(out_dir, "detections.csv"), det)
    return {
        "frames": rep.frames,
        "points": rep.points,
        "sdk_versions": sorted({f.version_string for f in frames}),
        "layouts": sorted({f.sdk for f in frames}),
        "side_info_frames": sum(f.has_side_info for f in frames),
        "unknown_velocity_points": int(
            sum(np.count_nonzero(np.isnan(f.points["velocity"])) for f in frames)
        ),
        "skipped_bytes": rep.skipped_bytes,
        "bad_frames": rep.bad_frames,
        "truncated_bytes": rep.truncated_bytes,
        "problems": list(rep.problems),
    }
