"""Measures the moving-radar acceptance numbers of docs/ego.md on the simulator's scenario C.

    PYTHONPATH=python python3 tools/ego_scenario_c.py [--seeds 1 2 3 4 5] [--json OUT]

Per configuration (filter frame world/radar; ego from ego.csv or estimated from the radar), the
means over the seeds of: static plots classified static, moving plots classified moving (and per
mover), static objects reported as moving tracks, the pedestrian's world-frame error, and the
median ego-velocity error. Each track belongs to the object that contributes most of its
clusters' plots over its life.
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from fmcwtrack import sim
from fmcwtrack.ego import EgoParams
from fmcwtrack.eval.moving_radar import moving_radar_scores, track_simulated_run


def main() -> int:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--seeds", type=int, nargs="*", default=None)
    p.add_argument("--json", metavar="OUT")
    args = p.parse_args()
    sc = sim.load_scenario("C")
    seeds = args.seeds or list(sc.runs)
    runs = [sim.simulate_points(sc, s) for s in seeds]
    configs = [
        ("world frame, ego.csv", EgoParams(filter_frame="world"), True),
        ("radar frame, ego.csv", EgoParams(filter_frame="radar"), True),
        (
            "world frame, ego from radar",
            EgoParams(filter_frame="world", estimate_from_radar=True),
            False,
        ),
        (
            "radar frame, ego from radar",
            EgoParams(filter_frame="radar", estimate_from_radar=True),
            False,
        ),
    ]
    table = {}
    for name, ep, use in configs:
        per_seed = [moving_radar_scores(r, *track_simulated_run(r, ep, use_ego=use)) for r in runs]
        table[name] = {k: float(np.mean([m[k] for m in per_seed])) for k in per_seed[0]}
        table[name]["static_objects_as_moving_tracks_max"] = max(
            m["static_objects_as_moving_tracks"] for m in per_seed
        )
        table[name]["per_seed"] = per_seed
    keys = [k for k in next(iter(table.values())) if k != "per_seed"]
    width = max(len(k) for k in keys)
    print(f"scenario C, seeds {seeds} (means over seeds)")
    print(" " * width + "".join(f" | {n:>28}" for n in table))
    for k in keys:
        print(f"{k:<{width}}" + "".join(f" | {table[n][k]:>28.3f}" for n in table))
    print(
        "\nper seed (static plots static / moving plots moving / static moving tracks / ego err):"
    )
    for n in table:
        print(f"  {n}:")
        for s, m in zip(seeds, table[n]["per_seed"], strict=True):
            print(
                f"    seed {s}: two-stage {m['static_plots_static']:.3f} / "
                f"{m['moving_plots_moving']:.3f}, eq. (12) alone "
                f"{m['static_plots_static_doppler']:.3f} / {m['moving_plots_moving_doppler']:.3f}"
                f", {m['static_objects_as_moving_tracks']}, ped {m['pedestrian_world_error_m']:.2f} m"
                f", ego {m['ego_error_median_mps']:.3f} m/s"
            )
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"seeds": seeds, "results": table}, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
