"""End to end over loopback UDP (127.0.0.1 only): ``replay``'s fake DCA1000 streams into ``live``;
what live writes (detections, tracks, MCAP) equals offline ``detect`` -> ``track`` of the same
recording, lost packets zero-filled in both."""

from __future__ import annotations

import os
import re
import signal
import socket
import subprocess
import sys
import time

import numpy as np
import pytest

from fmcwtrack import cli
from fmcwtrack.config import RadarConfig
from fmcwtrack.io import csv as fcsv
from fmcwtrack.io.mcap import read_mcap_detections, read_mcap_tracks
from fmcwtrack.io.pcap import make_payload, write_pcap_udp
from fmcwtrack.live import protocol as P
from fmcwtrack.live.fake import FakeDca1000, pcap_packets
from fmcwtrack.sim.adc import scatterers, synthesize_cube
from fmcwtrack.sim.scenario import radar_to_ti_cfg

pytest.importorskip("foxglove")
pytest.importorskip("mcap")

LOOP = "127.0.0.1"
FOXGLOVE_SCHEMAS = {
    "/radar/points": "foxglove.PointCloud",
    "/radar/tracks": "foxglove.SceneUpdate",
}


def free_port() -> int:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind((LOOP, 0))
    port = s.getsockname()[1]
    s.close()
    return port


def live_args(fake, cfg, out, *extra):
    return [
        "live",
        "--dca1000",
        "--cfg",
        str(cfg),
        "--fpga-ip",
        LOOP,
        "--command-port",
        str(fake.address[1]),
        "--host-ip",
        LOOP,
        "--host-command-port",
        "0",
        "--data-port",
        str(fake.data_port),
        "--detections",
        str(out / "live_det.csv"),
        "--tracks",
        str(out / "live_trk.csv"),
        "--mcap",
        str(out / "live.mcap"),
        "--mcap-raw",
        "--idle-timeout",
        "0.5",
        "--start-timeout",
        "5",
        "--quiet",
        *extra,
    ]


def offline(capture, cfg, out, params=None):
    extra = ["--params", str(params)] if params else []
    det = str(out / "off_det.csv")
    assert cli.main(["detect", str(capture), "--cfg", str(cfg), "-o", det, *extra]) == 0
    assert cli.main(["track", str(out / "off_det.csv"), "-o", str(out / "off_trk.csv")]) == 0


def mcap_summary(path):
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        s = make_reader(f).get_summary()
    schemas = {s.channels[c].topic: s.schemas[s.channels[c].schema_id] for c in s.channels}
    counts = {s.channels[c].topic: n for c, n in s.statistics.channel_message_counts.items()}
    return schemas, counts


def assert_live_equals_offline(out, capture, cfg, params=None):
    offline(capture, cfg, out, params)
    for a, b in (("live_det.csv", "off_det.csv"), ("live_trk.csv", "off_trk.csv")):
        assert (out / a).read_text() == (out / b).read_text(), a
    det = fcsv.read_detections(out / "off_det.csv")
    trk = fcsv.read_tracks(out / "off_trk.csv")
    np.testing.assert_array_equal(read_mcap_detections(out / "live.mcap"), det)
    np.testing.assert_array_equal(read_mcap_tracks(out / "live.mcap"), trk)
    schemas, counts = mcap_summary(out / "live.mcap")
    for topic, name in FOXGLOVE_SCHEMAS.items():
        assert schemas[topic].name == name and schemas[topic].encoding == "protobuf"
    # The recording replays offline: detect reads its raw frames, track its detections.
    mc = str(out / "live.mcap")
    extra = ["--params", str(params)] if params else []
    assert cli.main(["detect", mc, "-o", str(out / "mc_det.csv"), *extra]) == 0
    assert (out / "mc_det.csv").read_text() == (out / "off_det.csv").read_text()
    assert cli.main(["track", mc, "-o", str(out / "mc_trk.csv")]) == 0
    assert (out / "mc_trk.csv").read_text() == (out / "off_trk.csv").read_text()
    # export mcap of the offline CSVs has the same rows on the same Foxglove topics.
    exp = out / "export.mcap"
    args = ["export", "mcap", "--detections", str(out / "off_det.csv"), "--tracks"]
    assert cli.main([*args, str(out / "off_trk.csv"), "-o", str(exp)]) == 0
    np.testing.assert_array_equal(read_mcap_detections(exp), det)
    np.testing.assert_array_equal(read_mcap_tracks(exp), trk)
    assert {t: s.name for t, s in mcap_summary(exp)[0].items() if t in FOXGLOVE_SCHEMAS} == (
        FOXGLOVE_SCHEMAS
    )
    return det, trk, counts


REAL_PARAMS = """[detect]
cfar_window_doppler = 1
cfar_guard_doppler = 0
pool_doppler = 1
capon_doppler_span = 1
"""


