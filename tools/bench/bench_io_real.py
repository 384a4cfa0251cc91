"""Readers of real TI data: DCA1000 UDP reassembly and demo UART TLV parsing.

The reference for reassembly is the least any reader must do: join the in-order payloads
(``b"".join``, no gap handling). The goal is the DCA1000's gigabit link (~125 MB/s): the
reassembler must keep up with a live capture. The TLV goal is 1,000 frames/s (the demo sends
10-30 frames/s).
"""

from __future__ import annotations

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _common  # noqa: E402,F401  (picks the dev build or the installed package)

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import struct  # noqa: E402

import numpy as np  # noqa: E402
from _common import emit, measure, parser, row  # noqa: E402

from fmcwtrack.io.pcap import PacketReassembler, make_payload  # noqa: E402
from fmcwtrack.io.ti_tlv import TlvStreamParser  # noqa: E402


def tlv_stream(frames: int, points: int, rng) -> bytes:
    out = []
    magic = struct.pack("<4H", 0x0102, 0x0304, 0x0506, 0x0708)
    for k in range(frames):
        pts = rng.normal(0, 3, (points, 4)).astype("<f4").tobytes()
        side = rng.integers(0, 300, (points, 2)).astype("<i2").tobytes()
        body = struct.pack("<II", 1, len(pts)) + pts + struct.pack("<II", 7, len(side)) + side
        total = 40 + len(body)
        total += -total % 32
        hdr = struct.pack("<8I", 3 << 24, total, 0xA1843, k, 0, points, 2, 0)
        frame = magic + hdr + body
        out.append(frame + bytes(total - len(frame)))
    return b"".join(out)


def main() -> int:
    args = parser(__doc__).parse_args()
    rng = np.random.default_rng(0)
    n_packets = 5_000 if args.quick else 50_000
    repeat = 3 if args.quick else 7
    size = 1456
    stream = rng.integers(0, 256, n_packets * size, dtype=np.uint8).tobytes()
    packets = [
        make_payload(i + 1, i * size, stream[i * size : (i + 1) * size]) for i in range(n_packets)
    ]
    lossy = [p for i, p in enumerate(packets) if i % 100 != 50]
    mb = n_packets * size / 1e6

    def reassemble(feed):
        r = PacketReassembler(131072)
        for p in feed:
            r.feed(p)
        r.flush()

    def join():
        b"".join(p[10:] for p in packets)

    rows = []
    ref = measure(join, repeat=repeat, warmup=1)
    for name, feed in (("in order", packets), ("1% lost", lossy)):
        ours = measure(lambda feed=feed: reassemble(feed), repeat=repeat, warmup=1)
        rate = mb / (ours["median_ms"] / 1e3)
        rows.append(
            row(
                "pcap reassembly",
                f"{n_packets} x {size} B, {name}",
                ours,
                "b''.join of payloads",
                ref,
                goal=">= 125 MB/s",
                met=rate >= 125,
                note=f"{rate:.0f} MB/s",
            )
        )

    frames = 200 if args.quick else 2000
    data = tlv_stream(frames, 50, rng)

    def parse():
        p = TlvStreamParser()
        p.feed(data)
        p.finish()

    ours = measure(parse, repeat=repeat, warmup=1)
    rate = frames / (ours["median_ms"] / 1e3)
    rows.append(
        row(
            "TLV parse",
            f"{frames} SDK3 frames x 50 points",
            ours,
            goal=">= 1000 frames/s",
            met=rate >= 1000,
            note=f"{rate:.0f} frames/s",
        )
    )
    emit(rows, args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
