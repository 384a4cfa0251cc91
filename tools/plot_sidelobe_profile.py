#!/usr/bin/env python3
"""Writes docs/img/sidelobe_profile.png: the range profile of a strong point reflector (6.0 m,
0 m/s, about 75 dB above the noise after the 2D FFT, default AWR1642-like radar) at its Doppler
bin, with the detections of plain max pooling (before) and of the sidelobe-aware selection
(after), and the Hann window's worst-case sidelobe envelope around the peak (plus the margin).

Usage: PYTHONPATH=python python3 tools/plot_sidelobe_profile.py [-o docs/img/sidelobe_profile.png]
"""

from __future__ import annotations

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import fmcwtrack  # noqa: E402
from fmcwtrack.detect import Detector, DetectParams  # noqa: E402
from fmcwtrack.sim.adc import scatterers, synthesize_cube  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", default="docs/img/sidelobe_profile.png")
    args = ap.parse_args()
    cfg = fmcwtrack.RadarConfig.default()
    sc = scatterers([6.0], [0.0], [0.0], [10 ** (33.5 / 20)])
    cube = synthesize_cube(cfg, sc, noise_std=1.0, rng=0)
    old = Detector(
        cfg, dict(peak_selection="pooling", range_edge_near_bins=0, range_edge_far_bins=0)
    )
    new = Detector(cfg, DetectParams())
    d_old, d_new = old.process(cube), new.process(cube)
    pm = np.asarray(new.power_map())
    db = 10 * np.log10(pm)
    floor = np.median(db)
    k0 = int(np.argmax(pm.max(axis=1)))
    d0 = int(np.argmax(pm[k0]))
    rr = cfg.range_resolution_m
    bins = np.arange(pm.shape[0])
    profile = db[:, d0] - floor
    er = new.sidelobe_envelopes()[0]
    margin = new.params.sidelobe_margin_db
    off = np.abs(bins - k0)
    off = np.minimum(off, pm.shape[0] - off)
    env = profile[k0] + 10 * np.log10(np.maximum(er[np.minimum(off, er.size - 1)], 1e-30)) + margin
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    for ax, d, title in (
        (axes[0], d_old, f"before: max pooling only ({len(d_old)} detections)"),
        (axes[1], d_new, f"after: sidelobe-aware selection ({len(d_new)} detections)"),
    ):
        ax.plot(
            bins * rr,
            profile,
            color="0.3",
            lw=1.2,
            label="range profile at the target's Doppler bin",
        )
        ax.plot(
            bins * rr,
            env,
            color="tab:orange",
            lw=1.2,
            ls="--",
            label="Hann worst-case sidelobe envelope" + (f" + {margin:g} dB" if margin else ""),
        )
        sel = d[np.abs(d["velocity"]) < cfg.velocity_resolution_m_per_s]
        ax.plot(
            sel["range_bin"] * rr,
            profile[sel["range_bin"]],
            "o",
            mfc="none",
            mec="tab:red",
            ms=7,
            label="detections",
        )
        ax.set_xlim(3.5, 8.5)
        ax.set_ylim(-10, 85)
        ax.set_xlabel("range [m]")
        ax.set_title(title, fontsize=10)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("power above the noise floor [dB]")
    axes[1].legend(loc="lower center", fontsize=8)
    fig.suptitle("Point reflector at 6.0 m, ~75 dB above the noise after the 2D FFT", fontsize=11)
    fig.tight_layout()
    fig.savefig(args.output, dpi=110)
    print(f"{args.output}: before {len(d_old)}, after {len(d_new)} detections")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