def one_frame_cfg(real_dir, tmp_path):
    """The real cfg cut to one TX and 4 loops, so that the fragment (16,384 B) is one whole
    frame (4 chirps x 4 RX x 256 samples x 4 B), and detect parameters for a 4-bin Doppler
    axis."""
    text = (real_dir / "xwr18xx_profile_2023_01_01T00_00_00_000.cfg").read_text()
    for old, new in (
        ("frameCfg 0 1 16 ", "frameCfg 0 0 4 "),
        ("channelCfg 15 5 0", "channelCfg 15 1 0"),
    ):
        text, n = re.subn(rf"^{old}", new, text, flags=re.M)
        assert n == 1
    text = re.sub(r"^chirpCfg 1 .*\n", "", text, flags=re.M)
    cfg = tmp_path / "one_frame.cfg"
    cfg.write_text(text)
    assert RadarConfig.from_ti_cfg(cfg).frame_bytes == 16384
    params = tmp_path / "one_frame.toml"
    params.write_text(REAL_PARAMS)
    return cfg, params


@pytest.fixture
def real_pcap(real_data, tmp_path):
    d = real_data / "dca1000-udp-pcap-iwr1843"
    cfg, params = one_frame_cfg(d, tmp_path)
    return d / "test_one_frame.pcap", cfg, d / "xwr18xx_profile_2023_01_01T00_00_00_000.cfg", params


def test_real_pcap_replayed_live_equals_offline(real_pcap, tmp_path, capsys):
    pcap, cfg, _, params = real_pcap
    # The recording's last packet comes 2 s after the others: played at 4x, 0.5 s later.
    fake = FakeDca1000(pcap_packets(pcap), (LOOP, 0), data_port=free_port(), speed=4)
    with fake:
        args = live_args(fake, cfg, tmp_path, "--params", str(params), "--idle-timeout", "2")
        assert cli.main(args) == 0
    assert fake.commands[:4] == [
        P.SYSTEM_CONNECT,
        P.RESET_FPGA,
        P.CONFIG_FPGA_GEN,
        P.CONFIG_PACKET_DATA,
    ]
    assert fake.commands[-2:] == [P.RECORD_START, P.RECORD_STOP]
    det, _, counts = assert_live_equals_offline(tmp_path, pcap, cfg, params)
    assert det.size > 0 and set(det["frame"]) == {0}
    assert abs(np.median(det["range"]) - 2.56) < 0.1  # the reflector at 2.57 m (README)
    assert counts["/fmcwtrack/raw"] == 1
    err = capsys.readouterr().err
    assert "packets: 12 received, lost 0" in err and "0 incomplete" in err


def test_real_pcap_with_its_own_cfg_is_one_incomplete_frame(real_pcap, tmp_path, capsys):
    """The fragment is 1/8 of a frame of its cfg: the stream stops mid-frame, live finishes the
    frame with zeros and says so."""
    pcap, _, full_cfg, params = real_pcap
    with FakeDca1000(pcap_packets(pcap), (LOOP, 0), data_port=free_port(), speed=4) as fake:
        args = live_args(fake, full_cfg, tmp_path, "--idle-timeout", "2", "--params", str(params))
        code = cli.main(args)
    err = capsys.readouterr().err
    assert code == 0, err
    assert "stream stopped mid-frame" in err and "1 incomplete" in err
    from fmcwtrack.io.mcap import McapRawCapture

    raw = McapRawCapture(tmp_path / "live.mcap", RadarConfig.from_ti_cfg(full_cfg))
    assert raw.frame_numbers == [0] and raw.incomplete == [0]


