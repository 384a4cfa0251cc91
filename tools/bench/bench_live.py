"""Live DCA1000 path in real time: ``fmcwtrack replay`` (a fake DCA1000 in its own process)
streams a synthetic AWR1642 capture over loopback UDP (127.0.0.1) into ``fmcwtrack live``
(another process); the numbers are live's own end-of-run report (latency = arrival of a frame's
last packet -> tracks out) and its resident memory sampled from /proc while it runs.

Rows: an AWR1642 stream of 256 samples x 128 chirps x 4 RX (512 KiB frames every 50 ms,
10.5 MB/s) and the built-in default config (256 x 128 loops x 2 TX x 4 RX, 1 MiB frames, 21 MB/s)
at 1x (goals: no frame dropped for lack of CPU, median <= 10 ms, p99 <= 25 ms), and 4x (frames
dropped and counted, memory flat). The reference, measured in the same run on the same frames,
is the offline chain (decode + detect + track) per frame without network or threads.
"""

from __future__ import annotations

import os
import re
import socket
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _common  # noqa: E402,F401  (picks the dev build or the installed package)
import numpy as np  # noqa: E402
from _common import emit, measure, parser, row  # noqa: E402

import fmcwtrack  # noqa: E402
from fmcwtrack.detect import Detector, to_detections_schema  # noqa: E402
from fmcwtrack.io.dca1000 import write_dca1000  # noqa: E402
from fmcwtrack.sim.adc import scatterers, synthesize_cube  # noqa: E402
from fmcwtrack.sim.scenario import radar_to_ti_cfg  # noqa: E402
from fmcwtrack.track import Tracker  # noqa: E402

LOOP = "127.0.0.1"


def free_port(kind=socket.SOCK_DGRAM) -> int:
    s = socket.socket(socket.AF_INET, kind)
    s.bind((LOOP, 0))
    p = s.getsockname()[1]
    s.close()
    return p


def make_capture(tmp, loops, frames, rng):
    cfg = fmcwtrack.RadarConfig.default()
    cfg.loops_per_frame = loops
    cfg.validate()
    path_cfg = os.path.join(tmp, f"awr1642_{loops}.cfg")
    with open(path_cfg, "w") as f:
        f.write(radar_to_ti_cfg(cfg))
    cfg = fmcwtrack.RadarConfig.from_ti_cfg(path_cfg)
    cubes = []
    for k in range(frames):
        t = k * cfg.frame_period_s
        sc = scatterers(
            [4 + 2 * t, 15 - 1.5 * t, 9, 20],
            [2, -1.5, 0, 0],
            [0.3, -0.3, 0.05, -0.5],
            [40, 30, 25, 20],
        )
        cubes.append(synthesize_cube(cfg, sc, noise_std=2.0, rng=rng))
    path = os.path.join(tmp, f"awr1642_{loops}.bin")
    write_dca1000(path, cubes, cfg)
    return path, path_cfg, cfg, cubes


def reference_ms(cfg, cubes):
    """Offline chain per frame: encode -> decode -> detect -> track (no network, one thread)."""
    from fmcwtrack import _core

    det = Detector(cfg)
    raws = [
        _core.encode_dca1000_frame(np.ascontiguousarray(c, np.complex64), cfg.iq_swap)
        for c in cubes[:20]
    ]
    shape = (cfg.chirps_per_frame, cfg.num_rx, cfg.samples_per_chirp)
    state = {"k": 0, "tracker": Tracker()}

    def one():
        k = state["k"] % len(raws)
        if k == 0:
            state["tracker"] = Tracker()
        cube = _core.decode_dca1000_frame(raws[k], *shape, cfg.iq_swap)
        d = to_detections_schema(det.process(cube), k, k * cfg.frame_period_s)
        state["tracker"].step(d, k * cfg.frame_period_s, frame=k)
        state["k"] += 1

    return measure(one, repeat=40, warmup=5)


def rss_mb(pid) -> float | None:
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024
    except OSError:
        return None
    return None


