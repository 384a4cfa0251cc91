"""Plots are written atomically as valid images."""

from __future__ import annotations

import numpy as np
import pytest

from fmcwtrack import RadarConfig
from fmcwtrack.io import schema

plot = pytest.importorskip("fmcwtrack.plot")
PIL = pytest.importorskip("PIL.Image")


def scene(n_frames=12):
    d = np.zeros(n_frames * 5, schema.DETECTIONS_DTYPE)
    d["frame"] = np.repeat(np.arange(n_frames), 5)
    d["x"] = np.tile(np.linspace(-1, 1, 5), n_frames)
    d["y"] = 10.0
    d["range"] = np.hypot(d["x"], d["y"])
    d["amplitude"] = 20.0
    t = np.zeros(n_frames, schema.TRACKS_DTYPE)
    t["frame"] = np.arange(n_frames)
    t["track_id"] = 3
    t["status"] = "confirmed"
    t["x"], t["y"] = np.linspace(-1, 1, n_frames), 10.0
    t["xmin"], t["xmax"], t["ymin"], t["ymax"] = t["x"] - 0.3, t["x"] + 0.3, 9.7, 10.3
    return d, t


def test_bev_png_is_an_image(tmp_path):
    d, t = scene()
    path = plot.bev_png(tmp_path / "bev.png", d, t, truth=None, title="t")
    with PIL.open(path) as im:
        assert im.format == "PNG" and im.size[0] > 200
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bev.png"]


def test_gif_has_one_image_per_step(tmp_path):
    d, t = scene(12)
    path = plot.animate_bev(tmp_path / "a.gif", d, t, step=3)
    with PIL.open(path) as im:
        assert im.format == "GIF" and im.n_frames == 4
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.gif"]


def test_range_doppler_and_bars(tmp_path):
    cfg = RadarConfig.default()
    rd = np.random.default_rng(0).normal(size=(cfg.samples_per_chirp, cfg.loops_per_frame))
    d, _ = scene(1)
    for path in (
        plot.range_doppler_png(tmp_path / "rd.png", rd, cfg, d),
        plot.metric_bars(tmp_path / "m.png", {"a": {"f1": 0.5}}),
    ):
        with PIL.open(path) as im:
            assert im.format == "PNG"


def test_unwritable_output_raises_and_leaves_nothing(tmp_path):
    d, t = scene()
    with pytest.raises(OSError):
        plot.bev_png(tmp_path / "missing-dir" / "bev.png", d, t)
    assert list(tmp_path.iterdir()) == []
