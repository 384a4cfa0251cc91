"""What the pictures show (behaviour, not pixels): the bird's-eye view draws the truth on top in
the colour its title names, gives the detections' colours a colour bar, labels tracks legibly
with the truth's class, and overlays a reference tracker; the range-Doppler markers sit beside
the targets; the metric bars carry their values; the GIF says its frame step and speed."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("matplotlib")

import matplotlib  # noqa: E402

matplotlib.use("Agg", force=True)
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.colors import to_rgba  # noqa: E402

import fmcwtrack  # noqa: E402
from fmcwtrack.io import csv as fcsv  # noqa: E402
from fmcwtrack.io import schema  # noqa: E402
from fmcwtrack.plot import bars, bev, range_doppler  # noqa: E402


def _scene(n_frames=20):
    """Two objects (a sedan moving along x, a post), their truth, tracks and detections."""
    f = np.arange(n_frames)
    truth = np.zeros(2 * n_frames, dtype=schema.TRUTH_DTYPE)
    truth["frame"] = np.r_[f, f]
    truth["time"] = truth["frame"] * 0.05
    truth["id"] = np.r_[np.full(n_frames, 1), np.full(n_frames, 2)]
    truth["class"] = np.r_[["sedan"] * n_frames, ["post"] * n_frames]
    truth["x"] = np.r_[-5 + 0.3 * f, np.full(n_frames, 4.0)]
    truth["y"] = np.r_[np.full(n_frames, 15.0), np.full(n_frames, 8.0)]
    for k, half in (("x", 1.0), ("y", 1.0)):
        truth[f"{k}min"], truth[f"{k}max"] = truth[k] - half, truth[k] + half
    truth["world_x"], truth["world_y"] = truth["x"], truth["y"]
    tracks = np.zeros(2 * n_frames, dtype=schema.TRACKS_DTYPE)
    for name in ("frame", "time", "x", "y", "xmin", "xmax", "ymin", "ymax"):
        tracks[name] = truth[name]
    tracks["x"] += 0.2
    tracks["track_id"] = np.r_[np.full(n_frames, 7), np.full(n_frames, 9)]
    tracks["status"] = "confirmed"
    tracks["world_x"], tracks["world_y"] = tracks["x"], tracks["y"]
    det = np.zeros(3 * n_frames, dtype=schema.DETECTIONS_DTYPE)
    det["frame"] = np.repeat(f, 3)
    det["time"] = det["frame"] * 0.05
    det["x"] = np.repeat(-5 + 0.3 * f, 3) + np.tile([-0.5, 0.0, 0.5], n_frames)
    det["y"] = 15.0
    det["amplitude"] = np.linspace(10, 40, det.size)
    return det, tracks, truth


def test_track_classes_take_the_truth_class_nearest_in_most_frames():
    det, tracks, truth = _scene()
    assert bev.track_classes(tracks, truth) == {7: "sedan", 9: "post"}
    far = tracks.copy()
    far["x"] += 50.0  # beyond the gate: no class
    assert bev.track_classes(far, truth) == {}


def test_bev_truth_on_top_in_the_named_colour_with_class_labels():
    det, tracks, truth = _scene()
    fig, ax = plt.subplots()
    points = bev.draw_bev(ax, det, tracks, truth, title=bev.DEFAULT_TITLE)
    truth_lines = [ln for ln in ax.lines if ln.get_linestyle() == "--" and len(ln.get_xdata()) > 1]
    track_lines = [ln for ln in ax.lines if ln.get_linestyle() == "-" and len(ln.get_xdata()) > 1]
    assert len(truth_lines) == 2 and len(track_lines) == 2
    assert all(to_rgba(ln.get_color()) == to_rgba(bev.TRUTH_COLOR) for ln in truth_lines)
    assert "truth (black" in ax.get_title() and bev.TRUTH_COLOR == "black"
    top_track = max(ln.get_zorder() for ln in track_lines)
    assert min(ln.get_zorder() for ln in truth_lines) > top_track
    assert points is not None and points.get_zorder() < top_track
    labels = {t.get_text(): t for t in ax.texts}
    assert {"7 sedan", "9 post"} <= set(labels)
    for t in labels.values():
        assert t.get_fontsize() >= 8 and t.get_path_effects(), "ids must be legible"
        assert t.get_zorder() > min(ln.get_zorder() for ln in truth_lines)
    plt.close(fig)


def test_bev_png_has_a_colour_bar_for_the_detections(monkeypatch, tmp_path):
    det, tracks, truth = _scene()
    seen = {}

    def keep(fig, path, dpi=110):
        seen["fig"] = fig
        return str(path)

    monkeypatch.setattr(bev, "save", keep)
    bev.bev_png(tmp_path / "b.png", det, tracks, truth)
    fig = seen["fig"]
    assert len(fig.axes) == 2
    cbar_ax = fig.axes[1]
    assert cbar_ax.get_ylabel() == "detection amplitude [dB]"
    lo, hi = cbar_ax.get_ylim()
    assert lo == pytest.approx(10.0) and hi == pytest.approx(40.0)
    plt.close(fig)


def test_bev_reference_tracker_overlay():
    det, tracks, truth = _scene()
    ref = tracks.copy()
    ref["track_id"] = [3] * 20 + [4] * 20
    ref["x"] -= 0.4
    fig, ax = plt.subplots()
    bev.draw_bev(ax, det, tracks, truth, reference=ref, reference_name="TI gtrack")
    ref_lines = [
        ln
        for ln in ax.lines
        if to_rgba(ln.get_color()) == to_rgba(bev.REFERENCE_COLOR) and len(ln.get_xdata()) > 1
    ]
    assert len(ref_lines) == 2 and all(ln.get_linestyle() == "-." for ln in ref_lines)
    assert {"R3", "R4"} <= {t.get_text() for t in ax.texts}
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "TI gtrack tracks" in legend
    plt.close(fig)


def test_plot_bev_cli_reference(tmp_path):
    det, tracks, truth = _scene()
    tracks = tracks[np.argsort(tracks["frame"], kind="stable")]
    truth = truth[np.argsort(truth["frame"], kind="stable")]
    fcsv.write_detections(tmp_path / "d.csv", det)
    fcsv.write_tracks(tmp_path / "t.csv", tracks)
    fcsv.write_tracks(tmp_path / "r.csv", tracks)
    fcsv.write_truth(tmp_path / "g.csv", truth)
    r = subprocess.run(
        [sys.executable, "-m", "fmcwtrack", "plot", "bev", "--detections", "d.csv"]
        + ["--tracks", "t.csv", "--truth", "g.csv", "--reference", "r.csv", "-o", "b.png"],
        cwd=tmp_path,
        # In another folder: the same fmcwtrack as this test.
        env=dict(os.environ, PYTHONPATH=os.path.dirname(os.path.dirname(fmcwtrack.__file__))),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "b.png").stat().st_size > 10_000


def test_range_doppler_markers_sit_beside_the_targets(monkeypatch, tmp_path):
    from fmcwtrack.config import RadarConfig

    cfg = RadarConfig.default()
    rd = np.zeros((cfg.samples_per_chirp, cfg.loops_per_frame))
    det = np.zeros(2, dtype=[("range", "f4"), ("velocity", "f4")])
    det["range"], det["velocity"] = [5.0, 10.0], [0.0, 1.0]
    seen = {}
    monkeypatch.setattr(range_doppler, "save", lambda fig, path: seen.setdefault("fig", fig))
    range_doppler.range_doppler_png(tmp_path / "rd.png", rd, cfg, det)
    fig = seen["fig"]
    ax = fig.axes[0]
    (coll,) = ax.collections
    fig.canvas.draw()
    at = ax.transData.transform(np.c_[det["velocity"], det["range"]])
    marker = coll.get_offset_transform().transform(coll.get_offsets())
    shift_pt = (marker[:, 0] - at[:, 0]) * 72.0 / fig.dpi
    radius_pt = np.sqrt(coll.get_sizes()[0]) / 2.0
    # Left of each target, by more than the marker's own radius: the target's cells stay visible.
    assert np.all(shift_pt < -radius_pt) and np.allclose(marker[:, 1], at[:, 1])
    plt.close(fig)


def test_metric_bars_print_their_values(monkeypatch, tmp_path):
    seen = {}
    monkeypatch.setattr(bars, "save", lambda fig, path: seen.setdefault("fig", fig))
    bars.metric_bars(
        tmp_path / "m.png",
        {"default": {"mota": 0.9512, "bbor": None, "f1": -0.2}},
        metrics=("mota", "bbor", "f1"),
    )
    ax = seen["fig"].axes[0]
    texts = {t.get_text() for t in ax.texts}
    assert {"0.95", "n/a", "-0.20"} <= texts
    assert ax.get_ylim()[0] < -0.2  # a negative MOTA is not cut off
    plt.close(seen["fig"])


def test_gif_says_its_frame_step_and_speed(monkeypatch, tmp_path):
    det, tracks, truth = _scene(12)
    titles, ticks = [], []
    original = bev.draw_bev

    def spy(*a, **k):
        titles.append(k.get("title"))
        return original(*a, **k)

    monkeypatch.setattr(bev, "draw_bev", spy)
    bev.animate_bev(
        tmp_path / "a.gif",
        det,
        tracks,
        truth,
        step=4,
        fps=10,
        title="demo",
        on_frame=lambda i, n: ticks.append((i, n)),
    )
    # 0.05 s per frame (from the detections' times) x 4 frames per image x 10 images/s = 2x.
    assert titles and all("every 4 frames at 10 fps, 2x real time" in t for t in titles)
    assert titles[-1].startswith("demo: frame 8")
    assert ticks[-1] == (3, 3)
    assert (tmp_path / "a.gif").read_bytes()[:3] == b"GIF"
