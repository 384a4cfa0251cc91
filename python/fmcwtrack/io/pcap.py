"""DCA1000EVM raw-data UDP packets: reassembly from a pcap file or from a live stream of payloads.

The DCA1000 sends the LVDS stream of the radar as UDP datagrams to the host's data port (4098;
port 4096 carries command responses). Each data payload is::

    uint32 LE  sequence number (1 for the first packet of a recording, +1 per packet)
    uint48 LE  byte count: how many ADC bytes were sent before this packet
    ...        ADC bytes (int16 LE words in the DCA1000 ``.bin`` layout)

Reassembly places every packet at its byte count, so the stream is exact whatever the packet
size and whether or not a frame is a whole number of packets. The rules (documented in
``docs/real_data.md``):

- **Lost packets**: a jump in the byte count is a gap. Its bytes are filled with zeros and
  reported (bytes exactly; packets from the sequence-number jump). A gap is declared once
  ``reorder_window`` packets beyond it have arrived, or at ``flush()``.
- **Out of order**: packets are held in a window of ``reorder_window`` packets (default 64) and
  put back in byte-count order; a packet arriving within the window is placed exactly and
  counted in ``reordered_packets``. A packet arriving after its gap was declared (later than the
  window) is dropped and counted in ``late_packets``: its bytes stay zero and stay counted lost.
- **Duplicates**: a packet whose bytes were already received (same byte count) is dropped and
  counted in ``duplicate_packets``. A packet that partly overlaps received bytes keeps only its
  new bytes.
- **Implausible gaps**: a gap larger than ``max_gap_bytes`` (default 256 MiB) raises
  ``FmcwtrackError`` rather than zero-filling it (a corrupt byte count, or other traffic on
  the data port).
- **Frames**: frame ``k`` holds stream bytes ``[k*frame_bytes, (k+1)*frame_bytes)``, counted from
  byte count 0 (the DCA1000 starts a recording on a frame boundary). If the first packet seen has
  a non-zero byte count (a capture joined late), output starts at the frame that holds it, and
  the bytes of that frame before it are zero-filled and counted lost.
"""

from __future__ import annotations

import dataclasses
import mmap
import os
import struct
from collections.abc import Iterable, Iterator

import numpy as np

from .. import _core
from ..errors import FmcwtrackError

DATA_PORT = 4098
COMMAND_PORT = 4096
HEADER_BYTES = 10  # uint32 sequence number + 48-bit byte count

_LINK_ETHERNET = 1
_LINK_RAW = (101, 228)  # raw IPv4
_LINK_LINUX_SLL = 113


@dataclasses.dataclass(frozen=True)
class Frame:
    """One reassembled frame: ``data`` holds exactly ``frame_bytes`` bytes (gaps are zeros)."""

    index: int  # byte_count // frame_bytes of its first byte
    data: bytes
    lost_bytes: int  # zero-filled bytes in this frame
    lost_packets: int  # lost packets whose first byte falls in this frame (estimated, see docs)

    def int16(self) -> np.ndarray:
        return np.frombuffer(self.data, dtype="<i2")


@dataclasses.dataclass
class GapReport:
    """What reassembly saw. ``gaps`` lists ``(byte_offset, num_bytes, num_packets)`` per gap."""

    packets: int = 0  # data packets accepted (placed in the stream)
    payload_bytes: int = 0  # ADC bytes placed
    lost_packets: int = 0
    lost_bytes: int = 0
    duplicate_packets: int = 0
    reordered_packets: int = 0
    late_packets: int = 0
    malformed_packets: int = 0  # payloads shorter than the 10-byte header
    other_packets: int = 0  # pcap records that are not DCA1000 data (e.g. port 4096 commands)
    start_offset: int = 0  # byte count where output starts (a frame boundary; 0 normally)
    end_offset: int = 0  # one past the last received byte
    first_sequence: int | None = None
    last_sequence: int | None = None
    gaps: list[tuple[int, int, int]] = dataclasses.field(default_factory=list)
    frames_with_loss: dict[int, int] = dataclasses.field(default_factory=dict)  # frame -> bytes

    @property
    def complete(self) -> bool:
        return self.lost_bytes == 0

    def summary(self) -> str:
        return (
            f"{self.packets} packets, {self.payload_bytes} bytes, lost {self.lost_packets} "
            f"packets / {self.lost_bytes} bytes in {len(self.gaps)} gaps, "
            f"{self.duplicate_packets} duplicate, {self.reordered_packets} reordered, "
            f"{self.late_packets} late"
        )


