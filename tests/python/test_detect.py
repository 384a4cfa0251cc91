"""Detection front end: spectra against numpy, accuracy on synthesized targets, CFAR statistics."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fmcwtrack
from fmcwtrack import _core
from fmcwtrack.detect import Detector, DetectParams, angle_grid, cfar, doppler_bins
from fmcwtrack.sim.adc import scatterers, synthesize_cube

# One detection per point target: these tests check the issue-3 point-target contract, which
# holds with 3 x 3 pooling. The default pool_range = 1 (for extended targets, docs/detect.md)
# also reports a point target's main-lobe range cells.
POINT = dict(pool_range=3)
FOUR = [(6.0, 0.0, 0.0), (12.3, 1.5, 20.0), (18.7, -2.2, -30.0), (25.1, 0.6, 10.0)]
WINDOWS = {
    "hann": np.hanning,
    "hamming": np.hamming,
    "blackman": np.blackman,
    "rectangular": np.ones,
}


def cube_for(cfg, targets, snr_db=20.0, seed=0, noise=1.0):
    """Targets (range m, velocity m/s, azimuth deg) at `snr_db` per sample, random phases."""
    rng = np.random.default_rng(seed)
    t = np.asarray(targets, float).reshape(-1, 3)
    amp = noise * 10 ** (snr_db / 20) * np.exp(2j * np.pi * rng.random(len(t)))
    sc = scatterers(t[:, 0], t[:, 1], np.deg2rad(t[:, 2]), amp)
    return synthesize_cube(cfg, sc, noise_std=noise, rng=rng)


def numpy_spectrum(cfg, cube, range_window="hann", doppler_window="hann", clutter=False):
    """Independent reference: (range, element, Doppler) spectrum with numpy's FFT."""
    n_l, n_v, n_s = cfg.loops_per_frame, cfg.virtual_elements, cfg.samples_per_chirp
    x = cube.astype(np.complex128).reshape(n_l, n_v, n_s)  # chirp m = l*num_tx + t
    x = x * WINDOWS[range_window](n_s)[None, None, :]
    if clutter:
        x = x - x.mean(axis=0, keepdims=True)
    x = x * WINDOWS[doppler_window](n_l)[:, None, None]
    y = np.fft.fft(np.fft.fft(x, axis=2), axis=0)  # (Doppler, element, range)
    return y.transpose(2, 1, 0)


def match(dets, cfg, targets):
    """For each target, the detections within 3 range bins and 3 Doppler bins of it."""
    out = []
    for r, v, _ in targets:
        near = (np.abs(dets["range"] - r) < 3 * cfg.range_resolution_m) & (
            np.abs(dets["velocity"] - v) < 3 * cfg.velocity_resolution_m_per_s
        )
        out.append(dets[near])
    return out


@pytest.mark.parametrize("window", sorted(WINDOWS))
@pytest.mark.parametrize("clutter", [False, True])
def test_spectrum_matches_numpy_fft(radar, window, clutter):
    cube = cube_for(radar, FOUR[:3], snr_db=10.0, seed=1)
    det = Detector(
        radar, dict(range_window=window, doppler_window=window, static_clutter_removal=clutter)
    )
    det.process(cube)
    ours = det.spectrum()
    ref = numpy_spectrum(radar, cube, window, window, clutter)
    peak = np.abs(ref).max()
    assert np.abs(ours - ref).max() <= 1e-4 * peak
    power = (np.abs(ref) ** 2).sum(axis=1)
    db = det.range_doppler_map()
    strong = power > power.max() * 1e-8
    np.testing.assert_allclose(db[strong], 10 * np.log10(power[strong]), atol=2e-3)


def test_range_doppler_map_is_a_zero_copy_view_until_next_process(radar):
    det = Detector(radar, POINT)
    det.process(cube_for(radar, FOUR[:1], seed=2))
    a = det.range_doppler_map()
    b = det.range_doppler_map()
    assert a.shape == (radar.samples_per_chirp, radar.loops_per_frame) and a.dtype == np.float32
    assert np.shares_memory(a, b) and not a.flags.writeable
    first = a.copy()
    det.process(cube_for(radar, FOUR[3:], seed=3))
    c = det.range_doppler_map()  # the same buffer, now holding the new frame
    assert np.shares_memory(a, c) and not np.array_equal(first, c)


