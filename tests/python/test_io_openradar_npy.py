"""OpenRadar raw-array loader: unsigned->signed conversion and the TDM chirp order."""

from __future__ import annotations

import numpy as np
import pytest

from fmcwtrack.errors import FmcwtrackError
from fmcwtrack.io.openradar_npy import (
    load_openradar_cube,
    openradar_awr1642_config,
    unsigned_to_signed,
    virtual_array,
)


def as_unsigned(x: np.ndarray) -> np.ndarray:
    re = np.where(x.real < 0, x.real + 65536, x.real)
    im = np.where(x.imag < 0, x.imag + 65536, x.imag)
    return (re + 1j * im).astype(np.complex128)


def test_unsigned_to_signed_edges():
    v = np.array([0, 1, 32767, 32768, 65375, 65535], float)
    got = unsigned_to_signed(v + 1j * v[::-1])
    np.testing.assert_array_equal(got.real, [0, 1, 32767, -32768, -161, -1])
    np.testing.assert_array_equal(got.imag, [-1, -161, -32768, 32767, 1, 0])
    assert got.dtype == np.complex64


def test_tdm_virtual_order_to_chirps(rng, tmp_path):
    loops, ntx, nrx, ns = 5, 2, 4, 16
    signed = rng.integers(-32768, 32768, (loops, ntx * nrx, ns)) + 1j * rng.integers(
        -32768, 32768, (loops, ntx * nrx, ns)
    )
    path = tmp_path / "a.npy"
    np.save(path, as_unsigned(signed))
    cube = load_openradar_cube(path)
    assert cube.shape == (loops * ntx, nrx, ns) and cube.dtype == np.complex64
    for loop in range(loops):
        for tx in range(ntx):
            for rx in range(nrx):
                np.testing.assert_array_equal(cube[2 * loop + tx, rx], signed[loop, tx * nrx + rx])
    np.testing.assert_array_equal(virtual_array(cube, 2), signed.astype(np.complex64))
    # Explicit split: 8 virtual antennas as 4 TX x 2 RX.
    assert load_openradar_cube(as_unsigned(signed), num_tx=4).shape == (loops * 4, 2, ns)


def test_one_antenna_and_one_chirp(rng):
    x = rng.integers(-100, 100, (7, 12)) + 0j
    cube = load_openradar_cube(as_unsigned(x))
    assert cube.shape == (7, 1, 12)
    np.testing.assert_array_equal(cube[:, 0, :], x)
    assert load_openradar_cube(as_unsigned(x[0])).shape == (1, 1, 12)


def test_bad_arrays(tmp_path):
    with pytest.raises(FmcwtrackError, match="not unsigned 16-bit"):
        load_openradar_cube(np.array([-1.0 + 0j, 2]))
    with pytest.raises(FmcwtrackError, match="not unsigned 16-bit"):
        load_openradar_cube(np.array([70000.0 + 0j]))
    with pytest.raises(FmcwtrackError, match="is not num_tx"):
        load_openradar_cube(np.zeros((2, 6, 4), complex), num_tx=4)
    with pytest.raises(FmcwtrackError, match="cannot load"):
        load_openradar_cube(tmp_path / "missing.npy")
    with pytest.raises(FmcwtrackError, match="dimensions"):
        load_openradar_cube(np.zeros((2, 2, 2, 2), complex))


def test_awr1642_config_derived_quantities():
    c = openradar_awr1642_config()
    assert (c.num_tx, c.num_rx, c.samples_per_chirp, c.loops_per_frame) == (2, 4, 128, 128)
    assert c.tx_order == [0, 1]
    assert c.chirp_period_s == pytest.approx(92e-6)
    # c*fs/(2*S*N) = 3e8*2.5e6/(2*60.012e12*128) = 0.0488 m; max range 6.25 m.
    assert c.range_resolution_m == pytest.approx(299792458 * 2.5e6 / (2 * 60.012e12 * 128))
    assert c.range_resolution_m == pytest.approx(0.0488, abs=1e-4)
    assert c.max_range_m == pytest.approx(6.24, abs=0.01)
    lam = 299792458 / 77e9
    assert c.velocity_resolution_m_per_s == pytest.approx(lam / (2 * 128 * 184e-6))
    assert c.max_velocity_m_per_s == pytest.approx(lam / (4 * 184e-6))  # ~5.29 m/s
    s = openradar_awr1642_config(single_antenna=True)
    assert (s.num_tx, s.num_rx, s.virtual_elements) == (1, 1, 1)
    assert s.loop_period_s == pytest.approx(c.loop_period_s)
    assert s.range_resolution_m == c.range_resolution_m
    assert s.velocity_resolution_m_per_s == pytest.approx(c.velocity_resolution_m_per_s)


def test_txt_chirp(tmp_path):
    (tmp_path / "c.txt").write_text("(1+65535j)\n(65535+2j)\n")
    np.testing.assert_array_equal(load_openradar_cube(tmp_path / "c.txt")[0, 0], [1 - 1j, -1 + 2j])
    (tmp_path / "bad.txt").write_text("hello\n")
    with pytest.raises(FmcwtrackError, match="cannot read numpy complex text"):
        load_openradar_cube(tmp_path / "bad.txt")
