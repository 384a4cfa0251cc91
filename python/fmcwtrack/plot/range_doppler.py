"""Range-Doppler map (dB) with detections marked."""

from __future__ import annotations

import os

import numpy as np

from ._mpl import pyplot, save

#: How far left of a detection its marker sits, in points.
MARKER_OFFSET_PT = 7.0


def check_max_range(max_range_m) -> None:
    """``max_range_m`` is None or a finite number > 0 (FmcwtrackError naming --max-range)."""
    import math

    from ..errors import FmcwtrackError

    if max_range_m is not None and not (math.isfinite(max_range_m) and max_range_m > 0):
        raise FmcwtrackError(f"--max-range must be a finite number > 0 m, got {max_range_m:g}")


def _shown(shown: int, total: int) -> str:
    """The legend's count: all detections, or how many of them the cropped map shows."""
    return (
        f"{total}"
        if shown == total
        else f"{shown} of {total} shown, {total - shown} beyond the range"
    )


def range_doppler_png(
    path: str | os.PathLike,
    rd_db: np.ndarray,
    config,
    detections=None,
    title: str | None = None,
    max_range_m: float | None = None,
) -> str:
    """``rd_db``: (range bins, Doppler bins) power in dB, Doppler bin 0 = zero velocity at
    index 0 (unshifted) or centred (shifted): pass it as the detector returns it; the axis is
    labelled from the config. Detections (fields ``range``, ``velocity``) are circled."""
    check_max_range(max_range_m)
    plt = pyplot()
    rd = np.asarray(rd_db, dtype=np.float64)
    n_range, n_doppler = rd.shape
    dv = config.velocity_resolution_m_per_s
    dr = config.range_resolution_m
    # Centre zero velocity for display.
    shifted = np.fft.fftshift(rd, axes=1)
    v_axis = (np.arange(n_doppler) - n_doppler // 2) * dv
    r_max = n_range * dr if max_range_m is None else max_range_m
    rows = int(min(n_range, np.ceil(r_max / dr)))
    fig, ax = plt.subplots(figsize=(7, 5))
    im = ax.imshow(
        shifted[:rows],
        origin="lower",
        aspect="auto",
        cmap="magma",
        extent=(v_axis[0] - dv / 2, v_axis[-1] + dv / 2, -dr / 2, (rows - 0.5) * dr),
    )
    fig.colorbar(im, ax=ax, label="power [dB]")
    if detections is not None and len(detections):
        d = detections[detections["range"] <= r_max]
        # A small arrow head beside each detection, pointing at it from the left (offset in
        # points, whatever the zoom): the map's cells of the target itself stay uncovered.
        from matplotlib.transforms import offset_copy

        ax.scatter(
            d["velocity"],
            d["range"],
            s=22,
            marker=">",
            c="cyan",
            linewidths=0,
            transform=offset_copy(ax.transData, fig=fig, x=-MARKER_OFFSET_PT, units="points"),
            label=f"detections ({_shown(len(d), len(detections))})",
        )
        ax.legend(loc="upper right", fontsize=8)
    ax.set_xlabel("radial velocity [m/s] (+ receding)")
    ax.set_ylabel("range [m]")
    ax.set_title(title or "range-Doppler map")
    return save(fig, path)