@pytest.mark.parametrize("method,az_tol", [("fft", 1.5), ("capon", 1.0)])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_four_targets_detected_once_with_accuracy(radar, method, az_tol, seed):
    cube = cube_for(radar, FOUR, snr_db=20.0, seed=seed)
    det = Detector(radar, dict(POINT, angle_method=method))
    dets = det.process(cube)
    assert dets.size == 4, dets
    for (r, v, az), m in zip(FOUR, match(dets, radar, FOUR), strict=True):
        assert m.size == 1
        assert abs(m["range"][0] - r) <= 0.3 * radar.range_resolution_m
        assert abs(m["velocity"][0] - v) <= 0.5 * radar.velocity_resolution_m_per_s
        assert abs(np.rad2deg(m["azimuth"][0]) - az) <= az_tol
        assert m["x"][0] == pytest.approx(m["range"][0] * np.sin(m["azimuth"][0]), abs=1e-4)
        assert m["y"][0] == pytest.approx(m["range"][0] * np.cos(m["azimuth"][0]), abs=1e-4)
        assert m["snr"][0] > 20.0
    st_ = det.stats
    assert st_["detections"] == 4 and st_["peaks"] == 4 and not st_["overflow"]


@pytest.mark.parametrize("method,az_tol", [("fft", 1.5), ("capon", 1.0)])
def test_azimuth_accuracy_across_the_field_of_view(radar, method, az_tol):
    det = Detector(radar, dict(POINT, angle_method=method))
    for i, az in enumerate(np.linspace(-45, 45, 19)):
        target = [(9.0 + 0.37 * i, -3.0 + 0.31 * i, az)]
        dets = det.process(cube_for(radar, target, seed=10 + i))
        (m,) = match(dets, radar, target)
        assert m.size == 1, (az, dets)
        assert abs(np.rad2deg(m["azimuth"][0]) - az) <= az_tol, (az, m)


@settings(max_examples=25, deadline=None)
@given(
    r=st.floats(2.0, 29.0),
    v=st.floats(-8.0, 8.0),
    az=st.floats(-45.0, 45.0),
    seed=st.integers(0, 2**16),
)
def test_single_target_property(r, v, az, seed):
    cfg = fmcwtrack.RadarConfig.default()
    dets = _DET_FFT.process(cube_for(cfg, [(r, v, az)], seed=seed))
    (m,) = match(dets, cfg, [(r, v, az)])
    assert m.size == 1
    assert abs(m["range"][0] - r) <= 0.3 * cfg.range_resolution_m
    assert abs(m["velocity"][0] - v) <= 0.5 * cfg.velocity_resolution_m_per_s
    assert abs(np.rad2deg(m["azimuth"][0]) - az) <= 1.5


_DET_FFT = Detector(fmcwtrack.RadarConfig.default(), POINT)


@pytest.mark.parametrize("method", ["fft", "capon"])
def test_tdm_compensation_on_both_sides_of_the_doppler_wrap(radar, method):
    vres, vmax = radar.velocity_resolution_m_per_s, radar.max_velocity_m_per_s
    targets = [(10.0, vmax - 0.3 * vres, 25.0), (20.0, -vmax + 0.3 * vres, -35.0)]
    dets = Detector(radar, dict(POINT, angle_method=method)).process(
        cube_for(radar, targets, seed=4)
    )
    for (_, v, az), m in zip(targets, match(dets, radar, targets), strict=True):
        assert m.size == 1
        assert abs(m["velocity"][0] - v) <= 0.5 * vres
        assert abs(np.rad2deg(m["azimuth"][0]) - az) <= 1.5
    # Without the compensation the slot-1 elements carry ~pi/2 of Doppler phase: far off.
    raw = Detector(radar, dict(POINT, angle_method=method, tdm_compensation=False))
    dets = raw.process(cube_for(radar, targets, seed=4))
    errs = [
        abs(np.rad2deg(m["azimuth"]).min() - az) if m.size else 90.0
        for (_, _, az), m in zip(targets, match(dets, radar, targets), strict=True)
    ]
    assert min(errs) > 3.0


def test_capon_resolves_two_equal_targets_15_degrees_apart(radar):
    targets = [(14.0, 1.0, -5.0), (14.0, 1.0, 10.0)]
    cube = cube_for(radar, targets, seed=5)
    dets = Detector(radar, dict(POINT, angle_method="capon")).process(cube)
    cell = match(dets, radar, targets[:1])[0]
    assert cell.size == 2, cell
    found = np.sort(np.rad2deg(cell["azimuth"]))
    np.testing.assert_allclose(found, [-5.0, 10.0], atol=2.0)


def test_azimuth_sign_flips_reported_azimuth(radar):
    mirrored = fmcwtrack.RadarConfig.default()
    mirrored.azimuth_sign = -1
    target = [(12.0, 2.0, 20.0)]
    cube = cube_for(mirrored, target, seed=6)  # the synthesizer mirrors the array phase
    d_mirrored = Detector(mirrored, POINT).process(cube)
    d_plain = Detector(radar, POINT).process(cube)
    assert np.rad2deg(d_mirrored["azimuth"][0]) == pytest.approx(20.0, abs=1.5)
    assert np.rad2deg(d_plain["azimuth"][0]) == pytest.approx(-20.0, abs=1.5)


