"""Real AWR1642 frames (OpenRadar): the loader and config against an independent numpy chain."""

from __future__ import annotations

import numpy as np
import pytest

from fmcwtrack.io.openradar_npy import load_openradar_cube, openradar_awr1642_config

FOLDER = "openradar-awr1642-frames"


def range_doppler(cube: np.ndarray, num_tx: int):
    """numpy reference: Hann range FFT, static clutter removal (mean over loops), Doppler FFT
    per virtual antenna. Returns the shifted complex map (doppler, virtual, range)."""
    va = cube.astype(np.complex128).reshape(-1, num_tx * cube.shape[1], cube.shape[2])
    r = np.fft.fft(va * np.hanning(va.shape[2]), axis=2)
    r -= r.mean(axis=0, keepdims=True)
    return np.fft.fftshift(np.fft.fft(r, axis=0), axes=0)


def peak(rd: np.ndarray, min_bin: int = 3):
    p = (np.abs(rd) ** 2).sum(axis=1)[:, : rd.shape[2] // 2]
    p[:, :min_bin] = 0  # TX/RX leakage near 0.05 m (also removed by the clutter removal)
    d, r = np.unravel_index(np.argmax(p), p.shape)
    return int(d) - rd.shape[0] // 2, int(r), 10 * np.log10(p.max() / np.median(p))


def test_doppler_example_mover(real_data):
    cfg = openradar_awr1642_config()
    cube = load_openradar_cube(real_data / FOLDER / "doppler_example_1.npy")
    assert cube.shape == (256, 4, 128) and cube.dtype == np.complex64
    assert cube.shape == (cfg.chirps_per_frame, cfg.num_rx, cfg.samples_per_chirp)
    rd = range_doppler(cube, cfg.num_tx)
    dop, rbin, snr = peak(rd)
    assert rbin * cfg.range_resolution_m == pytest.approx(2.93, abs=cfg.range_resolution_m)
    assert dop * cfg.velocity_resolution_m_per_s == pytest.approx(
        0.58, abs=cfg.velocity_resolution_m_per_s
    )
    assert snr > 40
    # Image rejection: the mirror of the peak (negative beat and Doppler frequency) is > 40 dB
    # weaker, so the I/Q order is right (the README measured 46-50 dB).
    p = (np.abs(rd) ** 2).sum(axis=1)
    c = rd.shape[0] // 2
    image = p[c - dop, 128 - rbin]
    assert 10 * np.log10(p[c + dop, rbin] / image) > 40
    # Angle: phase step across RX0..RX3, in each TX half, ~0.33 rad -> asin(dphi/pi) ~ +6..7 deg.
    z = rd[dop + rd.shape[0] // 2, :, rbin]
    steps = np.angle(z[1:] * np.conj(z[:-1]))
    tx0, tx1 = steps[0:3].mean(), steps[4:7].mean()
    assert tx0 == pytest.approx(0.328, abs=0.05) and tx1 == pytest.approx(0.323, abs=0.05)
    az = np.degrees(np.arcsin((tx0 + tx1) / 2 / np.pi))
    assert 5.0 < az < 8.0


def test_simple_frame_mover(real_data):
    cfg = openradar_awr1642_config(single_antenna=True)
    cube = load_openradar_cube(real_data / FOLDER / "simple_frame_1.npy")
    assert cube.shape == (128, 1, 128)
    assert cube.shape == (cfg.chirps_per_frame, cfg.num_rx, cfg.samples_per_chirp)
    dop, rbin, snr = peak(range_doppler(cube, 1))
    assert (rbin, dop) == (41, -8)
    assert rbin * cfg.range_resolution_m == pytest.approx(2.00, abs=cfg.range_resolution_m)
    assert dop * cfg.velocity_resolution_m_per_s == pytest.approx(
        -0.66, abs=cfg.velocity_resolution_m_per_s
    )
    assert snr > 45


def test_raw_values_are_signed_16_bit(real_data):
    raw = np.load(real_data / FOLDER / "doppler_example_1.npy")
    assert raw.dtype == np.complex128 and raw.real.max() > 32767  # stored unsigned
    cube = load_openradar_cube(raw)
    assert cube.real.min() >= -32768 and cube.real.max() <= 32767
    assert cube.real.min() < 0  # negative samples recovered
    assert abs(float(cube.real.mean())) < 200  # centred, not offset by 32768


def test_chirp_txt(real_data):
    """One chirp, one antenna (numpy complex text): the leakage at bin 1 (0.05 m) and the
    reflector at bin 28 (1.37 m) are the two strongest range bins."""
    cfg = openradar_awr1642_config(single_antenna=True)
    cube = load_openradar_cube(real_data / FOLDER / "chirp.txt")
    assert cube.shape == (1, 1, 128)
    x = cube[0, 0].astype(np.complex128)
    p = np.abs(np.fft.fft((x - x.mean()) * np.hanning(128))) ** 2
    top = sorted(np.argsort(p[:64])[::-1][:2].tolist())
    assert top == [1, 28]
    assert 28 * cfg.range_resolution_m == pytest.approx(1.37, abs=cfg.range_resolution_m)
