"""Interruption: SIGINT during ``detect``, ``track`` or ``simulate`` leaves, in the
output folder, only complete and valid files (each read back by its reader) or nothing, never
a corrupt file and never a stray ``.*.tmp``; the exit code is 130 and there is no traceback.

The signal is sent at several delays after the command is running, so that it lands in
different phases (reading, computing, writing).
"""

from __future__ import annotations

import os
import pathlib
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import fmcwtrack
from fmcwtrack import RadarConfig, sim
from fmcwtrack.io import csv as csvio
from fmcwtrack.io import read_dca1000, write_dca1000

REPO = pathlib.Path(__file__).resolve().parents[2]
# Subprocesses import the same fmcwtrack as this test (a dev build in python/, or installed).
ENV = {**os.environ, "PYTHONPATH": str(pathlib.Path(fmcwtrack.__file__).resolve().parents[1])}

VALIDATE = {
    "detections.csv": csvio.read_detections,
    "truth.csv": csvio.read_truth,
    "ego.csv": csvio.read_ego,
    "tracks.csv": csvio.read_tracks,
    "scenario.toml": sim.load_scenario_file,
    "radar.cfg": RadarConfig.from_ti_cfg,
}


def _validate_folder(out: pathlib.Path) -> list[str]:
    """Every file is valid for its reader; returns their names. Fails on a temp file."""
    names = []
    for p in sorted(out.rglob("*")):
        if p.is_dir():
            continue
        assert not (p.name.startswith(".") and p.name.endswith(".tmp")), f"stray temp file {p}"
        if p.name == "capture.bin":
            cap = read_dca1000(p, RadarConfig.from_ti_cfg(p.parent / "radar.cfg"))
            assert cap.tail_bytes == 0 and len(cap) > 0
        else:
            VALIDATE[p.name](p)  # raises on a truncated or corrupt file
        names.append(p.name)
    return names


# The console script ``fmcwtrack`` is ``fmcwtrack.cli:main``: import, then call. The child says
# when the imports are done, so that the signal lands in the command, not in the interpreter's
# start-up (where Python's default KeyboardInterrupt handling applies, before any output).
_CHILD = (
    "import sys, fmcwtrack.cli; sys.stderr.write('ready\\n'); sys.stderr.flush(); "
    "sys.exit(fmcwtrack.cli.main(sys.argv[1:]))"
)


def _interrupt(argv, delay_s: float, cwd) -> tuple[subprocess.CompletedProcess, float]:
    proc = subprocess.Popen(
        [sys.executable, "-c", _CHILD, *argv],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=ENV,
        cwd=cwd,
    )
    try:
        t0 = time.monotonic()
        ready = proc.stderr.readline()
        if ready != "ready\n":  # the child failed to start: show why
            out, err = proc.communicate(timeout=60)
            raise AssertionError(f"child did not start: {ready}{err}")
        time.sleep(delay_s + 0.1)
        sent = time.monotonic()
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
        return subprocess.CompletedProcess(proc.args, proc.returncode, out, err), sent - t0
    finally:  # never leave a child running (or its pipes open) when an assertion fails
        if proc.poll() is None:
            proc.kill()
            proc.communicate()


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    d = tmp_path_factory.mktemp("interrupt-inputs")
    cfg = RadarConfig.default()
    rng = np.random.default_rng(0)
    shape = (cfg.chirps_per_frame, cfg.num_rx, cfg.samples_per_chirp)
    cube = (rng.normal(0, 50, shape) + 1j * rng.normal(0, 50, shape)).astype(np.complex64)
    write_dca1000(d / "capture.bin", [cube] * 150, cfg)
    res = sim.simulate_points(sim.load_scenario("crossing").with_(frames=6000), seed=2)
    csvio.write_detections(d / "detections.csv", res.detections)
    csvio.write_ego(d / "ego.csv", res.ego)
    return d


# (command, delay after start-up): early (reading/simulating), middle, and late (writing, or
# already finished, which must then have written everything).
CASES = [
    ("detect", 0.0), ("detect", 0.8), ("detect", 2.0),
    ("track", 0.0), ("track", 1.0),
    ("simulate", 0.0), ("simulate", 0.8), ("simulate", 2.0),
    ("simulate-adc", 0.0), ("simulate-adc", 1.0),
]  # fmt: skip


@pytest.mark.slow
@pytest.mark.parametrize(("command", "delay"), CASES)
def test_sigint_leaves_valid_files_or_nothing(tmp_path, inputs, command, delay):
    out = tmp_path / "out"
    out.mkdir()
    argv = {
        "detect": ["detect", str(inputs / "capture.bin"), "-o", str(out / "detections.csv")],
        "track": ["track", str(inputs / "detections.csv"), "--ego", str(inputs / "ego.csv"),
                  "-o", str(out / "tracks.csv")],
        "simulate": ["simulate", "crossing", "--frames", "10000", "-o", str(out)],
        "simulate-adc": ["simulate", "A", "--level", "adc", "--frames", "40", "-o", str(out)],
    }[command]  # fmt: skip
    proc, when = _interrupt(argv, delay, tmp_path)
    assert "Traceback" not in proc.stderr, proc.stderr
    files = _validate_folder(out)
    if proc.returncode == 130:
        assert proc.stderr.strip().splitlines()[-1] == "fmcwtrack: interrupted"
    else:  # it finished before the signal: then everything is there. A signal landing while
        # the interpreter shuts down (after the command returned) ends it by SIGINT (-2).
        assert proc.returncode in (0, -signal.SIGINT), (proc.returncode, proc.stderr, when)
        assert files
    assert list(tmp_path.rglob(".*.tmp")) == []


def test_at_least_one_run_is_really_interrupted(tmp_path, inputs):
    """The test above is not vacuous: a long run interrupted early exits 130 and leaves
    nothing (detect writes its one output at the end)."""
    out = tmp_path / "out"
    out.mkdir()
    argv = ["detect", str(inputs / "capture.bin"), "-o", str(out / "detections.csv")]
    proc, _ = _interrupt(argv, 0.0, tmp_path)
    assert proc.returncode == 130, proc.stderr
    assert _validate_folder(out) == []


def test_atomic_write_removes_its_temp_file_on_keyboard_interrupt(tmp_path):
    from fmcwtrack.io.atomic import atomic_write

    target = tmp_path / "x.csv"
    target.write_text("old\n")
    with pytest.raises(KeyboardInterrupt), atomic_write(target) as f:
        f.write("half a row,")
        assert len(list(tmp_path.glob(".*.tmp"))) == 1
        raise KeyboardInterrupt
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.csv"]
    assert target.read_text() == "old\n"


def test_atomic_write_never_replaces_a_device(tmp_path):
    """Found while testing disk full: writing to /dev/full renamed a temp file over the device
    node (as root). Now a non-regular target is written in place, and the error names it."""
    from fmcwtrack.io.atomic import atomic_write

    with pytest.raises(OSError, match="/dev/full"), atomic_write("/dev/full") as f:
        f.write("x" * 100_000)
    assert os.path.exists("/dev/full") and not os.path.isfile("/dev/full")
    with pytest.raises(IsADirectoryError, match="is a directory"), atomic_write(tmp_path):
        pass