@pytest.mark.parametrize("pfa,frames", [(1e-3, 4), (1e-4, 10)])
def test_ca_cfar_false_alarm_rate_on_noise(radar, pfa, frames):
    rng = np.random.default_rng(7)
    det = Detector(radar, dict(POINT, cfar_mode="2d", cfar_type="ca", cfar_pfa=pfa))
    hits = cells = 0
    shape = (radar.chirps_per_frame, radar.num_rx, radar.samples_per_chirp)
    for _ in range(frames):
        noise = rng.standard_normal(shape + (2,), dtype=np.float32).view(np.complex64)[..., 0]
        det.process(np.ascontiguousarray(noise))
        mask = det.cfar_mask()
        hits += int(mask.sum())
        cells += mask.size
    rate = hits / cells
    assert pfa / 2 <= rate <= 2 * pfa, rate


def test_ca_cfar_scale_matches_closed_forms():
    from scipy import stats

    for n in (8, 16, 32):
        # Single square-law cell: the textbook alpha = N (Pfa^(-1/N) - 1).
        assert _core.ca_cfar_scale(1e-5, n, 1) == pytest.approx(
            n * (1e-5 ** (-1 / n) - 1), rel=1e-9
        )
        # V-element sum: X/(X+Z) ~ Beta(V, N*V) for X ~ Gamma(V), Z ~ Gamma(N*V).
        for v in (2, 8):
            scale = _core.ca_cfar_scale(1e-4, n, v)
            tau = scale / n
            assert stats.beta.sf(tau / (1 + tau), v, n * v) == pytest.approx(1e-4, rel=1e-6)


@settings(max_examples=30, deadline=None)
@given(
    scale=st.floats(1e-6, 1e6),
    seed=st.integers(0, 1000),
    kind=st.sampled_from(["ca", "go", "so", "os"]),
    mode=st.sampled_from(["2d", "cross"]),
)
def test_cfar_is_scale_invariant(scale, seed, kind, mode):
    rng = np.random.default_rng(seed)
    power = rng.gamma(8.0, 1.0, (64, 32)).astype(np.float32)
    power[20, 5] *= 30.0
    p = DetectParams(
        cfar_type=kind, cfar_mode=mode, cfar_window_range=6, cfar_window_doppler=6, cfar_pfa=1e-2
    )
    m1, n1 = cfar(power, 8, p)
    m2, n2 = cfar(power * np.float32(scale), 8, p)
    # Only cells within float rounding of the threshold may differ.
    assert (m1 != m2).sum() <= 1
    assert m1[20, 5]
    np.testing.assert_allclose(n2, n1 * scale, rtol=1e-4)


def test_cfar_doppler_wraps_and_range_does_not():
    kw = dict(
        cfar_type="ca",  # the masking below is CA behaviour (SO, the default, keeps the weak cell)
        cfar_window_range=4,
        cfar_guard_range=1,
        cfar_window_doppler=4,
        cfar_guard_doppler=1,
        cfar_threshold="offset",
        cfar_threshold_db=3.0,
    )
    power = np.ones((40, 32), np.float32)
    power[10, 0] = 1000.0
    mask, noise = cfar(power, 1, DetectParams(cfar_mode="2d", **kw))
    assert mask[10, 0] and mask.sum() == 1
    assert noise[10, 28] > 10 and noise[10, 27] < 2  # bins 28..30 train on bin 0 across the wrap
    # Cross mode: a weaker cell 3 bins across the wrap is masked by the strong one...
    power[10, 29] = 30.0
    mask, _ = cfar(power, 1, DetectParams(cfar_mode="cross", **kw))
    assert mask[10, 0] and not mask[10, 29]
    # ...but passes on its own.
    power[10, 0] = 1.0
    mask, _ = cfar(power, 1, DetectParams(cfar_mode="cross", **kw))
    assert mask[10, 29] and mask.sum() == 1
    # Range does not wrap: at the first and last bins the window is cut, never wrapped.
    power = np.ones((40, 32), np.float32)
    power[39, 5] = 1000.0
    for mode in ("2d", "cross"):
        mask, noise = cfar(power, 1, DetectParams(cfar_mode=mode, **kw))
        assert mask[39, 5] and np.isfinite(noise).all()
        assert noise[0, 5] == pytest.approx(1.0) and noise[2, 5] == pytest.approx(1.0)


def test_pooling_keeps_one_peak_per_neighbourhood(radar):
    det = Detector(
        radar, dict(POINT, pool_range=1, pool_doppler=1, min_snr_db=0.0, peak_selection="pooling")
    )
    cube = cube_for(radar, FOUR, seed=8)
    unpooled = det.process(cube)
    pooled = Detector(radar, POINT).process(cube)
    assert det.stats["peaks"] == det.stats["cfar_hits"] > 4
    assert unpooled.size >= det.stats["peaks"] and pooled.size == 4