def parse_payload(payload: bytes) -> tuple[int, int, memoryview]:
    """Splits a DCA1000 data payload into (sequence number, byte count, ADC bytes)."""
    if len(payload) < HEADER_BYTES:
        raise FmcwtrackError(
            f"DCA1000 payload of {len(payload)} bytes is shorter than its {HEADER_BYTES}-byte header"
        )
    seq, lo, hi = struct.unpack_from("<IIH", payload, 0)
    return seq, lo | (hi << 32), memoryview(payload)[HEADER_BYTES:]


def make_payload(sequence: int, byte_count: int, adc: bytes) -> bytes:
    """Builds a DCA1000 data payload (for tests and simulators)."""
    return struct.pack("<IIH", sequence, byte_count & 0xFFFFFFFF, byte_count >> 32) + bytes(adc)


class PacketReassembler:
    """Turns DCA1000 data payloads (in arrival order) into whole frames of ``frame_bytes`` bytes.

    ``feed(payload)`` returns the frames completed by that packet (often none); ``flush()``
    declares the remaining gaps lost and returns the last whole frames; afterwards ``tail``
    holds the bytes of an incomplete last frame. ``report`` accumulates a ``GapReport``.
    """

    def __init__(self, frame_bytes: int, reorder_window: int = 64, max_gap_bytes: int = 256 << 20):
        if frame_bytes <= 0:
            raise FmcwtrackError(f"frame_bytes must be positive, got {frame_bytes}")
        if reorder_window < 0:
            raise FmcwtrackError(f"reorder_window must be >= 0, got {reorder_window}")
        self.frame_bytes = int(frame_bytes)
        self.reorder_window = int(reorder_window)
        self.max_gap_bytes = int(max_gap_bytes)
        self.report = GapReport()
        self.tail = b""
        self._pending: dict[int, tuple[int, bytes]] = {}  # byte offset -> (seq, adc bytes)
        self._committed: int | None = None  # stream offset up to which bytes are final
        self._last_seq: int | None = None  # sequence number of the packet ending at _committed
        self._frame = bytearray()
        self._frame_index = 0
        self._frame_lost = 0
        self._frame_lost_packets = 0
        self._future_lost_packets: dict[int, int] = {}  # frame index -> lost packets
        self._flushed = False

    # -- input ---------------------------------------------------------------------------------
    def feed(self, payload: bytes) -> list[Frame]:
        if self._flushed:
            raise FmcwtrackError("PacketReassembler: feed() after flush()")
        if len(payload) < HEADER_BYTES:
            self.report.malformed_packets += 1
            return []
        seq, offset, adc = parse_payload(payload)
        rep = self.report
        rep.first_sequence = seq if rep.first_sequence is None else min(rep.first_sequence, seq)
        if offset == self._committed and not self._pending:
            # In order with nothing held: placed at once (what _drain would do, without the
            # window bookkeeping; the common case of a live stream).
            rep.last_sequence = seq if rep.last_sequence is None else max(rep.last_sequence, seq)
            rep.packets += 1
            rep.payload_bytes += len(adc)
            self._last_seq = seq
            out: list[Frame] = []
            self._write(adc, len(adc), out)
            rep.end_offset = max(rep.end_offset, self._committed)
            return out
        end = offset + len(adc)
        if self._committed is None:  # not started: hold packets (see _drain)
            if offset in self._pending:
                rep.duplicate_packets += 1
                return []
        elif end <= self._committed or offset in self._pending:
            if offset in self._pending or self._was_received(offset, end):
                rep.duplicate_packets += 1
            else:
                rep.late_packets += 1
            return []
        elif offset < self._committed:  # partial overlap with final bytes: keep the new part
            adc = adc[self._committed - offset :]
            offset = self._committed
        if self._pending and offset < max(self._pending):
            rep.reordered_packets += 1
        self._pending[offset] = (seq, bytes(adc))
        rep.last_sequence = seq if rep.last_sequence is None else max(rep.last_sequence, seq)
        out: list[Frame] = []
        self._drain(out, force=False)
        return out

    def feed_all(self, payloads: Iterable[bytes]) -> Iterator[Frame]:
        """Feeds every payload and flushes at the end, yielding frames as they complete."""
        for p in payloads:
            yield from self.feed(p)
        yield from self.flush()

    def flush(self) -> list[Frame]:
        out: list[Frame] = []
        if not self._flushed:
            self._drain(out, force=True)
            self.tail = bytes(self._frame)
        self._flushed = True
        return out

    # -- internals -----------------------------------------------------------------------------
    def _was_received(self, offset: int, end: int) -> bool:
        for g_off, g_len, _ in reversed(self.report.gaps):
            if g_off < end and offset < g_off + g_len:
                return False
            if g_off + g_len <= offset:
                break
        return True

    def _drain(self, out: list[Frame], force: bool) -> None:
        rep = self.report
        if self._committed is None:
            # The start is fixed once the window is full (or at byte count 0, or at flush), so
            # that the first packet to arrive need not be the first one sent.
            if not self._pending:
                return
            first = min(self._pending)
            if first != 0 and not force and len(self._pending) <= self.reorder_window:
                return
            start = first - first % self.frame_bytes
            rep.start_offset = start
            self._committed = start
            self._frame_index = start // self.frame_bytes
        while self._pending:
            first = min(self._pending)
            if first > self._committed:
                if not force and len(self._pending) <= self.reorder_window:
                    return
                # A gap: declare it lost.
                seq = self._pending[first][0]
                # Before the first packet (a capture joined late) no sequence number is known.
                n_lost = max(0, seq - self._last_seq - 1) if self._last_seq is not None else 0
                gap = first - self._committed
                if gap > self.max_gap_bytes:
                    raise FmcwtrackError(
                        f"DCA1000 packet {seq}: byte count {first} jumps {gap} bytes past the "
                        f"data so far (max_gap_bytes {self.max_gap_bytes}): not DCA1000 data, or "
                        "a corrupt byte count"
                    )
                rep.gaps.append((self._committed, gap, n_lost))
                rep.lost_bytes += gap
                rep.lost_packets += n_lost
                self._append_zeros(gap, n_lost, out)
            seq, data = self._pending.pop(first)
            if first < self._committed:  # overlapped by a packet committed just before
                data = data[self._committed - first :]
                if not data:
                    rep.duplicate_packets += 1
                    continue
            rep.packets += 1
            rep.payload_bytes += len(data)
            self._last_seq = seq
            self._append(data, out)
        rep.end_offset = max(rep.end_offset, self._committed)

    def _append_zeros(self, n: int, n_packets: int, out: list[Frame]) -> None:
        # Spread the lost packets evenly over the gap to attribute them to frames.
        start = self._committed
        for k in range(n_packets):
            pos = start + (k * n) // max(n_packets, 1)
            f = pos // self.frame_bytes
            if f == self._frame_index:
                self._frame_lost_packets += 1
            else:
                self._future_lost_packets[f] = self._future_lost_packets.get(f, 0) + 1
        self._write(None, n, out)

    def _append(self, data: bytes, out: list[Frame]) -> None:
        self._write(data, len(data), out)

    def _write(self, data: bytes | None, n: int, out: list[Frame]) -> None:
        pos = 0
        while pos < n:
            room = self.frame_bytes - len(self._frame)
            take = min(room, n - pos)
            if data is None:
                self._frame += bytes(take)
                self._frame_lost += take
            else:
                self._frame += data[pos : pos + take]
            pos += take
            self._committed += take
            if len(self._frame) == self.frame_bytes:
                self._emit(out)

    def _emit(self, out: list[Frame]) -> None:
        frame = Frame(
            self._frame_index, bytes(self._frame), self._frame_lost, self._frame_lost_packets
        )
        if self._frame_lost:
            self.report.frames_with_loss[self._frame_index] = self._frame_lost
        out.append(frame)
        self._frame = bytearray()
        self._frame_index += 1
        self._frame_lost = 0
        self._frame_lost_packets = self._future_lost_packets.pop(self._frame_index, 0)


