"""Our tracker against TI's on-chip group tracker (gtrack) on the Joybien PC3 recordings, and the
comparison (fmcwtrack.eval.compare, ``fmcwtrack compare``) on cases whose answer is known by hand."""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import fmcwtrack
from fmcwtrack import cli, presets
from fmcwtrack.cluster import ClusterParams
from fmcwtrack.errors import FmcwtrackError
from fmcwtrack.eval.compare import SUMMARY_KEYS, compare_tracks, format_comparison
from fmcwtrack.io import csv as fcsv
from fmcwtrack.io import schema
from fmcwtrack.track import Tracker, TrackParams

ENV = {**os.environ, "PYTHONPATH": str(pathlib.Path(fmcwtrack.__file__).resolve().parents[1])}
FOLDER = "joybien-pc3-iwr6843"
SINGLE_PERSON = "pc3_v2_2023-06-21-12-27-01.csv"


def _tracks(rows):
    """rows: (frame, id, status, x, y)."""
    out = np.zeros(len(rows), dtype=schema.TRACKS_DTYPE)
    for i, (f, tid, status, x, y) in enumerate(rows):
        out[i]["frame"], out[i]["time"], out[i]["track_id"] = f, 0.1 * f, tid
        out[i]["status"], out[i]["x"], out[i]["y"] = status, x, y
        out[i]["world_x"], out[i]["world_y"] = x, y
        out[i]["xmin"], out[i]["xmax"], out[i]["ymin"], out[i]["ymax"] = (
            x - 0.2,
            x + 0.2,
            y - 0.2,
            y + 0.2,
        )
    return out[np.argsort(out["frame"], kind="stable")]


def _hand_case():
    """Reference id 7 at (0, 1) in frames 0..9, id 8 at (2, 2) in frames 3..4 (never matched).
    Ours: id 100 in frames 2-4 at 0.1 m and 6-7 at 0.2 m (absent in 5), id 200 in 8-9 at 0.3 m
    (an id switch), id 300 far away in every frame (a false track), and a tentative id 400 on
    the reference (ignored)."""
    ref = [(f, 7, "confirmed", 0.0, 1.0) for f in range(10)]
    ref += [(f, 8, "confirmed", 2.0, 2.0) for f in (3, 4)]
    ours = [(f, 100, "confirmed", 0.1, 1.0) for f in (2, 3, 4)]
    ours += [(f, 100, "coasting", 0.0, 1.2) for f in (6, 7)]
    ours += [(f, 200, "confirmed", 0.0, 1.3) for f in (8, 9)]
    ours += [(f, 300, "confirmed", 5.0, 5.0) for f in range(10)]
    ours += [(f, 400, "tentative", 0.0, 1.0) for f in (0, 1)]
    return _tracks(ours), _tracks(ref)


