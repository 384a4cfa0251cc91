"""The point level and the raw-ADC level agree on sensitivity, and the radar constant follows
the radar equation (docs/sim.md, "Sensitivity")."""

from __future__ import annotations

import math

import numpy as np
import pytest

import fmcwtrack
from fmcwtrack.detect import Detector
from fmcwtrack.sim import map_gain_db
from fmcwtrack.sim.adc import scatterers, synthesize_cube
from fmcwtrack.sim.scenario import DetectionSpec


def _adc_pd(cfg, det, snr_db, n, rng):
    """Detection rate of the default detector for one isolated scatterer whose SNR on the
    range-Doppler map is `snr_db` (the simulator's SNR), random range, velocity, azimuth."""
    noise = float(DetectionSpec().adc_noise_std)
    gain = map_gain_db(cfg)
    hits = 0
    for _ in range(n):
        r, v, az = rng.uniform(5, 25), rng.uniform(-5, 5), rng.uniform(-0.8, 0.8)
        a = noise * 10 ** ((snr_db - gain) / 20) * np.exp(2j * np.pi * rng.random())
        d = det.process(synthesize_cube(cfg, scatterers([r], [v], [az], [a]), noise, rng))
        hits += bool(np.any((np.abs(d["range"] - r) < 0.3) & (np.abs(d["velocity"] - v) < 0.3)))
    return hits / n


def test_raw_adc_detector_knee_is_near_the_point_level_snr50():
    # Measured (60 trials per dB): 0.02 at 7 dB, 0.45 at 9 dB, 0.87 at 10 dB, 1.0 from 12 dB:
    # the detector's knee is ~9 dB (min_snr_db 9 over the CFAR estimate), 3 dB below the point
    # level's snr50_db = 12. Before map_gain_db it was at 21.5 dB: 9.5 dB less sensitive.
    cfg = fmcwtrack.RadarConfig.default()
    det = Detector(cfg)
    spec = DetectionSpec()
    rng = np.random.default_rng(3)
    assert _adc_pd(cfg, det, spec.snr50_db - 5.0, 30, rng) <= 0.2
    assert _adc_pd(cfg, det, spec.snr50_db, 30, rng) >= 0.9


def test_radar_constant_is_the_awr1642_radar_equation_on_the_map():
    cfg = fmcwtrack.RadarConfig.default()
    lam = 299792458.0 / cfg.start_freq_hz
    # One virtual element: its loops x samples; Pt 12.5 dBm, Gt = Gr = 9 dBi, NF 15 dB.
    t_elem = cfg.loops_per_frame * cfg.samples_per_chirp / cfg.sample_rate_hz
    pt_dbw, g_dbi, nf_db, kt0_dbw_hz = 12.5 - 30.0, 9.0, 15.0, -204.0
    per_element = (
        pt_dbw
        + 2 * g_dbi
        + 20 * math.log10(lam)
        - 30 * math.log10(4 * math.pi)
        + 10 * math.log10(t_elem)
        - kt0_dbw_hz
        - nf_db
    )
    windows = 10 * math.log10(256 * 128) - map_gain_db(cfg)  # Hann SNR losses, 3.5 dB
    assert per_element == pytest.approx(85.6, abs=0.2)
    losses = per_element - windows - DetectionSpec().radar_constant_db
    assert 1.0 <= losses <= 4.0  # RF and implementation losses
