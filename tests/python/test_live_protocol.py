"""DCA1000 command protocol, the data-packet guard, the receiver's faults (loopback UDP only)."""

from __future__ import annotations

import socket
import struct
import threading
import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fmcwtrack.errors import FmcwtrackError
from fmcwtrack.io.pcap import PacketReassembler, iter_pcap_udp, make_payload
from fmcwtrack.live import protocol as P
from fmcwtrack.live.dca1000 import DataReceiver, Dca1000Client
from fmcwtrack.live.fake import FakeDca1000

LOOP = "127.0.0.1"


def test_request_layout_matches_ti_bytes():
    # SYSTEM_CONNECT and RECORD_START as TI's CLI sends them: 5A A5, code, size 0, AA EE.
    assert P.encode_request(P.SYSTEM_CONNECT) == bytes.fromhex("5aa509000000aaee")
    assert P.encode_request(P.RECORD_START) == bytes.fromhex("5aa505000000aaee")
    # FPGA config: raw, 2 lanes... 16-bit, 30 s timer.
    req = P.encode_request(P.CONFIG_FPGA_GEN, P.FpgaConfig().encode())
    assert req == bytes.fromhex("5aa5030006000102010203" + "1e" + "aaee")
    # Packet config: 1472 bytes, 25 us = 3125 ticks of 8 ns.
    req = P.encode_request(P.CONFIG_PACKET_DATA, P.PacketConfig().encode())
    assert req == bytes.fromhex("5aa50b000600c005350c0000aaee")
    assert P.decode_request(req) == (P.CONFIG_PACKET_DATA, bytes.fromhex("c005350c0000"))
    assert P.PacketConfig.decode(bytes.fromhex("c005350c0000")) == P.PacketConfig(1472, 25.0)


def test_real_board_responses_decode(real_data):
    """The command responses of the real DCA1000 recording decode, with status 0."""
    path = real_data / "dca1000-udp-pcap-iwr1843" / "test_cmd.pcap"
    statuses = {}
    for _, _, payload in iter_pcap_udp(path):
        code, status = P.decode_response(payload)
        statuses[code] = status
    assert set(statuses) <= set(P.COMMAND_NAMES)
    assert P.SYSTEM_CONNECT in statuses and P.RECORD_START in statuses
    assert all(s == 0 for c, s in statuses.items() if c != P.READ_FPGA_VERSION)
    assert P.fpga_version(statuses[P.READ_FPGA_VERSION]) == "2.8"


@given(st.binary(max_size=600))
@settings(max_examples=150, deadline=None)
def test_fuzz_command_parsers_never_crash(data):
    for fn in (P.decode_request, P.decode_response):
        try:
            fn(data)
        except P.ProtocolError:
            pass


@given(st.integers(0, 0xFFFF), st.binary(max_size=P.MAX_DATA_BYTES))
def test_request_round_trip(code, data):
    assert P.decode_request(P.encode_request(code, data)) == (code, data)


_packet = st.one_of(
    st.binary(max_size=3000),
    st.builds(
        lambda seq, off, n: make_payload(seq, off, bytes(n)),
        st.integers(0, 2**32 - 1),
        st.integers(0, 2**48 - 1),
        st.integers(0, 1600),
    ),
)


@given(st.lists(_packet, max_size=60), st.integers(8, 5000))
@settings(max_examples=60, deadline=None)
def test_fuzz_guard_and_reassembler_bounded(packets, frame_bytes):
    """Whatever arrives: no exception, and memory bounded by the reorder window."""
    guard = P.PacketGuard()
    r = PacketReassembler(frame_bytes, reorder_window=8)
    for p in packets:
        if guard.accept(p):
            r.feed(p)
        assert len(r._pending) <= 9
    r.flush()
    assert guard.report.skipped + r.report.packets + r.report.duplicate_packets + (
        r.report.late_packets + r.report.malformed_packets
    ) <= len(packets)


def test_guard_skips_implausible_packets():
    g = P.PacketGuard()
    assert g.accept(make_payload(1, 0, bytes(1456)))
    assert not g.accept(b"\x00" * 1500)  # oversize
    assert not g.accept(make_payload(5_000_000, 1456, bytes(1456)))  # sequence jump
    assert not g.accept(make_payload(2, 1 << 40, bytes(1456)))  # byte count far ahead
    assert g.accept(make_payload(2, 1456, bytes(1456)))
    assert g.accept(make_payload(40, 1 << 20, bytes(1456)))  # a plausible gap: accepted
    r = g.report
    assert (r.oversize_packets, r.sequence_jumps, r.byte_count_jumps) == (1, 1, 1)


def test_guard_byte_count_backwards():
    g = P.PacketGuard(max_byte_jump=1 << 20)
    assert g.accept(make_payload(1, 10 << 20, bytes(100)))
    assert not g.accept(make_payload(2, 0, bytes(100)))
    assert g.report.byte_count_backwards == 1


def _free_port() -> int:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind((LOOP, 0))
    port = s.getsockname()[1]
    s.close()
    return port


def test_client_talks_to_fake_board():
    with FakeDca1000([], (LOOP, 0)) as fake:
        with Dca1000Client(fake.address, (LOOP, 0), timeout_s=2) as c:
            c.connect()
            c.configure(P.FpgaConfig(), P.PacketConfig())
            assert c.read_fpga_version() == "2.8"
            c.start()
            c.stop()
    assert fake.commands == [
        P.SYSTEM_CONNECT,
        P.RESET_FPGA,
        P.CONFIG_FPGA_GEN,
        P.CONFIG_PACKET_DATA,
        P.READ_FPGA_VERSION,
        P.RECORD_START,
        P.RECORD_STOP,
    ]


