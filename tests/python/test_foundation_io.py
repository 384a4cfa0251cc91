"""DCA1000 capture reading and writing, and the CSV schemas."""

from __future__ import annotations

import numpy as np
import pytest

import fmcwtrack
from fmcwtrack.io import csv as fcsv
from fmcwtrack.io import read_dca1000, schema, write_dca1000


def small_config():
    cfg = fmcwtrack.RadarConfig.default()
    cfg.samples_per_chirp = 16
    cfg.loops_per_frame = 4
    cfg.sample_rate_hz = 1e6
    return cfg


def random_cubes(cfg, n, rng):
    shape = (cfg.chirps_per_frame, cfg.num_rx, cfg.samples_per_chirp)
    return [
        (rng.integers(-32768, 32768, shape) + 1j * rng.integers(-32768, 32768, shape)).astype(
            np.complex64
        )
        for _ in range(n)
    ]


@pytest.mark.parametrize("iq_swap", [False, True])
def test_round_trip_identical(tmp_path, rng, iq_swap):
    cfg = small_config()
    cubes = random_cubes(cfg, 3, rng)
    path = tmp_path / "cap.bin"
    assert write_dca1000(path, cubes, cfg, iq_swap=iq_swap) == 3
    assert path.stat().st_size == 3 * cfg.frame_bytes
    back = list(read_dca1000(path, cfg, iq_swap=iq_swap))
    assert len(back) == 3
    for a, b in zip(back, cubes, strict=True):
        assert a.dtype == np.complex64 and a.shape == b.shape
        np.testing.assert_array_equal(a, b)


def test_byte_layout_matches_the_lane_format(tmp_path):
    """Independent check of the documented layout: per chirp, per RX, groups [I0 I1 Q0 Q1]."""
    cfg = small_config()
    rng = np.random.default_rng(1)
    cube = random_cubes(cfg, 1, rng)[0]
    path = tmp_path / "one.bin"
    write_dca1000(path, [cube], cfg)
    raw = np.fromfile(path, dtype="<i2").reshape(-1, 4)
    flat = cube.reshape(-1)
    np.testing.assert_array_equal(raw[:, 0], flat.real[0::2])
    np.testing.assert_array_equal(raw[:, 1], flat.real[1::2])
    np.testing.assert_array_equal(raw[:, 2], flat.imag[0::2])
    np.testing.assert_array_equal(raw[:, 3], flat.imag[1::2])


def test_config_iq_swap_is_the_default_and_option_overrides(tmp_path, rng):
    cfg = small_config()
    cube = random_cubes(cfg, 1, rng)[0]
    path = tmp_path / "c.bin"
    write_dca1000(path, [cube], cfg, iq_swap=True)
    cfg.iq_swap = True
    np.testing.assert_array_equal(next(iter(read_dca1000(path, cfg))), cube)
    swapped = next(iter(read_dca1000(path, cfg, iq_swap=False)))
    assert not np.array_equal(swapped, cube)


def test_truncated_capture_reads_whole_frames_and_reports_tail(tmp_path, rng):
    cfg = small_config()
    cubes = random_cubes(cfg, 2, rng)
    path = tmp_path / "t.bin"
    write_dca1000(path, cubes, cfg)
    with open(path, "ab") as f:
        f.write(b"\x01" * 100)
    reader = read_dca1000(path, cfg)
    assert len(reader) == 2 and reader.tail_bytes == 100
    np.testing.assert_array_equal(list(reader)[1], cubes[1])
    with open(path, "r+b") as f:
        f.truncate(cfg.frame_bytes - 4)
    with pytest.raises(fmcwtrack.FmcwtrackError, match="shorter than one frame"):
        read_dca1000(path, cfg)


def test_write_rejects_wrong_shape_and_leaves_nothing(tmp_path, rng):
    cfg = small_config()
    path = tmp_path / "bad.bin"
    good = random_cubes(cfg, 1, rng)[0]
    with pytest.raises(fmcwtrack.FmcwtrackError, match="cube 1 has shape"):
        write_dca1000(path, [good, good[:, :, :8]], cfg)
    assert not path.exists() and list(tmp_path.iterdir()) == []


