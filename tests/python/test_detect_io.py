"""Detection front end: bad input, capacities, parameters (TOML), the synthesizer, the CLI."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import fmcwtrack
from fmcwtrack import _core
from fmcwtrack.cli import main
from fmcwtrack.detect import Detector, DetectParams
from fmcwtrack.errors import FmcwtrackError
from fmcwtrack.io.csv import read_detections
from fmcwtrack.io.dca1000 import write_dca1000
from fmcwtrack.sim.adc import SCATTERER_DTYPE, scatterers, synthesize_cube

FOUR = [(6.0, 0.0, 0.0), (12.3, 1.5, 20.0), (18.7, -2.2, -30.0), (25.1, 0.6, 10.0)]

# One detection per point target: these tests check the issue-3 point-target contract, which
# holds with 3 x 3 pooling. The default pool_range = 1 (for extended targets, docs/detect.md)
# also reports a point target's main-lobe range cells.
POINT = dict(pool_range=3)


def four_cube(cfg, seed=0):
    rng = np.random.default_rng(seed)
    t = np.asarray(FOUR)
    amp = 10.0 * np.array([1.0, 2.0, 4.0, 8.0]) * np.exp(2j * np.pi * rng.random(4))
    return synthesize_cube(
        cfg, scatterers(t[:, 0], t[:, 1], np.deg2rad(t[:, 2]), amp), noise_std=1.0, rng=rng
    )


def test_wrong_shape_dtype_layout_are_clear_errors(radar):
    det = Detector(radar, POINT)
    good = four_cube(radar)
    with pytest.raises(_core.StatusError, match=r"cube: shape \(256, 4, 128\) does not match"):
        det.process(good[:, :, :128].copy())
    with pytest.raises(_core.StatusError, match="cube: must be complex64"):
        det.process(good.astype(np.complex128))
    with pytest.raises(_core.StatusError, match="cube: must be complex64"):
        det.process(good.real.copy())
    with pytest.raises(_core.StatusError, match="C-contiguous"):
        det.process(np.asfortranarray(good))
    with pytest.raises(TypeError):
        det.process(good.tolist())
    assert det.process(good).size == 4  # still usable afterwards


def test_nan_and_inf_samples_never_crash_and_are_counted(radar):
    det = Detector(radar, POINT)
    cube = four_cube(radar)
    ref = det.process(cube)
    bad = cube.copy()
    bad[3, 1, 7] = np.nan
    bad[100, 2, 0] = complex(np.inf, 0)
    bad[200, 0, 255] = complex(0, -np.inf)
    dets = det.process(bad)
    assert det.stats["nonfinite_samples"] == 3
    assert all(np.isfinite(dets[f]).all() for f in ("range", "azimuth", "velocity", "amplitude"))
    assert dets.size == ref.size  # three zeroed samples barely change a frame
    assert np.isfinite(det.range_doppler_map()).all()
    dets = det.process(np.full_like(cube, np.nan))
    assert dets.size == 0 and det.stats["nonfinite_samples"] == cube.size


@pytest.mark.parametrize("method", ["fft", "capon"])
def test_capacity_overflow_keeps_the_strongest_and_flags(radar, method):
    cube = four_cube(radar)
    full = Detector(radar, dict(POINT, angle_method=method)).process(cube)
    assert full.size == 4
    strongest = np.sort(full["amplitude"])[::-1]
    det = Detector(radar, dict(POINT, angle_method=method, max_detections=2))
    dets = det.process(cube)
    assert dets.size == 2 and det.stats["overflow"]
    np.testing.assert_allclose(np.sort(dets["amplitude"])[::-1], strongest[:2])
    det = Detector(radar, dict(POINT, angle_method=method, max_peaks=3))
    dets = det.process(cube)
    assert det.stats["overflow"] and det.stats["peaks"] == 4 and det.stats["peaks_kept"] == 3
    np.testing.assert_allclose(np.sort(dets["amplitude"])[::-1], strongest[:3])
    det = Detector(radar, dict(POINT, angle_method=method))
    det.process(cube)
    assert not det.stats["overflow"]


@pytest.mark.parametrize(
    "change,field",
    [
        (dict(cfar_guard_range=10), "cfar_guard_range"),
        (dict(cfar_guard_doppler=8), "cfar_guard_doppler"),
        (dict(cfar_window_doppler=70), "cfar_window_doppler"),
        (dict(pool_range=0), "pool_range"),
        (dict(pool_doppler=4), "pool_doppler"),
        (dict(cfar_pfa=0.0), "cfar_pfa"),
        (dict(cfar_os_rank=1.5), "cfar_os_rank"),
        (dict(angle_bins=63), "angle_bins"),
        (dict(fov_deg=0.0), "fov_deg"),
        (dict(max_angles_per_cell=0), "max_angles_per_cell"),
        (dict(capon_subarray=9), "capon_subarray"),
        (dict(capon_loading=-1.0), "capon_loading"),
        (dict(min_range_m=5.0, max_range_m=4.0), "max_range_m"),
    ],
)
def test_invalid_params_are_rejected_at_configure_naming_the_field(radar, change, field):
    with pytest.raises(_core.StatusError, match=field):
        Detector(radar, change)


@pytest.mark.parametrize(
    "field,value",
    [
        ("range_window", "kaiser"),
        ("cfar_type", "xx"),
        ("cfar_mode", "3d"),
        ("angle_method", "music"),
        ("cfar_threshold", "db"),
    ],
)
def test_invalid_names_are_rejected_naming_the_field(radar, field, value):
    with pytest.raises(_core.StatusError, match=field):
        Detector(radar, {field: value})


def test_capacity_must_be_positive(radar):
    with pytest.raises(FmcwtrackError, match="max_detections"):
        Detector(radar, dict(POINT, max_detections=0))


def test_params_defaults_come_from_the_core_and_load_from_toml(tmp_path, radar):
    core = _core.DetectorParams()
    p = DetectParams()
    for f in dataclasses.fields(p):
        if hasattr(core, f.name):
            assert getattr(p, f.name) == getattr(core, f.name)
    assert p.max_detections == _core.DetectorCapacity().max_detections
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.cfar_pfa = 0.1
    with pytest.raises(TypeError):
        DetectParams(1e-3)
    path = tmp_path / "p.toml"
    path.write_text('[detect]\nangle_method = "capon"\ncfar_pfa = 1e-4\npool_range = 3\n')
    q = DetectParams.from_toml(path)
    assert q.angle_method == "capon" and q.cfar_pfa == 1e-4 and q.pool_range == 3
    assert Detector(radar, q).params == q
    path.write_text("[detect]\npool_size = 3\n")
    with pytest.raises(FmcwtrackError, match=r"\[detect\]: unknown key 'pool_size'"):
        DetectParams.from_toml(path)
    path.write_text('[detect]\npool_range = "3"\n')
    with pytest.raises(FmcwtrackError, match="pool_range: expected an integer"):
        DetectParams.from_toml(path)


def test_synthesizer_matches_the_reference_model_loop_by_loop():
    cfg = fmcwtrack.RadarConfig.default()
    cfg.samples_per_chirp, cfg.loops_per_frame = 16, 4
    sc = scatterers([3.0, 7.5], [1.2, -4.0], [0.3, -0.7], [1.0 + 0.5j, 0.25])
    cube = synthesize_cube(cfg, sc)
    c, f0, s_, fs, tc = (
        299_792_458.0,
        cfg.start_freq_hz,
        cfg.slope_hz_per_s,
        cfg.sample_rate_hz,
        cfg.chirp_period_s,
    )
    ref = np.zeros_like(cube, dtype=complex)
    for m in range(cfg.chirps_per_frame):
        t = m % cfg.num_tx
        for r in range(cfg.num_rx):
            for s in range(cfg.samples_per_chirp):
                for R, v, az, a, _el in sc:
                    ref[m, r, s] += (
                        a
                        * np.exp(2j * np.pi * (s_ * 2 * R / c) * s / fs)
                        * np.exp(4j * np.pi * f0 * (R + v * m * tc) / c)
                        * np.exp(1j * np.pi * (t * cfg.num_rx + r) * np.sin(az))
                    )
    assert cube.dtype == np.complex64 and cube.shape == (8, 4, 16)
    np.testing.assert_allclose(cube, ref, atol=1e-5)
    d = synthesize_cube(
        cfg, {"range": [3.0], "velocity": [1.2], "azimuth": [0.3], "amplitude": [1.0]}
    )
    np.testing.assert_allclose(d, synthesize_cube(cfg, sc[:1]) / (1.0 + 0.5j), atol=1e-5)
    assert SCATTERER_DTYPE.names == ("range", "velocity", "azimuth", "amplitude", "elevation")


def test_synthesizer_noise_has_the_requested_power(radar):
    cube = synthesize_cube(radar, scatterers([], [], [], []), noise_std=2.0, rng=1)
    assert np.mean(np.abs(cube) ** 2) == pytest.approx(4.0, rel=0.01)
    assert abs(np.mean(cube.real * cube.imag)) < 0.02
    again = synthesize_cube(radar, scatterers([], [], [], []), noise_std=2.0, rng=1)
    assert np.array_equal(cube, again)


def test_cli_detect_writes_the_detections_schema(tmp_path, radar, capsys):
    cubes = [four_cube(radar, seed) for seed in range(3)]
    cap = tmp_path / "cap.bin"
    write_dca1000(cap, cubes, radar)
    params = tmp_path / "p.toml"
    params.write_text('[detect]\nangle_method = "fft"\npool_range = 3\n')
    out = tmp_path / "det.csv"
    assert main(["detect", str(cap), "--params", str(params), "-o", str(out)]) == 0
    got = read_detections(out)
    assert sorted(set(got["frame"])) == [0, 1, 2]
    np.testing.assert_allclose(got["time"], got["frame"] * radar.frame_period_s)
    det = Detector(radar, POINT)
    # int16 quantisation of the capture changes the cube slightly: compare loosely.
    for f in range(3):
        mine = det.process(cubes[f])
        rows = got[got["frame"] == f]
        assert rows.size == mine.size == 4
        np.testing.assert_allclose(np.sort(rows["range"]), np.sort(mine["range"]), atol=0.02)
    assert main(["detect", str(tmp_path / "missing.bin"), "-o", str(out)]) == 2
    assert "fmcwtrack: error:" in capsys.readouterr().err
    params.write_text("[detect]\ncfar_guard_range = 99\n")
    assert main(["detect", str(cap), "--params", str(params), "-o", str(tmp_path / "x.csv")]) == 2
    assert "cfar_guard_range" in capsys.readouterr().err
    assert not (tmp_path / "x.csv").exists()


def test_cli_iq_swap_flag_reads_swapped_captures(tmp_path, radar):
    cube = four_cube(radar, 4)
    cap = tmp_path / "swapped.bin"
    write_dca1000(cap, [cube], radar, iq_swap=True)
    good, bad = tmp_path / "good.csv", tmp_path / "bad.csv"
    params = tmp_path / "p.toml"
    params.write_text("[detect]\npool_range = 3\n")
    assert main(["detect", str(cap), "--iq-swap", "--params", str(params), "-o", str(good)]) == 0
    assert main(["detect", str(cap), "--no-iq-swap", "--params", str(params), "-o", str(bad)]) == 0
    got = read_detections(good)
    assert got.size == 4
    np.testing.assert_allclose(
        np.sort(got["range"]), np.sort(Detector(radar, POINT).process(cube)["range"]), atol=0.02
    )
    swapped = read_detections(bad)  # unswapped reading sees j*conj(cube): another scene
    assert not np.allclose(np.sort(swapped["velocity"]), np.sort(got["velocity"]), atol=0.05)
