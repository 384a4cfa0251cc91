"""I/Q order sanity check of a complex-baseband FMCW capture.

With complex sampling a target's beat frequency is positive: its range-FFT energy lies in the
positive-frequency half (bins 1 .. N/2 - 1), the analog image in the negative half (bins
N/2 + 1 .. N - 1) is 30-50 dB lower on TI boards. Swapping I and Q conjugates the samples and
mirrors the spectrum, so a capture read with the wrong I/Q order has most of its energy on the
image side. ``image_ratio_db`` measures that ratio on one frame; ``warn_if_swapped`` writes one
warning line when it exceeds ``IMAGE_WARN_DB``. The check is a heuristic: a scene whose
strongest returns all lie beyond half the maximum range looks the same; the warning says so.
"""

from __future__ import annotations

import sys

import numpy as np

IMAGE_WARN_DB = 15.0
"""Warn when the negative beat frequencies hold this much more energy than the positive ones."""


def image_ratio_db(cube: np.ndarray, max_chirps: int = 64) -> float:
    """Energy of the negative over the positive beat frequencies of ``cube`` (chirp, rx, sample)
    in dB (Hann-windowed range FFT of the first ``max_chirps`` chirps, every RX; the DC and
    Nyquist bins are left out). NaN when the frame holds no energy."""
    x = np.asarray(cube)[:max_chirps]
    n = x.shape[-1]
    if n < 4:
        return float("nan")
    x = np.nan_to_num(x.astype(np.complex128, copy=False))
    x = x - x.mean(axis=-1, keepdims=True)
    spec = np.abs(np.fft.fft(x * np.hanning(n), axis=-1)) ** 2
    e = spec.reshape(-1, n).sum(axis=0)
    pos = float(e[1 : n // 2].sum())
    neg = float(e[n // 2 + 1 :].sum())
    if pos <= 0.0 and neg <= 0.0:
        return float("nan")
    return 10.0 * np.log10(max(neg, 1e-300) / max(pos, 1e-300))


def warn_if_swapped(cube: np.ndarray, source: str, stream=None) -> float:
    """Writes one warning line to ``stream`` (stderr) if ``image_ratio_db(cube)`` exceeds
    ``IMAGE_WARN_DB``; returns the ratio. Call it once per capture (on its first frame)."""
    ratio = image_ratio_db(cube)
    if np.isfinite(ratio) and ratio > IMAGE_WARN_DB:
        (stream or sys.stderr).write(
            f"fmcwtrack: warning: {source}: the negative beat frequencies hold {ratio:.1f} dB more "
            "energy than the positive ones, so I and Q look swapped (flip the order with "
            "--iq-swap / --no-iq-swap, iq_swap= in Python; ignore if every strong return is "
            "beyond half the maximum range)\n"
        )
    return ratio


__all__ = ["IMAGE_WARN_DB", "image_ratio_db", "warn_if_swapped"]
