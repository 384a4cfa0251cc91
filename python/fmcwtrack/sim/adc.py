"""Raw ADC cubes from point scatterers: numpy implementation of the library's reference model.

A scatterer at range R, radial velocity v, azimuth az, elevation el and complex amplitude a adds
to sample s of chirp m (transmission order within the frame), RX r, sent by TX slot
t = m mod num_tx::

    a * exp(j*2*pi*(S*2R/c)*s/fs) * exp(j*4*pi*f0*(R + v*m*Tc)/c)
      * exp(j*pi*(x_n*sin(az)*cos(el) + z_n*sin(el)))

with Tc = idle + ramp end time (``config.chirp_period_s``) and (x_n, z_n) the position of
virtual element n = t*num_rx + r in half wavelengths, from the config's antenna geometry
(``config.virtual_array()``; without a board, x_n = n and z_n = 0). For a mirrored board (``config.azimuth_sign = -1``) the array phase uses
-az, so that the detector, which multiplies its azimuths by the sign, reports ``az`` again.

Noise: circular complex Gaussian with E|n|^2 = noise_std**2 per sample, so the per-sample SNR of
a scatterer is |a|^2 / noise_std^2.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ..conventions import SPEED_OF_LIGHT

SCATTERER_DTYPE = np.dtype(
    [
        ("range", "f8"),
        ("velocity", "f8"),
        ("azimuth", "f8"),
        ("amplitude", "c16"),
        ("elevation", "f8"),
    ]
)


def scatterers(range, velocity, azimuth, amplitude=1.0, elevation=0.0) -> np.ndarray:  # noqa: A002
    """Builds a structured scatterer array (broadcasting the fields; elevation [rad], up)."""
    r, v, az, a, el = np.broadcast_arrays(
        np.asarray(range, float),
        np.asarray(velocity, float),
        np.asarray(azimuth, float),
        np.asarray(amplitude, complex),
        np.asarray(elevation, float),
    )
    out = np.empty(r.size, SCATTERER_DTYPE)
    out["range"], out["velocity"], out["azimuth"], out["amplitude"] = (
        r.ravel(),
        v.ravel(),
        az.ravel(),
        a.ravel(),
    )
    out["elevation"] = el.ravel()
    return out


def _fields(scat):
    if isinstance(scat, Mapping):
        get = scat.__getitem__
    elif isinstance(scat, np.ndarray) and scat.dtype.names is not None:
        get = scat.__getitem__
    else:
        raise TypeError(
            "scatterers must be a structured array or a dict of arrays "
            "with range, velocity, azimuth, amplitude"
        )
    try:
        r = np.atleast_1d(np.asarray(get("range"), float))
        v = np.atleast_1d(np.asarray(get("velocity"), float))
        az = np.atleast_1d(np.asarray(get("azimuth"), float))
        a = np.atleast_1d(np.asarray(get("amplitude"), complex))
    except (KeyError, ValueError) as e:
        raise ValueError(f"scatterers: missing field {e}") from None
    names = scat.keys() if isinstance(scat, Mapping) else scat.dtype.names
    el = np.atleast_1d(np.asarray(get("elevation"), float)) if "elevation" in names else 0.0
    r, v, az, a, el = np.broadcast_arrays(r, v, az, a, el)
    return r.ravel(), v.ravel(), az.ravel(), a.ravel(), el.ravel()


def synthesize_cube(
    config, scatterers, noise_std: float = 0.0, rng=None, channel_gain=None
) -> np.ndarray:
    """A complex64 cube ``(chirp, rx, sample)`` for one frame of ``config``.

    ``scatterers``: a structured array or dict of arrays ``range`` [m], ``velocity`` [m/s,
    positive receding], ``azimuth`` [rad, toward +x], ``amplitude`` (complex or real), and
    optionally ``elevation`` [rad, up]. ``noise_std``: per-sample complex noise standard
    deviation; ``rng``: a numpy Generator (or seed) for the noise. ``channel_gain``: optional
    complex (4, 4) array [tx][rx] by physical antennas, the receive chain's gain/phase errors
    each virtual element's signal is multiplied by (what compRangeBiasAndRxChanPhase undoes).
    """
    r, v, az, a, el = _fields(scatterers)
    n_tx, n_rx = int(config.num_tx), int(config.num_rx)
    n_s, n_l = int(config.samples_per_chirp), int(config.loops_per_frame)
    n_chirps = n_tx * n_l
    f0, slope, fs = config.start_freq_hz, config.slope_hz_per_s, config.sample_rate_hz
    tc = config.chirp_period_s
    sign = -1.0 if config.azimuth_sign < 0 else 1.0
    # Separable per scatterer: (chirp, rx) factor times the sample factor, summed by one matmul.
    s = np.arange(n_s)
    beat = slope * 2.0 * r / SPEED_OF_LIGHT / fs  # cycles per sample
    fast = np.exp(2j * np.pi * beat[:, None] * s[None, :])  # (K, S)
    m = np.arange(n_chirps)
    t = m % n_tx
    va = config.virtual_array()
    pos_az = np.asarray(va["az"], float).reshape(n_tx, n_rx)
    pos_el = np.asarray(va["el"], float).reshape(n_tx, n_rx)
    elem = pos_az[t]  # (M, R): azimuth position of each chirp's elements
    phase_slow = (4.0 * np.pi * f0 / SPEED_OF_LIGHT) * (r[:, None] + v[:, None] * (m * tc)[None, :])
    slow = a[:, None] * np.exp(1j * phase_slow)  # (K, M)
    u = np.sin(az) * np.cos(el)  # azimuth spatial frequency (el = 0: exactly sin(az))
    spatial = np.exp(1j * np.pi * sign * u[:, None, None] * elem[None, :, :])  # (K, M, R)
    if np.any(pos_el != 0.0) and np.any(el != 0.0):
        spatial = spatial * np.exp(1j * np.pi * np.sin(el)[:, None, None] * pos_el[t][None, :, :])
    chirp_rx = slow[:, :, None] * spatial  # (K, M, R)
    if channel_gain is not None:
        g = np.asarray(channel_gain, complex)
        if g.shape != (4, 4):
            raise ValueError("channel_gain must be a complex (4, 4) array [tx][rx]")
        txs = np.asarray(va["tx"]).reshape(n_tx, n_rx)
        rxs = np.asarray(va["rx"]).reshape(n_tx, n_rx)
        chirp_rx = chirp_rx * g[txs, rxs][t][None, :, :]
    k = r.size
    if k:
        cube = (chirp_rx.reshape(k, -1).T @ fast).reshape(n_chirps, n_rx, n_s)
    else:
        cube = np.zeros((n_chirps, n_rx, n_s), complex)
    out = cube.astype(np.complex64)
    if noise_std > 0.0:
        gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        noise = gen.standard_normal(2 * out.size, dtype=np.float32)
        noise *= np.float32(noise_std / np.sqrt(2.0))
        flat = out.reshape(-1).view(np.float32)
        flat += noise
    return out


__all__ = ["SCATTERER_DTYPE", "scatterers", "synthesize_cube"]
