"""TI people-counting CSV importer on files written here (both column orders)."""

from __future__ import annotations

import numpy as np
import pytest

from fmcwtrack import cli
from fmcwtrack.errors import FmcwtrackError
from fmcwtrack.io.csv import read_detections, read_tracks
from fmcwtrack.io.ti_pc3 import (
    ORDER_DOPPLER_RANGE,
    ORDER_RANGE_DOPPLER,
    detect_column_order,
    load_pc3,
    pc3_detections,
    pc3_tracks,
    snr_to_db,
)

HEADER = (
    "time,fN,type,posX,posY,posZ,velX,velY,velZ,accX,accY,accZ,"
    + ",".join(f"ec{i}" for i in range(16))
    + ",g,confi,tid\n"
)


def point_row(t, fn, el, az, r, dop, snr, order):
    x, y, z = r * np.cos(el) * np.sin(az), r * np.cos(el) * np.cos(az), r * np.sin(el)
    a, b = (r, dop) if order == ORDER_RANGE_DOPPLER else (dop, r)
    return f"{t},{fn},v6," + ",".join(repr(float(v)) for v in (el, az, a, b, snr, x, y, z)) + "\n"


def track_row(t, fn, tid, pos, vel):
    vals = list(pos) + list(vel) + [0.0] * 3 + [0.1] * 16 + [3.0, 0.9, float(tid)]
    return f"{t},{fn},v7," + ",".join(repr(float(v)) for v in vals) + "\n"


def make_file(tmp_path, order, rng, frames=(10, 11, 12, 14)):
    """Frames with 3 points each near (0.5, 2.0) (track 7) plus one noise point; v8 of each
    frame assigns the previous frame's points."""
    lines = [HEADER]
    truth = []
    prev_ids = None
    for k, fn in enumerate(frames):
        t = f"2024-01-02 03:04:{5 + k * 0.1:09.6f}"
        pts = []
        for _ in range(3):
            r = 2.06 + rng.normal(0, 0.05)
            pts.append((rng.normal(0.05, 0.02), 0.245 + rng.normal(0, 0.02), r, 0.3, 25.0, 7))
        pts.append((0.0, -0.5, 4.0, -1.0, 4.0, 255))
        for p in pts:
            lines.append(point_row(t, fn, *p[:5], order))
        lines.append(track_row(t, fn, 7, (0.5 + 0.01 * k, 2.0, 0.1), (0.6, 0.1, 0.0)))
        if prev_ids is not None:
            lines.append(f'{t},{fn},v8,"[{", ".join(str(i) for i in prev_ids)}]"\n')
        prev_ids = [p[5] for p in pts]
        truth.append(pts)
    path = tmp_path / f"rec_{order.replace(',', '_')}.csv"
    path.write_text("".join(lines))
    return path, truth


@pytest.mark.parametrize("order", [ORDER_RANGE_DOPPLER, ORDER_DOPPLER_RANGE])
def test_load_detects_order_and_assigns(tmp_path, rng, order):
    path, truth = make_file(tmp_path, order, rng)
    rec = load_pc3(path)
    assert rec.column_order == order and not rec.order_ambiguous
    assert rec.order_errors[order] < 1e-12
    other = ORDER_DOPPLER_RANGE if order == ORDER_RANGE_DOPPLER else ORDER_RANGE_DOPPLER
    assert rec.order_errors[other] > 0.5
    p = rec.points
    assert p.size == 16
    np.testing.assert_allclose(p["range"][:4], [q[2] for q in truth[0]])
    np.testing.assert_allclose(p["doppler"][:4], [0.3, 0.3, 0.3, -1.0])
    np.testing.assert_allclose(p["time"][[0, 4, 8, 12]], [0.0, 0.1, 0.2, 0.3], atol=1e-9)
    # v8 of frame k labels the points of the frame before; the last frame has no v8 after it.
    np.testing.assert_array_equal(p["track_id"][:12], [7, 7, 7, 255] * 3)
    np.testing.assert_array_equal(p["track_id"][12:], [-1] * 4)
    assert rec.frames["associated"].tolist() == [True, True, True, False]
    assert rec.tracks.size == 4 and set(rec.tracks["tid"]) == {7}


