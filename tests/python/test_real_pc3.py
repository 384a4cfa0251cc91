"""Real IWR6843 people-counting recordings (Joybien PC3/POS CSV): importer checks."""

from __future__ import annotations

import numpy as np
import pytest

from fmcwtrack import cli
from fmcwtrack.io.csv import read_detections, read_tracks
from fmcwtrack.io.ti_pc3 import load_pc3, pc3_tracks, summarize

FOLDER = "joybien-pc3-iwr6843"
FILES = {
    # file: (column order, frames, associated frames, TI track ids, median centroid distance)
    "pc3_v2_2023-06-21-12-27-01.csv": ("range,doppler", 122, 120, [0, 1], 0.20),
    "pc3_v3_2025-02-13-13-40-12.csv": ("range,doppler", 24, 21, [13, 15], 0.36),
    "pos_pc3Aop2021-04-07-23-52-34.csv": ("doppler,range", 21, 17, [3], 0.48),
}


@pytest.mark.parametrize("name", sorted(FILES))
def test_recording(real_data, name):
    order, frames, associated, ids, centroid = FILES[name]
    rec = load_pc3(real_data / FOLDER / name)
    s = summarize(rec)
    assert s["column_order"] == order and not rec.order_ambiguous
    assert rec.order_errors[order] < 1e-9
    assert min(rec.order_errors.values()) < 1e-9 < 1.0 < max(rec.order_errors.values())
    assert s["frames"] == frames and s["associated_frames"] == associated
    assert s["track_ids"] == ids
    # Independent geometry check with the chosen order.
    p = rec.points
    r3 = p["range"]
    np.testing.assert_allclose(
        p["x"], r3 * np.cos(p["elevation"]) * np.sin(p["azimuth"]), atol=1e-9
    )
    np.testing.assert_allclose(p["z"], r3 * np.sin(p["elevation"]), atol=1e-9)
    assert (r3 > 0).all()
    # v8 semantics: the points assigned to a track in frame k's list (points of frame k-1) lie
    # close to that track's frame-k position (README: median 0.20 / 0.36 / 0.48 m).
    d = []
    fr = rec.frames["frame"]
    for prev, cur in zip(fr[:-1], fr[1:], strict=False):
        pts = p[p["frame"] == prev]
        for t in rec.tracks[rec.tracks["frame"] == cur]:
            m = pts["track_id"] == t["tid"]
            if m.any():
                d.append(
                    np.hypot(pts["x"][m].mean() - t["pos"][0], pts["y"][m].mean() - t["pos"][1])
                )
    assert np.median(d) == pytest.approx(centroid, abs=0.03)


def test_pc3_v2_timeline_and_tracks(real_data):
    rec = load_pc3(real_data / FOLDER / "pc3_v2_2023-06-21-12-27-01.csv")
    fr = rec.frames
    assert fr["frame"][0] == 170 and fr["frame"][-1] == 291
    np.testing.assert_array_equal(np.diff(fr["frame"]), 1)  # contiguous
    dt = np.diff(fr["time"])
    assert fr["time"][0] == 0.0 and (dt > 0).all()
    assert np.median(dt) == pytest.approx(0.1, abs=0.01)  # ~0.1 s frames: 122 in 12.1 s
    assert rec.points.size == 16774
    trk = pc3_tracks(rec)
    t0 = trk[trk["track_id"] == 0]
    assert t0.size == 121  # the person's track, frames 170..290
    assert trk[trk["track_id"] == 1].size == 4  # the short second track
    # Track 0 stays within x -0.25..+0.18 m, y 0.61..1.08 m; the README's "x -1.1 .. +0.2"
    # spans both tracks (track 1 sits at x = -1.11 m).
    assert -0.3 < t0["x"].min() < -0.2 and 0.15 < t0["x"].max() < 0.2
    assert 0.6 < t0["y"].min() and t0["y"].max() < 1.1
    assert trk[trk["track_id"] == 1]["x"].max() < -1.1
    speed = np.hypot(t0["vx"], t0["vy"])
    assert speed.max() < 0.65  # "speed <= 0.6 m/s"
    assert t0["moving"].sum() == np.count_nonzero(speed > 0.5)


def test_cli_import_pc3_v2(real_data, tmp_path, capsys):
    out = tmp_path / "pc3"
    src = real_data / FOLDER / "pc3_v2_2023-06-21-12-27-01.csv"
    assert cli.main(["import", "ti-pc3", str(src), "-o", str(out)]) == 0
    assert "column order range,doppler" in capsys.readouterr().out
    det = read_detections(out / "detections.csv")
    trk = read_tracks(out / "ti_tracks.csv")
    assert det.size == 16774 and trk.size == 125
    assert set(np.unique(det["frame"])) <= set(range(170, 292))
    rec = load_pc3(src)
    np.testing.assert_allclose(det["x"], rec.points["x"], atol=1e-8)
    np.testing.assert_allclose(det["velocity"], rec.points["doppler"], atol=1e-8)
    assert np.isfinite(det["amplitude"]).all() and (det["amplitude"] >= 0).all()
    assert (trk["xmin"] <= trk["xmax"]).all() and (trk["ymin"] <= trk["ymax"]).all()


def test_cli_inside_boundary_filter(real_data, tmp_path):
    src = real_data / FOLDER / "pc3_v2_2023-06-21-12-27-01.csv"
    out = tmp_path / "roi"
    assert cli.main(["import", "ti-pc3", str(src), "-o", str(out), "--inside-boundary"]) == 0
    det = read_detections(out / "detections.csv")
    rec = load_pc3(src)
    assert det.size == rec.points.size - np.count_nonzero(rec.points["track_id"] == 254)
    assert det.size == 16774 - 14410