def run_live(capture, cfg_path, speed, env):
    cmd_port, data_port = free_port(), free_port()
    py = [sys.executable, "-m", "fmcwtrack"]
    replay = subprocess.Popen(
        [
            *py,
            "replay",
            capture,
            "--cfg",
            cfg_path,
            "--speed",
            str(speed),
            "--fpga-ip",
            LOOP,
            "--command-port",
            str(cmd_port),
            "--data-port",
            str(data_port),
            "--quiet",
            "--linger",
            "10",
        ],
        env=env,
    )
    time.sleep(1.0)
    live = subprocess.Popen(
        [
            *py,
            "live",
            "--dca1000",
            "--cfg",
            cfg_path,
            "--fpga-ip",
            LOOP,
            "--command-port",
            str(cmd_port),
            "--host-ip",
            LOOP,
            "--host-command-port",
            "0",
            "--data-port",
            str(data_port),
            "--idle-timeout",
            "1",
            "--quiet",
        ],
        env=env,
        stderr=subprocess.PIPE,
        text=True,
    )
    samples = []
    try:
        while live.poll() is None:
            r = rss_mb(live.pid)
            if r is not None:
                samples.append((time.monotonic(), r))
            time.sleep(0.1)
        err = live.stderr.read()
    finally:
        for p in (live, replay):
            if p.poll() is None:
                p.kill()
            p.wait()
    return err, samples


def parse(err):
    out = {}
    m = re.search(r"frames: (\d+) received, (\d+) processed, (\d+) dropped", err)
    if m:
        out["received"], out["processed"], out["dropped"] = map(int, m.groups())
    m = re.search(r"median ([\d.]+) ms, p99 ([\d.]+) ms, max ([\d.]+) ms", err)
    if m:
        out["median"], out["p99"], out["max"] = map(float, m.groups())
    m = re.search(r"packets: (\d+) received, lost (\d+)", err)
    if m:
        out["packets"], out["lost_packets"] = map(int, m.groups())
    return out


def main() -> int:
    args = parser(__doc__).parse_args()
    rng = np.random.default_rng(0)
    frames = 40 if args.quick else 200
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([p for p in sys.path if p])
    rows, extra = [], {"runs": []}
    with tempfile.TemporaryDirectory() as tmp:
        for loops, label in ((64, "10.5 MB/s (512 KiB / 50 ms)"), (128, "21 MB/s (1 MiB / 50 ms)")):
            capture, cfg_path, cfg, cubes = make_capture(tmp, loops, frames, rng)
            ref = reference_ms(cfg, cubes)
            for speed in (1.0, 4.0):
                err, samples = run_live(capture, cfg_path, speed, env)
                s = parse(err)
                if "median" not in s:
                    sys.stderr.write(err)
                    return 1
                rss = [r for _, r in samples]
                half = rss[len(rss) // 2 :] if rss else [0]
                growth = (max(half) - min(half)) if rss else float("nan")
                run = {
                    "loops": loops,
                    "speed": speed,
                    **s,
                    "rss_mb_max": max(rss or [0]),
                    "rss_growth_second_half_mb": growth,
                }
                extra["runs"].append(run)
                ours = {"median_ms": s["median"], "min_ms": s["median"], "n": s["processed"]}
                if speed == 1.0:
                    met = s["dropped"] == 0 and s["median"] <= 10 and s["p99"] <= 25
                    goal = "0 dropped, median <= 10 ms, p99 <= 25 ms"
                else:
                    met = growth < 50
                    goal = "drops counted, RSS flat (< 50 MB growth)"
                rows.append(
                    row(
                        f"live latency {speed:g}x",
                        f"{label}, {frames} frames",
                        ours,
                        "offline decode+detect+track per frame",
                        ref,
                        goal=goal,
                        met=met,
                        note=(
                            f"p99 {s['p99']:.1f} ms, max {s['max']:.1f} ms; {s['processed']}/"
                            f"{s['received']} processed, {s['dropped']} dropped (CPU), "
                            f"{s.get('lost_packets', 0)} packets lost; RSS max "
                            f"{run['rss_mb_max']:.0f} MB, 2nd-half growth {growth:.1f} MB"
                        ),
                    )
                )
    emit(rows, args, extra)
    return 0


if __name__ == "__main__":
    sys.exit(main())
