"""The bad-input contract (docs/reliability.md): every class of bad input, for every CLI
command, run as a real subprocess. A user error exits 2 with exactly one stderr line
``fmcwtrack: error: ...`` naming the file (and line/column/field where there is one), never a
traceback, and leaves no output file and no temp file behind.

``python tests/python/test_bad_input_contract.py`` prints the table of docs/reliability.md from
the actual runs.
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import fmcwtrack

REPO = pathlib.Path(__file__).resolve().parents[2]
# Subprocesses import the same fmcwtrack as this test (a dev build in python/, or installed).
ENV = {**os.environ, "PYTHONPATH": str(pathlib.Path(fmcwtrack.__file__).resolve().parents[1])}
# Unwritable for everybody, root included (mkstemp there gives EACCES / ENOENT).
UNWRITABLE_DIR = "/sys"


@dataclasses.dataclass(frozen=True)
class Case:
    command: str
    bad: str  # the class of bad input (a row of the docs table)
    argv: tuple[str, ...]  # {d}: the shared folder of inputs, {o}: the case's output folder
    must_name: tuple[str, ...]  # substrings the error line must contain
    code: int = 2
    limit_file_size: bool = False  # run under RLIMIT_FSIZE (a disk that fills up mid-write)
    stderr_has: str = ""  # for successful runs: an expected warning


OUT = "{o}"  # every case's own output folder; it must stay empty on error

CASES = [
    # detect --------------------------------------------------------------------------------
    Case("detect", "file missing", ("detect", "{d}/nope.bin", "-o", f"{OUT}/d.csv"),
         ("nope.bin", "cannot open")),
    Case("detect", "empty", ("detect", "{d}/empty.bin", "-o", f"{OUT}/d.csv"),
         ("empty.bin", "shorter than one frame")),
    Case("detect", "truncated", ("detect", "{d}/trunc.bin", "-o", f"{OUT}/d.csv"), (), code=0,
         stderr_has="bytes after the last whole frame"),
    Case("detect", "not a capture", ("detect", "{d}/det.csv", "-o", f"{OUT}/d.csv"),
         ("det.csv", "a text file, not a DCA1000 raw capture")),
    Case("detect", "wrong cube shape", ("detect", "{d}/capture.bin", "--cfg", "{d}/big.cfg",
         "-o", f"{OUT}/d.csv"), ("capture.bin", "shorter than one frame")),
    Case("detect", "bad config", ("detect", "{d}/capture.bin", "--cfg", "{d}/bad.cfg", "-o",
         f"{OUT}/d.csv"), ("bad.cfg:2", "adcCfg")),
    Case("detect", "config missing", ("detect", "{d}/capture.bin", "--cfg", "{d}/nope.cfg", "-o",
         f"{OUT}/d.csv"), ("nope.cfg",)),
    Case("detect", "bad parameters", ("detect", "{d}/capture.bin", "--params", "{d}/badp.toml",
         "-o", f"{OUT}/d.csv"), ("badp.toml", "[detect]", "bogus")),
    Case("detect", "malformed parameter file", ("detect", "{d}/capture.bin", "--params",
         "{d}/trunc.toml", "-o", f"{OUT}/d.csv"), ("trunc.toml", "malformed TOML")),
    Case("detect", "unwritable output", ("detect", "{d}/capture.bin", "-o",
         f"{UNWRITABLE_DIR}/d.csv"), ("/sys/d.csv",)),
    Case("detect", "disk full", ("detect", "{d}/capture.bin", "-o", "/dev/full"),
         ("/dev/full", "No space left")),
    # cluster -------------------------------------------------------------------------------
    Case("cluster", "file missing", ("cluster", "{d}/nope.csv", "-o", f"{OUT}/c.csv"),
         ("nope.csv", "cannot open")),
    Case("cluster", "empty", ("cluster", "{d}/empty.csv", "-o", f"{OUT}/c.csv"),
         ("empty.csv", "empty file")),
    Case("cluster", "truncated", ("cluster", "{d}/trunc.csv", "-o", f"{OUT}/c.csv"),
         ("trunc.csv", "line 6", "short row")),
    Case("cluster", "not CSV", ("cluster", "{d}/capture.bin", "-o", f"{OUT}/c.csv"),
         ("capture.bin",)),
    Case("cluster", "wrong columns", ("cluster", "{d}/wrongcols.csv", "-o", f"{OUT}/c.csv"),
         ("wrongcols.csv", "missing column 'time'")),
    Case("cluster", "NaN", ("cluster", "{d}/nan.csv", "-o", f"{OUT}/c.csv"),
         ("nan.csv", "line 4", "column 'y'", "non-finite")),
    Case("cluster", "bad parameters", ("cluster", "{d}/det.csv", "--params", "{d}/badp.toml",
         "-o", f"{OUT}/c.csv"), ("badp.toml", "[detect]", "bogus")),
    Case("cluster", "unwritable output", ("cluster", "{d}/det.csv", "-o",
         f"{UNWRITABLE_DIR}/c.csv"), ("/sys/c.csv",)),
    Case("cluster", "disk full", ("cluster", "{d}/det.csv", "-o", "/dev/full"),
         ("/dev/full", "No space left")),
    Case("cluster", "disk fills up mid-write", ("cluster", "{d}/det.csv", "-o", f"{OUT}/c.csv"),
         ("/c.csv", "too large"), limit_file_size=True),
    # track ---------------------------------------------------------------------------------
    Case("track", "file missing", ("track", "{d}/nope.csv", "-o", f"{OUT}/t.csv"),
         ("nope.csv", "cannot open")),
    Case("track", "empty", ("track", "{d}/empty.csv", "-o", f"{OUT}/t.csv"),
         ("empty.csv", "empty file")),
    Case("track", "truncated", ("track", "{d}/trunc.csv", "-o", f"{OUT}/t.csv"),
         ("trunc.csv", "line 6", "short row")),
    Case("track", "not CSV", ("track", "{d}/capture.bin", "-o", f"{OUT}/t.csv"),
         ("capture.bin",)),
    Case("track", "wrong columns", ("track", "{d}/wrongcols.csv", "-o", f"{OUT}/t.csv"),
         ("wrongcols.csv", "missing column 'time'")),
    Case("track", "NaN", ("track", "{d}/nan.csv", "-o", f"{OUT}/t.csv"),
         ("nan.csv", "line 4", "column 'y'", "non-finite")),
    Case("track", "NaN in ego", ("track", "{d}/det.csv", "--ego", "{d}/ego_nan.csv", "-o",
         f"{OUT}/t.csv"), ("ego_nan.csv", "line 3", "column 'vy'")),
    Case("track", "ego missing", ("track", "{d}/det.csv", "--ego", "{d}/nope.csv", "-o",
         f"{OUT}/t.csv"), ("nope.csv", "cannot open")),
    Case("track", "bad parameters", ("track", "{d}/det.csv", "--params", "{d}/badweights.toml",
         "-o", f"{OUT}/t.csv"), ("weights must sum to 1",)),
    Case("track", "unwritable output", ("track", "{d}/det.csv", "-o",
         f"{UNWRITABLE_DIR}/t.csv"), ("/sys/t.csv",)),
    Case("track", "disk full", ("track", "{d}/det.csv", "-o", "/dev/full"),
         ("/dev/full", "No space left")),
    Case("track", "disk fills up mid-write", ("track", "{d}/det.csv", "-o", f"{OUT}/t.csv"),
         ("/t.csv", "too large"), limit_file_size=True),
    Case("track", "bad parameters: unknown preset", ("track", "{d}/det.csv", "--preset", "nope",
         "-o", f"{OUT}/t.csv"), ("unknown preset 'nope'", "indoor-people")),
    # evaluate ------------------------------------------------------------------------------
    # batch / sweep / tune: checked before any Dask cluster starts ----------------------------
    Case("batch", "file missing", ("batch", "{d}/nope.csv", "-o", f"{OUT}/b"),
         ("nope.csv", "no such file")),
    Case("batch", "bad parameters", ("batch", "{d}/det.csv", "--params", "{d}/badp.toml", "-o",
         f"{OUT}/b"), ("badp.toml",)),
    Case("sweep", "file missing", ("sweep", "{d}/det.csv", "--space", "{d}/nope.toml", "-o",
         f"{OUT}/s"), ("nope.toml", "cannot read")),
    Case("sweep", "truncated", ("sweep", "{d}/det.csv", "--space", "{d}/trunc.toml", "-o",
         f"{OUT}/s"), ("trunc.toml", "malformed TOML")),
    Case("tune", "file missing", ("tune", "{d}/det.csv", "--space", "{d}/nope.toml", "-o",
         f"{OUT}/t"), ("nope.toml", "cannot read")),
    Case("evaluate", "file missing", ("evaluate", "--tracks", "{d}/nope.csv", "--truth",
         "{d}/truth.csv"), ("nope.csv", "cannot open")),
    Case("evaluate", "empty", ("evaluate", "--tracks", "{d}/tracks.csv", "--truth",
         "{d}/empty.csv"), ("empty.csv", "empty file")),
    Case("evaluate", "truncated", ("evaluate", "--tracks", "{d}/tracks_trunc.csv", "--truth",
         "{d}/truth.csv"), ("tracks_trunc.csv", "short row")),
    Case("evaluate", "not CSV", ("evaluate", "--tracks", "{d}/capture.bin", "--truth",
         "{d}/truth.csv"), ("capture.bin",)),
    Case("evaluate", "wrong columns", ("evaluate", "--tracks", "{d}/det.csv", "--truth",
         "{d}/truth.csv"), ("det.csv", "missing column 'track_id'")),
    Case("evaluate", "NaN", ("evaluate", "--tracks", "{d}/tracks.csv", "--truth",
         "{d}/truth_nan.csv"), ("truth_nan.csv", "line 3", "column 'x'", "non-finite")),
    Case("evaluate", "bad parameters", ("evaluate", "--tracks", "{d}/tracks.csv", "--truth",
         "{d}/truth.csv", "--gate", "-1"), ("--gate",)),
    Case("evaluate", "unwritable output", ("evaluate", "--tracks", "{d}/tracks.csv", "--truth",
         "{d}/truth.csv", "--json", f"{UNWRITABLE_DIR}/m.json"), ("/sys/m.json",)),
    Case("evaluate", "disk full", ("evaluate", "--tracks", "{d}/tracks.csv", "--truth",
         "{d}/truth.csv", "--json", "/dev/full"), ("/dev/full", "No space left")),
    # compare -------------------------------------------------------------------------------
    Case("compare", "file missing", ("compare", "--tracks", "{d}/nope.csv", "--reference",
         "{d}/tracks.csv"), ("nope.csv", "cannot open")),
    Case("compare", "empty", ("compare", "--tracks", "{d}/tracks.csv", "--reference",
         "{d}/empty.csv"), ("empty.csv", "empty file")),
    Case("compare", "truncated", ("compare", "--tracks", "{d}/tracks_trunc.csv", "--reference",
         "{d}/tracks.csv"), ("tracks_trunc.csv", "short row")),
    Case("compare", "not CSV", ("compare", "--tracks", "{d}/capture.bin", "--reference",
         "{d}/tracks.csv"), ("capture.bin",)),
    Case("compare", "wrong columns", ("compare", "--tracks", "{d}/tracks.csv", "--reference",
         "{d}/det.csv"), ("det.csv", "missing column 'track_id'")),
    Case("compare", "bad parameters", ("compare", "--tracks", "{d}/tracks.csv", "--reference",
         "{d}/tracks.csv", "--gate", "-1"), ("--gate",)),
    Case("compare", "unwritable output", ("compare", "--tracks", "{d}/tracks.csv", "--reference",
         "{d}/tracks.csv", "--json", f"{UNWRITABLE_DIR}/c.json"), ("/sys/c.json",)),
    Case("compare", "disk full", ("compare", "--tracks", "{d}/tracks.csv", "--reference",
         "{d}/tracks.csv", "--json", "/dev/full"), ("/dev/full", "No space left")),
    # simulate ------------------------------------------------------------------------------
    Case("simulate", "file missing", ("simulate", "{d}/nope.toml", "-o", OUT),
         ("nope.toml", "cannot read")),
    Case("simulate", "unknown scenario", ("simulate", "nope", "-o", OUT), ("nope", "known")),
    Case("simulate", "truncated", ("simulate", "{d}/trunc.toml", "-o", OUT),
         ("trunc.toml", "malformed TOML")),
    Case("simulate", "not TOML", ("simulate", "{d}/binary.toml", "-o", OUT),
         ("binary.toml", "UTF-8")),
    Case("simulate", "bad config", ("simulate", "{d}/badscen.toml", "-o", OUT),
         ("badscen.toml", "objects[0]", "colour")),
    Case("simulate", "bad parameters", ("simulate", "A", "--frames", "0", "-o", OUT),
         ("--frames",)),
    Case("simulate", "bad parameters (seed)", ("simulate", "A", "--seed", "-1", "--frames", "2",
         "-o", OUT), ("seed",)),
    Case("simulate", "unwritable output", ("simulate", "A", "--frames", "2", "-o",
         f"{UNWRITABLE_DIR}/sim"), ("/sys/sim",)),
    Case("simulate", "disk full", ("simulate", "A", "--frames", "2", "-o", "/dev/full"),
         ("/dev/full", "not a folder")),
    Case("simulate", "disk fills up mid-write", ("simulate", "A", "--frames", "200", "-o", OUT),
         ("detections.csv", "too large"), limit_file_size=True),
    # import --------------------------------------------------------------------------------
    Case("import", "file missing", ("import", "ti-pc3", "{d}/nope.csv", "-o", OUT),
         ("nope.csv",)),
    Case("import", "empty", ("import", "ti-pc3", "{d}/empty.csv", "-o", OUT), ("empty.csv",)),
    Case("import", "not CSV", ("import", "ti-pc3", "{d}/capture.bin", "-o", OUT),
         ("capture.bin",)),
    Case("import", "file missing (tlv)", ("import", "ti-tlv", "{d}/nope.bin", "-o", OUT),
         ("nope.bin",)),
    Case("import", "empty (tlv)", ("import", "ti-tlv", "{d}/empty.bin", "-o", OUT),
         ("empty.bin",)),
    Case("import", "bad config (tlv)", ("import", "ti-tlv", "{d}/capture.bin", "--cfg",
         "{d}/bad.cfg", "-o", OUT), ("bad.cfg:2", "adcCfg")),
    Case("import", "bad parameters", ("import", "ti-pc3", "{d}/det.csv", "--box", "0", "-o",
         OUT), ("--box",)),
    # info ----------------------------------------------------------------------------------
    Case("info", "file missing", ("info", "--cfg", "{d}/nope.cfg"), ("nope.cfg",)),
    Case("info", "empty", ("info", "--cfg", "{d}/empty.csv"), ("empty.csv",)),
    Case("info", "bad config", ("info", "--cfg", "{d}/bad.cfg"), ("bad.cfg:2", "adcCfg")),
    Case("info", "not a config", ("info", "--cfg", "{d}/capture.bin"), ("capture.bin",)),
    # ego -----------------------------------------------------------------------------------
    Case("ego", "file missing", ("ego", "{d}/nope.csv", "-o", f"{OUT}/e.csv"),
         ("nope.csv", "cannot open")),
    Case("ego", "empty", ("ego", "{d}/empty.csv", "-o", f"{OUT}/e.csv"),
         ("empty.csv", "empty file")),
    Case("ego", "NaN", ("ego", "{d}/nan.csv", "-o", f"{OUT}/e.csv"),
         ("nan.csv", "line 4", "column 'y'", "non-finite")),
    Case("ego", "not CSV", ("ego", "{d}/capture.bin", "-o", f"{OUT}/e.csv"), ("capture.bin",)),
    Case("ego", "disk full", ("ego", "{d}/det.csv", "-o", "/dev/full"),
         ("/dev/full", "No space left")),
    # plot ----------------------------------------------------------------------------------
    Case("plot", "file missing", ("plot", "rd", "{d}/nope.bin", "-o", f"{OUT}/rd.png"),
         ("nope.bin", "cannot open")),
    Case("plot", "bad config", ("plot", "rd", "{d}/capture.bin", "--cfg", "{d}/bad.cfg", "-o",
         f"{OUT}/rd.png"), ("bad.cfg:2", "adcCfg")),
    Case("plot", "wrong columns", ("plot", "bev", "--tracks", "{d}/det.csv", "-o",
         f"{OUT}/bev.png"), ("det.csv", "missing column 'track_id'")),
    Case("plot", "NaN", ("plot", "bev", "--detections", "{d}/nan.csv", "-o", f"{OUT}/bev.png"),
         ("nan.csv", "line 4", "column 'y'", "non-finite")),
    Case("plot", "unwritable output", ("plot", "bev", "--detections", "{d}/det.csv", "-o",
         f"{UNWRITABLE_DIR}/bev.png"), ("/sys/bev.png",)),
    # report --------------------------------------------------------------------------------
    Case("report", "bad parameters", ("report", "--seeds", "0", "-o", OUT), ("--seeds",)),
    Case("report", "unwritable output", ("report", "--quick", "-o", "{d}/det.csv"),
         ("det.csv", "not a folder")),
    # demo ----------------------------------------------------------------------------------
    Case("demo", "bad parameters", ("demo", "--frames", "0", "-o", OUT), ("--frames",)),
    Case("demo", "unwritable output", ("demo", "--frames", "1", "-o", f"{UNWRITABLE_DIR}/demo"),
         ("/sys/demo",)),
    Case("demo", "unknown scenario", ("demo", "--scenario", "nope", "-o", OUT), ("nope", "known")),
    Case("demo", "a group, not a scenario", ("demo", "--scenario", "motion", "-o", OUT),
         ("motion", "group", "stop_and_go")),
    # live / replay / replay-uart / export ---------------------------------------------------
    Case("live", "file missing", ("live", "--dca1000", "--cfg", "{d}/nope.cfg", "--mcap",
         f"{OUT}/r.mcap"), ("nope.cfg", "cannot read")),
    Case("live", "bad config", ("live", "--dca1000", "--cfg", "{d}/bad.cfg"), ("bad.cfg:2",
         "adcCfg")),
    Case("live", "bad parameters", ("live", "--dca1000", "--frames", "0"), ("--frames",)),
    Case("replay", "file missing", ("replay", "{d}/nope.pcap"), ("nope.pcap", "no such file")),
    Case("replay", "bad parameters", ("replay", "{d}/capture.bin", "--speed", "0"),
         ("--speed",)),
    Case("replay", "bad config", ("replay", "{d}/capture.bin", "--cfg", "{d}/bad.cfg"),
         ("bad.cfg:2", "adcCfg")),
    Case("replay-uart", "file missing", ("replay-uart", "{d}/nope.bin"), ("nope.bin",
         "cannot read")),
    Case("replay-uart", "empty", ("replay-uart", "{d}/empty.bin"), ("empty.bin", "empty")),
    Case("export", "file missing", ("export", "mcap", "--detections", "{d}/nope.csv", "-o",
         f"{OUT}/r.mcap"), ("nope.csv",)),
    Case("export", "not CSV", ("export", "mcap", "--tracks", "{d}/capture.bin", "-o",
         f"{OUT}/r.mcap"), ("capture.bin",)),
    Case("export", "wrong columns", ("export", "mcap", "--tracks", "{d}/det.csv", "-o",
         f"{OUT}/r.mcap"), ("det.csv", "missing column 'track_id'")),
    # argument errors (argparse) ------------------------------------------------------------
    Case("any", "unknown command / option", ("track", "{d}/det.csv", "-o", f"{OUT}/t.csv",
         "--bogus"), ("--bogus",)),
    Case("any", "missing required option", ("cluster", "{d}/det.csv"), ("-o/--output",)),
]  # fmt: skip


def _scratch(d: pathlib.Path) -> None:
    """Valid inputs (a short simulated run) and one bad file per class."""
    from fmcwtrack import sim
    from fmcwtrack.io import csv as csvio
    from fmcwtrack.track import Tracker

    res = sim.simulate_points(sim.load_scenario("A").with_(frames=40), seed=1)
    csvio.write_detections(d / "det.csv", res.detections)
    csvio.write_truth(d / "truth.csv", res.truth)
    csvio.write_ego(d / "ego.csv", res.ego)
    tr = Tracker()
    rows = [tr.step(res.frame_detections(k), k * 0.05, frame=k) for k in range(40)]
    csvio.write_tracks(d / "tracks.csv", np.concatenate(rows))
    cfg = res.scenario.radar
    from fmcwtrack.io import write_dca1000

    cube = np.zeros((cfg.chirps_per_frame, cfg.num_rx, cfg.samples_per_chirp), np.complex64)
    write_dca1000(d / "capture.bin", [cube, cube], cfg)
    raw = (d / "capture.bin").read_bytes()
    (d / "trunc.bin").write_bytes(raw[: int(cfg.frame_bytes * 1.5)])
    (d / "empty.bin").write_bytes(b"")
    (d / "empty.csv").write_bytes(b"")
    lines = (d / "det.csv").read_text().splitlines(keepends=True)
    (d / "trunc.csv").write_text("".join(lines[:5]) + lines[5][:12])
    (d / "wrongcols.csv").write_text("frame,x,y,velocity,amplitude\n0,1,2,3,4\n")
    nan = lines[:3] + [",".join(["1", "0.05", "1", "nan", *lines[3].split(",")[4:]])] + lines[4:]
    (d / "nan.csv").write_text("".join(nan))
    ego = (d / "ego.csv").read_text().splitlines(keepends=True)
    (d / "ego_nan.csv").write_text("".join(ego[:2]) + "1,0.05,0,inf,0\n" + "".join(ego[3:]))
    truth = (d / "truth.csv").read_text().splitlines(keepends=True)
    parts = truth[2].split(",")
    parts[4] = "NaN"
    (d / "truth_nan.csv").write_text("".join(truth[:2]) + ",".join(parts) + "".join(truth[3:]))
    tracks = (d / "tracks.csv").read_text()
    (d / "tracks_trunc.csv").write_text(tracks[: len(tracks) // 2].rsplit(",", 3)[0])
    (d / "bad.cfg").write_text("channelCfg 15 3 0\nadcCfg 2 -1\n")
    big = sim.radar_to_ti_cfg(cfg).replace("frameCfg 0 1 128 0 50", "frameCfg 0 1 512 0 100")
    (d / "big.cfg").write_text(big)
    (d / "badp.toml").write_text("[detect]\nbogus = 1\n[cluster]\nbogus = 1\n")
    (d / "badweights.toml").write_text("[track]\nw_distance = 0.9\n")
    (d / "trunc.toml").write_text('name = "x"\n[[objects]]\nclass = "sed')
    (d / "binary.toml").write_bytes(b"\x80\x81\xfe")
    (d / "badscen.toml").write_text('[[objects]]\nclass = "sedan"\ncolour = "red"\n')
    (d / "out").mkdir(exist_ok=True)


# A disk that fills up mid-write: the file-size limit makes write() fail with EFBIG once the
# output passes 3,000 bytes (SIGXFSZ ignored). Set in the child itself (no preexec_fn: the
# cases run from threads).
_LIMITED = (
    "import resource, runpy, signal, sys; signal.signal(signal.SIGXFSZ, signal.SIG_IGN); "
    "resource.setrlimit(resource.RLIMIT_FSIZE, (3000, 3000)); sys.argv[0] = 'fmcwtrack'; "
    "runpy.run_module('fmcwtrack', run_name='__main__')"
)


def run_case(case: Case, d: pathlib.Path, o: pathlib.Path | None = None):
    argv = [a.format(d=d, o=o if o is not None else d / "out") for a in case.argv]
    head = ["-c", _LIMITED] if case.limit_file_size else ["-m", "fmcwtrack"]
    return subprocess.run(
        [sys.executable, *head, *argv], capture_output=True, text=True, env=ENV, timeout=120
    )


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    """Runs every case once, in parallel (most of the time is interpreter start-up): shared
    inputs, one empty output folder per case."""
    base = tmp_path_factory.mktemp("contract")
    inputs = base / "in"
    inputs.mkdir()
    _scratch(inputs)
    outs = [base / f"out{i}" for i in range(len(CASES))]
    for o in outs:
        o.mkdir()
    with concurrent.futures.ThreadPoolExecutor(6) as pool:
        procs = list(pool.map(run_case, CASES, [inputs] * len(CASES), outs))
    return {c: (p, o, inputs) for c, p, o in zip(CASES, procs, outs, strict=True)}


def _leftovers(o: pathlib.Path, d: pathlib.Path) -> list[str]:
    """Files the run left in its output folder, and temp files among the inputs."""
    out = [str(p.relative_to(o)) for p in o.rglob("*") if p.is_file()]
    tmp = [str(p.relative_to(d)) for p in d.rglob(".*.tmp")]
    return out + tmp


@pytest.mark.parametrize("case", CASES, ids=lambda c: f"{c.command}-{c.bad}".replace(" ", "_"))
def test_contract(results, case):
    proc, o, d = results[case]
    assert "Traceback" not in proc.stderr, proc.stderr
    assert proc.returncode == case.code, (proc.returncode, proc.stderr)
    if case.code == 0:
        assert case.stderr_has in proc.stderr
        return
    lines = proc.stderr.strip().splitlines()
    errors = [ln for ln in lines if ln.startswith("fmcwtrack: error: ")]
    assert len(errors) == 1 and lines[-1] == errors[0], proc.stderr
    for word in case.must_name:
        assert word in errors[0], (word, errors[0])
    assert _leftovers(o, d) == [], _leftovers(o, d)


def test_every_command_and_class_is_covered():
    """Every CLI command has rows; every class of the issue is somewhere in the table."""
    from fmcwtrack.cli import _load_commands

    commands = {m.NAME for m in _load_commands()}
    assert commands <= {c.command for c in CASES}
    classes = " ".join(c.bad for c in CASES)
    for word in (
        "missing",
        "empty",
        "truncated",
        "not CSV",
        "wrong columns",
        "NaN",
        "wrong cube shape",
        "bad config",
        "bad parameters",
        "disk full",
        "unwritable",
    ):
        assert word in classes, word  # fmt: skip


def test_disk_fills_up_keeps_the_previous_output(tmp_path):
    """A write that fails half-way (RLIMIT_FSIZE: EFBIG, like a full disk) leaves the previous
    version of the output intact, and no temp file."""
    d = tmp_path
    _scratch(d)
    (d / "out" / "t.csv").write_text("previous\n")
    case = Case("track", "disk fills up", ("track", "{d}/det.csv", "-o", "{d}/out/t.csv"), (),
                limit_file_size=True)  # fmt: skip
    proc = run_case(case, d)
    assert proc.returncode == 2 and "File too large" in proc.stderr, proc.stderr
    assert (d / "out" / "t.csv").read_text() == "previous\n"
    assert list(d.rglob(".*.tmp")) == []


# --- The public API: the same classes raise FmcwtrackError or StatusError (both ValueError,
# both caught by the CLI as user errors), or OSError naming the file; nothing else.


def _api_cases(d: pathlib.Path):
    import importlib

    import fmcwtrack
    from fmcwtrack import io as fio
    from fmcwtrack import metrics, sim
    from fmcwtrack.io import csv as csvio
    from fmcwtrack.io.atomic import atomic_write
    from fmcwtrack.params import load_params_file

    cl = importlib.import_module("fmcwtrack.cluster")
    cfg = fmcwtrack.RadarConfig.default()
    shape = (cfg.chirps_per_frame, cfg.num_rx, cfg.samples_per_chirp)
    det = fmcwtrack.Detector(cfg)
    tracker = fmcwtrack.Tracker()
    tracker.step(csvio.read_detections(d / "det.csv")[:3], 1.0)

    def write_to(path):
        with atomic_write(path) as f:
            f.write("x" * 100_000)

    fe, se = fmcwtrack.FmcwtrackError, fmcwtrack._core.StatusError
    return [
        ("RadarConfig.from_ti_cfg", "file missing", lambda: fmcwtrack.RadarConfig.from_ti_cfg(
            d / "nope.cfg"), fe, "nope.cfg: cannot read config"),
        ("RadarConfig.from_ti_cfg", "bad config", lambda: fmcwtrack.RadarConfig.from_ti_cfg(
            d / "bad.cfg"), se, "bad.cfg:2: adcCfg"),
        ("io.read_dca1000", "empty", lambda: fio.read_dca1000(d / "empty.bin", cfg), fe,
         "shorter than one frame"),
        ("io.read_dca1000", "truncated", lambda: _tail(fio.read_dca1000(d / "trunc.bin", cfg)),
         None, ""),
        ("io.write_dca1000", "wrong cube shape", lambda: fio.write_dca1000(
            d / "out" / "w.bin", [np.zeros((2, 2, 2), np.complex64)], cfg), fe,
         "cube 0 has shape (2, 2, 2)"),
        ("Detector.process", "wrong cube shape", lambda: det.process(
            np.zeros((3, 4, 5), np.complex64)), se, "cube: shape (3, 4, 5) does not match"),
        ("Detector.process", "wrong dtype", lambda: det.process(np.zeros(shape)), se,
         "must be complex64"),
        ("io.csv.read_detections", "NaN", lambda: csvio.read_detections(d / "nan.csv"), fe,
         "line 4: column 'y': non-finite"),
        ("io.csv.read_tracks", "wrong columns", lambda: csvio.read_tracks(d / "det.csv"), fe,
         "missing column 'track_id'"),
        ("io.csv.write_tracks", "wrong columns", lambda: csvio.write_tracks(
            d / "out" / "t.csv", np.zeros(2, [("x", float)])), fe, "lacks field 'frame'"),
        ("params.load_params_file", "not TOML", lambda: load_params_file(d / "binary.toml"), fe,
         "not a UTF-8 text file"),
        ("sim.load_scenario_file", "bad config", lambda: sim.load_scenario_file(
            d / "badscen.toml"), fe, "objects[0].colour: unknown key"),
        ("TrackParams", "bad parameters", lambda: fmcwtrack.TrackParams(confirm_hits=-1), fe,
         "confirm_hits = -1"),
        ("ClusterParams", "bad parameters", lambda: cl.ClusterParams(eps_m=-1.0), se,
         "eps_m: must be > 0"),
        ("Tracker.step", "missing field", lambda: tracker.step({"x": [1.0]}, 2.0), fe,
         "missing field 'y'"),
        ("Tracker.step", "time going back", lambda: tracker.step(np.zeros(0, _det_dtype()), 0.5),
         se, "not after the previous frame"),
        ("Tracker.step", "NaN time", lambda: tracker.step(np.zeros(0, _det_dtype()),
         float("nan")), se, "not finite"),
        ("Tracker.step", "NaN plots", lambda: _nan_plots_ignored(fmcwtrack.Tracker()), None, ""),
        ("cluster.cluster_points", "NaN plots", lambda: _nan_plots_ignored(None), None, ""),
        ("metrics.evaluate", "no rows at all", lambda: metrics.evaluate(
            csvio.read_tracks(d / "tracks.csv")[:0], np.zeros(0, csvio.schema.TRUTH_DTYPE)), fe,
         "no frames to evaluate"),
        ("io.atomic.atomic_write", "unwritable output", lambda: write_to(
            f"{UNWRITABLE_DIR}/x.csv"), OSError, "/sys/x.csv"),
        ("io.atomic.atomic_write", "disk full", lambda: write_to("/dev/full"), OSError,
         "No space left on device: '/dev/full'"),
    ]  # fmt: skip


def _det_dtype():
    from fmcwtrack.io import schema

    return schema.DETECTIONS_DTYPE


def _tail(cap):
    assert len(cap) == 1 and cap.tail_bytes == cap.frame_bytes // 2


def _nan_plots_ignored(tracker):
    """Non-finite plots are not clustered (label -1); the finite ones are."""
    import importlib

    pts = np.zeros(4, _det_dtype())
    pts["x"] = [1.0, np.nan, np.inf, 1.1]
    pts["y"] = 5.0
    pts["amplitude"] = 20.0
    if tracker is None:
        labels, _ = importlib.import_module("fmcwtrack.cluster").cluster_points(pts)
    else:
        tracker.step(pts, 0.0)
        labels = tracker.last["labels"]
    assert list(labels) == [0, -1, -1, 0]


@pytest.fixture(scope="module")
def api_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("api")
    _scratch(d)
    return d


def test_api_contract(api_dir):
    """Each public API entry, each bad input: the documented exception with its message, or
    (expected None) a valid result; nothing else; no file left in the output folder."""
    for entry, bad, fn, expected, text in _api_cases(api_dir):
        if expected is None:
            fn()
            continue
        with pytest.raises(expected) as info:
            fn()
        assert text in str(info.value), (entry, bad, str(info.value))
    assert _leftovers(api_dir / "out", api_dir) == []


def markdown(results_by_case) -> str:
    rows = ["| command | bad input | exit | stderr |", "|---|---|---|---|"]
    for case, (proc, o, d) in results_by_case.items():
        line = proc.stderr.strip().splitlines()[-1] if proc.stderr.strip() else ""
        line = line.replace(str(o), "OUT").replace(str(d), "D").replace("|", "\\|")
        args = " ".join(case.argv).replace("{d}", "D").replace("{o}", "OUT")
        rows.append(f"| `{args}` | {case.bad} | {proc.returncode} | `{line}` |")
    return "\n".join(rows)


if __name__ == "__main__":  # prints the docs table from real runs
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        base = pathlib.Path(tmp)
        (base / "in").mkdir()
        _scratch(base / "in")
        out = {}
        for i, case in enumerate(CASES):
            o = base / f"out{i}"
            o.mkdir()
            out[case] = (run_case(case, base / "in", o), o, base / "in")
        print(markdown(out))