def test_board_not_answering_names_ip_and_port():
    with FakeDca1000([], (LOOP, 0), silent=True) as fake:
        with Dca1000Client(fake.address, (LOOP, 0), timeout_s=0.3) as c:
            t0 = time.monotonic()
            with pytest.raises(
                FmcwtrackError,
                match=rf"{LOOP}:{fake.address[1]} did not answer "
                r"SYSTEM_CONNECT",
            ):
                c.connect()
            assert time.monotonic() - t0 < 2


def test_error_status_names_command_and_status():
    with FakeDca1000([], (LOOP, 0), fail={P.CONFIG_FPGA_GEN: 3}) as fake:
        with Dca1000Client(fake.address, (LOOP, 0), timeout_s=1) as c:
            c.connect()
            with pytest.raises(FmcwtrackError, match=r"CONFIG_FPGA_GEN.*failed with status 3"):
                c.configure(P.FpgaConfig(), P.PacketConfig())


def test_async_event_is_kept_not_taken_for_the_answer():
    srv = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    srv.bind((LOOP, 0))

    def board():
        pkt, src = srv.recvfrom(100)
        srv.sendto(P.encode_response(P.SYSTEM_STATUS, 9), src)  # LVDS buffer full
        srv.sendto(b"junk", src)
        srv.sendto(P.encode_response(P.SYSTEM_CONNECT, 0), src)

    t = threading.Thread(target=board)
    t.start()
    with Dca1000Client(srv.getsockname(), (LOOP, 0), timeout_s=2) as c:
        c.connect()
        assert c.event_messages() == ["system status: LVDS buffer full"]
    t.join()
    srv.close()


def _receive(payloads, frame_bytes, idle=0.3):
    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx.bind((LOOP, 0))
    got = []
    recv = DataReceiver(
        rx, frame_bytes, lambda f, t, inc: got.append((f, inc)), idle_timeout_s=idle
    )
    recv.start()
    tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    for p in payloads:
        tx.sendto(p, rx.getsockname())
        time.sleep(0.0002)
    recv.join(10)
    tx.close()
    rx.close()
    return recv, got


def test_stream_stopping_mid_frame_finishes_frame_as_incomplete(rng):
    frame_bytes = 4000
    stream = rng.integers(0, 256, 2 * frame_bytes + 1500, dtype=np.uint8).tobytes()
    payloads = [
        make_payload(k + 1, off, stream[off : off + 1000])
        for k, off in enumerate(range(0, len(stream), 1000))
    ]
    recv, got = _receive(payloads, frame_bytes)
    assert [inc for _, inc in got] == [False, False, True]
    assert got[2][0].data[:1500] == stream[2 * frame_bytes :]
    assert got[2][0].data[1500:] == bytes(frame_bytes - 1500)
    assert recv.stats.stream_stopped_mid_frame and "stream stopped" in recv.end_reason


def test_receiver_skips_garbage_with_bounded_state(rng):
    frame_bytes = 2000
    stream = rng.integers(0, 256, 3 * frame_bytes, dtype=np.uint8).tobytes()
    good = [
        make_payload(k + 1, off, stream[off : off + 500])
        for k, off in enumerate(range(0, len(stream), 500))
    ]
    bad = [
        b"\xff" * 1600,  # oversize
        make_payload(9_000_000, 500, bytes(500)),  # sequence jump of millions
        make_payload(3, 1 << 45, bytes(500)),  # byte count jumps far ahead
        b"\x01\x02",  # short
    ]
    payloads = good[:3] + bad + good[3:]
    recv, got = _receive(payloads, frame_bytes)
    assert [f.data for f, _ in got] == [
        stream[i * frame_bytes : (i + 1) * frame_bytes] for i in range(3)
    ]
    g = recv.guard.report
    assert (g.oversize_packets, g.sequence_jumps, g.byte_count_jumps, g.short_packets) == (
        1,
        1,
        1,
        1,
    )


def test_payload_struct_is_little_endian():
    p = make_payload(0x01020304, 0x0000_0506_0708_090A, b"")
    assert struct.unpack("<IIH", p) == (0x01020304, 0x0708090A, 0x0506)


def test_pipeline_drops_whole_frames_when_behind_and_never_blocks():
    """A consumer slower than the stream: submit() returns at once, the queue stays bounded,
    the frames that do not fit are dropped whole and counted, the rest are processed in order."""
    from fmcwtrack.io import schema
    from fmcwtrack.live.pipeline import Item, LivePipeline

    class SlowTracker:
        frames: list[int] = []

        def step(self, det, t, frame):
            time.sleep(0.02)
            self.frames.append(frame)
            return np.zeros(0, schema.TRACKS_DTYPE)

    det = np.zeros(1, schema.DETECTIONS_DTYPE)
    trk = SlowTracker()
    pipe = LivePipeline(trk, queue_frames=2, first_index=0, quiet=True)
    pipe.start()
    t0 = time.perf_counter()
    for k in range(100):
        d = det.copy()
        d["frame"], d["time"] = k, 0.05 * k
        pipe.submit(Item(k, time.perf_counter(), False, detections=d))
        assert pipe.queue.qsize() <= 2
    submit_s = time.perf_counter() - t0
    pipe.finish()
    assert submit_s < 0.5  # 100 frames of 20 ms work: never waited for the consumer
    s = pipe.summary()
    assert s["received_frames"] == 100
    assert s["dropped_frames"] == 100 - s["processed_frames"] and s["dropped_frames"] > 80
    assert trk.frames == sorted(trk.frames) and s["latency"]["frames"] == s["processed_frames"]
