"""Sidelobe-aware peak selection, range-edge bins, DC removal, .cfg processing commands, the I/Q
order check and numpy cubes through `fmcwtrack detect`."""

from __future__ import annotations

import numpy as np
import pytest

import fmcwtrack
from fmcwtrack.cli import main
from fmcwtrack.detect import Detector, DetectParams, cfg_processing, params_for_run
from fmcwtrack.errors import FmcwtrackError
from fmcwtrack.io.csv import read_detections
from fmcwtrack.io.dca1000 import write_dca1000
from fmcwtrack.io.iq_check import IMAGE_WARN_DB, image_ratio_db
from fmcwtrack.sim.adc import scatterers, synthesize_cube

FOUR = [(6.0, 0.0, 0.0), (12.3, 1.5, 20.0), (18.7, -2.2, -30.0), (25.1, 0.6, 10.0)]
OLD = dict(peak_selection="pooling", range_edge_near_bins=0, range_edge_far_bins=0)


@pytest.fixture(scope="module")
def cfg():
    return fmcwtrack.RadarConfig.default()


def four_cube(cfg, sample_snr_db, seed):
    t = np.asarray(FOUR)
    amp = np.full(4, 10 ** (sample_snr_db / 20)) * np.exp(2j * np.pi * np.arange(4) / 7)
    sc = scatterers(t[:, 0], t[:, 1], np.deg2rad(t[:, 2]), amp)
    return synthesize_cube(cfg, sc, noise_std=1.0, rng=seed)


def split_counts(d, cfg):
    """Detections within each reflector's main lobe (+-2 range bins, +-2 Doppler bins), and the
    rest (false alarms)."""
    rr, vr = cfg.range_resolution_m, cfg.velocity_resolution_m_per_s
    per = []
    for r, v, _ in FOUR:
        per.append(
            int(np.sum((np.abs(d["range"] - r) <= 2 * rr) & (np.abs(d["velocity"] - v) <= 2 * vr)))
        )
    return per, len(d) - sum(per)


@pytest.mark.parametrize("sample_snr_db", [18.5, 33.5])
def test_strong_point_reflectors_main_lobe_only(cfg, sample_snr_db):
    det = Detector(cfg)
    for seed in (0, 1):
        d = det.process(four_cube(cfg, sample_snr_db, seed))
        pm = det.power_map()
        peak_db = 10 * np.log10(pm.max() / np.median(pm))
        assert 59.0 <= peak_db <= 77.0  # 60-75 dB above the floor after the 2D FFT
        per, fa = split_counts(d, cfg)
        assert all(1 <= n <= 3 for n in per), per
        assert fa <= 3, fa


def test_plain_pooling_reports_the_range_sidelobes(cfg):
    """The case the selection exists for: max pooling alone reports a 75 dB reflector at 6.0 m
    ~15 times between 5.2 and 6.9 m, dozens of false alarms per frame beyond the main lobes."""
    d = Detector(cfg, OLD).process(four_cube(cfg, 33.5, 0))
    near6 = d[(np.abs(d["range"] - 6.0) < 1.0) & (np.abs(d["velocity"]) < 0.2)]
    assert near6.size >= 14
    assert near6["range"].min() < 5.4 and near6["range"].max() > 6.7
    _, fa = split_counts(d, cfg)
    assert fa >= 30
    new = Detector(cfg).process(four_cube(cfg, 33.5, 0))
    assert np.sum((np.abs(new["range"] - 6.0) < 1.0) & (np.abs(new["velocity"]) < 0.2)) <= 3


def test_second_object_above_the_envelope_is_kept(cfg):
    """A target 40 dB weaker, 8 range bins from a 75 dB one at the same Doppler and angle: far
    above the Hann envelope there, so it is its own detection; 1 bin away it would be inside
    the main lobe."""
    rr = cfg.range_resolution_m
    amp = np.array([10 ** (33.5 / 20), 10 ** ((33.5 - 40) / 20) * 10])
    sc = scatterers([10.0, 10.0 + 8 * rr], [0.0, 0.0], [0.0, 0.0], amp)
    d = Detector(cfg).process(synthesize_cube(cfg, sc, noise_std=1.0, rng=3))
    assert np.any(np.abs(d["range"] - (10.0 + 8 * rr)) < 0.5 * rr)
    assert np.any(np.abs(d["range"] - 10.0) < 0.5 * rr)


