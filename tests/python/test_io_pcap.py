"""DCA1000 UDP packet reassembly (synthetic streams and pcap files written here)."""

from __future__ import annotations

import struct

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fmcwtrack
from fmcwtrack.errors import FmcwtrackError
from fmcwtrack.io import open_capture
from fmcwtrack.io.pcap import (
    PacketReassembler,
    iter_stream_cubes,
    make_payload,
    parse_payload,
    read_pcap_bytes,
    read_pcap_capture,
)


def packetize(stream: bytes, sizes, start_seq=1, start_offset=0):
    """[(seq, offset, payload)] cutting ``stream`` into packets of the given sizes (cycled)."""
    out = []
    off = 0
    seq = start_seq
    k = 0
    while off < len(stream):
        n = sizes[k % len(sizes)]
        k += 1
        chunk = stream[off : off + n]
        out.append((seq, start_offset + off, make_payload(seq, start_offset + off, chunk)))
        off += len(chunk)
        seq += 1
    return out


def reassemble(payloads, frame_bytes, window=64):
    r = PacketReassembler(frame_bytes, reorder_window=window)
    frames = []
    for p in payloads:
        frames.extend(r.feed(p))
    frames.extend(r.flush())
    return frames, r


def expected_stream(stream: bytes, packets, dropped: set[int]) -> bytes:
    buf = bytearray(stream)
    for i in dropped:
        _, off, p = packets[i]
        n = len(p) - 10
        buf[off : off + n] = bytes(n)
    return bytes(buf)


def test_payload_header_round_trip():
    p = make_payload(7, (3 << 32) + 1234, b"\x01\x02")
    seq, count, adc = parse_payload(p)
    assert (seq, count, bytes(adc)) == (7, (3 << 32) + 1234, b"\x01\x02")
    assert p[:10] == struct.pack("<I", 7) + (1234).to_bytes(4, "little") + (3).to_bytes(2, "little")
    with pytest.raises(FmcwtrackError, match="shorter than its 10-byte header"):
        parse_payload(b"\x00" * 9)


@pytest.mark.parametrize(
    ("frame_bytes", "packet"), [(1000, 1456), (4096, 1456), (2912, 1456), (64, 1456)]
)
def test_in_order_exact_when_frame_not_multiple_of_packet(rng, frame_bytes, packet):
    extra = min(123, frame_bytes - 1)
    stream = rng.integers(0, 256, 10 * frame_bytes + extra, dtype=np.uint8).tobytes()
    packets = packetize(stream, [packet])
    frames, r = reassemble([p for _, _, p in packets], frame_bytes)
    assert [f.index for f in frames] == list(range(10))
    assert b"".join(f.data for f in frames) == stream[: 10 * frame_bytes]
    assert r.tail == stream[10 * frame_bytes :]
    assert r.report.complete and r.report.lost_packets == 0 and r.report.gaps == []
    assert r.report.packets == len(packets)
    assert r.report.end_offset == len(stream)


def test_lost_packets_zero_filled_and_reported_per_frame(rng):
    frame_bytes = 5000
    stream = rng.integers(1, 256, 6 * frame_bytes, dtype=np.uint8).tobytes()  # no zero bytes
    packets = packetize(stream, [1456, 1000, 368])
    dropped = {3, 4, 9, 17}
    frames, r = reassemble(
        [p for i, (_, _, p) in enumerate(packets) if i not in dropped], frame_bytes
    )
    got = b"".join(f.data for f in frames) + r.tail
    assert got == expected_stream(stream, packets, dropped)
    lost = sum(len(packets[i][2]) - 10 for i in dropped)
    rep = r.report
    assert rep.lost_bytes == lost
    assert rep.lost_packets == len(dropped)
    assert len(rep.gaps) == 3  # {3,4} is one gap
    assert rep.gaps[0] == (packets[3][1], len(packets[3][2]) + len(packets[4][2]) - 20, 2)
    # Per-frame: zero-filled bytes per frame add up, and match where the gaps fall.
    per_frame = {f.index: f.lost_bytes for f in frames if f.lost_bytes}
    assert per_frame == rep.frames_with_loss
    assert sum(per_frame.values()) == lost
    zeros = np.frombuffer(got, np.uint8).reshape(-1, frame_bytes) == 0
    assert {i: int(z.sum()) for i, z in enumerate(zeros) if z.any()} == per_frame
    assert sum(f.lost_packets for f in frames) == len(dropped)


