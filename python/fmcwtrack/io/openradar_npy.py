"""Loader for pre-arranged raw ADC arrays as published by OpenRadar (PreSenseRadar/OpenRadar).

These arrays hold 16-bit two's-complement ADC samples stored as *unsigned* values 0..65535 in
the real and imaginary parts of a complex128 array (``65375`` means ``-161``). They are already
de-interleaved from the DCA1000 LVDS stream, arranged as:

- ``(loops, virtual_antennas, samples)``: virtual antenna ``v = tx * num_rx + rx`` (TX0.RX0..3,
  then TX1.RX0..3 for the AWR1642), e.g. ``doppler_example_1.npy`` (128, 8, 128);
- ``(loops, samples)``: one virtual antenna, e.g. ``simple_frame_1.npy`` (128, 128);
- ``(samples,)``: one chirp of one antenna, e.g. ``chirp.txt`` (numpy complex text, one
  ``(re+imj)`` per line; ``.txt`` files are read with ``numpy.loadtxt``).

``load_openradar_cube`` returns our cube layout ``(chirp, rx, sample)`` (complex64) with the TDM
chirps in transmission order: chirp ``2*loop + tx``.
"""

from __future__ import annotations

import os

import numpy as np

from ..config import RadarConfig
from ..errors import FmcwtrackError


def unsigned_to_signed(a: np.ndarray) -> np.ndarray:
    """complex array of unsigned 16-bit values -> complex64 of the signed values."""
    a = np.asarray(a)
    if not np.iscomplexobj(a):
        a = a.astype(np.complex128)
    re = np.real(a).astype(np.float64)
    im = np.imag(a).astype(np.float64)
    for part, name in ((re, "real"), (im, "imaginary")):
        if part.size and (
            part.min() < 0 or part.max() > 65535 or not np.all(part == np.round(part))
        ):
            raise FmcwtrackError(
                f"{name} parts are not unsigned 16-bit integers "
                f"(range {part.min():g}..{part.max():g}): not an OpenRadar raw array"
            )
    re = np.where(re > 32767, re - 65536, re)
    im = np.where(im > 32767, im - 65536, im)
    return (re + 1j * im).astype(np.complex64)


def openradar_awr1642_config(single_antenna: bool = False) -> RadarConfig:
    """The AWR1642 configuration of the OpenRadar tutorials and its mmWave Studio lua script:
    77 GHz, 60.012 MHz/us, 128 complex samples at 2500 ksps, idle 30 us, ADC start 7 us, ramp
    end 62 us, TX0/TX1 TDM, 4 RX, 128 loops, 50 ms frames.

    ``single_antenna=True`` gives the config of one virtual antenna of that frame (1 TX slot,
    1 RX). The chirps of one antenna are still a TDM loop apart (2 x 92 us), so its idle time is
    lengthened to 122 us to keep the loop period, hence the velocity axis, of the real frame.
    """
    c = RadarConfig()
    c.start_freq_hz = 77e9
    c.slope_hz_per_s = 60.012e12
    c.samples_per_chirp = 128
    c.sample_rate_hz = 2.5e6
    c.idle_time_s = 30e-6
    c.adc_start_time_s = 7e-6
    c.ramp_end_time_s = 62e-6
    c.loops_per_frame = 128
    c.frame_period_s = 0.05
    c.tx_order = [0, 1]
    c.num_rx = 4
    c.iq_swap = False
    if single_antenna:
        tdm_loop = 2 * (c.idle_time_s + c.ramp_end_time_s)
        c.tx_order = [0]
        c.num_rx = 1
        c.idle_time_s = tdm_loop - c.ramp_end_time_s
    c.validate()
    return c


