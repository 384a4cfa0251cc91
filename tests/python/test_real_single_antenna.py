"""The detector on a single virtual element: OpenRadar's real AWR1642 frame `simple_frame_1.npy`
(one antenna, 128 loops x 128 samples, in ../shared; skipped when absent) and a synthesized
one-element cube. With one element there is no angle: every detection is at azimuth 0 (x = 0,
y = range) with angle_bin -1 (docs/detect.md)."""

from __future__ import annotations

import numpy as np
import pytest

import fmcwtrack
from fmcwtrack.io.openradar_npy import load_openradar_cube, openradar_awr1642_config
from fmcwtrack.sim.adc import scatterers, synthesize_cube

FRAME = "openradar-awr1642-frames/simple_frame_1.npy"


def numpy_peak(cube: np.ndarray) -> tuple[int, int]:
    """Independent reference: Hann range FFT, clutter removal, Hann Doppler FFT, strongest cell
    beyond the leakage bins; returns (range bin, signed Doppler bin)."""
    x = cube[:, 0, :].astype(np.complex128)  # (loop, sample)
    n_l, n_s = x.shape
    r = np.fft.fft(x * np.hanning(n_s), axis=1)
    r -= r.mean(axis=0)
    rd = np.abs(np.fft.fft(r * np.hanning(n_l)[:, None], axis=0)) ** 2  # (Doppler, range)
    rd[:, :3] = 0.0
    d, k = np.unravel_index(np.argmax(rd), rd.shape)
    return int(k), int(d if d < n_l // 2 else d - n_l)


def check_no_angle(d: np.ndarray) -> None:
    assert len(d) > 0
    assert np.all(d["angle_bin"] == -1)
    assert np.all(d["azimuth"] == 0.0)
    assert np.all(d["x"] == 0.0)
    np.testing.assert_array_equal(d["y"], d["range"])


@pytest.fixture
def frame(real_data):
    cfg = openradar_awr1642_config(single_antenna=True)
    cube = load_openradar_cube(real_data / FRAME)
    assert cube.shape == (cfg.chirps_per_frame, cfg.num_rx, cfg.samples_per_chirp) == (128, 1, 128)
    return cfg, cube


def near_mover(cfg, d: np.ndarray) -> np.ndarray:
    # The recording's README: about 2.00 m and -0.66 m/s, within one range bin and one Doppler bin.
    return (np.abs(d["range"] - 2.00) <= cfg.range_resolution_m) & (
        np.abs(d["velocity"] + 0.66) <= cfg.velocity_resolution_m_per_s
    )


@pytest.mark.parametrize("angle_method", ["fft", "capon"])
def test_single_antenna_frame_defaults_find_the_mover(frame, angle_method):
    cfg, cube = frame
    det = fmcwtrack.Detector(cfg, fmcwtrack.DetectParams(angle_method=angle_method))
    d = det.process(cube)
    check_no_angle(d)
    hit = near_mover(cfg, d)
    # At the default 1 x 3 pooling the mover also reports its main-lobe range cells (+-1 bin).
    assert 1 <= hit.sum() <= 3, d[["range", "velocity", "amplitude"]]
    one = fmcwtrack.Detector(
        cfg, fmcwtrack.DetectParams(angle_method=angle_method, pool_range=3)
    ).process(cube)
    assert near_mover(cfg, one).sum() == 1, one[["range", "velocity", "amplitude"]]
    # The strongest moving detection is the mover (the stronger ones are static: TX/RX leakage
    # near 0.05 m and a static return at 5.2 m, both at Doppler bin 0).
    moving = d[d["doppler_bin"] != 0]
    assert near_mover(cfg, moving[np.argmax(moving["amplitude"])][None])[0]
    assert det.stats["capon_failures"] == 0


def test_single_antenna_frame_with_clutter_removal_matches_numpy(frame):
    cfg, cube = frame
    d = fmcwtrack.Detector(cfg, fmcwtrack.DetectParams(static_clutter_removal=True)).process(cube)
    check_no_angle(d)
    top = d[0]  # strongest cell first
    assert near_mover(cfg, top[None])[0]
    k, dop = numpy_peak(cube)
    assert (k, dop) == (41, -8)  # the README's numpy verification
    assert abs(int(top["range_bin"]) - k) <= 1 and abs(int(top["doppler_bin"]) - dop) <= 1
    assert top["snr"] > 30.0


def single_element_config():
    cfg = fmcwtrack.RadarConfig.default()
    cfg.tx_order = [0]
    cfg.num_rx = 1
    cfg.validate()
    return cfg


def test_synthesized_single_element_cube():
    cfg = single_element_config()
    assert cfg.virtual_elements == 1
    truth = [(6.0, 0.0), (12.3, 1.5), (18.7, -2.2)]
    sc = scatterers(
        [t[0] for t in truth], [t[1] for t in truth], np.deg2rad([0.0, 20.0, -30.0]), [10.0] * 3
    )
    cube = synthesize_cube(cfg, sc, noise_std=1.0, rng=4)
    for method in ("fft", "capon"):
        # pool_range 3: one detection per point target (the issue-3 contract, docs/detect.md).
        params = fmcwtrack.DetectParams(angle_method=method, pool_range=3)
        d = fmcwtrack.Detector(cfg, params).process(cube)
        check_no_angle(d)
        assert len(d) == 3, d[["range", "velocity"]]
        for r, v in truth:
            i = np.argmin(np.abs(d["range"] - r))
            assert abs(d["range"][i] - r) <= 0.3 * cfg.range_resolution_m
            assert abs(d["velocity"][i] - v) <= 0.5 * cfg.velocity_resolution_m_per_s


def test_single_element_rejects_a_larger_capon_subarray():
    cfg = single_element_config()
    with pytest.raises(ValueError, match="capon_subarray"):
        fmcwtrack.Detector(cfg, fmcwtrack.DetectParams(capon_subarray=2))
