"""The mmWave demo UART path through pseudo-terminals: CLI configuration (Done / Error), TLV
frames in TI's format with a corrupted frame and a resync, tracked live == offline
``import ti-tlv`` -> ``track``. And the radar CLI driving in ``live --dca1000 --radar-cli``."""

from __future__ import annotations

import socket
import struct
import threading

import numpy as np
import pytest

from fmcwtrack import cli
from fmcwtrack.config import RadarConfig
from fmcwtrack.errors import FmcwtrackError
from fmcwtrack.io import csv as fcsv
from fmcwtrack.live import protocol as P
from fmcwtrack.live.fake import FakeDca1000, FakeMmwaveDemo, FakeRadarCli, pcap_packets
from fmcwtrack.live.radar_cli import RadarCli, open_serial
from fmcwtrack.sim.scenario import radar_to_ti_cfg

pytest.importorskip("serial")

MAGIC = struct.pack("<4H", 0x0102, 0x0304, 0x0506, 0x0708)
V3 = (3 << 24) | (6 << 16)


def tlv_frame(number, pts):
    """An SDK 3.x demo frame built from TI's documented layout (header, TLV, padding to 32)."""
    body = b""
    if len(pts):
        payload = np.asarray(pts, "<f4").tobytes()
        body = struct.pack("<II", 1, len(payload)) + payload
    total = 40 + len(body)
    total += -total % 32
    hdr = MAGIC + struct.pack("<8I", V3, total, 0xA1642, number, 0, len(pts), 1 if body else 0, 0)
    out = hdr + body
    return out + bytes(total - len(out))


def tlv_log(frames=40):
    """A walker and a static reflector; frame 11 corrupted (TLV length past the packet), garbage
    before frame 20 (resync on the next magic word)."""
    rng = np.random.default_rng(1)
    out = b"\x00\x13garbage"
    for k in range(frames):
        pts = []
        for _ in range(6):
            pts.append([-2 + 0.1 * k + rng.normal(0, 0.1), 6 + rng.normal(0, 0.1), 0, -1.0])
        for _ in range(4):
            pts.append([3 + rng.normal(0, 0.05), 4 + rng.normal(0, 0.05), 0, 0.0])
        f = bytearray(tlv_frame(k, pts))
        if k == 11:
            struct.pack_into("<I", f, 44, 100000)  # the detected-points TLV length: corrupt
        if k == 20:
            out += b"\x02\x01\x04\x03junk"  # a broken magic word and noise
        out += bytes(f)
    return out


@pytest.fixture
def cfg(tmp_path):
    p = tmp_path / "radar.cfg"
    p.write_text(radar_to_ti_cfg(RadarConfig.default()))
    return p


def test_uart_live_equals_offline_import_and_track(tmp_path, cfg, capsys):
    log = tlv_log()
    (tmp_path / "log.bin").write_bytes(log)
    period = RadarConfig.from_ti_cfg(cfg).frame_period_s
    with FakeMmwaveDemo(log, period, speed=4.0) as demo:
        code = cli.main(
            [
                "live",
                "--uart",
                demo.cli_path,
                "--uart-data",
                demo.data_path,
                "--cfg",
                str(cfg),
                "--detections",
                str(tmp_path / "live_det.csv"),
                "--tracks",
                str(tmp_path / "live_trk.csv"),
                "--idle-timeout",
                "0.5",
                "--queue",
                "100",
            ]
        )
        sent = list(demo.cli.commands)
    err = capsys.readouterr().err
    assert code == 0, err
    assert sent[-1] == "sensorStop" and "sensorStart" in sent
    assert "1 bad (resynchronised)" in err
    assert (
        cli.main(
            [
                "import",
                "ti-tlv",
                str(tmp_path / "log.bin"),
                "-o",
                str(tmp_path / "off"),
                "--frame-period",
                repr(period),
            ]
        )
        == 0
    )
    assert (
        cli.main(
            ["track", str(tmp_path / "off" / "detections.csv"), "-o", str(tmp_path / "off_trk.csv")]
        )
        == 0
    )
    live_det = (tmp_path / "live_det.csv").read_text()
    assert live_det == (tmp_path / "off" / "detections.csv").read_text()
    assert (tmp_path / "live_trk.csv").read_text() == (tmp_path / "off_trk.csv").read_text()
    det = fcsv.read_detections(tmp_path / "live_det.csv")
    assert 11 not in set(det["frame"]) and len(set(det["frame"])) == 39
    assert fcsv.read_tracks(tmp_path / "live_trk.csv").size > 0


def _serial(path):
    return open_serial(path, 115200, timeout_s=0.05)