# -- pcap files ------------------------------------------------------------------------------------
def iter_pcap_udp(path: str | os.PathLike) -> Iterator[tuple[int, int, bytes]]:
    """Yields ``(src_port, dst_port, udp_payload)`` for every UDP/IPv4 record of a pcap or pcapng
    file, and ``(-1, -1, b"")`` for every other record (so callers can count them)."""
    path = os.fspath(path)
    try:
        f = open(path, "rb")
    except OSError as e:
        raise FmcwtrackError(f"{path}: cannot open capture: {e.strerror or e}") from None
    with f:
        size = os.fstat(f.fileno()).st_size
        if size < 24:
            raise FmcwtrackError(f"{path}: {size} bytes is too short for a pcap file header")
        # Records are sliced out of the map as bytes (a copy of ~1.5 kB each), so no buffer
        # export outlives the map.
        with mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ) as mm:
            if mm[:4] == b"\x0a\x0d\x0d\x0a":
                records = _pcapng_records(mm, path)
            else:
                records = _pcap_records(mm, path)
            for link, frame, _ in records:
                yield _udp_of(link, frame)


def iter_pcap_udp_timed(path: str | os.PathLike) -> Iterator[tuple[float, int, int, bytes]]:
    """Like ``iter_pcap_udp`` with each record's capture time in seconds first (pcapng
    timestamps are read at their default microsecond resolution)."""
    path = os.fspath(path)
    try:
        f = open(path, "rb")
    except OSError as e:
        raise FmcwtrackError(f"{path}: cannot open capture: {e.strerror or e}") from None
    with f:
        if os.fstat(f.fileno()).st_size < 24:
            raise FmcwtrackError(f"{path}: too short for a pcap file header")
        with mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ) as mm:
            if mm[:4] == b"\x0a\x0d\x0d\x0a":
                records = _pcapng_records(mm, path)
            else:
                records = _pcap_records(mm, path)
            for link, frame, ts in records:
                yield (ts, *_udp_of(link, frame))


