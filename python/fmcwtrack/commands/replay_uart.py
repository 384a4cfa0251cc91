"""fmcwtrack replay-uart: play a recorded TLV stream as a fake mmWave demo on pseudo-terminals."""

from __future__ import annotations

import sys
import time

NAME = "replay-uart"
HELP = "play a mmWave demo UART recording (TLV frames) on two pseudo-terminals"
DESCRIPTION = (
    "Opens two pseudo-terminals: a CLI port that answers like the mmWave demo (echo, Done, "
    "prompt) and a data port that, after sensorStart, streams the recorded TLV frames one every "
    "frame period (of --cfg's frameCfg, or --frame-period) divided by --speed. Prints both "
    "paths (and links them to --cli-link/--data-link); point `fmcwtrack live --uart CLI "
    "--uart-data DATA` at them. Ends after the stream when sensorStop arrives or after --linger."
)
ORDER = 93
OUTPUTS = ("cli_link", "data_link")


def add_arguments(p):
    p.add_argument("log", metavar="LOG.bin", help="recorded UART data (TLV frames)")
    p.add_argument("--cfg", metavar="RADAR.cfg", help="the radar config (its frame period)")
    p.add_argument("--frame-period", type=float, help="seconds between frames (default 0.1)")
    p.add_argument("--speed", type=float, default=1.0, help="play faster (>1)")
    p.add_argument("--cli-link", metavar="PATH", help="also make PATH a symlink to the CLI pty")
    p.add_argument("--data-link", metavar="PATH", help="also make PATH a symlink to the data pty")
    p.add_argument("--linger", type=float, default=5.0, help="seconds to wait after the stream")
    p.add_argument("--wait", type=float, default=600.0, help="seconds to wait for sensorStart")


def run(args) -> int:
    import os

    from ..config import RadarConfig
    from ..errors import FmcwtrackError
    from ..live.fake import FakeMmwaveDemo

    if not (args.speed > 0 and args.speed < 1e6):
        raise FmcwtrackError(f"--speed must be in (0, 1e6), got {args.speed}")
    for name in ("linger", "wait"):
        v = getattr(args, name)
        if not (v >= 0 and v < 1e7):
            raise FmcwtrackError(f"--{name} must be in [0, 1e7) s, got {v}")
    if args.frame_period is not None:
        if not (args.frame_period > 0 and args.frame_period < 1e4):
            raise FmcwtrackError(f"--frame-period must be in (0, 1e4) s, got {args.frame_period}")
        period = args.frame_period
    elif args.cfg:
        period = float(RadarConfig.from_ti_cfg(args.cfg).frame_period_s)
    else:
        period = 0.1
    try:
        with open(args.log, "rb") as f:
            data = f.read()
    except OSError as e:
        raise FmcwtrackError(f"{args.log}: cannot read: {e.strerror or e}") from None
    if not data:
        raise FmcwtrackError(f"{args.log}: empty")
    demo = FakeMmwaveDemo(data, period, args.speed)
    links = []
    try:
        for link, target in ((args.cli_link, demo.cli_path), (args.data_link, demo.data_path)):
            if link:
                if os.path.lexists(link):
                    os.unlink(link)
                os.symlink(target, link)
                links.append(link)
        print(f"CLI {demo.cli_path} data {demo.data_path}", flush=True)
        demo.start()
        t0 = time.monotonic()
        while demo._stream is None:
            if time.monotonic() - t0 > args.wait:
                raise FmcwtrackError(f"no sensorStart within {args.wait:g} s")
            time.sleep(0.02)
        demo.stream_done.wait()
        t1 = time.monotonic()
        while time.monotonic() - t1 < args.linger and "sensorStop" not in [
            c.split()[0] for c in demo.cli.commands
        ]:
            time.sleep(0.05)
    except KeyboardInterrupt:
        return 130
    finally:
        demo.close()
        for link in links:
            try:
                os.unlink(link)
            except OSError:
                pass
    sys.stderr.write(f"fmcwtrack replay-uart: {len(demo.chunks)} frames played\n")
    return 0