def test_radar_cli_done_and_error_line(tmp_path, cfg):
    text = cfg.read_text()
    lines = text.splitlines()
    commands = [(n, s) for n, s in enumerate(lines, 1) if s.strip() and not s.startswith("%")]
    with FakeRadarCli() as fake:
        port = _serial(fake.path)
        RadarCli(port, timeout_s=2).send_cfg(text, str(cfg))
        port.close()
    assert fake.commands == [s for _, s in commands]
    with FakeRadarCli(fail_line=4) as fake:
        port = _serial(fake.path)
        with pytest.raises(FmcwtrackError) as e:
            RadarCli(port, timeout_s=2).send_cfg(text, str(cfg))
        port.close()
    n, cmd = commands[3]
    assert str(e.value) == f"{cfg}: line {n}: radar CLI answered 'Error -1' to '{cmd}'"
    assert len(fake.commands) == 4  # start-up stopped at that line


def test_radar_cli_silent_times_out_naming_line(tmp_path, cfg):
    from fmcwtrack.live.fake import open_pty

    master, path, slave = open_pty()
    try:
        port = _serial(path)
        with pytest.raises(FmcwtrackError, match=r"line \d+: radar CLI did not answer"):
            RadarCli(port, timeout_s=0.2).send_cfg(cfg.read_text(), str(cfg))
        port.close()
    finally:
        import os

        os.close(master)
        os.close(slave)


def _free_udp_port():
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    p = s.getsockname()[1]
    s.close()
    return p


def test_dca1000_with_radar_cli_starts_and_stops_in_order(real_data, tmp_path, capsys):
    from test_live_e2e import one_frame_cfg

    d = real_data / "dca1000-udp-pcap-iwr1843"
    cfg, params = one_frame_cfg(d, tmp_path)
    events = []
    lock = threading.Lock()

    def note(s):
        with lock:
            events.append(s)

    fake = FakeDca1000(
        pcap_packets(d / "test_one_frame.pcap"),
        ("127.0.0.1", 0),
        data_port=_free_udp_port(),
        log=note,
        speed=4,
    )
    with fake, FakeRadarCli(on_command=lambda c: note("radar " + c.split()[0])) as radar:
        code = cli.main(
            [
                "live",
                "--dca1000",
                "--radar-cli",
                radar.path,
                "--cfg",
                str(cfg),
                "--fpga-ip",
                "127.0.0.1",
                "--command-port",
                str(fake.address[1]),
                "--host-ip",
                "127.0.0.1",
                "--host-command-port",
                "0",
                "--data-port",
                str(fake.data_port),
                "--idle-timeout",
                "1",
                "--quiet",
                "--params",
                str(params),
            ]
        )
    assert code == 0, capsys.readouterr().err
    names = [e.split(" from ")[0].replace("fake DCA1000: ", "") for e in events]
    i_cfg = names.index("CONFIG_PACKET_DATA (record-packet configuration)")
    i_lvds = names.index("radar lvdsStreamCfg")
    i_rec = names.index("RECORD_START")
    i_start = names.index("radar sensorStart")
    i_stop = len(names) - 1 - names[::-1].index("radar sensorStop")  # the .cfg starts with one
    i_rstop = names.index("RECORD_STOP")
    assert i_cfg < i_lvds < i_rec < i_start < i_stop < i_rstop
    assert names.count("radar sensorStart") == 1
    assert fake.commands[-1] == P.RECORD_STOP


def test_radar_cli_error_stops_live_naming_line(real_data, tmp_path, capsys):
    from test_live_e2e import one_frame_cfg

    cfg, params = one_frame_cfg(real_data / "dca1000-udp-pcap-iwr1843", tmp_path)
    lines = cfg.read_text().splitlines()
    commands = [n for n, s in enumerate(lines, 1) if s.strip() and not s.strip().startswith("%")]
    fake = FakeDca1000([], ("127.0.0.1", 0), data_port=_free_udp_port())
    with fake, FakeRadarCli(fail_line=5) as radar:
        code = cli.main(
            [
                "live",
                "--dca1000",
                "--radar-cli",
                radar.path,
                "--cfg",
                str(cfg),
                "--fpga-ip",
                "127.0.0.1",
                "--command-port",
                str(fake.address[1]),
                "--host-ip",
                "127.0.0.1",
                "--host-command-port",
                "0",
                "--data-port",
                str(fake.data_port),
                "--quiet",
                "--params",
                str(params),
            ]
        )
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1 and err[0].startswith(f"fmcwtrack: error: {cfg}: line {commands[4]}: ")
    assert "Error -1" in err[0]
    assert P.RECORD_START not in fake.commands
