"""Antenna geometry, board presets, elevation, TDM slot times, calibration and mmWave Studio
captures: the behaviour a user of a 3-TX board relies on."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import fmcwtrack
from fmcwtrack import sim
from fmcwtrack.config import RadarConfig
from fmcwtrack.detect import Detector, DetectParams
from fmcwtrack.errors import FmcwtrackError
from fmcwtrack.io import open_capture, write_dca1000
from fmcwtrack.sim.adc import scatterers, synthesize_cube

REAL = os.path.join(
    os.path.dirname(__file__),
    "..",
    "..",
    "..",
    "shared",
    "data",
    "real",
    "dca1000-udp-pcap-iwr1843",
)
REAL = os.path.normpath(
    REAL if os.path.isdir(REAL) else "/work/shared/data/real/dca1000-udp-pcap-iwr1843"
)
POINT = DetectParams(pool_range=3)  # one detection per point reflector
BOARDS = ("awr1642boost", "awr1843boost", "iwr1843boost", "iwr6843isk", "iwr6843aop")


def _radar(board, loops=64):
    cfg = RadarConfig.default()
    cfg.loops_per_frame = loops
    return sim.radar_for_board(cfg, board=board)


def _cli(*args, cwd=None):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.path.dirname(os.path.dirname(fmcwtrack.__file__))
    return subprocess.run(
        [sys.executable, "-m", "fmcwtrack", *args], capture_output=True, text=True, env=env, cwd=cwd
    )


def test_board_names_and_presets():
    assert RadarConfig.board_names() == list(BOARDS)
    for b in BOARDS:
        cfg = _radar(b)
        va = cfg.virtual_array()
        assert cfg.board == b and len(va["az"]) == cfg.num_tx * cfg.num_rx
        assert va["azimuth_uniform"]
    # The 1843: 8 azimuth elements at 0..7 and 4 raised by lambda/2 at 2..5 (TX1), slots TX0,
    # TX2, TX1.
    va = _radar("awr1843boost").virtual_array()
    assert va["az"] == [0, 1, 2, 3, 4, 5, 6, 7, 2, 3, 4, 5]
    assert va["el"] == [0] * 8 + [1] * 4
    assert va["tx"] == [0] * 4 + [2] * 4 + [1] * 4 and va["has_elevation"]
    assert sum(va["azimuth_row"]) == 8
    assert not _radar("awr1642boost").virtual_array()["has_elevation"]
    aop = _radar("iwr6843aop").virtual_array()
    assert len({(a, e) for a, e in zip(aop["az"], aop["el"], strict=True)}) == 12
    assert sum(aop["azimuth_row"]) == 4 and aop["has_elevation"]


def test_three_tx_without_board_is_an_error_listing_boards():
    cfg = RadarConfig.default()
    cfg.tx_order = [0, 2, 1]
    with pytest.raises(ValueError, match="--board.*awr1843boost.*iwr6843aop"):
        cfg.virtual_array()
    with pytest.raises(ValueError, match="--board"):
        Detector(cfg)
    cfg.tx_order = [0, 1, 0]  # two slots on one TX
    with pytest.raises(ValueError, match="--antenna"):
        cfg.virtual_array()


def test_cli_refuses_3tx_cfg_without_board(tmp_path):
    cfg = _radar("awr1843boost", loops=32)
    p = tmp_path / "xwr18xx.cfg"
    p.write_text(sim.radar_to_ti_cfg(cfg))
    cap = tmp_path / "cap.bin"
    write_dca1000(cap, [np.zeros((cfg.chirps_per_frame, 4, 256), np.complex64)], cfg)
    r = _cli("detect", str(cap), "--cfg", str(p), "-o", str(tmp_path / "d.csv"))
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "--board" in r.stderr and "iwr6843isk" in r.stderr and len(r.stderr.splitlines()) == 1
    assert not (tmp_path / "d.csv").exists()
    r = _cli(
        "detect",
        str(cap),
        "--cfg",
        str(p),
        "--board",
        "iwr1843boost",
        "-o",
        str(tmp_path / "d.csv"),
    )
    assert r.returncode == 0, r.stderr


def test_board_mismatch_names_file_line_field(tmp_path):
    cfg = _radar("awr1843boost", loops=16)
    text = sim.radar_to_ti_cfg(cfg)
    p = tmp_path / "x.cfg"
    p.write_text(text)
    with pytest.raises(FmcwtrackError) as e:
        RadarConfig.from_ti_cfg(p, board="awr1642boost")
    line = next(i for i, s in enumerate(text.splitlines(), 1) if s.endswith(" 4"))  # TX2 chirp
    assert f"{p}:{line}: chirpCfg.txEnable" in str(e.value) and "TX2" in str(e.value)
    with pytest.raises(FmcwtrackError, match="unknown board 'nope'.*awr1642boost"):
        RadarConfig.from_ti_cfg(p, board="nope")


def test_two_tx_default_unchanged_bit_for_bit():
    """The default 2-TX config with and without the explicit awr1642boost preset, and the
    simulator against the element formula n = t * num_rx + r of the single-line model."""
    cfg = RadarConfig.default()
    cfg.loops_per_frame = 32
    sc = scatterers([4.0, 7.5, 11.0], [1.0, -2.0, 0.5], np.radians([-30.0, 5.0, 40.0]), 1.0)
    cube = synthesize_cube(cfg, sc, noise_std=0.05, rng=1)
    # Independent reference of the single-line array model.
    n_s, n_l, lam = 256, 32, cfg.wavelength_m
    m = np.arange(2 * n_l)
    elem = (m % 2)[:, None] * 4 + np.arange(4)[None, :]
    ref = np.zeros((2 * n_l, 4, n_s), complex)
    for r, v, az in zip(sc["range"], sc["velocity"], sc["azimuth"], strict=True):
        fast = np.exp(
            2j
            * np.pi
            * cfg.slope_hz_per_s
            * 2
            * r
            / 299_792_458.0
            / cfg.sample_rate_hz
            * np.arange(n_s)
        )
        slow = np.exp(1j * 4 * np.pi / lam * (r + v * m * cfg.chirp_period_s))
        ref += slow[:, None, None] * np.exp(1j * np.pi * np.sin(az) * elem)[:, :, None] * fast
    clean = synthesize_cube(cfg, sc)
    np.testing.assert_allclose(clean, ref, atol=2e-4)
    board = RadarConfig.with_board(cfg, board="awr1642boost")
    for method in ("fft", "capon"):
        p = DetectParams(angle_method=method)
        a = Detector(cfg, p).process(cube)
        b = Detector(board, p).process(cube)
        assert a.tobytes() == b.tobytes() and len(a) >= 3
        assert not np.any(a["z"]) and not np.any(a["elevation"])


def _sweep(board, method, seed=3):
    """Reflectors over +-60 deg azimuth (+-20 deg elevation on 2-D arrays), one per range."""
    cfg = _radar(board)
    has_el = cfg.virtual_array()["has_elevation"]
    az = np.radians(np.linspace(-60.0, 60.0, 13))
    el = (
        np.radians(np.where(np.arange(13) % 2, 20.0, -20.0) * np.linspace(1, 0.25, 13))
        if has_el
        else np.zeros(13)
    )
    rng_m = 2.0 + 1.3 * np.arange(13)
    vel = np.linspace(-4.0, 4.0, 13)
    sc = scatterers(rng_m, vel, az, 1.0, elevation=el)
    cube = synthesize_cube(cfg, sc, noise_std=3.0, rng=seed)  # per-sample SNR -9.5 dB
    # 3 x 3 pooling: one detection per point reflector (the default 1 x 3 pooling, made for
    # extended targets, also reports the reflector's range main-lobe cells).
    d = Detector(cfg, DetectParams(angle_method=method, pool_range=3)).process(cube)
    return cfg, sc, d, has_el


@pytest.mark.parametrize("board", BOARDS)
@pytest.mark.parametrize("method", ["fft", "capon"])
def test_angles_per_board(board, method):
    cfg, sc, d, has_el = _sweep(board, method)
    res = cfg.range_resolution_m
    for r, az, el in zip(sc["range"], sc["azimuth"], sc["elevation"], strict=True):
        near = d[np.abs(d["range"] - r) < 1.5 * res]
        assert len(near) == 1, (np.degrees(az), near[["range", "azimuth", "snr"]])
        (det,) = near
        assert det["snr"] >= 20.0
        if abs(np.degrees(az)) <= 45.0:
            assert abs(np.degrees(det["azimuth"] - az)) <= 0.5, (
                np.degrees(az),
                np.degrees(det["azimuth"]),
            )
        if has_el:
            assert abs(np.degrees(det["elevation"] - el)) <= 2.0
            assert det["z"] == pytest.approx(det["range"] * np.sin(det["elevation"]), abs=1e-4)
        else:
            assert det["elevation"] == 0.0 and det["z"] == 0.0


def test_tdm_slot_times_any_tx_order():
    """A fast target seen with slots TX0, TX2, TX1 and TX1, TX0, TX2: same angle either way."""
    for order in ([0, 2, 1], [1, 0, 2], [2, 1, 0]):
        cfg = _radar("awr1843boost")
        cfg.tx_order = order
        sc = scatterers([6.0], [4.5], np.radians([25.0]), 1.0, elevation=np.radians([10.0]))
        d = Detector(cfg, POINT).process(synthesize_cube(cfg, sc, noise_std=1.0, rng=0))
        assert len(d) == 1
        assert abs(np.degrees(d["azimuth"][0]) - 25.0) < 0.5
        assert abs(np.degrees(d["elevation"][0]) - 10.0) < 2.0


def test_duplicate_tx_slots_not_duplicated():
    cfg = RadarConfig.with_board(RadarConfig.default(), board="awr1642boost")
    cfg.tx_order = [0, 1, 0]
    cfg.loops_per_frame = 64
    va = cfg.virtual_array()
    assert len(va["az"]) == 12 and sum(va["used"]) == 8 and sum(va["azimuth_row"]) == 8
    sc = scatterers([5.0], [2.0], np.radians([-20.0]), 1.0)
    for method in ("fft", "capon"):
        d = Detector(cfg, DetectParams(angle_method=method, pool_range=3)).process(
            synthesize_cube(cfg, sc, noise_std=1.0, rng=0)
        )
        assert len(d) == 1 and abs(np.degrees(d["azimuth"][0]) + 20.0) < 0.5


def test_calibration_corrects_channel_phase_errors(tmp_path):
    """+-40 deg per-channel phase errors: wrong angles without compRangeBiasAndRxChanPhase,
    <= 0.5 deg with it (and the range bias is subtracted)."""
    base = _radar("awr1843boost")
    rng = np.random.default_rng(7)
    phase = np.radians(rng.choice([-40.0, 40.0], size=(4, 4)) * rng.uniform(0.5, 1.0, (4, 4)))
    phase[0, 0] = 0.0
    gain = np.exp(1j * phase)
    az = np.radians([-40.0, -15.0, 0.0, 20.0, 35.0])
    sc = scatterers(3.0 + 2.0 * np.arange(5), 1.0, az, 1.0)
    cube = synthesize_cube(base, sc, noise_std=1.0, rng=2, channel_gain=gain)
    comp = np.conj(gain[:3]).reshape(-1)
    text = sim.radar_to_ti_cfg(base).replace(
        "sensorStart",
        "compRangeBiasAndRxChanPhase 0.05 "
        + " ".join(f"{g.real:.7f} {g.imag:.7f}" for g in comp)
        + "\nsensorStart",
    )
    p = tmp_path / "cal.cfg"
    p.write_text(text)
    cal = RadarConfig.from_ti_cfg(p, board="awr1843boost")
    assert cal.range_bias_m == pytest.approx(0.05) and cal.calibration_tx_count == 3
    raw = RadarConfig.from_ti_cfg_text(sim.radar_to_ti_cfg(base), board="awr1843boost")

    def worst(cfg):
        d = Detector(cfg).process(cube)
        errs = []
        for r, a in zip(sc["range"], az, strict=True):
            near = d[np.abs(d["range"] - r) < 0.3]
            if len(near) == 0:
                return np.inf, d
            errs.append(np.min(np.abs(np.degrees(near["azimuth"] - a))))
        return max(errs), d

    bad, _ = worst(raw)
    good, d = worst(cal)
    assert bad > 2.0 and good <= 0.5
    d_raw = Detector(raw).process(cube)
    assert np.median(d["range"][:5]) < np.median(d_raw["range"][:5])  # bias subtracted


def test_real_iwr1843_cfg_with_board():
    cfgs = [f for f in os.listdir(REAL)] if os.path.isdir(REAL) else []
    cfgs = [f for f in cfgs if f.endswith(".cfg")]
    if not cfgs:
        pytest.skip("real iwr1843 recording not available")
    path = os.path.join(REAL, cfgs[0])
    cfg = RadarConfig.from_ti_cfg(path, board="iwr1843boost")
    va = cfg.virtual_array()
    assert (
        cfg.tx_order == [0, 2] and va["az"] == [0, 1, 2, 3, 4, 5, 6, 7] and not va["has_elevation"]
    )
    r = _cli("info", "--cfg", path, "--board", "iwr1843boost")
    assert r.returncode == 0, r.stderr
    assert "iwr1843boost" in r.stdout and "slot 1: TX2" in r.stdout and "virtual array" in r.stdout
    r = _cli("info", "--cfg", path)
    assert r.returncode == 0 and "awr1642boost (the default for a 2-TX config" in r.stdout


def test_multi_file_capture_spans_boundary(tmp_path):
    cfg = RadarConfig.default()
    cfg.loops_per_frame = 32
    rng = np.random.default_rng(0)
    cubes = [
        (rng.integers(-500, 500, (64, 4, 256)) + 1j * rng.integers(-500, 500, (64, 4, 256))).astype(
            np.complex64
        )
        for _ in range(3)
    ]
    whole = tmp_path / "whole.bin"
    write_dca1000(whole, cubes, cfg)
    data = whole.read_bytes()
    cut = int(cfg.frame_bytes * 1.5)  # frame 1 spans the two files
    d = tmp_path / "cap"
    d.mkdir()
    (d / "adc_data_Raw_0.bin").write_bytes(data[:cut])
    (d / "adc_data_Raw_1.bin").write_bytes(data[cut:])
    for src in (d / "adc_data_Raw_0.bin", d, str(d / "adc_data_Raw_*.bin")):
        cap = open_capture(src, cfg)
        assert len(cap) == 3
        for a, b in zip(cap, cubes, strict=True):
            np.testing.assert_array_equal(a, b)
    out = tmp_path / "d.csv"
    cfg_path = tmp_path / "r.cfg"
    cfg_path.write_text(sim.radar_to_ti_cfg(cfg))
    r = _cli("detect", str(d), "--cfg", str(cfg_path), "-o", str(out))
    assert r.returncode == 0, r.stderr
    r2 = _cli("detect", str(whole), "--cfg", str(cfg_path), "-o", str(tmp_path / "w.csv"))
    assert r2.returncode == 0 and out.read_bytes() == (tmp_path / "w.csv").read_bytes()


def _mmwave_json(cfg) -> dict:
    return {
        "mmWaveDevices": [
            {
                "rfConfig": {
                    "rlChanCfg_t": {"rxChannelEn": "0xF", "txChannelEn": "0x7"},
                    "rlAdcOutCfg_t": {"fmt": {"b2AdcBits": 2, "b2AdcOutFmt": 1}},
                    "rlDevDataFmtCfg_t": {"iqSwapSel": 0, "chInterleave": 0},
                    "rlProfiles": [
                        {
                            "rlProfileCfg_t": {
                                "profileId": 0,
                                "startFreqConst_GHz": 77.0,
                                "idleTimeConst_usec": 7.0,
                                "adcStartTimeConst_usec": 6.0,
                                "rampEndTime_usec": 48.0,
                                "freqSlopeConst_MHz_usec": 30.0,
                                "numAdcSamples": 256,
                                "digOutSampleRate": 6250,
                            }
                        }
                    ],
                    "rlChirps": [
                        {
                            "rlChirpCfg_t": {
                                "chirpStartIdx": i,
                                "chirpEndIdx": i,
                                "profileId": 0,
                                "txEnable": hex(1 << t),
                            }
                        }
                        for i, t in enumerate(cfg.tx_order)
                    ],
                    "rlFrameCfg_t": {
                        "chirpStartIdx": 0,
                        "chirpEndIdx": 2,
                        "numLoops": cfg.loops_per_frame,
                        "numFrames": 0,
                        "framePeriodicity_msec": 50.0,
                    },
                }
            }
        ]
    }


def test_mmwave_studio_json_matches_cfg(tmp_path):
    ref = _radar("awr1843boost")
    (tmp_path / "run.mmwave.json").write_text(json.dumps(_mmwave_json(ref)))
    (tmp_path / "run.setup.json").write_text(
        json.dumps({"configUsed": "C:\\\\captures\\\\run.mmwave.json", "capturedFiles": {}})
    )
    (tmp_path / "run.cfg").write_text(sim.radar_to_ti_cfg(ref))
    from_cfg = RadarConfig.from_ti_cfg(tmp_path / "run.cfg", board="awr1843boost")
    for name in ("run.mmwave.json", "run.setup.json"):
        j = RadarConfig.from_ti_cfg(tmp_path / name, board="awr1843boost")
        for f in (
            "start_freq_hz",
            "slope_hz_per_s",
            "idle_time_s",
            "adc_start_time_s",
            "ramp_end_time_s",
            "samples_per_chirp",
            "sample_rate_hz",
            "loops_per_frame",
            "tx_order",
            "rx_channels",
            "frame_period_s",
            "iq_swap",
        ):
            assert getattr(j, f) == pytest.approx(getattr(from_cfg, f)), f
        assert j.virtual_array() == from_cfg.virtual_array()
    bad = _mmwave_json(ref)
    del bad["mmWaveDevices"][0]["rfConfig"]["rlFrameCfg_t"]["numLoops"]
    (tmp_path / "bad.mmwave.json").write_text(json.dumps(bad))
    with pytest.raises(FmcwtrackError, match="bad.mmwave.json.*rlFrameCfg_t.*numLoops"):
        RadarConfig.from_ti_cfg(tmp_path / "bad.mmwave.json")


def test_antenna_toml(tmp_path):
    p = tmp_path / "myboard.toml"
    p.write_text(
        '[antenna]\nname = "myboard"\ntx = [[0, 0], [4, 0], [2, 1]]\nrx = [[0, 0], [1, 0], [2, 0], [3, 0]]\n'
        "[calibration]\nrange_bias_m = 0.02\n"
    )
    base = RadarConfig.default()
    base.loops_per_frame = 64
    base.tx_order = [0, 2, 1]
    cfg = RadarConfig.with_board(base, antenna=p)
    va = cfg.virtual_array()
    assert cfg.board == "myboard" and va["has_elevation"] and cfg.range_bias_m == 0.02
    assert va["el"] == [0] * 4 + [1] * 4 + [0] * 4
    sc = scatterers([6.0], [1.0], np.radians([-25.0]), 1.0, elevation=np.radians([12.0]))
    d = Detector(cfg, POINT).process(synthesize_cube(cfg, sc, noise_std=1.0, rng=0))
    assert len(d) == 1 and abs(np.degrees(d["azimuth"][0]) + 25.0) < 0.5
    assert abs(np.degrees(d["elevation"][0]) - 12.0) < 2.0
    p.write_text("[antenna]\ntx = [[0, 0]]\nrx = [[0, 0]]\ncolour = 3\n")
    with pytest.raises(FmcwtrackError, match="myboard.toml.*unknown key 'colour'"):
        RadarConfig.with_board(base, antenna=p)


def test_simulate_and_demo_board(tmp_path):
    r = _cli(
        "simulate",
        "A",
        "--level",
        "adc",
        "--frames",
        "3",
        "--board",
        "iwr6843isk",
        "-o",
        str(tmp_path / "s"),
    )
    assert r.returncode == 0, r.stderr
    cfg_text = (tmp_path / "s" / "radar.cfg").read_text()
    assert "--board iwr6843isk" in cfg_text
    out = tmp_path / "d.csv"
    r = _cli(
        "detect",
        str(tmp_path / "s" / "capture.bin"),
        "--cfg",
        str(tmp_path / "s" / "radar.cfg"),
        "--board",
        "iwr6843isk",
        "-o",
        str(out),
    )
    assert r.returncode == 0, r.stderr
    assert out.read_text().splitlines()[0].endswith(",z")
    r = _cli(
        "demo",
        "--frames",
        "4",
        "--no-plots",
        "--board",
        "awr1843boost",
        "-o",
        str(tmp_path / "demo"),
    )
    assert r.returncode == 0, r.stderr
    assert "board" in r.stdout and "awr1843boost" in r.stdout