def _pcap_records(view, path: str) -> Iterator[tuple[int, bytes, float]]:
    magic = bytes(view[:4])
    table = {
        b"\xd4\xc3\xb2\xa1": "<",  # microsecond, little-endian file
        b"\xa1\xb2\xc3\xd4": ">",
        b"\x4d\x3c\xb2\xa1": "<",  # nanosecond variant
        b"\xa1\xb2\x3c\x4d": ">",
    }
    if magic not in table:
        raise FmcwtrackError(f"{path}: not a pcap file (magic {magic.hex()})")
    e = table[magic]
    tick = 1e-9 if magic in (b"\x4d\x3c\xb2\xa1", b"\xa1\xb2\x3c\x4d") else 1e-6
    _, _, _, _, _, link = struct.unpack_from(e + "HHiIII", view, 4)
    link &= 0x0FFFFFFF
    off = 24
    n = len(view)
    index = 0
    while off < n:
        if off + 16 > n:
            raise FmcwtrackError(
                f"{path}: record {index}: truncated record header at byte {off} (file ends)"
            )
        sec, frac, incl = struct.unpack_from(e + "III", view, off)
        if off + 16 + incl > n:
            raise FmcwtrackError(
                f"{path}: record {index}: captured length {incl} runs past the end of the file"
            )
        yield link, view[off + 16 : off + 16 + incl], sec + frac * tick
        off += 16 + incl
        index += 1


