"""Fuzz of the command line (docs/reliability.md): for every command and every numeric option,
no value (huge, negative, NaN, Inf, 1e308, not a number) gives a traceback. Each run exits 0,
or exits 2 with exactly one stderr line ``fmcwtrack: error: ...``.

The options are found by walking the real parser, so a new numeric option is fuzzed without
editing this file. Commands that are cheap on tiny inputs run in full (in-process); ``demo``,
``report`` and ``simulate`` run their argument parsing and up-front validation only (a valid
value starts minutes of work).
"""

from __future__ import annotations

import argparse
import io
import struct
import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fmcwtrack import cli
from fmcwtrack.errors import USER_ERRORS

# Run parse + validate only: a valid value of these starts a long run.
VALIDATE_ONLY = {"demo", "report", "simulate", "batch", "sweep", "tune"}

SPECIAL = [
    "nan", "NaN", "inf", "-inf", "Infinity", "1e308", "-1e308", "1e309", "1e-320", "0", "-0",
    "-1", "1", "2", "9223372036854775808", "-9223372036854775809", "1" * 30, "1e15", "1e16",
    "abc", "", " ", "0x10", "1_000", "--", "1e", "٣",
]  # fmt: skip

VALUES = st.one_of(
    st.sampled_from(SPECIAL),
    st.integers(min_value=-(2**70), max_value=2**70).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.text(max_size=6),
)


def _numeric_options(parser: argparse.ArgumentParser, prefix=()):
    """(command path, option string) of every int / float option, sub-parsers included."""
    out = []
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                out += _numeric_options(sub, (*prefix, name))
        elif action.type in (cli.finite_float, cli.bounded_int, int, float) and (
            action.option_strings
        ):
            out.append((prefix, max(action.option_strings, key=len)))
    return out


OPTIONS = _numeric_options(cli.build_parser())


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    """Tiny valid inputs for every command."""
    from fmcwtrack import sim
    from fmcwtrack.io import csv as csvio
    from fmcwtrack.io import write_dca1000
    from fmcwtrack.track import Tracker

    d = tmp_path_factory.mktemp("fuzzcli")
    res = sim.simulate_points(sim.load_scenario("A").with_(frames=6), seed=1)
    csvio.write_detections(d / "det.csv", res.detections)
    csvio.write_truth(d / "truth.csv", res.truth)
    tr = Tracker()
    rows = [tr.step(res.frame_detections(k), k * 0.05, frame=k) for k in range(6)]
    csvio.write_tracks(d / "tracks.csv", np.concatenate(rows))
    # A small radar (64 samples, 2 TX x 32 loops, 4 RX): one frame of 64 KiB.
    cfg = (
        "channelCfg 15 3 0\nadcCfg 2 1\nadcbufCfg -1 0 0 1 1\n"
        "profileCfg 0 77 7 6 48 0 0 30 1 64 6250 0 0 30\n"
        "chirpCfg 0 0 0 0 0 0 0 1\nchirpCfg 1 1 0 0 0 0 0 2\nframeCfg 0 1 32 0 50 1 0\n"
    )
    (d / "small.cfg").write_text(cfg)
    from fmcwtrack.config import RadarConfig

    rc = RadarConfig.from_ti_cfg(d / "small.cfg")
    rng = np.random.default_rng(0)
    shape = (rc.chirps_per_frame, rc.num_rx, rc.samples_per_chirp)
    cube = (rng.normal(size=shape) + 1j * rng.normal(size=shape)).astype(np.complex64) * 100
    write_dca1000(d / "cap.bin", [cube], rc)
    # TI people-counting CSV: two frames of one point and one track.
    head = (
        "time,fN,type,posX,posY,posZ,velX,velY,velZ,accX,accY,accZ,"
        + ",".join(f"ec{i}" for i in range(16))
        + ",g,confi,tid\n"
    )
    lines = [head]
    for k in range(2):
        t = f"2024-01-02 03:04:{5 + k * 0.1:09.6f}"
        el, az, r = 0.05, 0.25, 2.0
        xyz = (r * np.cos(el) * np.sin(az), r * np.cos(el) * np.cos(az), r * np.sin(el))
        lines.append(
            f"{t},{10 + k},v6,{el},{az},{r},0.3,25.0,"
            + ",".join(repr(float(v)) for v in xyz)
            + "\n"
        )
        lines.append(f"{t},{10 + k},v7,0.5,2.0,0.1,0.6,0.1,0,0,0,0," + "0.1," * 16 + "3,0.9,7\n")
    (d / "pc3.csv").write_text("".join(lines))
    # mmWave demo UART stream (SDK 3.x TLV): two frames of one point.
    magic = struct.pack("<4H", 0x0102, 0x0304, 0x0506, 0x0708)
    frames = []
    for k in range(2):
        pts = np.asarray([[0.5, 2.0, 0.1, -0.2]], "<f4").tobytes()
        body = struct.pack("<II", 1, len(pts)) + pts
        total = 40 + len(body)
        total += -total % 32
        hdr = struct.pack("<8I", (3 << 24) | (6 << 16), total, 0xA1843, 10 + k, 0, 1, 1, 0)
        frame = magic + hdr + body
        frames.append(frame + bytes(total - len(frame)))
    (d / "uart.bin").write_bytes(b"".join(frames))
    return d