def test_reordering_within_window_is_exact(rng):
    frame_bytes = 3000
    stream = rng.integers(0, 256, 8 * frame_bytes, dtype=np.uint8).tobytes()
    packets = packetize(stream, [1456])
    order = list(range(len(packets)))
    for i in range(0, len(order) - 3, 4):  # swap neighbours and move some 3 places
        order[i], order[i + 3] = order[i + 3], order[i]
    frames, r = reassemble([packets[i][2] for i in order], frame_bytes, window=8)
    assert b"".join(f.data for f in frames) == stream
    assert r.report.complete and r.report.reordered_packets > 0


def test_duplicates_are_dropped(rng):
    stream = rng.integers(0, 256, 9000, dtype=np.uint8).tobytes()
    packets = packetize(stream, [1456])
    feed = []
    for _, _, p in packets:
        feed += [p, p]
    feed.insert(3, packets[0][2])  # a stale duplicate after its bytes were committed
    frames, r = reassemble(feed, 3000)
    assert b"".join(f.data for f in frames) + r.tail == stream
    assert r.report.duplicate_packets == len(packets) + 1
    assert r.report.complete


def test_late_packet_beyond_window_stays_lost(rng):
    stream = rng.integers(1, 256, 20 * 1456, dtype=np.uint8).tobytes()
    packets = packetize(stream, [1456])
    order = [i for i in range(len(packets)) if i != 2] + [2]  # packet 2 arrives last
    frames, r = reassemble([packets[i][2] for i in order], 1456 * 4, window=4)
    got = b"".join(f.data for f in frames) + r.tail
    assert got == expected_stream(stream, packets, {2})
    assert r.report.late_packets == 1 and r.report.lost_packets == 1
    # With a window wide enough, the same order is exact.
    frames, r = reassemble([packets[i][2] for i in order], 1456 * 4, window=32)
    assert b"".join(f.data for f in frames) + r.tail == stream and r.report.complete


def test_partial_overlap_keeps_new_bytes(rng):
    stream = rng.integers(0, 256, 4000, dtype=np.uint8).tobytes()
    feed = [
        make_payload(1, 0, stream[:1500]),
        make_payload(2, 1000, stream[1000:2500]),  # overlaps the first by 500 bytes
        make_payload(3, 2500, stream[2500:]),
    ]
    frames, r = reassemble(feed, 1000)
    assert b"".join(f.data for f in frames) == stream
    assert r.report.complete and r.report.payload_bytes == 4000


def test_capture_joined_late_starts_at_frame_boundary(rng):
    frame_bytes = 2000
    stream = rng.integers(1, 256, 10 * frame_bytes, dtype=np.uint8).tobytes()
    packets = packetize(stream, [700])
    # The first packets were missed: the first one seen starts at byte 4900 (frame 2).
    first = next(i for i, (_, off, _) in enumerate(packets) if off >= 4900)
    frames, r = reassemble([p for _, _, p in packets[first:]], frame_bytes)
    assert frames[0].index == 2
    start = packets[first][1]
    assert r.report.start_offset == 4000
    assert frames[0].lost_bytes == start - 4000
    assert frames[0].data[: start - 4000] == bytes(start - 4000)
    assert b"".join(f.data for f in frames) + r.tail == bytes(start - 4000) + stream[start:]


def test_first_packet_out_of_order_still_starts_at_lowest(rng):
    stream = rng.integers(0, 256, 6000, dtype=np.uint8).tobytes()
    packets = packetize(stream, [1000])
    feed = [packets[1][2], packets[0][2]] + [p for _, _, p in packets[2:]]
    frames, r = reassemble(feed, 2000)
    assert b"".join(f.data for f in frames) == stream and r.report.complete


def test_malformed_and_feed_after_flush():
    r = PacketReassembler(100)
    assert r.feed(b"\x01\x02") == []
    assert r.report.malformed_packets == 1
    r.flush()
    with pytest.raises(FmcwtrackError, match="after flush"):
        r.feed(make_payload(1, 0, b"ab"))
    with pytest.raises(FmcwtrackError, match="frame_bytes"):
        PacketReassembler(0)