def test_csv_round_trip_all_schemas(tmp_path, rng):
    for name, dtype in [
        ("detections", schema.DETECTIONS_DTYPE),
        ("ego", schema.EGO_DTYPE),
        ("truth", schema.TRUTH_DTYPE),
        ("tracks", schema.TRACKS_DTYPE),
    ]:
        a = np.zeros(5, dtype)
        for f in dtype.names:
            if dtype[f].kind == "f":
                a[f] = rng.normal(size=5)
            elif dtype[f].kind == "i":
                a[f] = np.arange(5)
        if "class" in dtype.names:
            a["class"] = "pedestrian"
        if "status" in dtype.names:
            a["status"] = "confirmed"
        if "motion" in dtype.names:
            a["motion"] = "stopped"
        if name == "detections":
            a["x"], a["y"] = fmcwtrack.conventions.polar_to_xy(a["range"], a["azimuth"])
        path = tmp_path / f"{name}.csv"
        getattr(fcsv, f"write_{name}")(path, a)
        b = getattr(fcsv, f"read_{name}")(path)
        assert b.dtype == dtype
        for f in dtype.names:
            if dtype[f].kind == "f":
                np.testing.assert_allclose(b[f], a[f], rtol=1e-8, atol=1e-12)
            else:
                np.testing.assert_array_equal(b[f], a[f])


def test_detections_derive_missing_pair(tmp_path):
    p = tmp_path / "d.csv"
    p.write_text("frame,time,range,azimuth,velocity,amplitude,extra\n0,0,10,0.5,1,20,zzz\n")
    d = fcsv.read_detections(p)
    assert d["x"][0] == pytest.approx(10 * np.sin(0.5)) and d["y"][0] == pytest.approx(
        10 * np.cos(0.5)
    )
    p.write_text("frame,time,x,y,velocity,amplitude\n0,0,3,4,1,20\n")
    d = fcsv.read_detections(p)
    assert d["range"][0] == pytest.approx(5.0) and d["azimuth"][0] == pytest.approx(
        np.arctan2(3, 4)
    )


@pytest.mark.parametrize(
    "text, message",
    [
        ("frame,time,x,y,amplitude\n0,0,1,2,3\n", "missing column 'velocity'"),
        (
            "frame,time,x,y,velocity,amplitude\n0,0,1,abc,1,2\n",
            "line 2: column 'y': not a number: 'abc'",
        ),
        (
            "frame,time,x,y,velocity,amplitude\n0,0,1,2,1,2\n0,0,1,nan,1,2\n",
            "line 3: column 'y': non-finite",
        ),
        (
            "frame,time,x,y,velocity,amplitude\n0,0,1,2,inf,2\n",
            "line 2: column 'velocity': non-finite",
        ),
        ("frame,time,velocity,amplitude\n0,0,1,2\n", "needs columns x and y, or range and azimuth"),
        ("", "empty file"),
        ("frame,time,x,y,velocity,amplitude\n0,0,1\n", "line 2: column 'y' is missing"),
    ],
)
def test_bad_csv_names_row_and_column(tmp_path, text, message):
    p = tmp_path / "d.csv"
    p.write_text(text)
    with pytest.raises(fmcwtrack.FmcwtrackError) as e:
        fcsv.read_detections(p)
    assert str(p) in str(e.value) and message in str(e.value)


def test_failed_write_leaves_previous_file_intact(tmp_path):
    p = tmp_path / "d.csv"
    p.write_text("old\n")
    bad = np.zeros(2, dtype=[("frame", int)])
    with pytest.raises(fmcwtrack.FmcwtrackError, match="lacks field"):
        fcsv.write_detections(p, bad)
    assert p.read_text() == "old\n" and len(list(tmp_path.iterdir())) == 1
