"""Nothing lost: a bad row in the middle of an input stops the run with the row named
and nothing written; with ``--skip-bad-rows`` the rest is processed and the count skipped is
reported on stderr. Readers: ``read_*(path, skip_bad_rows=True)`` -> ``(array, SkippedRows)``.
"""

from __future__ import annotations

import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import fmcwtrack
from fmcwtrack import sim
from fmcwtrack.errors import FmcwtrackError
from fmcwtrack.io import csv as csvio
from fmcwtrack.track import Tracker

REPO = pathlib.Path(__file__).resolve().parents[2]
# Subprocesses import the same fmcwtrack as this test (a dev build in python/, or installed).
ENV = {**os.environ, "PYTHONPATH": str(pathlib.Path(fmcwtrack.__file__).resolve().parents[1])}


def _cli(*argv):
    return subprocess.run(
        [sys.executable, "-m", "fmcwtrack", *map(str, argv)],
        capture_output=True,
        text=True,
        env=ENV,
        timeout=120,
    )


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    d = tmp_path_factory.mktemp("lost")
    res = sim.simulate_points(sim.load_scenario("A").with_(frames=60), seed=4)
    csvio.write_detections(d / "det.csv", res.detections)
    csvio.write_truth(d / "truth.csv", res.truth)
    lines = (d / "det.csv").read_text().splitlines(keepends=True)
    mid = len(lines) // 2
    bad = list(lines)
    bad[mid] = bad[mid].replace(",", ",abc,", 1).rsplit(",", 1)[0] + "\n"  # not a number
    bad[mid + 3] = ",".join(bad[mid + 3].split(",")[:3]) + "\n"  # short row
    bad[mid + 7] = bad[mid + 7].replace(bad[mid + 7].split(",")[2], "inf", 1)  # non-finite x
    (d / "bad.csv").write_text("".join(bad))
    good = [ln for i, ln in enumerate(lines) if i not in (mid, mid + 3, mid + 7)]
    (d / "good.csv").write_text("".join(good))
    return d, mid + 1  # the 1-based line number of the first bad row


def test_reader_reports_the_row_or_skips_and_counts(run):
    d, line = run
    with pytest.raises(FmcwtrackError, match=rf"bad\.csv: line {line}: column 'time'"):
        csvio.read_detections(d / "bad.csv")
    arr, skipped = csvio.read_detections(d / "bad.csv", skip_bad_rows=True)
    assert skipped.count == 3 and f"line {line}:" in skipped.first
    expected = csvio.read_detections(d / "good.csv")
    assert np.array_equal(arr, expected)
    arr2, none = csvio.read_detections(d / "good.csv", skip_bad_rows=True)
    assert none == csvio.SkippedRows(0, None) and np.array_equal(arr2, expected)


def test_reader_skip_covers_every_reader(tmp_path):
    for kind in ("ego", "truth", "tracks"):
        path = tmp_path / f"{kind}.csv"
        columns = getattr(csvio.schema, f"{kind.upper()}_COLUMNS")
        text = {"status": "confirmed", "class": "car", "motion": "moving"}
        good = [text.get(c, "1") for c in columns]
        bad = ["bogus" if c == "status" else "x" for c in columns]
        path.write_text(",".join(columns) + "\n" + ",".join(good) + "\n" + ",".join(bad) + "\n")
        reader = getattr(csvio, f"read_{kind}")
        with pytest.raises(FmcwtrackError, match="line 3"):
            reader(path)
        arr, skipped = reader(path, skip_bad_rows=True)
        assert len(arr) == 1 and skipped.count == 1


@pytest.mark.parametrize("command", ["track", "cluster"])
def test_cli_fails_on_a_bad_row_and_writes_nothing(run, tmp_path, command):
    d, line = run
    out = tmp_path / "out.csv"
    p = _cli(command, d / "bad.csv", "-o", out)
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert p.stderr.strip() == (
        f"fmcwtrack: error: {d / 'bad.csv'}: line {line}: column 'time': not a number: 'abc'"
    )
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("command", ["track", "cluster"])
def test_cli_skip_bad_rows_processes_the_rest(run, tmp_path, command):
    d, line = run
    skipped_out, good_out = tmp_path / "skipped.csv", tmp_path / "good.csv"
    p = _cli(command, d / "bad.csv", "--skip-bad-rows", "-o", skipped_out)
    assert p.returncode == 0, p.stderr
    assert f"fmcwtrack: warning: {d / 'bad.csv'}: skipped 3 bad rows (first: line {line}:" in (
        p.stderr
    )
    q = _cli(command, d / "good.csv", "-o", good_out)
    assert q.returncode == 0, q.stderr
    # Skipping the bad rows gives exactly the output of the file without them.
    assert skipped_out.read_text() == good_out.read_text()
    if command == "track":
        tracks = csvio.read_tracks(skipped_out)
        assert len(tracks) > 0
        expected = Tracker()
        rows = [expected.step(r, t, frame=f) for f, t, r in csvio.frames_of(
            csvio.read_detections(d / "good.csv"))]  # fmt: skip
        assert np.array_equal(np.concatenate(rows)["track_id"], tracks["track_id"])


def test_evaluate_skip_bad_rows(run, tmp_path):
    d, _ = run
    tracks = tmp_path / "tracks.csv"
    assert _cli("track", d / "good.csv", "-o", tracks).returncode == 0
    lines = (d / "truth.csv").read_text().splitlines(keepends=True)
    lines.insert(5, "5,0.25,1,sedan,x,1,0,0,0,1,0,1,0,1,0\n")
    (tmp_path / "truth_bad.csv").write_text("".join(lines))
    p = _cli("evaluate", "--tracks", tracks, "--truth", tmp_path / "truth_bad.csv")
    assert p.returncode == 2 and "line 6: column 'x': not a number: 'x'" in p.stderr
    p = _cli(
        "evaluate", "--tracks", tracks, "--truth", tmp_path / "truth_bad.csv", "--skip-bad-rows"
    )
    q = _cli("evaluate", "--tracks", tracks, "--truth", d / "truth.csv")
    assert p.returncode == 0 and "skipped 1 bad row (first: line 6:" in p.stderr
    assert p.stdout.replace(str(tmp_path / "truth_bad.csv"), "T") == q.stdout.replace(
        str(d / "truth.csv"), "T"
    )
