"""Progress and output of the commands: tqdm progress on a terminal only (a pty here), nothing
extra through a pipe or with --quiet; the success lines; the demo's capture size and
--keep-capture; help texts (every option documented, no reST marks, a readable --column-order);
`info` shows the I/Q order."""

from __future__ import annotations

import argparse
import fcntl
import os
import pty
import struct
import subprocess
import sys
import termios

import numpy as np
import pytest

import fmcwtrack
from fmcwtrack.cli import build_parser
from fmcwtrack.commands import _progress
from fmcwtrack.io import csv as fcsv
from fmcwtrack.io import schema

_BAR = ("frame/s", "s/frame", "it/s", "run/s", "s/run")
# The subprocesses run in other folders: they import the same fmcwtrack as this test.
_ENV = dict(
    os.environ,
    PYTHONPATH=os.pathsep.join(
        [os.path.dirname(os.path.dirname(fmcwtrack.__file__)), os.environ.get("PYTHONPATH", "")]
    ),
)


def _cli(args, cwd, tty: bool):
    """Runs the CLI with stderr on a pty (tty=True) or a pipe; returns (rc, stdout, stderr)."""
    cmd = [sys.executable, "-m", "fmcwtrack", *args]
    out_path = os.path.join(cwd, ".stdout")
    with open(out_path, "wb") as out:
        if not tty:
            r = subprocess.run(
                cmd,
                cwd=cwd,
                stdout=out,
                stderr=subprocess.PIPE,
                stdin=subprocess.DEVNULL,
                env=_ENV,
                timeout=300,
            )
            err = r.stderr
            rc = r.returncode
        else:
            master, slave = pty.openpty()
            # A terminal of 24 x 100, as a user's (a fresh pty has 0 columns).
            fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
            p = subprocess.Popen(
                cmd, cwd=cwd, stdout=out, stderr=slave, stdin=subprocess.DEVNULL, env=_ENV
            )
            os.close(slave)
            chunks = []
            while True:
                try:
                    data = os.read(master, 65536)
                except OSError:  # EIO: the child closed the terminal
                    break
                if not data:
                    break
                chunks.append(data)
            os.close(master)
            rc = p.wait(timeout=300)
            err = b"".join(chunks)
    with open(out_path, "rb") as f:
        stdout = f.read().decode()
    return rc, stdout, err.decode(errors="replace")


def _has_bar(err: str) -> bool:
    return any(u in err for u in _BAR)


@pytest.fixture(scope="module")
def points_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("prog")
    r = subprocess.run(
        [sys.executable, "-m", "fmcwtrack", "simulate", "crossing", "--frames", "30", "-o", "sim"],
        cwd=d,
        env=_ENV,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    return d


@pytest.mark.parametrize(
    "args",
    [
        ["track", "sim/detections.csv", "-o", "{out}.csv"],
        ["cluster", "sim/detections.csv", "-o", "{out}.csv"],
        ["simulate", "crossing", "--level", "adc", "--frames", "3", "-o", "{out}"],
    ],
    ids=["track", "cluster", "simulate"],
)
def test_progress_only_on_a_terminal_and_not_with_quiet(points_run, args):
    runs = {}
    for mode in ("tty", "pipe", "quiet"):
        a = [x.format(out=f"o_{args[0]}_{mode}") for x in args]
        if mode == "quiet":
            a.append("--quiet")
        rc, _, err = _cli(a, points_run, tty=mode != "pipe")
        assert rc == 0, err
        runs[mode] = err
    assert _has_bar(runs["tty"]), runs["tty"]
    for mode in ("pipe", "quiet"):
        assert not _has_bar(runs[mode]) and "\r" not in runs[mode].replace("\r\n", "\n")
        # Nothing but the command's own result line(s).
        assert len(runs[mode].strip().splitlines()) <= 1, runs[mode]


def test_simulate_points_says_what_it_does_on_a_terminal(points_run):
    rc, _, err = _cli(["simulate", "crossing", "--frames", "20", "-o", "s1"], points_run, tty=True)
    assert rc == 0 and "simulating crossing: 20 frames ..." in err
    rc, _, err = _cli(["simulate", "crossing", "--frames", "20", "-o", "s2"], points_run, tty=False)
    assert rc == 0 and "simulating" not in err


def test_detect_shows_progress_on_a_terminal(tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "fmcwtrack", "simulate", "crossing", "--level", "adc"]
        + ["--frames", "3", "-o", "adc"],
        cwd=tmp_path,
        env=_ENV,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    base = ["detect", "adc/capture.bin", "--cfg", "adc/radar.cfg", "-o"]
    rc, _, err = _cli([*base, "d1.csv"], tmp_path, tty=True)
    assert rc == 0 and _has_bar(err), err
    rc, _, err = _cli([*base, "d2.csv", "-q"], tmp_path, tty=True)
    assert rc == 0 and not _has_bar(err) and err.count("\n") == 1, err


def test_cluster_prints_a_success_line(points_run):
    rc, _, err = _cli(["cluster", "sim/detections.csv", "-o", "c.csv"], points_run, tty=False)
    assert rc == 0
    assert err.startswith("fmcwtrack cluster: 30 frames,") and "clusters -> c.csv" in err


def test_reading_a_large_file_says_so_on_a_terminal(monkeypatch, tmp_path, capsys):
    from fmcwtrack.commands._rows import read

    d = np.zeros(3, dtype=schema.DETECTIONS_DTYPE)
    path = tmp_path / "d.csv"
    fcsv.write_detections(path, d)
    monkeypatch.setattr(_progress, "BIG_FILE_BYTES", 1)
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True, raising=False)
    read(fcsv.read_detections, str(path), argparse.Namespace(quiet=False))
    err = capsys.readouterr().err
    assert f"reading {path} (" in err and err.rstrip().endswith(" s")
    read(fcsv.read_detections, str(path), argparse.Namespace(quiet=True))
    assert capsys.readouterr().err == ""