def test_comparison_by_hand():
    ours, ref = _hand_case()
    c = compare_tracks(ours, ref, gate_m=1.0)
    s = c.summary
    assert list(s) == list(SUMMARY_KEYS)
    assert s["frames"] == 10 and s["reference_frames"] == 10 and s["track_frames"] == 10
    assert s["both_frames"] == 10 and s["coverage"] == 1.0
    assert s["matched_frames"] == 7 and s["matched_coverage"] == pytest.approx(0.7)
    assert s["matches"] == 7
    assert s["mean_distance_m"] == pytest.approx((3 * 0.1 + 2 * 0.2 + 2 * 0.3) / 7)
    assert s["median_distance_m"] == pytest.approx(0.2)
    assert s["max_distance_m"] == pytest.approx(0.3)
    assert (s["reference_ids"], s["track_ids"], s["matched_track_ids"]) == (2, 3, 2)
    assert s["id_switches"] == 1
    # Ref 7: unmatched, unmatched, then matched 2-4, a miss in 5, matched 6-9: 1 fragmentation.
    assert s["fragmentations"] == 1
    assert s["fragmented_references"] == 1 and s["unmatched_references"] == 1
    r7, r8 = c.per_reference
    assert r7["reference_id"] == 7 and r7["track_ids"] == [100, 200]
    assert (r7["frames"], r7["matched_frames"], r7["fragmentations"]) == (10, 7, 1)
    assert (r7["first_frame"], r7["last_frame"]) == (0, 9)
    assert r8["track_ids"] == [] and r8["mean_distance_m"] is None and r8["matched_frames"] == 0
    assert list(c.matches["track_id"]) == [100] * 5 + [200] * 2
    text = format_comparison(c, "ours", "TI")
    assert "id switches" in text and "1 / 1" in text

    # A narrower gate drops the 0.3 m pairs: 5 matches, no switch, no fragmentation beyond 5.
    c2 = compare_tracks(ours, ref, gate_m=0.25).summary
    assert c2["matches"] == 5 and c2["id_switches"] == 0 and c2["fragmentations"] == 1
    assert c2["mean_distance_m"] == pytest.approx(0.7 / 5)
    # Restricting the frames: 0..4 only.
    c3 = compare_tracks(ours, ref, frames=range(5)).summary
    assert c3["frames"] == 5 and c3["matches"] == 3 and c3["track_ids"] == 2
    assert c3["fragmentations"] == 0
    # The lag: the same reference one frame later gives the same comparison.
    late = ref.copy()
    late["frame"] += 1
    c4 = compare_tracks(ours, late, reference_lag=1).summary
    assert {k: v for k, v in c4.items() if k != "reference_lag"} == {
        k: v for k, v in s.items() if k != "reference_lag"
    }
    assert c4["reference_lag"] == 1
    # world coordinates are used when asked
    moved = ours.copy()
    moved["world_x"] += 10.0
    assert compare_tracks(moved, ref, world=True).summary["matches"] == 0
    assert compare_tracks(moved, ref).summary["matches"] == 7


def test_continuity_rule_keeps_the_last_match():
    """CLEAR-MOT: once matched, the reference keeps our track while it stays within the gate,
    even when another track comes nearer (no switch)."""
    ref = _tracks([(f, 1, "confirmed", 0.0, 0.0) for f in range(4)])
    ours = _tracks(
        [(f, 10, "confirmed", 0.5, 0.0) for f in range(4)]
        + [(f, 20, "confirmed", 0.05, 0.0) for f in (2, 3)]
    )
    c = compare_tracks(ours, ref, gate_m=1.0)
    assert c.summary["id_switches"] == 0 and list(c.matches["track_id"]) == [10] * 4
    assert c.summary["mean_distance_m"] == pytest.approx(0.5)


def test_bad_arguments():
    ours, ref = _hand_case()
    with pytest.raises(FmcwtrackError, match="gate_m"):
        compare_tracks(ours, ref, gate_m=0)
    with pytest.raises(FmcwtrackError, match="reference_lag"):
        compare_tracks(ours, ref, reference_lag=0.5)
    with pytest.raises(FmcwtrackError, match="reference has no rows"):
        compare_tracks(ours, ref[:0])
    with pytest.raises(FmcwtrackError, match="missing field 'track_id'"):
        compare_tracks(np.zeros(2, dtype=schema.DETECTIONS_DTYPE), ref)