def test_extended_contour_keeps_its_range_bins(cfg):
    """A run of 12 scatterers one bin apart (a car's side): every cell of the run is above the
    envelope of the others, so the selection keeps (nearly) every range bin of the run; plain
    pooling also reports the run's sidelobes beyond its ends."""
    rr = cfg.range_resolution_m
    r = 12.0 + rr * np.arange(12) + 0.3 * rr
    rng = np.random.default_rng(4)
    amp = 30.0 * (0.6 + 0.4 * rng.random(12)) * np.exp(2j * np.pi * rng.random(12))
    sc = scatterers(r, np.full(12, 2.0), np.full(12, 0.1), amp)
    cube = synthesize_cube(cfg, sc, noise_std=1.0, rng=5)
    new = Detector(cfg).process(cube)
    old = Detector(cfg, OLD).process(cube)
    on_new = np.sum((new["range"] > r[0] - 2 * rr) & (new["range"] < r[-1] + 2 * rr))
    on_old = np.sum((old["range"] > r[0] - 2 * rr) & (old["range"] < r[-1] + 2 * rr))
    run_bins = np.unique(new["range_bin"][(new["range"] > r[0] - rr) & (new["range"] < r[-1] + rr)])
    assert run_bins.size >= 10 and on_new <= on_old


def numpy_envelope(w, n_fft, steps=32):
    """Independent reference: worst-case sampled envelope from zero-padded numpy FFTs."""
    over = 64
    spec = np.abs(np.fft.fft(w, n_fft * over)) ** 2
    half = n_fft // 2
    env = np.zeros(half + 1)
    for j in range(steps + 1):
        dlt = 0.5 * j / steps
        idx = lambda x: int(round(x * over)) % (n_fft * over)  # noqa: E731
        peak = spec[idx(dlt)]
        for m in range(half + 1):
            env[m] = max(env[m], spec[idx(m - dlt)] / peak, spec[idx(m + dlt)] / peak)
    return np.maximum.accumulate(env[::-1])[::-1]


@pytest.mark.parametrize("window", ["hann", "blackman", "rectangular"])
def test_envelope_is_derived_from_the_window(cfg, window):
    det = Detector(cfg, dict(range_window=window, doppler_window=window))
    er, ed, ea = det.sidelobe_envelopes()
    n, loops = cfg.samples_per_chirp, cfg.loops_per_frame
    w = fmcwtrack._core.make_window(window, n)
    ref = numpy_envelope(np.asarray(w, float), n)
    assert er[0] == 1.0 and np.all(np.diff(er) <= 0)
    big = ref > 1e-9
    np.testing.assert_allclose(10 * np.log10(er[big]), 10 * np.log10(ref[big]), atol=0.3)
    assert ed.size == loops // 2 + 1 and ea.size == 64 // 2 + 1
    # The sidelobe level 4 bins away is the window's: rectangular >> hann >> blackman.
    level = {"rectangular": -20.0, "hann": -40.0, "blackman": -60.0}[window]
    assert 10 * np.log10(er[4]) == pytest.approx(level, abs=12.0)


def test_range_edge_bins_are_excluded_and_configurable(cfg):
    rr = cfg.range_resolution_m
    sc = scatterers([1 * rr, 40 * rr], [0.5, 0.5], [0.0, 0.0], [300.0, 300.0])
    cube = synthesize_cube(cfg, sc, noise_std=1.0, rng=6)
    d = Detector(cfg).process(cube)
    assert d["range_bin"].min() >= 2
    d0 = Detector(cfg, dict(range_edge_near_bins=0)).process(cube)
    assert np.any(d0["range_bin"] <= 1)
    with pytest.raises(fmcwtrack._core.StatusError, match="range_edge_near_bins"):
        Detector(cfg, dict(range_edge_near_bins=200, range_edge_far_bins=100))