@settings(max_examples=60, deadline=None)
@given(
    data=st.data(),
    frame_bytes=st.integers(8, 3000),
    total=st.integers(1, 12000),
    sizes=st.lists(st.integers(1, 1500), min_size=1, max_size=5),
    window=st.integers(0, 16),
)
def test_property_reassembly(data, frame_bytes, total, sizes, window):
    """Random packet sizes, frame sizes, drops, duplicates and bounded reordering: the output is
    the stream with exactly the dropped packets' bytes zeroed, and the report counts them."""
    rng = np.random.default_rng(data.draw(st.integers(0, 2**31)))
    stream = rng.integers(1, 256, total, dtype=np.uint8).tobytes()
    packets = packetize(stream, sizes)
    n = len(packets)
    keep_first = data.draw(st.booleans())
    drop_p = data.draw(st.floats(0, 0.4))
    dropped = {i for i in range(n) if rng.random() < drop_p and not (keep_first and i == 0)}
    kept = [i for i in range(n) if i not in dropped]
    if not kept:
        return
    # Reorder: displace packets by at most `window` positions (a sort of noisy keys).
    keys = [k + rng.uniform(0, window) for k in range(len(kept))] if window else range(len(kept))
    order = [kept[j] for j in np.argsort(np.asarray(keys, float), kind="stable")]
    dups = [i for i in order if rng.random() < 0.1]
    feed = [packets[i][2] for i in order] + [packets[i][2] for i in dups]
    frames, r = reassemble(feed, frame_bytes, window=window + 1)
    rep = r.report
    first_off, last_end = packets[kept[0]][1], packets[kept[-1]][1] + len(packets[kept[-1]][2]) - 10
    start = first_off - first_off % frame_bytes
    expect = bytearray(expected_stream(stream, packets, dropped)[start:last_end])
    expect[: first_off - start] = bytes(first_off - start)
    got = b"".join(f.data for f in frames) + r.tail
    assert got == bytes(expect)
    assert [f.index for f in frames] == list(
        range(start // frame_bytes, start // frame_bytes + len(frames))
    )
    assert all(len(f.data) == frame_bytes for f in frames) and len(r.tail) < frame_bytes
    inner = [i for i in dropped if kept[0] < i < kept[-1]]
    assert rep.lost_packets == len(inner)
    assert rep.lost_bytes == sum(len(packets[i][2]) - 10 for i in inner) + first_off - start
    assert rep.late_packets == 0
    assert rep.packets == len(kept)
    assert rep.duplicate_packets == len(dups)
    assert (
        sum(f.lost_bytes for f in frames) + int(np.sum(np.frombuffer(r.tail, np.uint8) == 0))
        == rep.lost_bytes
    )


# -- pcap files ----------------------------------------------------------------------------------
def udp_frame(payload: bytes, dport: int, sport: int = 1024, vlan: bool = False) -> bytes:
    udp = struct.pack(">HHHH", sport, dport, 8 + len(payload), 0) + payload
    ip = struct.pack(
        ">BBHHHBBH4s4s",
        0x45,
        0,
        20 + len(udp),
        0,
        0x4000,
        64,
        17,
        0,
        bytes([192, 168, 33, 180]),
        bytes([192, 168, 33, 30]),
    )
    eth = b"\xff" * 6 + b"\x11" * 6 + ((b"\x81\x00\x00\x05") if vlan else b"") + b"\x08\x00"
    frame = eth + ip + udp
    return frame + bytes(max(0, 60 - len(frame)))  # Ethernet minimum-size padding


def write_pcap(path, frames, endian="<", nanosecond=False, link=1):
    magic = 0xA1B23C4D if nanosecond else 0xA1B2C3D4
    out = [struct.pack(endian + "IHHiIII", magic, 2, 4, 0, 0, 65535, link)]
    for i, fr in enumerate(frames):
        out.append(struct.pack(endian + "IIII", 1000 + i, 0, len(fr), len(fr)) + fr)
    path.write_bytes(b"".join(out))


def small_config():
    c = fmcwtrack.RadarConfig.default()
    c.samples_per_chirp = 32
    c.loops_per_frame = 4
    c.num_rx = 2
    return c


def make_cubes(rng, cfg, n):
    shape = (cfg.chirps_per_frame, cfg.num_rx, cfg.samples_per_chirp)
    re = rng.integers(-2000, 2000, (n, *shape))
    im = rng.integers(-2000, 2000, (n, *shape))
    return (re + 1j * im).astype(np.complex64)


@pytest.mark.parametrize(
    ("endian", "ns", "vlan"), [("<", False, False), (">", False, True), ("<", True, False)]
)
def test_pcap_capture_round_trip(tmp_path, rng, endian, ns, vlan):
    cfg = small_config()
    cfg.iq_swap = True
    cubes = make_cubes(rng, cfg, 3)
    stream = b"".join(
        fmcwtrack._core.encode_dca1000_frame(c, True).astype("<i2").tobytes() for c in cubes
    )
    stream += b"\x07" * 100  # a partial fourth frame
    assert cfg.frame_bytes % 1456 != 0
    frames = [udp_frame(b"\x5a\xa5\x09\x00\x00\x00\xaa\xee", 4096, vlan=vlan)]
    frames += [udp_frame(p, 4098, vlan=vlan) for _, _, p in packetize(stream, [1456])]
    frames.insert(3, b"\x00" * 20)  # a non-IP record
    path = tmp_path / "cap.pcap"
    write_pcap(path, frames, endian, ns)

    cap = read_pcap_capture(path, cfg)
    assert len(cap) == 3 and cap.tail_bytes == 100
    got = list(cap)
    assert all(g.dtype == np.complex64 and g.shape == cubes[0].shape for g in got)
    np.testing.assert_array_equal(np.stack(got), cubes)
    assert cap.report.complete and cap.report.other_packets == 2
    # open_capture dispatches .pcap here; the explicit iq_swap overrides the config.
    cfg2 = small_config()
    cfg2.iq_swap = False
    np.testing.assert_array_equal(next(iter(open_capture(path, cfg2, iq_swap=True))), cubes[0])
    assert not np.array_equal(next(iter(open_capture(path, cfg2))), cubes[0])

    data, rep = read_pcap_bytes(path)
    assert data == stream and rep.packets == len(packetize(stream, [1456]))


def test_pcap_capture_with_loss_reports_frames(tmp_path, rng):
    cfg = small_config()
    cubes = make_cubes(rng, cfg, 4)
    stream = b"".join(
        fmcwtrack._core.encode_dca1000_frame(c, False).astype("<i2").tobytes() for c in cubes
    )
    packets = packetize(stream, [1456])
    drop = 2
    write_pcap(
        tmp_path / "l.pcap",
        [udp_frame(p, 4098) for i, (_, _, p) in enumerate(packets) if i != drop],
    )
    cap = read_pcap_capture(tmp_path / "l.pcap", cfg)
    assert len(cap) == 4
    assert cap.report.lost_packets == 1 and cap.report.lost_bytes == 1456
    lossy = {packets[drop][1] // cfg.frame_bytes, (packets[drop][1] + 1455) // cfg.frame_bytes}
    assert set(cap.report.frames_with_loss) == lossy
    got = np.stack(list(cap))
    good = [i for i in range(4) if i not in lossy]
    np.testing.assert_array_equal(got[good], cubes[good])


def test_pcapng_is_read(tmp_path, rng):
    stream = rng.integers(0, 256, 4000, dtype=np.uint8).tobytes()

    def block(btype, body):
        body += bytes(-len(body) % 4)
        n = len(body) + 12
        return struct.pack("<II", btype, n) + body + struct.pack("<I", n)

    blocks = [block(0x0A0D0D0A, struct.pack("<IHHq", 0x1A2B3C4D, 1, 0, -1))]
    blocks.append(block(1, struct.pack("<HHI", 1, 0, 65535)))
    for _, _, p in packetize(stream, [1456]):
        fr = udp_frame(p, 4098)
        blocks.append(block(6, struct.pack("<IIIII", 0, 0, 0, len(fr), len(fr)) + fr))
    (tmp_path / "c.pcapng").write_bytes(b"".join(blocks))
    data, rep = read_pcap_bytes(tmp_path / "c.pcapng")
    assert data == stream and rep.complete


def test_pcap_errors(tmp_path):
    bad = tmp_path / "bad.pcap"
    bad.write_bytes(b"\x00" * 40)
    with pytest.raises(FmcwtrackError, match="not a pcap file"):
        read_pcap_bytes(bad)
    short = tmp_path / "short.pcap"
    short.write_bytes(b"\xd4\xc3")
    with pytest.raises(FmcwtrackError, match="too short"):
        read_pcap_bytes(short)
    trunc = tmp_path / "trunc.pcap"
    write_pcap(trunc, [udp_frame(make_payload(1, 0, b"\x01" * 64), 4098)])
    trunc.write_bytes(trunc.read_bytes()[:-10])
    with pytest.raises(FmcwtrackError, match="record 0: captured length .* past the end"):
        read_pcap_bytes(trunc)
    empty = tmp_path / "cmd.pcap"
    write_pcap(empty, [udp_frame(b"\x5a\xa5\x01\x00\x00\x00\xaa\xee", 4096)])
    with pytest.raises(FmcwtrackError, match="no DCA1000 data packets"):
        read_pcap_bytes(empty)
    with pytest.raises(FmcwtrackError, match="cannot open"):
        read_pcap_bytes(tmp_path / "missing.pcap")
    frag = tmp_path / "frag.pcap"
    write_pcap(frag, [udp_frame(make_payload(1, 0, b"\x01" * 64), 4098)])
    with pytest.raises(FmcwtrackError, match="shorter than one frame"):
        read_pcap_capture(frag, small_config())


def test_implausible_gap_is_an_error():
    r = PacketReassembler(1000, reorder_window=0)
    r.feed(make_payload(1, 0, b"\x01" * 100))
    with pytest.raises(FmcwtrackError, match=r"packet 2: byte count 1099511627776 jumps"):
        r.feed(make_payload(2, 1 << 40, b"\x01" * 100))


@pytest.mark.parametrize("link", [101, 113])
def test_raw_ip_and_linux_cooked_links(tmp_path, rng, link):
    stream = rng.integers(0, 256, 3000, dtype=np.uint8).tobytes()
    frames = []
    for _, _, p in packetize(stream, [1456]):
        ip_udp = udp_frame(p, 4098)[14:]  # strip the Ethernet header (padding is harmless)
        if link == 113:  # Linux cooked: 14 bytes, then the protocol type
            ip_udp = bytes(14) + b"\x08\x00" + ip_udp
        frames.append(ip_udp)
    write_pcap(tmp_path / "l.pcap", frames, link=link)
    data, rep = read_pcap_bytes(tmp_path / "l.pcap")
    assert data == stream and rep.complete


def test_stream_cubes_from_payload_iterator(rng):
    """A live stream (an iterator of payloads, as a socket hands them over) with one lost and
    two swapped packets gives the cubes, the lossy frame flagged."""
    cfg = small_config()
    cubes = make_cubes(rng, cfg, 3)
    stream = b"".join(
        fmcwtrack._core.encode_dca1000_frame(c, False).astype("<i2").tobytes() for c in cubes
    )
    packets = [p for _, _, p in packetize(stream, [1000])]
    packets[1], packets[2] = packets[2], packets[1]
    del packets[5]  # bytes 5000..5999: frame 2 (frames are 2048 B)
    r = PacketReassembler(cfg.frame_bytes)
    got = list(iter_stream_cubes(iter(packets), cfg, reassembler=r))
    assert [f.index for _, f in got] == [0, 1, 2]
    np.testing.assert_array_equal(got[0][0], cubes[0])
    np.testing.assert_array_equal(got[1][0], cubes[1])
    assert got[2][1].lost_bytes == 1000 and got[2][1].lost_packets == 1
    assert r.report.reordered_packets == 1 and r.report.lost_packets == 1
    with pytest.raises(FmcwtrackError, match="differs from the config"):
        list(iter_stream_cubes([], cfg, reassembler=PacketReassembler(10)))