def _pcapng_records(view, path: str) -> Iterator[tuple[int, bytes, float]]:
    n = len(view)
    off = 0
    e = "<"
    links: list[int] = []
    index = 0
    while off + 12 <= n:
        btype = struct.unpack_from(e + "I", view, off)[0]
        if btype == 0x0A0D0D0A:  # section header: byte order from its magic
            bom = bytes(view[off + 8 : off + 12])
            e = "<" if bom == b"\x4d\x3c\x2b\x1a" else ">"
            links = []
        blen = struct.unpack_from(e + "I", view, off + 4)[0]
        if blen < 12 or blen % 4 or off + blen > n:
            raise FmcwtrackError(f"{path}: pcapng block {index}: bad block length {blen}")
        body = view[off + 8 : off + blen - 4]
        if btype == 1:  # interface description
            links.append(struct.unpack_from(e + "H", body, 0)[0])
        elif btype == 6:  # enhanced packet
            iface, ts_hi, ts_lo, cap = struct.unpack_from(e + "IIII", body, 0)
            if iface >= len(links):
                raise FmcwtrackError(f"{path}: pcapng block {index}: unknown interface {iface}")
            yield links[iface], body[20 : 20 + cap], ((ts_hi << 32) | ts_lo) * 1e-6
        elif btype == 3:  # simple packet (interface 0)
            orig = struct.unpack_from(e + "I", body, 0)[0]
            yield (
                (links[0] if links else _LINK_ETHERNET),
                body[4 : 4 + min(orig, len(body) - 4)],
                0.0,
            )
        off += blen
        index += 1
    if off != n:
        raise FmcwtrackError(f"{path}: pcapng: truncated block at byte {off}")


_NOT_UDP = (-1, -1, b"")


def _udp_of(link: int, frame: bytes) -> tuple[int, int, bytes]:
    if link == _LINK_ETHERNET:
        if len(frame) < 14:
            return _NOT_UDP
        ethertype = struct.unpack_from(">H", frame, 12)[0]
        ip = 14
        while ethertype in (0x8100, 0x88A8) and len(frame) >= ip + 4:  # VLAN tags
            ethertype = struct.unpack_from(">H", frame, ip + 2)[0]
            ip += 4
        if ethertype != 0x0800:
            return _NOT_UDP
    elif link in _LINK_RAW:
        ip = 0
    elif link == _LINK_LINUX_SLL:
        if len(frame) < 16 or struct.unpack_from(">H", frame, 14)[0] != 0x0800:
            return _NOT_UDP
        ip = 16
    else:
        return _NOT_UDP
    if len(frame) < ip + 20 or frame[ip] >> 4 != 4:
        return _NOT_UDP
    ihl = (frame[ip] & 0x0F) * 4
    total = struct.unpack_from(">H", frame, ip + 2)[0]
    flags_frag = struct.unpack_from(">H", frame, ip + 6)[0]
    if frame[ip + 9] != 17 or flags_frag & 0x3FFF:  # not UDP, or an IP fragment
        return _NOT_UDP
    udp = ip + ihl
    if len(frame) < udp + 8:
        return _NOT_UDP
    sport, dport, ulen = struct.unpack_from(">HHH", frame, udp)
    # The UDP length trims Ethernet padding (60-byte minimum frames); clamp to what was captured.
    end = min(udp + max(ulen, 8), ip + total if total else len(frame), len(frame))
    return sport, dport, frame[udp + 8 : end]