def test_demo_says_how_big_the_capture_is_and_can_delete_it(tmp_path):
    rc, out, err = _cli(
        ["demo", "--frames", "8", "--no-plots", "--no-keep-capture", "-o", "o"], tmp_path, tty=True
    )
    assert rc == 0, err
    assert "writing the raw capture o/capture.bin: 8 MB (8 frames x 1048576 bytes)" in out
    assert "capture.bin deleted (--no-keep-capture)" in out
    assert not (tmp_path / "o" / "capture.bin").exists()
    assert (tmp_path / "o" / "detections.csv").exists()
    assert _has_bar(err)
    rc, out, err = _cli(["demo", "--frames", "8", "--no-plots", "-o", "k"], tmp_path, tty=False)
    assert rc == 0 and (tmp_path / "k" / "capture.bin").stat().st_size == 8 * 1048576
    assert "capture.bin (8 MB)" in out and not _has_bar(err)


def _leaf_parsers(parser, path=()):
    subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    if not subs:
        yield " ".join(path), parser
    for sub in subs:
        for name, child in sub.choices.items():
            yield from _leaf_parsers(child, (*path, name))


def test_every_option_has_help_and_no_rest_marks():
    leaves = dict(_leaf_parsers(build_parser()))
    assert {"plot rd", "plot bev", "ego", "demo", "report"} <= set(leaves)
    for name, parser in leaves.items():
        for action in parser._actions:
            assert action.help, f"{name}: {action.option_strings or action.dest} has no help"
        text = parser.format_help()
        assert "`" not in text, f"{name} --help shows code marks"
        assert "--quiet" in text, name


def test_column_order_is_readable():
    leaves = dict(_leaf_parsers(build_parser()))
    text = leaves["import ti-pc3"].format_help()
    assert "{auto,range,doppler,doppler,range}" not in text
    assert "--column-order ORDER" in text
    for choice in ("'range,doppler'", "'doppler,range'", "'auto'"):
        assert choice in " ".join(text.split())


def test_info_shows_the_iq_order(tmp_path):
    from fmcwtrack.commands.info import describe
    from fmcwtrack.config import RadarConfig

    cfg = RadarConfig.default()
    assert "I before Q (no I/Q swap" in describe(cfg)
    cfg.iq_swap = True
    assert "Q before I (I/Q swap" in describe(cfg)
    # From a TI .cfg: adcbufCfg's SampleSwap.
    r = subprocess.run(
        [sys.executable, "-m", "fmcwtrack", "info"], capture_output=True, text=True, timeout=60
    )
    assert r.returncode == 0 and "DCA1000 sample order" in r.stdout