def simulated_capture(tmp_path, frames=200, drop=0.01, reorder=0.01, seed=3):
    """A 200-frame small-radar capture of two movers as a pcap with ~1% of its data packets
    dropped and ~1% swapped with their successor (never the first or the last)."""
    cfg = RadarConfig.default()
    cfg.samples_per_chirp = 64
    cfg.loops_per_frame = 32  # 64 KiB frames: 0.49 m range bins up to 31 m
    cfg.validate()
    path_cfg = tmp_path / "sim.cfg"
    path_cfg.write_text(radar_to_ti_cfg(cfg))
    cfg = RadarConfig.from_ti_cfg(path_cfg)
    rng = np.random.default_rng(seed)
    period = cfg.frame_period_s
    stream = bytearray()
    from fmcwtrack import _core

    for k in range(frames):
        t = k * period
        sc = scatterers(
            [3.0 + 1.5 * t, 14.0 - 0.8 * t, 8.0],
            [1.5, -0.8, 0.0],
            [0.3, -0.4, 0.05],
            [40.0, 30.0, 20.0],
        )
        cube = synthesize_cube(cfg, sc, noise_std=1.0, rng=rng)
        raw = _core.encode_dca1000_frame(np.ascontiguousarray(cube, np.complex64), cfg.iq_swap)
        stream += raw.astype("<i2").tobytes()
    size = 1456
    packets = []
    for seq, off in enumerate(range(0, len(stream), size), 1):
        k, within = divmod(off, cfg.frame_bytes)
        t = (k + 0.5 * within / cfg.frame_bytes) * period
        packets.append((t, make_payload(seq, off, bytes(stream[off : off + size]))))
    n = len(packets)
    inner = np.arange(1, n - 2)
    dropped = set(rng.choice(inner, size=int(drop * n), replace=False).tolist())
    swapped = set(rng.choice(inner, size=int(reorder * n), replace=False).tolist()) - dropped
    order = list(range(n))
    for i in sorted(swapped):
        if i + 1 not in dropped and i - 1 not in swapped:
            order[i], order[i + 1] = order[i + 1], order[i]
    kept = [
        (packets[order[i]][0] if i not in swapped else packets[i][0], packets[order[i]][1])
        for i in range(n)
        if order[i] not in dropped
    ]
    pcap = tmp_path / "sim.pcap"
    write_pcap_udp(pcap, kept)
    return pcap, path_cfg, len(dropped), len(swapped)


def test_simulated_200_frames_with_loss_and_reordering(tmp_path, capsys):
    pcap, cfg, n_drop, n_swap = simulated_capture(tmp_path)
    assert n_drop > 10 and n_swap > 10
    with FakeDca1000(pcap_packets(pcap), (LOOP, 0), data_port=free_port(), speed=5.0) as fake:
        assert cli.main(live_args(fake, cfg, tmp_path, "--queue", "1000")) == 0
    err = capsys.readouterr().err
    m = re.search(r"lost (\d+) \((\d+) bytes zero-filled\), (\d+) reordered", err)
    assert m and int(m.group(1)) == n_drop and int(m.group(3)) > 0, err
    assert "200 received, 200 processed, 0 dropped" in err
    det, trk, counts = assert_live_equals_offline(tmp_path, pcap, cfg)
    assert counts["/fmcwtrack/raw"] == 200 and counts["/radar/points"] == 200
    assert len(np.unique(det["frame"])) > 150
    assert trk.size > 0 and len(np.unique(trk["track_id"])) >= 2


def test_ctrl_c_stops_the_board_closes_mcap_and_exits_130(tmp_path):
    pcap, cfg, _, _ = simulated_capture(tmp_path, frames=60, drop=0, reorder=0)
    fake = FakeDca1000(pcap_packets(pcap), (LOOP, 0), data_port=free_port(), speed=0.5)
    fake.start()
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    cmd = [sys.executable, "-m", "fmcwtrack", *live_args(fake, cfg, tmp_path)]
    cmd[cmd.index("--quiet")] = "--stats"
    proc = subprocess.Popen(cmd, env=env, stderr=subprocess.PIPE, text=True)
    try:
        t0 = time.monotonic()
        while fake.sent_packets < 200 and time.monotonic() - t0 < 20:
            time.sleep(0.05)
        time.sleep(0.5)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=20)
    finally:
        if proc.poll() is None:
            proc.kill()
        fake.close()
    assert proc.returncode == 130, err
    assert fake.commands[-1] == P.RECORD_STOP and fake.stopped.is_set()
    assert "interrupted (Ctrl-C)" in err and "Traceback" not in err
    det = read_mcap_detections(tmp_path / "live.mcap")  # a cleanly closed, readable file
    assert det.size > 0
    assert fcsv.read_detections(tmp_path / "live_det.csv").size == det.size


def test_board_not_answering_is_one_line_naming_it(tmp_path, capsys):
    with FakeDca1000([], (LOOP, 0), silent=True) as fake:
        code = cli.main(live_args(fake, _default_cfg(tmp_path), tmp_path, "--timeout", "0.3"))
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert err == [
        f"fmcwtrack: error: DCA1000 at {LOOP}:{fake.address[1]} did not answer SYSTEM_CONNECT "
        f"(system-alive check) within 0.3 s (is it powered and cabled, and is this host {LOOP}?)"
    ]
    assert not (tmp_path / "live.mcap").exists()


def test_command_error_status_is_named(tmp_path, capsys):
    with FakeDca1000([], (LOOP, 0), fail={P.RECORD_START: 1}) as fake:
        code = cli.main(live_args(fake, _default_cfg(tmp_path), tmp_path))
    err = capsys.readouterr().err
    assert code == 2
    assert f"DCA1000 at {LOOP}:{fake.address[1]}: RECORD_START failed with status 1" in err


def _default_cfg(tmp_path):
    p = tmp_path / "default.cfg"
    p.write_text(radar_to_ti_cfg(RadarConfig.default()))
    return p