def iter_pcap_payloads(
    path: str | os.PathLike, data_port: int = DATA_PORT, report: GapReport | None = None
) -> Iterator[bytes]:
    """The DCA1000 data payloads of a pcap file (UDP to ``data_port``), in file order. Other
    records (command responses on port 4096, non-UDP traffic) are counted in
    ``report.other_packets`` when a report is given."""
    for _, dport, payload in iter_pcap_udp(path):
        if dport == data_port:
            yield payload
        elif report is not None:
            report.other_packets += 1


def read_pcap_bytes(
    path: str | os.PathLike, data_port: int = DATA_PORT, reorder_window: int = 64
) -> tuple[bytes, GapReport]:
    """The whole reassembled ADC byte stream of a pcap (from ``report.start_offset`` to
    ``report.end_offset``, gaps zero-filled) and its gap report. Loads everything into memory:
    for captures of many frames use ``read_pcap_capture``."""
    chunk = 1 << 20
    r = PacketReassembler(chunk, reorder_window)
    other = GapReport()
    parts = [f.data for f in r.feed_all(iter_pcap_payloads(path, data_port, other))]
    parts.append(r.tail)
    rep = r.report
    rep.other_packets = other.other_packets
    # frames_with_loss of the internal 1 MiB chunks mean nothing to a caller.
    rep.frames_with_loss = {}
    data = b"".join(parts)[: rep.end_offset - rep.start_offset]
    if rep.first_sequence is None:
        raise FmcwtrackError(f"{os.fspath(path)}: no DCA1000 data packets (UDP port {data_port})")
    return data, rep


class PcapCapture:
    """The whole frames of a DCA1000 pcap as complex64 cubes ``(chirp, rx, sample)``.

    Construction makes one pass over the file (memory-mapped) to count frames and build the gap
    ``report``; iteration reassembles again, yielding one frame at a time (bounded memory).
    ``tail_bytes`` counts the bytes of an incomplete last frame, which is not yielded; a capture
    with no whole frame is an error (``read_pcap_bytes`` still gives its bytes).
    """

    def __init__(
        self,
        path: str | os.PathLike,
        config,
        iq_swap: bool | None = None,
        data_port: int = DATA_PORT,
        reorder_window: int = 64,
    ):
        self.path = os.fspath(path)
        self.config = config
        config.validate()
        self.iq_swap = bool(config.iq_swap if iq_swap is None else iq_swap)
        if config.samples_per_chirp % 2:
            raise FmcwtrackError(f"{self.path}: samples_per_chirp must be even for DCA1000 data")
        self.frame_bytes = int(config.frame_bytes)
        self.data_port = data_port
        self.reorder_window = reorder_window
        self.shape = (config.chirps_per_frame, config.num_rx, config.samples_per_chirp)
        r = self._reassembler()
        self.frame_indices: list[int] = []
        self.frame_lost_bytes: list[int] = []
        other = GapReport()
        for fr in r.feed_all(iter_pcap_payloads(self.path, data_port, other)):
            self.frame_indices.append(fr.index)
            self.frame_lost_bytes.append(fr.lost_bytes)
        self.report = r.report
        self.report.other_packets = other.other_packets
        self.tail_bytes = len(r.tail)
        if self.report.first_sequence is None:
            raise FmcwtrackError(f"{self.path}: no DCA1000 data packets (UDP port {data_port})")
        if not self.frame_indices:
            raise FmcwtrackError(
                f"{self.path}: capture of {self.tail_bytes} bytes is shorter than one frame "
                f"({self.frame_bytes} bytes); fmcwtrack.io.pcap.read_pcap_bytes gives the raw bytes"
            )

    def _reassembler(self) -> PacketReassembler:
        return PacketReassembler(self.frame_bytes, self.reorder_window)

    def __len__(self) -> int:
        return len(self.frame_indices)

    def frames(self) -> Iterator[Frame]:
        """The reassembled frames (raw bytes and per-frame loss)."""
        r = self._reassembler()
        yield from r.feed_all(iter_pcap_payloads(self.path, self.data_port))

    def __iter__(self) -> Iterator[np.ndarray]:
        for fr in self.frames():
            yield _core.decode_dca1000_frame(fr.int16(), *self.shape, self.iq_swap)