def _argv(command, option, value, d):
    out = d / "out"
    base = {
        ("compare",): ["compare", "--tracks", f"{d}/tracks.csv", "--reference", f"{d}/tracks.csv"],
        ("evaluate",): ["evaluate", "--tracks", f"{d}/tracks.csv", "--truth", f"{d}/truth.csv"],
        ("plot", "rd"): ["plot", "rd", f"{d}/cap.bin", "--cfg", f"{d}/small.cfg", "-o",
                         f"{out}/rd.png"],
        ("plot", "bev"): ["plot", "bev", "--detections", f"{d}/det.csv", "-o", f"{out}/b.png"],
        ("import", "ti-pc3"): ["import", "ti-pc3", f"{d}/pc3.csv", "-o", f"{out}/pc3"],
        ("import", "ti-tlv"): ["import", "ti-tlv", f"{d}/uart.bin", "-o", f"{out}/tlv"],
        ("demo",): ["demo", "-o", f"{out}/demo"],
        ("report",): ["report", "-o", f"{out}/report"],
        ("simulate",): ["simulate", "A", "-o", f"{out}/sim"],
        ("batch",): ["batch", f"{d}/det.csv", "-o", f"{out}/batch"],
        ("sweep",): ["sweep", f"{d}/det.csv", "--space", f"{d}/space.toml", "-o", f"{out}/sw"],
        ("tune",): ["tune", f"{d}/det.csv", "--space", f"{d}/space.toml", "-o", f"{out}/tune"],
    }  # fmt: skip
    if command not in base:
        raise AssertionError(f"no fuzz inputs for command {' '.join(command)}: add them here")
    return [*base[command], f"{option}={value}"]


def _run(argv, validate_only):
    """Exit code and stderr of one command line, in-process; any exception but the CLI's own
    exits propagates (a traceback)."""
    err, out = io.StringIO(), io.StringIO()
    old = sys.stderr, sys.stdout
    sys.stderr, sys.stdout = err, out
    try:
        if not validate_only:
            code = cli.main(argv)
        else:
            try:
                args = cli.build_parser().parse_args(argv)
                code = 0
                if args._validate is not None:
                    args._validate(args)
            except SystemExit as e:
                code = e.code
            except USER_ERRORS as e:
                sys.stderr.write(f"fmcwtrack: error: {e}\n")
                code = 2
    except SystemExit as e:
        code = e.code
    finally:
        sys.stderr, sys.stdout = old
    return code, err.getvalue()


def test_every_command_with_numeric_options_is_fuzzed():
    commands = {c for c, _ in OPTIONS}
    assert {("compare",), ("evaluate",), ("demo",), ("report",), ("simulate",)} <= commands
    assert ("plot", "rd") in commands and ("import", "ti-tlv") in commands


@pytest.mark.parametrize(
    "command,option", OPTIONS, ids=lambda v: " ".join(v) if isinstance(v, tuple) else v
)
def test_no_value_gives_a_traceback(inputs, command, option):
    validate_only = command[0] in VALIDATE_ONLY
    (inputs / "out").mkdir(exist_ok=True)

    @settings(
        max_examples=25 if validate_only else 12,
        deadline=None,
        derandomize=True,
        suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
    )
    @given(value=VALUES)
    def check(value):
        code, err = _run(_argv(command, option, value, inputs), validate_only)
        assert code in (0, 2), (value, code, err)
        if code == 2:
            lines = err.strip().splitlines()
            assert len(lines) == 1 and lines[0].startswith("fmcwtrack: error: "), (value, err)

    check()