@pytest.mark.parametrize("seed", range(12))
def test_equal_to_motmetrics(seed):
    """Switches, fragmentations, matches and the mean distance equal py-motmetrics'
    (num_switches, num_fragmentations, num_detections, motp on Euclidean distances)."""
    mm = pytest.importorskip("motmetrics")
    rng = np.random.default_rng(seed)
    ref_rows, our_rows = [], []
    n_frames = 40
    for obj in range(3):
        start, end = sorted(rng.integers(0, n_frames, 2))
        pos = rng.uniform(-3, 3, 2)
        tid = 100 + 10 * obj
        for f in range(start, end + 1):
            pos = pos + rng.normal(0, 0.1, 2)
            ref_rows.append((f, obj, "confirmed", *pos))
            if rng.random() < 0.8:
                if rng.random() < 0.08:
                    tid += 1  # a new id of ours for this object
                noise = rng.normal(0, 0.4, 2)
                our_rows.append((f, tid, "confirmed", *(pos + noise)))
    for f in range(n_frames):  # false tracks
        if rng.random() < 0.3:
            our_rows.append((f, 900 + f % 3, "confirmed", *rng.uniform(-3, 3, 2)))
    ref, ours = _tracks(ref_rows), _tracks(our_rows)
    frames = np.arange(n_frames)
    c = compare_tracks(ours, ref, gate_m=1.0, frames=frames)

    acc = mm.MOTAccumulator(auto_id=False)
    for f in frames:
        r, o = ref[ref["frame"] == f], ours[ours["frame"] == f]
        d = np.hypot(r["x"][:, None] - o["x"][None, :], r["y"][:, None] - o["y"][None, :])
        d[d > 1.0] = np.nan
        acc.update(r["track_id"].tolist(), o["track_id"].tolist(), d, frameid=int(f))
    m = mm.metrics.create().compute(
        acc, metrics=["num_switches", "num_fragmentations", "num_detections", "motp"], name="x"
    )
    assert c.summary["id_switches"] == int(m["num_switches"].iloc[0])
    assert c.summary["fragmentations"] == int(m["num_fragmentations"].iloc[0])
    assert c.summary["matches"] == int(m["num_detections"].iloc[0])
    if c.summary["matches"]:
        assert c.summary["mean_distance_m"] == pytest.approx(float(m["motp"].iloc[0]), abs=1e-12)


def test_compare_cli(tmp_path, capsys):
    ours, ref = _hand_case()
    t, r, j = tmp_path / "t.csv", tmp_path / "r.csv", tmp_path / "c.json"
    fcsv.write_tracks(t, ours)
    fcsv.write_tracks(r, ref)
    assert cli.main(["compare", "--tracks", str(t), "--reference", str(r), "--json", str(j)]) == 0
    assert "frames with both" in capsys.readouterr().out
    data = json.loads(j.read_text())
    assert list(data["summary"]) == list(SUMMARY_KEYS) and data["summary"]["matches"] == 7
    assert data["per_reference"][0]["track_ids"] == [100, 200]
    # --detections fixes the frames evaluated.
    det = np.zeros(3, dtype=schema.DETECTIONS_DTYPE)
    det["frame"] = [0, 1, 2]
    d = tmp_path / "d.csv"
    fcsv.write_detections(d, det)
    assert cli.main(["compare", "--tracks", str(t), "--reference", str(r), "--detections", str(d),
                     "--json", str(j)]) == 0  # fmt: skip
    assert json.loads(j.read_text())["summary"]["frames"] == 3


def test_compare_cli_errors(tmp_path):
    ours, ref = _hand_case()
    t, r = tmp_path / "t.csv", tmp_path / "r.csv"
    fcsv.write_tracks(t, ours)
    fcsv.write_tracks(r, ref[:0])

    def run(*argv):
        return subprocess.run([sys.executable, "-m", "fmcwtrack", "compare", *argv], env=ENV,
                              capture_output=True, text=True, timeout=120)  # fmt: skip

    p = run("--tracks", str(t), "--reference", str(r))
    assert p.returncode == 2 and p.stderr.count("\n") == 1
    assert "fmcwtrack: error: " in p.stderr and "r.csv" in p.stderr and "no track rows" in p.stderr
    p = run("--tracks", str(t), "--reference", str(t), "--gate", "0")
    assert p.returncode == 2 and "--gate" in p.stderr
    p = run("--tracks", str(tmp_path / "nope.csv"), "--reference", str(t))
    assert p.returncode == 2 and "nope.csv" in p.stderr and "Traceback" not in p.stderr
    p = run("--help")
    assert p.returncode == 0 and "--reference-lag" in p.stdout


# --------------------------------------------------------------------------------------------
# The real recordings (skip without ../shared).


def _track_with_preset(det_path):
    tables = presets.load_preset("indoor-people")
    tr = Tracker(
        TrackParams.from_mapping(tables.get("track")),
        ClusterParams.from_mapping(tables.get("cluster")),
    )
    dets = fcsv.read_detections(det_path)
    out = [tr.step(rows, t, frame=f) for f, t, rows in fcsv.frames_of(dets)]
    return np.concatenate(out), dets