def test_detections_and_tracks_conversion(tmp_path, rng):
    path, _ = make_file(tmp_path, ORDER_RANGE_DOPPLER, rng)
    rec = load_pc3(path)
    det = pc3_detections(rec)
    np.testing.assert_allclose(det["x"], det["range"] * np.sin(det["azimuth"]), atol=1e-12)
    np.testing.assert_allclose(det["y"], det["range"] * np.cos(det["azimuth"]), atol=1e-12)
    np.testing.assert_allclose(det["range"], rec.points["range"] * np.cos(rec.points["elevation"]))
    np.testing.assert_allclose(det["azimuth"], rec.points["azimuth"], atol=1e-12)
    np.testing.assert_allclose(det["amplitude"][:4], 10 * np.log10([25, 25, 25, 4]))
    assert det["frame"].tolist()[:5] == [10, 10, 10, 10, 11]
    trk = pc3_tracks(rec)
    assert (trk["status"] == "confirmed").all() and (trk["moving"] == 1).all()  # 0.61 m/s
    assert pc3_tracks(rec, moving_speed_m_per_s=0.7)["moving"].sum() == 0
    # Frame 10 has no previous frame: default 0.5 m box. Frame 11: box of frame 10's points.
    assert trk["xmax"][0] - trk["xmin"][0] == pytest.approx(0.5)
    pts10 = rec.points[(rec.points["frame"] == 10) & (rec.points["track_id"] == 7)]
    assert trk["xmin"][1] == pytest.approx(pts10["x"].min())
    assert trk["ymax"][1] == pytest.approx(pts10["y"].max())
    np.testing.assert_array_equal(trk["world_x"], trk["x"])


def test_cli_import_writes_schema_files(tmp_path, rng, capsys):
    path, _ = make_file(tmp_path, ORDER_DOPPLER_RANGE, rng)
    out = tmp_path / "out"
    assert cli.main(["import", "ti-pc3", str(path), "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "column order doppler,range" in text
    det = read_detections(out / "detections.csv")
    trk = read_tracks(out / "ti_tracks.csv")
    assert det.size == 16 and trk.size == 4
    np.testing.assert_allclose(det["velocity"], load_pc3(path).points["doppler"], atol=1e-8)


def test_snr_mapping():
    np.testing.assert_allclose(snr_to_db([100.0, 1.0, 0.5, -3.0]), [20.0, 0, 0, 0])
    np.testing.assert_allclose(snr_to_db([12.5], "db"), [12.5])
    with pytest.raises(FmcwtrackError, match="snr scale"):
        snr_to_db([1.0], "log")


def test_column_order_errors():
    v = np.array([[0.0, 0.0, 2.0, 1.0, 5.0, 9.0, 9.0, 9.0]])
    with pytest.raises(FmcwtrackError, match="neither column order"):
        detect_column_order(v)
    order, _, ambiguous = detect_column_order(np.array([[0.0, 0.0, 2.0, 2.0, 5.0, 0.0, 2.0, 0.0]]))
    assert ambiguous and order == ORDER_RANGE_DOPPLER


@pytest.mark.parametrize(
    ("line", "match"),
    [
        (
            "2024-01-02 03:04:05.0,10,v6,0.1,0.2,abc,0.3,5,0,0,0\n",
            r"line 2: column 6: not a number",
        ),
        ("2024-01-02 03:04:05.0,10,v6,0.1,0.2\n", r"line 2: v6 row has 5 columns"),
        ("2024-01-02 03:04:05.0,x,v6,0.1\n", r"line 2: column 2 \(frame\)"),
        ("yesterday,10,v6,0,0,1,0,5,0,1,0\n", r"line 2: column 1 \(time\)"),
        ("2024-01-02 03:04:05.0,10,v9,1\n", r"line 2: column 3: unknown row type"),
        ('2024-01-02 03:04:05.0,10,v8,"1, 2"\n', r"line 2: column 4: v8 list"),
        ("2024-01-02 03:04:05.0,10,v6,0,0,1,0,5,0,1,nan\n", r"line 2: column 11: non-finite"),
    ],
)
def test_bad_rows(tmp_path, line, match):
    p = tmp_path / "bad.csv"
    p.write_text(HEADER + line)
    with pytest.raises(FmcwtrackError, match=match):
        load_pc3(p)


def test_bad_files(tmp_path):
    empty = tmp_path / "e.csv"
    empty.write_text(HEADER)
    with pytest.raises(FmcwtrackError, match="no v6/v7/v8 rows"):
        load_pc3(empty)
    with pytest.raises(FmcwtrackError, match="cannot open"):
        load_pc3(tmp_path / "nope.csv")
    back = tmp_path / "b.csv"
    back.write_text(HEADER + '2024-01-02 03:04:05.0,11,v8,"[]"\n2024-01-02 03:04:05.1,10,v8,"[]"\n')
    with pytest.raises(FmcwtrackError, match="not increasing"):
        load_pc3(back)
    assert cli.main(["import", "ti-pc3", str(tmp_path / "nope.csv"), "-o", str(tmp_path)]) == 2