def read_pcap_capture(
    path: str | os.PathLike,
    config,
    iq_swap: bool | None = None,
    data_port: int = DATA_PORT,
    reorder_window: int = 64,
) -> PcapCapture:
    """Opens a DCA1000 pcap; iterate it for complex64 cubes ``(chirp, rx, sample)``."""
    return PcapCapture(path, config, iq_swap, data_port, reorder_window)


def iter_stream_cubes(
    payloads: Iterable[bytes],
    config,
    iq_swap: bool | None = None,
    reorder_window: int = 64,
    reassembler: PacketReassembler | None = None,
) -> Iterator[tuple[np.ndarray, Frame]]:
    """Live use: DCA1000 data payloads (e.g. ``sock.recv(2048)`` in a loop on port 4098) ->
    ``(cube, frame)`` pairs as frames complete; ``frame`` carries the frame index and its loss.
    Pass ``reassembler`` to read its ``report`` while streaming."""
    config.validate()
    swap = bool(config.iq_swap if iq_swap is None else iq_swap)
    shape = (config.chirps_per_frame, config.num_rx, config.samples_per_chirp)
    r = reassembler or PacketReassembler(int(config.frame_bytes), reorder_window)
    if r.frame_bytes != config.frame_bytes:
        raise FmcwtrackError(
            f"reassembler frame_bytes {r.frame_bytes} differs from the config's {config.frame_bytes}"
        )
    for fr in r.feed_all(payloads):
        yield _core.decode_dca1000_frame(fr.int16(), *shape, swap), fr


def decode_samples(data: bytes, iq_swap: bool) -> np.ndarray:
    """Decodes a DCA1000 byte stream (a whole number of 8-byte groups) into a flat complex64
    array of samples in stream order, via the core's frame decoder."""
    if len(data) % 8:
        raise FmcwtrackError(f"{len(data)} bytes is not a whole number of 4-int16 groups")
    raw = np.frombuffer(data, dtype="<i2")
    n = raw.size // 2
    return _core.decode_dca1000_frame(raw, 1, 1, n, iq_swap).reshape(-1)


def write_pcap_udp(
    path: str | os.PathLike,
    records: Iterable[tuple[float, bytes]],
    dst_port: int = DATA_PORT,
    src: tuple[str, int] = ("192.168.33.180", 1024),
    dst_ip: str = "192.168.33.30",
) -> int:
    """Writes ``(seconds, udp_payload)`` records as a classic microsecond pcap of Ethernet /
    IPv4 / UDP frames (for tests and simulators), atomically. Returns the record count."""
    import socket as _socket

    from .atomic import atomic_write

    s_ip, d_ip = _socket.inet_aton(src[0]), _socket.inet_aton(dst_ip)
    n = 0
    with atomic_write(path, "wb") as f:
        f.write(struct.pack("<IHHiIII", 0xA1B2C3D4, 2, 4, 0, 0, 65535, _LINK_ETHERNET))
        for t, payload in records:
            udp = struct.pack(">HHHH", src[1], dst_port, 8 + len(payload), 0) + bytes(payload)
            ip = struct.pack(
                ">BBHHHBBH4s4s", 0x45, 0, 20 + len(udp), n & 0xFFFF, 0, 64, 17, 0, s_ip, d_ip
            )
            eth = b"\x00\x11\x22\x33\x44\x55" + b"\x66\x77\x88\x99\xaa\xbb" + b"\x08\x00"
            frame = eth + ip + udp
            sec = int(t)
            usec = int(round((t - sec) * 1e6))
            if usec >= 1_000_000:
                sec, usec = sec + 1, usec - 1_000_000
            f.write(struct.pack("<IIII", sec, usec, len(frame), len(frame)) + frame)
            n += 1
    return n
