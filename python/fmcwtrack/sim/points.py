"""Point-level simulation: scenario -> detections (DETECTIONS_DTYPE), truth and ego rows.

Per frame (all frames at once, vectorised):

1. every object's visible scatterers (``sim.targets``) are moved into the radar frame: range,
   azimuth and radial velocity ``(v_scatterer - v_radar) . line_of_sight`` (positive receding);
2. those outside the field of view (``detection.min_range_m..max_range_m``, ``|az| <=
   fov_azimuth_deg``) are dropped; SNR_dB = radar_constant_db + 10 log10(RCS) - 40 log10(R)
   (amplitude ~ sqrt(RCS) / R^2). These scatterers (true values) feed the raw-ADC level;
3. with ``merge_cells``, scatterers sharing one range x Doppler x angle resolution cell of the
   radar (range resolution, velocity resolution, and 2 / N_virtual in sin(azimuth)) merge into
   one plot at their power-weighted centroid, with the power of their sum with random phases;
4. each plot is detected with probability ``pd_max / (1 + exp(-(SNR - snr50_db) / slope_db))``;
5. detected plots get Gaussian noise in range, azimuth and radial velocity, a Rician amplitude
   (``10 log10 |sqrt(SNR) + n|^2``, n complex unit noise), and, with ``velocity_aliasing``, the
   radial velocity is wrapped into [-v_max, v_max);
6. Poisson false alarms (``noise.false_alarm_rate`` per frame) are spread uniformly in range,
   sin(azimuth) and radial velocity, with amplitudes just above the detection threshold.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import FmcwtrackError
from ..io.schema import DETECTIONS_DTYPE
from .scenario import Scenario, ego_poses, object_states, scene_to_body
from .targets import object_scatterers
from .truth import ego_rows, frame_times, truth_rows

#: Per-frame scatterers (true values) for the raw-ADC level. ``amplitude`` is the linear
#: amplitude per ADC sample for complex noise of std ``SimResult.adc_noise_std`` per sample, so
#: that on the detector's range-Doppler map (per virtual element, Hann windows) the scatterer's
#: SNR is ``snr_db`` (``map_gain_db``).
SCATTERER_DTYPE = np.dtype(
    [
        ("frame", np.int64),
        ("id", np.int64),
        ("range", np.float64),
        ("velocity", np.float64),
        ("azimuth", np.float64),
        ("amplitude", np.float64),
        ("snr_db", np.float64),
    ]
)


def _window_snr_loss_db(n: int) -> float:
    """SNR loss of the symmetric Hann window (the detector's default) over n samples, dB."""
    w = np.hanning(n)
    return float(-10.0 * math.log10(w.sum() ** 2 / (n * (w**2).sum())))


def map_gain_db(radar) -> float:
    """SNR gain from one ADC sample to one cell of the detector's range-Doppler map:
    10 log10(N_samples N_loops) less the Hann windows' SNR losses (1.76 dB each). The map sums
    the virtual elements' powers non-coherently, which adds no SNR; the angle FFT's coherent
    gain (``processing_gain_db`` - this) comes after the detection decision. The point level's
    SNR (and its ``snr50_db``) is this map SNR, where the CFAR decides (docs/sim.md)."""
    n_s, n_l = int(radar.samples_per_chirp), int(radar.loops_per_frame)
    return 10.0 * math.log10(n_s * n_l) - _window_snr_loss_db(n_s) - _window_snr_loss_db(n_l)


def processing_gain_db(radar) -> float:
    """Coherent gain of the range, Doppler and angle FFTs: 10 log10(N_samples N_loops N_virtual)."""
    return 10.0 * math.log10(
        radar.samples_per_chirp * radar.loops_per_frame * radar.virtual_elements
    )


@dataclass
class SimResult:
    """One simulated run. ``detection_source`` (aligned with ``detections``) is the id of the
    object whose scatterer dominates each plot, 0 for false alarms."""

    scenario: Scenario
    seed: int
    detections: np.ndarray  # DETECTIONS_DTYPE
    truth: np.ndarray  # TRUTH_DTYPE
    ego: np.ndarray  # EGO_DTYPE
    scatterers: np.ndarray  # SCATTERER_DTYPE, sorted by frame
    detection_source: np.ndarray  # int64
    adc_noise_std: float

    @property
    def num_frames(self) -> int:
        return self.scenario.num_frames

    @property
    def objects(self) -> np.ndarray:
        """Per-object truth (``truth.OBJECT_DTYPE``: id, class, static = never moves)."""
        from .truth import object_rows

        return object_rows(self.scenario)

    def frame_scatterers(self, frame: int) -> np.ndarray:
        """The scatterers of one frame (fields range, velocity, azimuth, amplitude, ...)."""
        f = self.scatterers["frame"]
        lo, hi = np.searchsorted(f, frame, "left"), np.searchsorted(f, frame, "right")
        return self.scatterers[lo:hi]

    def frame_detections(self, frame: int) -> np.ndarray:
        f = self.detections["frame"]
        lo, hi = np.searchsorted(f, frame, "left"), np.searchsorted(f, frame, "right")
        return self.detections[lo:hi]


def _wrap(v, vmax):
    return (v + vmax) % (2 * vmax) - vmax


def simulate_points(scenario: Scenario, seed: int | None = None) -> SimResult:
    """Simulates a scenario at the point level. ``seed`` overrides ``scenario.seed``; the same
    scenario and seed give identical output."""
    seed = scenario.seed if seed is None else int(seed)
    if seed < 0:
        raise FmcwtrackError(f"seed must be >= 0, got {seed}")
    rng = np.random.default_rng(seed)
    radar = scenario.radar
    det = scenario.detection
    noise = scenario.noise
    t = frame_times(scenario)
    F = len(t)
    poses = ego_poses(scenario.ego, t)
    rx, ry, rh, rvx, rvy = poses
    states = [object_states(o, t) for o in scenario.all_objects]

    # 1. Scatterers of every object, scene frame.
    parts = []
    for o, st in zip(scenario.all_objects, states, strict=True):
        sc = object_scatterers(o, st, t, (rx, ry), noise, rng)
        if sc is not None:
            sc["id"] = np.full(len(sc["frame"]), o.id, dtype=np.int64)
            parts.append(sc)
    if parts:
        sc = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    else:
        sc = {
            k: np.zeros(0, dtype=np.int64 if k in ("frame", "id") else float)
            for k in ("frame", "x", "y", "vx", "vy", "rcs", "id")
        }
    fr = sc["frame"]
    c, s = np.cos(rh[fr]), np.sin(rh[fr])
    dx, dy = sc["x"] - rx[fr], sc["y"] - ry[fr]
    xr, yr = scene_to_body(dx, dy, c, s)
    rng_m = np.hypot(xr, yr)
    az = np.arctan2(xr, yr)
    vr = ((sc["vx"] - rvx[fr]) * dx + (sc["vy"] - rvy[fr]) * dy) / np.maximum(rng_m, 1e-9)

    # 2. Field of view and SNR.
    fov = math.radians(det.fov_azimuth_deg)
    max_r = scenario.max_range_m
    keep = (rng_m >= det.min_range_m) & (rng_m <= max_r) & (np.abs(az) <= fov) & (sc["rcs"] > 0)
    fr, ids, rng_m, az, vr, rcs = (
        fr[keep],
        sc["id"][keep],
        rng_m[keep],
        az[keep],
        vr[keep],
        sc["rcs"][keep],
    )
    snr_db = det.radar_constant_db + 10 * np.log10(rcs) - 40 * np.log10(rng_m)
    order = np.lexsort((rng_m, fr))
    fr, ids, rng_m, az, vr, snr_db = (
        fr[order],
        ids[order],
        rng_m[order],
        az[order],
        vr[order],
        snr_db[order],
    )

    scat = np.zeros(len(fr), dtype=SCATTERER_DTYPE)
    scat["frame"], scat["id"], scat["range"], scat["velocity"], scat["azimuth"], scat["snr_db"] = (
        fr,
        ids,
        rng_m,
        vr,
        az,
        snr_db,
    )
    gain = map_gain_db(radar)
    scat["amplitude"] = det.adc_noise_std * 10 ** ((snr_db - gain) / 20)

    vmax = float(radar.max_velocity_m_per_s)
    power = 10 ** (snr_db / 10)

    # 3. Resolution cells.
    if det.merge_cells and len(fr):
        rbin = np.floor(rng_m / radar.range_resolution_m).astype(np.int64)
        dbin = np.floor(_wrap(vr, vmax) / radar.velocity_resolution_m_per_s).astype(np.int64) + 2048
        abin = np.floor((np.sin(az) + 1) / (2.0 / radar.virtual_elements)).astype(np.int64)
        key = ((fr * 4096 + rbin) * 4096 + dbin) * 256 + abin
        uniq, inv = np.unique(key, return_inverse=True)
        n = len(uniq)
        w = power
        wsum = np.bincount(inv, w, n)
        m_r = np.bincount(inv, w * rng_m, n) / wsum
        m_az = np.bincount(inv, w * az, n) / wsum
        m_v = np.bincount(inv, w * vr, n) / wsum
        phase = rng.uniform(0, 2 * np.pi, len(fr))
        amp = np.sqrt(power)
        re = np.bincount(inv, amp * np.cos(phase), n)
        im = np.bincount(inv, amp * np.sin(phase), n)
        m_p = re**2 + im**2
        single = np.bincount(inv, minlength=n) == 1
        m_p = np.where(single, wsum, m_p)
        # Strongest contributor's id.
        strongest = np.lexsort((-power, inv))
        first = np.ones(len(inv), dtype=bool)
        first[1:] = inv[strongest][1:] != inv[strongest][:-1]
        m_id = np.zeros(n, dtype=np.int64)
        m_id[inv[strongest][first]] = ids[strongest][first]
        m_fr = np.zeros(n, dtype=np.int64)
        m_fr[inv] = fr
    else:
        m_fr, m_id, m_r, m_az, m_v, m_p = fr, ids, rng_m, az, vr, power

    # 4. Detection probability.
    m_snr = 10 * np.log10(np.maximum(m_p, 1e-30))
    pd = det.pd_max / (1 + np.exp(-(m_snr - det.snr50_db) / det.slope_db))
    hit = rng.random(len(m_fr)) < pd
    m_fr, m_id, m_r, m_az, m_v, m_p = m_fr[hit], m_id[hit], m_r[hit], m_az[hit], m_v[hit], m_p[hit]
    n_det = len(m_fr)

    # 5. Measurement noise.
    meas_r = np.abs(m_r + rng.normal(0, noise.range_std_m, n_det))
    meas_az = m_az + rng.normal(0, math.radians(noise.azimuth_std_deg), n_det)
    meas_v = m_v + rng.normal(0, noise.velocity_std_mps, n_det)
    nz = rng.normal(0, math.sqrt(0.5), n_det) + 1j * rng.normal(0, math.sqrt(0.5), n_det)
    meas_amp = 10 * np.log10(np.maximum(np.abs(np.sqrt(m_p) + nz) ** 2, 1e-12))

    # 6. False alarms.
    n_fa = (
        rng.poisson(noise.false_alarm_rate, F)
        if noise.false_alarm_rate > 0
        else np.zeros(F, dtype=np.int64)
    )
    tot = int(n_fa.sum())
    fa_fr = np.repeat(np.arange(F), n_fa)
    fa_r = rng.uniform(det.min_range_m, max_r, tot)
    fa_az = np.arcsin(rng.uniform(-math.sin(fov), math.sin(fov), tot))
    fa_v = rng.uniform(-vmax, vmax, tot)
    thr = 10 ** (det.snr50_db / 10)
    fa_amp = 10 * np.log10(thr + rng.exponential(1.0, tot))

    all_fr = np.concatenate([m_fr, fa_fr])
    all_r = np.concatenate([meas_r, fa_r])
    all_az = np.concatenate([meas_az, fa_az])
    all_v = np.concatenate([meas_v, fa_v])
    all_amp = np.concatenate([meas_amp, fa_amp])
    src = np.concatenate([m_id, np.zeros(tot, dtype=np.int64)])
    if det.velocity_aliasing:
        all_v = _wrap(all_v, vmax)
    order = np.lexsort((all_r, all_fr))
    d = np.zeros(len(all_fr), dtype=DETECTIONS_DTYPE)
    d["frame"] = all_fr[order]
    d["time"] = t[d["frame"]]
    d["range"] = all_r[order]
    d["azimuth"] = all_az[order]
    d["x"] = d["range"] * np.sin(d["azimuth"])
    d["y"] = d["range"] * np.cos(d["azimuth"])
    d["velocity"] = all_v[order]
    d["amplitude"] = all_amp[order]

    truth = truth_rows(scenario, t, poses, states)
    ego = ego_rows(scenario, t, rng)
    return SimResult(
        scenario=scenario,
        seed=seed,
        detections=d,
        truth=truth,
        ego=ego,
        scatterers=scat,
        detection_source=src[order],
        adc_noise_std=float(det.adc_noise_std),
    )