def test_single_person_recording_meets_the_goal(real_data, tmp_path):
    """PC3_v2 (one person, ~12 s), static points dropped, preset indoor-people, compared with
    gtrack one frame later (its output of frame k used the points of frame k - 1): one track of
    ours for the person's whole visit, no fragmentation, within 0.3 m of TI's on average, and no
    more confirmed tracks than TI's count + 1."""
    out = tmp_path / "pc3"
    assert cli.main(["import", "ti-pc3", str(real_data / FOLDER / SINGLE_PERSON), "-o", str(out),
                     "--drop-static"]) == 0  # fmt: skip
    ours, dets = _track_with_preset(out / "detections.csv")
    ti = fcsv.read_tracks(out / "ti_tracks.csv")
    c = compare_tracks(ours, ti, gate_m=1.0, frames=np.unique(dets["frame"]), reference_lag=1)
    s = c.summary
    person = next(r for r in c.per_reference if r["reference_id"] == 0)
    assert person["frames"] >= 115  # TI's person track over the evaluated frames
    assert len(person["track_ids"]) == 1, person  # one track of ours for the whole visit
    assert person["fragmentations"] == 0, person
    # the whole visit: matched from within the confirmation delay of TI's first frame to its end
    assert person["matched_frames"] >= person["frames"] - 4, person
    assert person["mean_distance_m"] < 0.3, person
    assert s["track_ids"] <= s["reference_ids"] + 1, s
    assert s["coverage"] >= 0.95, s


def test_cli_chain_on_single_person_recording(real_data, tmp_path):
    """The documented commands (import, track --preset, compare --json) give the same numbers."""
    out = tmp_path / "pc3"
    assert cli.main(["import", "ti-pc3", str(real_data / FOLDER / SINGLE_PERSON), "-o", str(out),
                     "--drop-static"]) == 0  # fmt: skip
    assert cli.main(["track", str(out / "detections.csv"), "--preset", "indoor-people", "-o",
                     str(out / "tracks.csv")]) == 0  # fmt: skip
    j = out / "cmp.json"
    assert cli.main(["compare", "--tracks", str(out / "tracks.csv"), "--reference",
                     str(out / "ti_tracks.csv"), "--detections", str(out / "detections.csv"),
                     "--reference-lag", "1", "--json", str(j)]) == 0  # fmt: skip
    s = json.loads(j.read_text())["summary"]
    ours, dets = _track_with_preset(out / "detections.csv")
    ti = fcsv.read_tracks(out / "ti_tracks.csv")
    direct = compare_tracks(ours, ti, frames=np.unique(dets["frame"]), reference_lag=1).summary
    assert s["matches"] == direct["matches"] and s["track_ids"] == direct["track_ids"]
    assert s["mean_distance_m"] == pytest.approx(direct["mean_distance_m"], abs=1e-6)


def test_drop_static_removes_only_points_gtrack_never_tracks(real_data):
    """--drop-static: PC3_v2 streams 13,329 zero-Doppler points, none of which gtrack assigns to
    a track; the other two files have none (docs/real_data.md)."""
    from fmcwtrack.io.ti_pc3 import load_pc3, pc3_detections

    counts = {}
    for name in sorted(p.name for p in (real_data / FOLDER).glob("*.csv")):
        rec = load_pc3(real_data / FOLDER / name)
        static = rec.points["doppler"] == 0
        tracked = (rec.points["track_id"] >= 0) & (rec.points["track_id"] < 253)
        assert not (static & tracked).any()
        kept = pc3_detections(rec, drop_static=True)
        assert len(kept) == len(rec.points) - int(static.sum())
        assert (kept["velocity"] != 0).all()
        counts[name] = int(static.sum())
    assert counts == {
        SINGLE_PERSON: 13329,
        "pc3_v3_2025-02-13-13-40-12.csv": 0,
        "pos_pc3Aop2021-04-07-23-52-34.csv": 0,
    }