def test_dc_removal_frame_and_calibration(cfg):
    """A static coupling return on bin 0 (the same every chirp) and a mover at bin 5: frame
    mode removes the coupling and keeps the mover; calibration mode measures it on the first
    chirps and then subtracts the frozen signature."""
    rr = cfg.range_resolution_m
    sc = scatterers([0.0, 5 * rr], [0.0, 1.2], [0.0, 0.0], [3000.0, 30.0])
    cube = synthesize_cube(cfg, sc, noise_std=1.0, rng=7)
    near = dict(range_edge_near_bins=0)
    off = Detector(cfg, near)
    off.process(cube)
    dc_off = off.power_map()[0, 0]
    for mode in ("frame", "calibration"):
        det = Detector(cfg, dict(near, dc_removal=mode))
        d = det.process(cube)
        assert det.power_map()[0, 0] < 1e-4 * dc_off
        assert np.any((d["range_bin"] == 5) & (np.abs(d["velocity"] - 1.2) < 0.1))
    # Calibration: frozen after dc_calibration_chirps; a frame without the coupling then shows
    # the subtracted signature (the coupling's negative) at bin 0.
    det = Detector(cfg, dict(near, dc_removal="calibration", dc_calibration_chirps=128))
    det.process(cube)
    quiet = synthesize_cube(cfg, scatterers([5 * rr], [1.2], [0.0], [30.0]), 1.0, rng=8)
    det.process(quiet)
    assert det.power_map()[0, 0] > 0.5 * dc_off
    det.reset_dc_calibration()
    det.process(quiet)
    assert det.power_map()[0, 0] < 1e-3 * dc_off


CFG_TEXT = """\
channelCfg 15 3 0
adcCfg 2 1
adcbufCfg -1 0 1 1 1
profileCfg 0 77 7 6 48 0 0 30 1 256 6250 0 0 30
chirpCfg 0 0 0 0 0 0 0 1
chirpCfg 1 1 0 0 0 0 0 2
frameCfg 0 1 128 0 50 1 0
clutterRemoval -1 1
calibDcRangeSig -1 1 -5 8 256
"""


def test_cfg_clutter_removal_and_calib_dc_are_honoured(tmp_path):
    path = tmp_path / "r.cfg"
    path.write_text(CFG_TEXT)
    got = cfg_processing(path)
    assert got == dict(
        static_clutter_removal=True,
        dc_removal="calibration",
        dc_near_bins=9,
        dc_far_bins=5,
        dc_calibration_chirps=256,
    )
    p = params_for_run(None, path)
    assert p.static_clutter_removal and p.dc_removal == "calibration"
    toml = tmp_path / "p.toml"
    toml.write_text("[detect]\nstatic_clutter_removal = false\n")
    assert not params_for_run(toml, path).static_clutter_removal  # the table wins
    assert params_for_run(toml, path, static_clutter_removal=True).static_clutter_removal
    off = tmp_path / "off.cfg"
    off.write_text(
        CFG_TEXT.replace("clutterRemoval -1 1", "clutterRemoval -1 0").replace(
            "calibDcRangeSig -1 1", "calibDcRangeSig -1 0"
        )
    )
    assert cfg_processing(off) == dict(static_clutter_removal=False)
    bad = tmp_path / "bad.cfg"
    bad.write_text(CFG_TEXT.replace("calibDcRangeSig -1 1 -5 8 256", "calibDcRangeSig -1 1 5"))
    with pytest.raises(fmcwtrack._core.StatusError, match=r"bad.cfg:9: calibDcRangeSig"):
        cfg_processing(bad)


def write_capture(tmp_path, cfg, frames=2, swap=False):
    cubes = [
        synthesize_cube(cfg, scatterers([4.0, 9.0], [0.5, -1.0], [0.1, -0.2], [40.0, 20.0]), 1.0, k)
        for k in range(frames)
    ]
    path = tmp_path / "cap.bin"
    write_dca1000(path, cubes, cfg, iq_swap=swap)
    return path


def test_iq_swapped_capture_warns_once(tmp_path, cfg, capsys):
    """Written I-first, read with SampleSwap 1 (Q-first): one warning line naming the file and
    the option, not one per frame; the correct order gives none."""
    path = write_capture(tmp_path, cfg, frames=3, swap=False)
    swapped_cfg = tmp_path / "swap.cfg"
    swapped_cfg.write_text(
        CFG_TEXT.replace("clutterRemoval -1 1\ncalibDcRangeSig -1 1 -5 8 256\n", "")
    )
    assert fmcwtrack.RadarConfig.from_ti_cfg(swapped_cfg).iq_swap
    out = tmp_path / "d.csv"
    assert main(["detect", str(path), "--cfg", str(swapped_cfg), "-o", str(out)]) == 0
    err = capsys.readouterr().err
    lines = [x for x in err.splitlines() if "warning" in x]
    assert len(lines) == 1 and str(path) in lines[0] and "--iq-swap" in lines[0]
    assert "iq_swap=" in lines[0]
    assert (
        main(["detect", str(path), "--cfg", str(swapped_cfg), "--no-iq-swap", "-o", str(out)]) == 0
    )
    assert "warning" not in capsys.readouterr().err
    assert main(["detect", str(path), "-o", str(out)]) == 0
    assert "warning" not in capsys.readouterr().err


