"""fmcwtrack replay: play a recording as a fake DCA1000EVM (UDP), for tests and demos."""

from __future__ import annotations

import sys
import time

NAME = "replay"
HELP = "play a DCA1000 recording (.pcap, or .bin with --cfg) as a fake DCA1000 over UDP"
DESCRIPTION = (
    "Answers the DCA1000EVM command protocol on --fpga-ip:--command-port (UDP) like the board "
    "(status 0), and on RECORD_START streams the recording's data packets to the host that sent "
    "it, port --data-port, at the recording's rate (pcap timestamps; for a .bin, one frame per "
    "frame period of --cfg, 1456 ADC bytes per packet) divided by --speed. Ends after the "
    "stream when RECORD_STOP arrives, or --linger seconds after the stream if none does. "
    "Binds 127.0.0.1 unless told otherwise; point `fmcwtrack live --dca1000 --fpga-ip` at it."
)
ORDER = 92
OUTPUTS = ()


def add_arguments(p):
    p.add_argument("capture", metavar="CAPTURE", help="DCA1000 .pcap/.pcapng or raw .bin")
    p.add_argument("--cfg", metavar="RADAR.cfg", help="the radar config (needed for a .bin)")
    p.add_argument("--speed", type=float, default=1.0, help="play faster (>1) or slower (1)")
    p.add_argument("--fpga-ip", default="127.0.0.1", help="address to answer on (127.0.0.1)")
    p.add_argument("--command-port", type=int, default=4096, help="command port (4096)")
    p.add_argument("--data-port", type=int, default=4098, help="host data port to send to (4098)")
    p.add_argument(
        "--host-ip", help="send data to this IP (default: the IP the commands come from)"
    )
    p.add_argument(
        "--linger",
        type=float,
        default=5.0,
        help="seconds to wait for RECORD_STOP after the stream ended (5)",
    )
    p.add_argument(
        "--wait",
        type=float,
        default=600.0,
        help="seconds to wait for RECORD_START before giving up (600)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress messages")


def run(args) -> int:
    import os

    from ..config import RadarConfig
    from ..errors import FmcwtrackError
    from ..live.fake import FakeDca1000, bin_packets, pcap_packets

    if not (args.speed > 0 and args.speed < 1e6):
        raise FmcwtrackError(f"--speed must be in (0, 1e6), got {args.speed}")
    for name in ("linger", "wait"):
        v = getattr(args, name)
        if not (v >= 0 and v < 1e7):
            raise FmcwtrackError(f"--{name} must be in [0, 1e7) s, got {v}")
    path = os.fspath(args.capture)
    if not os.path.exists(path):
        raise FmcwtrackError(f"{path}: no such file")
    if path.lower().endswith((".pcap", ".pcapng")):
        packets = pcap_packets(path)
        what = f"{len(packets)} packets over {packets[-1][0]:.3f} s"
    else:
        if not args.cfg:
            raise FmcwtrackError(f"{path}: a .bin capture needs --cfg RADAR.cfg")
        config = RadarConfig.from_ti_cfg(args.cfg)
        config.validate()
        fb, period = int(config.frame_bytes), float(config.frame_period_s)
        size = os.path.getsize(path)
        if size < fb:
            raise FmcwtrackError(f"{path}: {size} bytes is shorter than one frame ({fb} bytes)")

        def packets():
            return bin_packets(path, fb, period)

        what = f"{size // fb} frames of {fb} B every {period * 1e3:g} ms"
    say = (lambda s: None) if args.quiet else (lambda s: sys.stderr.write(s + "\n"))
    fake = FakeDca1000(
        packets,
        (args.fpga_ip, args.command_port),
        data_port=args.data_port,
        data_host=args.host_ip,
        speed=args.speed,
        log=say,
    )
    say(
        f"fmcwtrack replay: fake DCA1000 on {fake.address[0]}:{fake.address[1]}: {what}, "
        f"speed {args.speed:g}x"
    )
    fake.start()
    try:
        t0 = time.monotonic()
        while fake._stream is None:
            if time.monotonic() - t0 > args.wait:
                raise FmcwtrackError(f"no RECORD_START within {args.wait:g} s")
            time.sleep(0.02)
        fake.stream_done.wait()
        say(f"fmcwtrack replay: stream done, {fake.sent_packets} packets sent")
        fake.stopped.wait(args.linger)
    except KeyboardInterrupt:
        fake.close()
        return 130
    fake.close()
    return 0