def test_deterministic_bit_identical(radar):
    cube = cube_for(radar, FOUR, seed=9)
    for method in ("fft", "capon"):
        a = Detector(radar, dict(POINT, angle_method=method)).process(cube)
        b = Detector(radar, dict(POINT, angle_method=method)).process(cube)
        assert a.tobytes() == b.tobytes()


def test_detection_fields_and_helpers(radar):
    dets = Detector(radar, POINT).process(cube_for(radar, FOUR, seed=11))
    for name in ("range", "azimuth", "x", "y", "velocity", "amplitude", "snr"):
        assert dets.dtype[name] == np.float32
    for name in ("range_bin", "doppler_bin", "angle_bin"):
        assert dets.dtype[name] == np.int32
    assert (np.diff(dets["amplitude"]) <= 1e-3).all()  # strongest cell first
    np.testing.assert_allclose(
        dets["range"] / radar.range_resolution_m, dets["range_bin"], atol=0.5
    )
    np.testing.assert_allclose(
        dets["velocity"] / radar.velocity_resolution_m_per_s, dets["doppler_bin"], atol=0.5
    )
    grid = angle_grid()
    np.testing.assert_allclose(np.sin(dets["azimuth"]), grid[dets["angle_bin"]], atol=1 / 32)
    assert list(doppler_bins(8)) == [0, 1, 2, 3, -4, -3, -2, -1]


def test_amplitude_is_db_of_integrated_cell_power(radar):
    det = Detector(radar, POINT)
    dets = det.process(cube_for(radar, FOUR, seed=12))
    power = det.power_map()
    cells = {}
    for d in dets:  # a cell's further angle peaks carry their level relative to the first
        key = (int(d["range_bin"]), int(d["doppler_bin"]) % radar.loops_per_frame)
        cells[key] = max(cells.get(key, -1e9), float(d["amplitude"]))
    for (k, dbin), amp in cells.items():
        assert amp == pytest.approx(10 * np.log10(power[k, dbin]), abs=1e-3)


def test_stage_range_doppler_matches_detector(radar):
    from fmcwtrack.detect import range_doppler

    cube = cube_for(radar, FOUR, seed=13)
    det = Detector(radar, POINT)
    det.process(cube)
    spec, db = range_doppler(radar, cube)
    assert np.array_equal(spec, det.spectrum())
    assert np.array_equal(db, det.range_doppler_map())


def test_fft_angle_spectrum_is_the_zero_padded_fft():
    from fmcwtrack.detect import angle_spectrum, estimate_angles

    rng = np.random.default_rng(14)
    y = (rng.standard_normal(8) + 1j * rng.standard_normal(8)).astype(np.complex64)
    ours = angle_spectrum(y)
    ref = np.abs(np.fft.fft(y.astype(complex), 64)) ** 2  # bin q <-> sin = 2q/64
    ref = np.fft.fftshift(ref)  # grid index i <-> sin = 2(i - 32)/64
    np.testing.assert_allclose(ours, 10 * np.log10(ref), atol=1e-3)
    s = np.sin(np.deg2rad(23.0))
    y = np.exp(1j * np.pi * np.arange(8) * s).astype(np.complex64)
    (peak,) = estimate_angles(y)
    assert peak[0] == pytest.approx(s, abs=0.01) and peak[1] == 0.0


def test_capon_spectrum_matches_a_numpy_mvdr():
    from fmcwtrack.detect import angle_spectrum

    rng = np.random.default_rng(15)
    x = rng.standard_normal((8, 40)) + 1j * rng.standard_normal((8, 40))
    r = (x @ x.conj().T / 40).astype(np.complex64)
    p = DetectParams(angle_method="capon", capon_subarray=6, capon_loading=0.05)
    ours = angle_spectrum(r, p)
    # Independent reference: smoothing over 3 subarrays, forward-backward, loading, MVDR.
    rs = sum(r[q : q + 6, q : q + 6].astype(complex) for q in range(3)) / 3
    j = np.eye(6)[::-1]
    rs = 0.5 * (rs + j @ rs.conj() @ j)
    rs += 0.05 * np.trace(rs).real / 6 * np.eye(6)
    inv = np.linalg.inv(rs)
    sn = angle_grid(p)
    a = np.exp(1j * np.pi * np.arange(6)[:, None] * sn[None, :])
    ref = 1.0 / np.einsum("ik,ij,jk->k", a.conj(), inv, a).real
    np.testing.assert_allclose(ours, 10 * np.log10(ref), atol=1e-3)
