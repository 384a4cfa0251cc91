"""The detection chain on real AWR1642 frames (OpenRadar's recordings in ../shared)."""

from __future__ import annotations

import numpy as np

import fmcwtrack
from fmcwtrack.io.openradar_npy import load_openradar_cube, openradar_awr1642_config


def phase_slope_azimuth_deg(cube, config, range_bin, doppler_bin):
    """Independent estimate (numpy only): the mean phase step across RX0..RX3 of TX0 at the
    mover's range-Doppler cell, for a lambda/2 array."""
    tx0 = cube[0::2].astype(np.complex128)  # (loop, rx, sample)
    n = config.samples_per_chirp
    rng = np.fft.fft(tx0 * np.hanning(n), axis=2)[:, :, range_bin]  # (loop, rx)
    rng -= rng.mean(axis=0)
    dop = np.fft.fft(rng * np.hanning(rng.shape[0])[:, None], axis=0)[doppler_bin % rng.shape[0]]
    step = np.angle(np.sum(dop[1:] * np.conj(dop[:-1])))
    return np.degrees(np.arcsin(step / np.pi))


def test_doppler_example_mover(real_data):
    path = real_data / "openradar-awr1642-frames" / "doppler_example_1.npy"
    cube = load_openradar_cube(path)
    config = openradar_awr1642_config()
    det = fmcwtrack.Detector(config, fmcwtrack.DetectParams(static_clutter_removal=True))
    d = det.process(cube)
    # The strongest detection is the mover at about 2.93 m, +0.58 m/s (README: bins 60, +7).
    top = d[np.argmax(d["amplitude"])]
    assert abs(top["range"] - 2.93) <= config.range_resolution_m
    assert abs(top["velocity"] - 0.58) <= config.velocity_resolution_m_per_s
    expected = phase_slope_azimuth_deg(cube, config, int(top["range_bin"]), int(top["doppler_bin"]))
    assert 4.0 < expected < 9.0
    assert abs(np.degrees(top["azimuth"]) - expected) <= 3.0
    # The TX/RX leakage near 0.05 m is removed by static clutter removal.
    assert not np.any((d["range"] < 0.15) & (d["amplitude"] > top["amplitude"] - 20))


def test_leakage_without_clutter_removal_is_cut_by_min_range(real_data):
    path = real_data / "openradar-awr1642-frames" / "doppler_example_1.npy"
    cube = load_openradar_cube(path)
    config = openradar_awr1642_config()
    raw = fmcwtrack.Detector(config).process(cube)
    assert np.any(raw["range"] < 0.15), "leakage expected without clutter removal"
    cut = fmcwtrack.Detector(config, fmcwtrack.DetectParams(min_range_m=0.2)).process(cube)
    assert not np.any(cut["range"] < 0.2)
    assert np.any(np.abs(cut["range"] - 2.93) <= config.range_resolution_m)


def test_plot_rd_of_real_frame(real_data, tmp_path):
    import subprocess
    import sys

    out = tmp_path / "rd.png"
    path = real_data / "openradar-awr1642-frames" / "doppler_example_1.npy"
    r = subprocess.run(
        [sys.executable, "-m", "fmcwtrack", "plot", "rd", str(path), "-o", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0, r.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