def load_openradar_cube(
    source: str | os.PathLike | np.ndarray, num_tx: int | None = None, num_rx: int | None = None
) -> np.ndarray:
    """Loads an OpenRadar raw array (``.npy`` or ``.txt`` path, or an array) as a complex64 cube
    ``(chirp, rx, sample)``.

    A 3-D array ``(loops, virtual, samples)`` is split as ``virtual = num_tx * num_rx`` (defaults:
    4 RX, so 8 virtual antennas -> 2 TX) and re-ordered to chirp ``num_tx*loop + tx``. A 2-D
    array ``(loops, samples)`` gives ``(loops, 1, samples)``, a 1-D chirp ``(1, 1, samples)``.
    """
    where = os.fspath(source) if isinstance(source, (str, os.PathLike)) else "<array>"
    if isinstance(source, np.ndarray):
        a = source
    elif where.lower().endswith(".txt"):
        try:
            a = np.loadtxt(where, dtype=np.complex128, ndmin=1)
        except (OSError, ValueError) as e:
            raise FmcwtrackError(f"{where}: cannot read numpy complex text: {e}") from None
    else:
        try:
            a = np.load(where, allow_pickle=False)
        except (OSError, ValueError) as e:
            raise FmcwtrackError(f"{where}: cannot load numpy array: {e}") from None
    try:
        x = unsigned_to_signed(a)
    except FmcwtrackError as e:
        raise FmcwtrackError(f"{where}: {e}") from None
    if x.ndim == 1:
        return x.reshape(1, 1, -1)
    if x.ndim == 2:
        return x[:, None, :].copy()
    if x.ndim != 3:
        raise FmcwtrackError(f"{where}: expected 1-3 dimensions, got shape {x.shape}")
    loops, virtual, samples = x.shape
    if num_rx is None:
        num_rx = 4 if num_tx is None else virtual // num_tx
    if num_tx is None:
        num_tx = virtual // num_rx
    if num_tx * num_rx != virtual or num_tx < 1 or num_rx < 1:
        raise FmcwtrackError(
            f"{where}: {virtual} virtual antennas is not num_tx ({num_tx}) x num_rx ({num_rx})"
        )
    # (loop, tx, rx, sample) -> (loop*num_tx + tx, rx, sample)
    return np.ascontiguousarray(x.reshape(loops, num_tx, num_rx, samples)).reshape(
        loops * num_tx, num_rx, samples
    )


def virtual_array(cube: np.ndarray, num_tx: int) -> np.ndarray:
    """Inverse of the TDM ordering: cube ``(chirp, rx, sample)`` -> ``(loop, tx*rx, sample)``."""
    chirps, rx, samples = cube.shape
    if chirps % num_tx:
        raise FmcwtrackError(f"{chirps} chirps is not a whole number of {num_tx}-TX loops")
    return cube.reshape(chirps // num_tx, num_tx * rx, samples)


def _as_signed_cube(a: np.ndarray, where: str) -> np.ndarray:
    """complex array -> complex64; OpenRadar's unsigned 16-bit encoding (every part an integer
    in 0..65535) is converted to the signed values."""
    if not np.iscomplexobj(a):
        raise FmcwtrackError(f"{where}: array of dtype {a.dtype} is not complex I/Q samples")
    re, im = np.real(a), np.imag(a)
    if a.size and all(
        p.min() >= 0 and p.max() <= 65535 and np.all(p == np.round(p)) for p in (re, im)
    ):
        return unsigned_to_signed(a)
    return a.astype(np.complex64)  # non-finite samples: the detector zeroes and counts them


def load_npy_cubes(path: str | os.PathLike, config) -> list:
    """A numpy I/Q array as a list of complex64 cubes ``(chirp, rx, sample)`` of ``config``.

    Accepted shapes (a leading frame axis is optional): ``(chirp, rx, sample)`` with chirp =
    loops * num_tx, or ``(loop, virtual, sample)`` with virtual = num_tx * num_rx (TX-major, as
    OpenRadar), or ``(loop, sample)`` for one virtual element. The file is loaded with
    ``numpy.load`` (no pickles) and never decoded as a DCA1000 byte stream. Any other shape is
    an error naming the file, the shape and the two the config expects.
    """
    where = os.fspath(path)
    try:
        a = np.load(where, allow_pickle=False, mmap_mode="r")
    except (OSError, ValueError) as e:
        raise FmcwtrackError(f"{where}: cannot load numpy array: {e}") from None
    if not isinstance(a, np.ndarray):
        raise FmcwtrackError(f"{where}: expected one numpy array, found an archive")
    t, r = int(config.num_tx), int(config.num_rx)
    loops, n = int(config.loops_per_frame), int(config.samples_per_chirp)
    chirp_shape, virtual_shape = (loops * t, r, n), (loops, t * r, n)
    shape = tuple(a.shape)
    frames = None
    if len(shape) >= 3 and shape[-3:] in (chirp_shape, virtual_shape) and len(shape) <= 4:
        body = shape[-3:]
        frames = a.reshape((-1, *body))
    elif t * r == 1 and len(shape) in (2, 3) and shape[-2:] == (loops, n):
        body = (loops, 1, n)
        frames = a.reshape((-1, *body))
    if frames is None:
        raise FmcwtrackError(
            f"{where}: numpy array of shape {shape} (read as an I/Q cube, not a DCA1000 stream) "
            "does not match the radar config: expected "
            f"(chirp, rx, sample) = {chirp_shape} or (loop, virtual, sample) = {virtual_shape}, "
            "optionally with a leading frame axis (check --cfg)"
        )
    cubes = []
    for f in frames:
        x = _as_signed_cube(np.asarray(f), where)
        if x.shape == virtual_shape and virtual_shape != chirp_shape:
            x = x.reshape(loops, t, r, n).reshape(loops * t, r, n)
        cubes.append(np.ascontiguousarray(x.reshape(chirp_shape)))
    return cubes
