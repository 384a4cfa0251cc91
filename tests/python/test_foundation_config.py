"""RadarConfig and the TI .cfg parser, from Python."""

from __future__ import annotations

import math

import pytest

import fmcwtrack
from fmcwtrack._core import StatusError

EXAMPLE = """\
channelCfg 15 3 0
adcCfg 2 1
profileCfg 0 77 7 6 48 0 0 30 1 256 6250 0 0 30
chirpCfg 0 0 0 0 0 0 0 1
chirpCfg 1 1 0 0 0 0 0 2
frameCfg 0 1 128 0 50 1 0
cfarCfg -1 0 2 8 4 3 0 15 1
"""


def test_example_cfg_derived_quantities_by_hand(tmp_path):
    p = tmp_path / "radar.cfg"
    p.write_text(EXAMPLE)
    cfg = fmcwtrack.RadarConfig.from_ti_cfg(p)
    c = 299_792_458.0
    assert cfg.num_rx == 4 and cfg.tx_order == [0, 1] and cfg.num_tx == 2
    assert cfg.range_resolution_m == pytest.approx(c * 6.25e6 / (2 * 30e12 * 256), rel=1e-12)
    assert round(cfg.range_resolution_m, 4) == 0.1220
    lam = c / 77e9
    tc = 7e-6 + 48e-6
    assert cfg.wavelength_m == pytest.approx(lam)
    assert cfg.max_velocity_m_per_s == pytest.approx(lam / (4 * 2 * tc))
    assert cfg.velocity_resolution_m_per_s == pytest.approx(lam / (2 * 128 * 2 * tc))
    assert cfg.virtual_elements == 8
    assert cfg.frame_period_s == pytest.approx(0.05)


def test_default_is_the_example(tmp_path):
    p = tmp_path / "radar.cfg"
    p.write_text(EXAMPLE)
    a, b = fmcwtrack.RadarConfig.from_ti_cfg(p), fmcwtrack.RadarConfig.default()
    for name in ("range_resolution_m", "max_velocity_m_per_s", "chirps_per_frame", "frame_bytes"):
        assert getattr(a, name) == getattr(b, name)


@pytest.mark.parametrize(
    "edit, expected",
    [
        (
            lambda t: t.replace("frameCfg 0 1 128 0 50 1 0\n", ""),
            "radar.cfg: frameCfg: mandatory command missing",
        ),
        (
            lambda t: t.replace("0 0 30 1 256", "0 0 -30 1 256"),
            "radar.cfg:3: profileCfg.freqSlopeConst",
        ),
        (lambda t: t.replace("adcCfg 2 1", "adcCfg 2 5"), "radar.cfg:2: adcCfg.adcOutputFmt"),
        (
            lambda t: t.replace("frameCfg 0 1 128", "frameCfg 0 1 0"),
            "radar.cfg:6: frameCfg.numLoops",
        ),
    ],
)
def test_bad_cfg_names_file_line_field(tmp_path, edit, expected):
    p = tmp_path / "radar.cfg"
    p.write_text(edit(EXAMPLE))
    with pytest.raises(StatusError) as e:
        fmcwtrack.RadarConfig.from_ti_cfg(p)
    assert str(e.value).startswith(str(tmp_path / expected)) or expected in str(e.value)


def test_missing_cfg_file_is_a_user_error(tmp_path):
    with pytest.raises(fmcwtrack.FmcwtrackError, match="cannot read config"):
        fmcwtrack.RadarConfig.from_ti_cfg(tmp_path / "nope.cfg")


def test_config_fields_validate():
    cfg = fmcwtrack.RadarConfig.default()
    cfg.num_rx = 9
    with pytest.raises(StatusError, match="num_rx"):
        cfg.validate()
    cfg = fmcwtrack.RadarConfig.default()
    cfg.tx_order = [0, 2, 1]
    assert cfg.num_tx == 3 and math.isclose(cfg.loop_period_s, 3 * 55e-6)
