"""`fmcwtrack track` without ego motion on a moving radar's recording: one warning line naming
--ego and --estimate-ego; a static radar's output is unchanged byte for byte."""

from __future__ import annotations

import numpy as np
import pytest

from fmcwtrack import sim
from fmcwtrack.cli import main
from fmcwtrack.ego import check_moving_radar
from fmcwtrack.io import csv as csvio
from fmcwtrack.io.schema import TRACKS_DTYPE
from fmcwtrack.sim.scenario import EgoSpec
from fmcwtrack.track import Tracker


def _run(name, frames=60, ego=None):
    scenario = sim.load_scenario(name).with_(frames=frames)
    if ego is not None:
        scenario = scenario.with_(ego=ego)
    return sim.simulate_points(scenario, seed=1)


def _write(tmp_path, run, stem):
    path = tmp_path / f"{stem}.csv"
    csvio.write_detections(path, run.detections)
    return path


def _warnings(err):
    return [line for line in err.splitlines() if line.startswith("fmcwtrack track: warning")]


@pytest.mark.parametrize("speed", [5.0, 2.0])
def test_moving_radar_without_ego_warns_once(tmp_path, capsys, speed):
    run = _run("C") if speed == 5.0 else _run("A", ego=EgoSpec(vy=speed))
    det = _write(tmp_path, run, "det")
    check = check_moving_radar(run.detections)
    assert check.moving and check.speed_mps == pytest.approx(speed, abs=0.3)
    assert main(["track", str(det), "-o", str(tmp_path / "t.csv")]) == 0
    warn = _warnings(capsys.readouterr().err)
    assert len(warn) == 1, warn
    assert "moving radar" in warn[0] and "--ego" in warn[0] and "--estimate-ego" in warn[0]
    assert str(det) in warn[0]
    # With ego motion given or estimated there is nothing to warn about.
    ego = tmp_path / "ego.csv"
    csvio.write_ego(ego, run.ego)
    assert main(["track", str(det), "--ego", str(ego), "-o", str(tmp_path / "e.csv")]) == 0
    assert main(["track", str(det), "--estimate-ego", "-o", str(tmp_path / "s.csv")]) == 0
    assert _warnings(capsys.readouterr().err) == []


@pytest.mark.parametrize("name", ["A", "crossing", "default", "B-sedan-tangential"])
def test_static_radar_no_warning_and_output_unchanged(tmp_path, capsys, name):
    run = _run(name)
    det = _write(tmp_path, run, name)
    assert not check_moving_radar(run.detections).moving
    out = tmp_path / "t.csv"
    assert main(["track", str(det), "-o", str(out)]) == 0
    assert _warnings(capsys.readouterr().err) == []
    # The same bytes as tracking the file directly, the static path the command takes.
    dets = csvio.read_detections(det)
    tracker = Tracker()
    parts = [tracker.step(rows, t, None, frame=f) for f, t, rows in csvio.frames_of(dets)]
    direct = tmp_path / "direct.csv"
    csvio.write_tracks(direct, np.concatenate(parts) if parts else np.zeros(0, TRACKS_DTYPE))
    assert out.read_bytes() == direct.read_bytes()
    skipped = tmp_path / "skipped.csv"
    assert main(["track", str(det), "--no-moving-check", "-o", str(skipped)]) == 0
    assert skipped.read_bytes() == out.read_bytes()


def test_check_on_few_or_no_frames():
    run = _run("C", frames=60)
    assert check_moving_radar(run.detections[:0]).frames == 0
    c = check_moving_radar(run.detections, max_frames=15)
    assert c.frames == 15 and c.moving and c.moving_frames <= 15
    assert check_moving_radar(run.detections, max_frames=100).frames == 60
