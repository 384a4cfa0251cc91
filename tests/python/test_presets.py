"""Named parameter presets (fmcwtrack.presets, ``fmcwtrack track --preset``)."""

from __future__ import annotations

import dataclasses
import os
import pathlib
import subprocess
import sys
import tomllib

import numpy as np
import pytest

import fmcwtrack
from fmcwtrack import cli, presets
from fmcwtrack.cluster import ClusterParams
from fmcwtrack.errors import FmcwtrackError
from fmcwtrack.io import csv as fcsv
from fmcwtrack.io import schema
from fmcwtrack.track import TrackParams

ENV = {**os.environ, "PYTHONPATH": str(pathlib.Path(fmcwtrack.__file__).resolve().parents[1])}
PRESET_DIR = pathlib.Path(presets.__file__).parent


def test_indoor_people_is_listed_and_valid():
    assert "indoor-people" in presets.names()
    tables = presets.load_preset("indoor-people")
    assert set(tables) <= {"detect", "cluster", "track", "ego"}
    # Every table builds its dataclass (unknown keys or bad values would raise).
    tp = TrackParams.from_mapping(tables["track"], "indoor-people: [track]")
    cp = ClusterParams.from_mapping(tables["cluster"], "indoor-people: [cluster]")
    # The preset really changes parameters, and only through the file: the defaults are intact.
    assert tp != TrackParams() and cp != ClusterParams()
    for key, value in tables["track"].items():
        assert getattr(tp, key) == pytest.approx(value)
    # Every parameter is pinned (not only the tuned ones), so a change of the defaults does not
    # change the preset; only the capacities are left to the defaults.
    for cls, table in ((TrackParams, "track"), (ClusterParams, "cluster")):
        fields = {f.name for f in dataclasses.fields(cls)} - {"max_tracks", "max_clusters"}
        assert set(tables[table]) == fields, table


def test_every_shipped_preset_loads():
    files = sorted(p.stem for p in PRESET_DIR.glob("*.toml"))
    assert files == presets.names()
    for name in files:
        with open(PRESET_DIR / f"{name}.toml", "rb") as f:
            raw = tomllib.load(f)
        assert presets.load_preset(name) == raw


def test_unknown_preset_lists_known():
    with pytest.raises(FmcwtrackError, match=r"unknown preset 'nope' \(known: .*indoor-people"):
        presets.load_preset("nope")


def test_params_override_preset_key_by_key(tmp_path):
    p = tmp_path / "p.toml"
    p.write_text("[track]\nd_thres_m = 0.9\n[cluster]\nmin_pts = 2\n")
    base = presets.load_preset("indoor-people")
    merged = presets.load_params(p, "indoor-people")
    assert merged["track"]["d_thres_m"] == 0.9
    assert merged["cluster"]["min_pts"] == 2
    for table in base:  # every other key of the preset survives
        for key, value in base[table].items():
            if (table, key) not in {("track", "d_thres_m"), ("cluster", "min_pts")}:
                assert merged[table][key] == value
    assert presets.load_preset("indoor-people") == base  # merge copies
    assert presets.load_params(None, None) == {}
    assert presets.load_params(p, None) == {"track": {"d_thres_m": 0.9}, "cluster": {"min_pts": 2}}
    assert presets.where(p, "indoor-people") == f"preset indoor-people + {p}"


def _detections(n_frames=30):
    """A person walking slowly 1 m in front of the radar, 6 plots per frame, 10 Hz."""
    rng = np.random.default_rng(3)
    rows = []
    for k in range(n_frames):
        cx, cy = -0.5 + 0.03 * k, 1.2
        for _ in range(6):
            x, y = cx + rng.normal(0, 0.08), cy + rng.normal(0, 0.08)
            rows.append((k, 0.1 * k, x, y, np.hypot(x, y), np.arctan2(x, y), 0.2, 12.0))
    return np.array(rows, dtype=schema.DETECTIONS_DTYPE)


def test_track_cli_preset_equals_python_and_params_override(tmp_path, capsys):
    det = tmp_path / "det.csv"
    fcsv.write_detections(det, _detections())
    out_p, out_d = tmp_path / "p.csv", tmp_path / "d.csv"
    assert cli.main(["track", str(det), "--preset", "indoor-people", "-o", str(out_p)]) == 0
    assert cli.main(["track", str(det), "-o", str(out_d)]) == 0
    ours = fcsv.read_tracks(out_p)
    # Same result as the Python API with the preset's tables.
    tables = presets.load_preset("indoor-people")
    tr = fmcwtrack.Tracker(
        TrackParams.from_mapping(tables["track"]), ClusterParams.from_mapping(tables["cluster"])
    )
    rows = [tr.step(r, t, frame=f) for f, t, r in fcsv.frames_of(fcsv.read_detections(det))]
    expected = np.concatenate(rows)
    np.testing.assert_array_equal(ours["track_id"], expected["track_id"])
    np.testing.assert_allclose(ours["x"], expected["x"], rtol=0, atol=1e-9)
    # The person is tracked with the preset (one confirmed id).
    assert len(np.unique(ours["track_id"])) == 1 and len(ours) >= 20
    # --params on top: a key changes the result; an impossible value is an error naming both.
    p = tmp_path / "o.toml"
    p.write_text("[track]\nconfirm_hits = 5\nconfirm_window = 5\n")
    out_o = tmp_path / "o.csv"
    assert (
        cli.main(
            ["track", str(det), "--preset", "indoor-people", "--params", str(p), "-o", str(out_o)]
        )
        == 0
    )
    assert len(fcsv.read_tracks(out_o)) < len(ours)
    bad = tmp_path / "bad.toml"
    bad.write_text("[track]\nbogus = 1\n")
    capsys.readouterr()
    assert cli.main(["track", str(det), "--preset", "indoor-people", "--params", str(bad), "-o",
                     str(tmp_path / "b.csv")]) == 2  # fmt: skip
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(bad) in err[0] and "bogus" in err[0]
    assert not (tmp_path / "b.csv").exists()


def test_track_cli_unknown_preset_and_help(tmp_path):
    det = tmp_path / "det.csv"
    fcsv.write_detections(det, _detections(3))
    proc = subprocess.run(
        [sys.executable, "-m", "fmcwtrack", "track", str(det), "--preset", "nope", "-o",
         str(tmp_path / "t.csv")],
        env=ENV, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 2
    assert proc.stderr.strip() == (
        f"fmcwtrack: error: unknown preset 'nope' (known: {', '.join(presets.names())})"
    )
    assert not (tmp_path / "t.csv").exists()
    proc = subprocess.run(
        [sys.executable, "-m", "fmcwtrack", "track", "--help"],
        env=ENV, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 0
    assert "--preset" in proc.stdout and "indoor-people" in " ".join(proc.stdout.split())


def test_preset_is_package_data():
    """The preset ships inside the package directory that scikit-build-core puts in the wheel
    (wheel.packages = ["python/fmcwtrack"] copies every file of the directory)."""
    with open(pathlib.Path(__file__).resolve().parents[2] / "pyproject.toml", "rb") as f:
        cfg = tomllib.load(f)
    assert "python/fmcwtrack" in cfg["tool"]["scikit-build"]["wheel"]["packages"]
    assert (PRESET_DIR / "indoor-people.toml").is_file()
    assert (PRESET_DIR / "__init__.py").is_file()
