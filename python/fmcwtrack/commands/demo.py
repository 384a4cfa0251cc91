"""fmcwtrack demo: the README's first command."""

from __future__ import annotations

import os

NAME = "demo"
HELP = "run the built-in demonstration (no user data needed)"
ORDER = 0


def add_arguments(p):
    p.add_argument("-o", "--out", default="out", help="output folder (default: out)")
    p.add_argument("--frames", type=int, default=4, help="frames to synthesize (default: 4)")


def run(args) -> int:
    import numpy as np

    from ..config import RadarConfig
    from ..io import read_dca1000, write_dca1000
    from .info import describe

    if args.frames < 1:
        from ..errors import FmcwtrackError

        raise FmcwtrackError("--frames must be at least 1")
    cfg = RadarConfig.default()
    print("Default radar (AWR1642-like):")
    print(describe(cfg))
    rng = np.random.default_rng(0)
    shape = (cfg.chirps_per_frame, cfg.num_rx, cfg.samples_per_chirp)
    cubes = [
        (rng.integers(-2000, 2000, shape) + 1j * rng.integers(-2000, 2000, shape)).astype(
            np.complex64
        )
        for _ in range(args.frames)
    ]
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "demo_capture.bin")
    write_dca1000(path, cubes, cfg)
    back = list(read_dca1000(path, cfg))
    same = len(back) == len(cubes) and all(
        np.array_equal(a, b) for a, b in zip(back, cubes, strict=True)
    )
    print(
        f"Wrote {path}: {len(cubes)} frames of {cfg.frame_bytes} bytes; read back identical: {same}"
    )
    return 0 if same else 1