def test_iq_check_on_the_real_captures(real_data):
    from fmcwtrack.io.openradar_npy import load_openradar_cube
    from fmcwtrack.io.pcap import decode_samples, read_pcap_bytes

    folder = real_data / "dca1000-udp-pcap-iwr1843"
    data, _ = read_pcap_bytes(folder / "test_one_frame.pcap")
    right = decode_samples(data, True).reshape(16, 1, 256)  # SampleSwap 1, as its cfg says
    wrong = decode_samples(data, False).reshape(16, 1, 256)
    assert image_ratio_db(right) < -15.0
    assert image_ratio_db(wrong) > 15.0
    frames = real_data / "openradar-awr1642-frames"
    for name in ("doppler_example_1.npy", "simple_frame_1.npy"):
        # These frames hold strong returns on both sides (measured -2.7 and -2.8 dB): no
        # warning in the right order, and the check cannot tell the wrong one either.
        assert image_ratio_db(load_openradar_cube(frames / name)) < IMAGE_WARN_DB, name


def test_detect_npy_doppler_example_finds_the_mover(real_data, tmp_path, capsys):
    src = real_data / "openradar-awr1642-frames" / "doppler_example_1.npy"
    out = tmp_path / "d.csv"
    assert main(["detect", str(src), "-o", str(out)]) == 0
    assert "warning" not in capsys.readouterr().err
    d = read_detections(out)
    mover = d[(np.abs(d["range"] - 2.93) < 0.1) & (np.abs(d["velocity"] - 0.58) < 0.1)]
    assert mover.size >= 1
    # The same detections as `plot rd` (the same loader and detector).
    from fmcwtrack.io.openradar_npy import load_openradar_cube, openradar_awr1642_config

    ref = Detector(openradar_awr1642_config(), DetectParams()).process(load_openradar_cube(src))
    assert d.size == ref.size
    np.testing.assert_allclose(np.sort(d["range"]), np.sort(ref["range"]), rtol=1e-6)


def test_detect_npy_layouts_and_shape_errors(tmp_path, cfg, capsys):
    cube = synthesize_cube(cfg, scatterers([7.0], [1.0], [0.2], [50.0]), 1.0, rng=9)
    ref = Detector(cfg).process(cube)
    loops, t, r, n = cfg.loops_per_frame, cfg.num_tx, cfg.num_rx, cfg.samples_per_chirp
    virtual = cube.reshape(loops, t * r, n)  # (loop, virtual, sample)
    for name, arr in (
        ("chirp.npy", cube),
        ("virtual.npy", virtual),
        ("frames.npy", np.stack([cube, cube])),
    ):
        path = tmp_path / name
        np.save(path, arr)
        cfgfile = tmp_path / "r.cfg"
        cfgfile.write_text(CFG_TEXT.replace("adcbufCfg -1 0 1 1 1", "adcbufCfg -1 0 0 1 1"))
        out = tmp_path / (name + ".csv")
        assert main(["detect", str(path), "--cfg", str(cfgfile), "-o", str(out)]) == 0
        capsys.readouterr()
        d = read_detections(out)
        frames = 2 if name == "frames.npy" else 1
        assert d.size == frames * ref.size
        np.testing.assert_allclose(d["range"][: ref.size], ref["range"], rtol=1e-6)
    bad = tmp_path / "bad.npy"
    np.save(bad, cube[:, :, :100])
    assert main(["detect", str(bad), "--cfg", str(cfgfile), "-o", str(tmp_path / "x.csv")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bad.npy: numpy array of shape (256, 4, 100)" in err[0]
    real = tmp_path / "real.npy"
    np.save(real, np.abs(cube))
    assert main(["detect", str(real), "--cfg", str(cfgfile), "-o", str(tmp_path / "y.csv")]) == 2
    assert "not complex" in capsys.readouterr().err
    with pytest.raises(FmcwtrackError, match="does not match"):
        from fmcwtrack.io.openradar_npy import load_npy_cubes

        load_npy_cubes(bad, cfg)
