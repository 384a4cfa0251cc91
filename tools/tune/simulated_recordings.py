#!/usr/bin/env python3
"""Writes the simulator's named scenes as recording folders, with a manifest that tags some seeds
`train` and others `test`, for `fmcwtrack batch`, `sweep` and `tune` (docs/scale.md).

    python3 tools/tune/simulated_recordings.py OUT [--train 1 2 3] [--test 4 5 6]
        [--scenes A crossing ...] [--level points|adc] [--frames N]

Each recording is `fmcwtrack simulate SCENE --seed S` (OUT/SCENE-sS/); OUT/manifest.csv lists
them with their tags. Then, for example:

    fmcwtrack tune OUT/manifest.csv --space tools/tune/space.toml --trials 200 -o tune/
"""

from __future__ import annotations

import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python"))

from fmcwtrack import sim  # noqa: E402
from fmcwtrack.scale.recordings import write_manifest  # noqa: E402
from fmcwtrack.sim.output import write_run  # noqa: E402


def main() -> int:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("out", help="output folder")
    p.add_argument(
        "--train", type=int, nargs="+", default=[1, 2, 3], help="training seeds (default: 1 2 3)"
    )
    p.add_argument(
        "--test", type=int, nargs="+", default=[4, 5, 6], help="held-out seeds (default: 4 5 6)"
    )
    p.add_argument(
        "--scenes", nargs="+", default=sim.names(), help="scenes (default: every named scene)"
    )
    p.add_argument("--level", choices=("points", "adc"), default="points", help="default: points")
    p.add_argument("--frames", type=int, default=None, help="frames per run (default: the scene's)")
    args = p.parse_args()
    if set(args.train) & set(args.test):
        p.error("a seed cannot be both train and test")
    rows = []
    for scene in args.scenes:
        scen = sim.load_scenario(scene)
        if args.frames is not None:
            scen = scen.with_(frames=args.frames)
        for tag, seeds in (("train", args.train), ("test", args.test)):
            for seed in seeds:
                name = f"{scene}-s{seed}"
                write_run(
                    sim.simulate_points(scen, seed=seed), os.path.join(args.out, name), args.level
                )
                rows.append({"recording": name, "name": name, "tags": f"{tag} {scene}"})
    write_manifest(args.out, rows)
    print(f"{len(rows)} recordings -> {args.out}/manifest.csv")
    return 0


if __name__ == "__main__":
    sys.exit(main())
