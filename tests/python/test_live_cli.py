"""Bad input to live / replay / replay-uart / export: one line naming the problem, exit 2, and
the export of an offline run with truth read back as Foxglove topics."""

from __future__ import annotations

import numpy as np
import pytest

from fmcwtrack import cli
from fmcwtrack.config import RadarConfig
from fmcwtrack.io import csv as fcsv
from fmcwtrack.io import schema
from fmcwtrack.sim.scenario import radar_to_ti_cfg

pytest.importorskip("mcap")
pytest.importorskip("foxglove")


def one_line_error(capsys, argv, *needles):
    try:
        code = cli.main(argv)
    except SystemExit as e:  # argparse's own errors
        code = e.code
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2, err
    assert len(err) == 1 and err[0].startswith("fmcwtrack: error: "), err
    for n in needles:
        assert n in err[0], err[0]
    return err[0]


@pytest.fixture
def cfg(tmp_path):
    p = tmp_path / "r.cfg"
    p.write_text(radar_to_ti_cfg(RadarConfig.default()))
    return p


def test_live_option_errors(capsys, tmp_path, cfg):
    one_line_error(capsys, ["live", "--uart", "/dev/null", "--cfg", str(cfg)], "--uart-data")
    one_line_error(capsys, ["live", "--uart", "/dev/null", "--uart-data", "/dev/null"], "--cfg")
    one_line_error(capsys, ["live", "--dca1000", "--mcap-raw"], "--mcap-raw needs --mcap")
    one_line_error(capsys, ["live", "--dca1000", "--board", "xyz"], "--board xyz")
    one_line_error(capsys, ["live", "--dca1000", "--radar-cli", "/dev/null"], "--cfg")
    one_line_error(capsys, ["live", "--dca1000", "--frames", "0"], "--frames")
    one_line_error(capsys, ["live", "--dca1000", "--idle-timeout", "nan"], "--idle-timeout")
    one_line_error(capsys, ["live", "--dca1000", "--foxglove", "http://x"], "--foxglove")
    one_line_error(
        capsys, ["live", "--dca1000", "--cfg", str(cfg), "--mcap", str(cfg)], "overwrite an input"
    )
    one_line_error(
        capsys,
        ["live", "--dca1000", "--host-ip", "203.0.113.7", "--host-command-port", "0"],
        "cannot bind the command socket to 203.0.113.7",
    )
    one_line_error(
        capsys,
        ["live", "--uart", str(tmp_path / "nope"), "--uart-data", "x", "--cfg", str(cfg)],
        "cannot open serial port",
    )
    text = cfg.read_text().replace("lvdsStreamCfg", "%")
    no_lvds = tmp_path / "nolvds.cfg"
    no_lvds.write_text(text)
    one_line_error(
        capsys,
        ["live", "--dca1000", "--radar-cli", "/dev/null", "--cfg", str(no_lvds)],
        "no lvdsStreamCfg",
    )


def test_replay_errors(capsys, tmp_path, cfg):
    one_line_error(capsys, ["replay", str(tmp_path / "no.pcap")], "no such file")
    (tmp_path / "c.bin").write_bytes(bytes(100))
    one_line_error(capsys, ["replay", str(tmp_path / "c.bin")], "needs --cfg")
    one_line_error(capsys, ["replay", str(tmp_path / "c.bin"), "--cfg", str(cfg)], "shorter")
    one_line_error(capsys, ["replay", str(tmp_path / "c.bin"), "--speed", "0"], "--speed")
    one_line_error(capsys, ["replay-uart", str(tmp_path / "none.bin")], "cannot read")


def test_mcap_input_errors(capsys, tmp_path):
    bad = tmp_path / "x.mcap"
    bad.write_bytes(b"not an mcap at all")
    one_line_error(capsys, ["track", str(bad), "-o", str(tmp_path / "t.csv")], "not an MCAP")
    one_line_error(capsys, ["detect", str(bad), "-o", str(tmp_path / "d.csv")], "not an MCAP")
    one_line_error(capsys, ["export", "mcap", "-o", str(tmp_path / "o.mcap")], "at least one")


def test_export_with_truth_reads_back(tmp_path, capsys):
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory

    from fmcwtrack.io.mcap import read_mcap_detections, read_mcap_tracks

    det = np.zeros(4, schema.DETECTIONS_DTYPE)
    det["frame"], det["time"] = [0, 0, 2, 2], [0, 0, 0.1, 0.1]
    det["x"], det["y"] = [1, 2, 3, 4], [5, 6, 7, 8]
    truth = np.zeros(2, schema.TRUTH_DTYPE)
    truth["frame"], truth["time"], truth["id"] = [0, 1], [0, 0.05], [3, 3]
    truth["class"], truth["moving"] = "car", 1
    truth["xmin"], truth["xmax"], truth["ymin"], truth["ymax"] = 0, 2, 4, 8
    truth["vx"], truth["vy"] = 0, 5
    fcsv.write_detections(tmp_path / "d.csv", det)
    fcsv.write_truth(tmp_path / "truth.csv", truth)
    out = tmp_path / "run.mcap"
    assert (
        cli.main(
            [
                "export",
                "mcap",
                "--detections",
                str(tmp_path / "d.csv"),
                "--truth",
                str(tmp_path / "truth.csv"),
                "-o",
                str(out),
            ]
        )
        == 0
    )
    np.testing.assert_array_equal(read_mcap_detections(out), det)
    assert read_mcap_tracks(out).size == 0
    with open(out, "rb") as f:
        r = make_reader(f, decoder_factories=[DecoderFactory()])
        got = [
            (m.log_time, msg) for _, _, m, msg in r.iter_decoded_messages(topics=["/radar/truth"])
        ]
    assert [t for t, _ in got] == [0, 50_000_000, 100_000_000]  # frames 0, 1, 2 at their times
    assert [len(msg.entities) for _, msg in got] == [1, 1, 0]
    assert got[0][1].entities[0].id == "truth/3"
