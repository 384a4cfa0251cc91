"""Motion acceptance: scenes x seeds x variants x levels, the defaults beside a plain baseline.

Every run simulates a scene (``fmcwtrack.sim``) with one seed, tracks it with one parameter
variant at the point level (``experiments.run_points_experiment``: the simulator's plots) or the
raw-ADC level (``experiments.run_adc_experiment``: synthesised cubes -> ``Detector`` ->
``Tracker``) and scores the confirmed and coasting tracks against the full truth (every object,
static ones included; ``metrics.evaluate``, gate 2 m). Reported per run and pooled over seeds
(the runs as one long run, ``defaults.pool_runs``):

- MOTA, IDF1 and ID switches (``metrics.evaluate``);
- ``max_ids``: the most distinct track ids matched (CLEAR-MOT) to one truth object,
  ``split_objects``: the objects matched to more than one id, ``missed_objects``: those never
  matched to a track;
- ``static_as_moving``: static world objects (``sim.truth.object_rows``: never move in the
  scene) matched to a track row that says it moves: its ``motion`` state is ``moving`` (the
  tracker's motion states on) or, with the motion states off (``motion_enabled = false``, as in
  the baseline), its ``moving`` flag is 1.

Seeds 1-3 are the training seeds, 4-6 the held-out ones (docs/tuning.md): the tables pool each
group separately. After the tables, the acceptance lines (``GOALS``: on the stop scenes at most
one ID switch per run, IDF1 >= 0.95, MOTA >= 0.90, no static object as a moving track; on the
parked scenes one track per object, MOTA >= 0.95 on ``parked``; everywhere the defaults' IDF1
>= the baseline's), checked on every seed of the defaults.

Variants: ``defaults`` (the library defaults), ``baseline`` (``fmcwtrack/presets/baseline.toml``:
standard DBSCAN, Mahalanobis GNN, constant velocity, no extended-object rules), and optionally
the defaults with ``--set`` overrides, a ``--params`` file or a ``--preset``.

    python3 tools/tune/evaluate_motion.py [--scenes NAME ...] [--seeds 1 2 ...]
        [--level points|adc|both] [--frames N] [--jobs N] [--quick] [--json OUT]
        [--set track.KEY=VALUE ...] [--params FILE] [--preset NAME]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field

import numpy as np

#: Seeds used for tuning, and the held-out seeds reported separately.
TRAIN_SEEDS = (1, 2, 3)
HELD_OUT_SEEDS = (4, 5, 6)
#: Every existing scene, then the motion scenes (sim.GROUPS["motion"]).
EXISTING_SCENES = (
    "A",
    "B-pedestrian-radial",
    "B-pedestrian-tangential",
    "B-bicycle-radial",
    "B-bicycle-tangential",
    "B-sedan-radial",
    "B-sedan-tangential",
    "C",
    "crossing",
    "dense",
    "default",
)
LEVELS = ("points", "adc")
KEYS = (
    "mota",
    "idf1",
    "id_switches",
    "max_ids",
    "split_objects",
    "missed_objects",
    "static_as_moving",
)
#: Frames of each raw-ADC run with --quick.
QUICK_ADC_FRAMES = 40


@dataclass(frozen=True)
class Variant:
    """A named parameter set: ``[track]`` and ``[cluster]`` tables (``TrackParams.from_mapping``
    / ``ClusterParams.from_mapping``; empty = the defaults)."""

    name: str
    track: dict = field(default_factory=dict)
    cluster: dict = field(default_factory=dict)

    def params(self):
        from ..cluster import ClusterParams
        from ..track import TrackParams

        tp = TrackParams.from_mapping(self.track, f"{self.name}: [track]")
        cp = ClusterParams.from_mapping(self.cluster, f"{self.name}: [cluster]")
        return tp, cp


def defaults_variant() -> Variant:
    return Variant("defaults")


def preset_variant(name: str) -> Variant:
    """The ``[track]`` and ``[cluster]`` tables of a shipped preset."""
    from ..presets import load_preset

    tables = load_preset(name)
    return Variant(name, dict(tables.get("track", {})), dict(tables.get("cluster", {})))


def baseline_variant() -> Variant:
    return preset_variant("baseline")


def file_variant(path: str) -> Variant:
    from ..params import load_params_file

    tables = load_params_file(path)
    return Variant(f"params {path}", dict(tables.get("track", {})), dict(tables.get("cluster", {})))


def static_ids(scenario) -> set[int]:
    """Ids of the scenario's static world objects (never moving)."""
    from ..sim.truth import object_rows

    rows = object_rows(scenario)
    return set(rows["id"][rows["static"]].tolist())


def _track_moving(tracks: np.ndarray, motion_state: bool = True) -> np.ndarray:
    """Per track row: does the track say it moves? The ``motion`` state (``moving``) when the
    tracks have that column and the tracker ran with its motion states on (``motion_state``;
    with them off the column is the moving flag's), else the paper's ``moving`` flag."""
    names = tracks.dtype.names or ()
    if motion_state and "motion" in names:
        return np.char.strip(np.asarray(tracks["motion"]).astype(str)) == "moving"
    return np.asarray(tracks["moving"]) != 0


def _motion_state_on(track_params) -> bool:
    return bool(getattr(track_params, "motion_enabled", True))


def score(
    tracks: np.ndarray, truth: np.ndarray, frames, static: set[int], motion_state: bool = True
) -> dict:
    """The harness's numbers for one run (or pooled runs): ``metrics.evaluate_detailed`` plus the
    id counts per truth object and the static objects that became a moving track
    (``motion_state``: whether the tracker's motion states were on, see ``_track_moving``)."""
    from .. import metrics

    ev = metrics.evaluate_detailed(tracks, truth, frames=frames)
    mt = ev.matches
    ids_per_object = {}
    for oid in np.unique(truth["id"]).tolist():
        ids_per_object[int(oid)] = int(np.unique(mt["track_id"][mt["id"] == oid]).size)
    # Join the matches with the track rows (frame, track_id) -> moving.
    moving = _track_moving(tracks, motion_state)
    moving_rows = set(
        zip(tracks["frame"][moving].tolist(), tracks["track_id"][moving].tolist(), strict=True)
    )
    bad = sorted(
        {
            int(i)
            for f, i, t in zip(
                mt["frame"].tolist(), mt["id"].tolist(), mt["track_id"].tolist(), strict=True
            )
            if i in static and (f, t) in moving_rows
        }
    )
    return {
        "mota": ev.metrics["mota"],
        "idf1": ev.metrics["idf1"],
        "id_switches": ev.metrics["id_switches"],
        "max_ids": max(ids_per_object.values(), default=0),
        "split_objects": sum(1 for n in ids_per_object.values() if n > 1),
        "missed_objects": sum(1 for n in ids_per_object.values() if n == 0),
        "static_as_moving": len(bad),
        "static_as_moving_ids": bad,
        "ids_per_object": ids_per_object,
    }


def run_one(scene: str, seed: int, variant: Variant, level: str, frames: int | None) -> dict:
    """One run: simulate, track, score. Returns the scores, the wall time and the arrays needed
    for pooling (``_runs`` = (tracks, truth, frames))."""
    return run_variants(scene, seed, [variant], level, frames)[0]


def run_variants(
    scene: str, seed: int, variants, level: str, frames: int | None = None
) -> list[dict]:
    """One scene and seed with every variant, at one level. The scene is simulated (and at the
    raw-ADC level detected) once; the first variant runs the whole chain
    (``experiments.run_points_experiment`` / ``run_adc_experiment``), the others re-track the
    same detections (``experiments.retrack_experiment``), which gives the same tracks as a
    whole run of their own. ``wall_s`` is the variant's own time (for the first: simulation and
    detection included); ``chain_wall_s`` the first variant's whole chain."""
    from .. import sim
    from .experiments import retrack_experiment, run_adc_experiment, run_points_experiment

    if level not in LEVELS:
        raise ValueError(f"unknown level {level!r}")
    scenario = sim.load_scenario(scene)
    static = static_ids(scenario)
    out = []
    first = None
    for v in variants:
        tp, cp = v.params()
        t0 = time.perf_counter()
        if first is None:
            if level == "points":
                r = run_points_experiment(scenario, seed=seed, cluster_params=cp, track_params=tp)
            else:
                r = run_adc_experiment(
                    scenario, seed=seed, cluster_params=cp, track_params=tp, frames=frames
                )
            first = r
        else:
            r = retrack_experiment(first, cluster_params=cp, track_params=tp)
        wall = time.perf_counter() - t0
        fr = np.asarray(list(r["frames"]), dtype=np.int64)
        out.append(
            {
                "scene": scene,
                "seed": int(seed),
                "variant": v.name,
                "level": level,
                "frames": int(fr.size),
                "wall_s": wall,
                **score(r["tracks"], r["truth"], fr, static, _motion_state_on(tp)),
                "motion_state": _motion_state_on(tp),
                "_runs": (r["tracks"], r["truth"], fr),
            }
        )
    chain = out[0]["wall_s"]
    for row in out:
        row["chain_wall_s"] = chain
    return out


def _run_task(task):
    return run_variants(*task)


def _pooled(rows: list[dict], scene: str) -> dict | None:
    from .. import sim
    from .defaults import POOL_OFFSET, pool_runs

    if not rows:
        return None
    tracks, truth, frames = pool_runs([r["_runs"] for r in rows])
    scen_static = static_ids(sim.load_scenario(scene))
    # pool_runs offsets run k's truth ids by k * POOL_OFFSET: the static set follows.
    static = {i + k * POOL_OFFSET for k in range(len(rows)) for i in scen_static}
    s = score(tracks, truth, frames, static, rows[0]["motion_state"])
    s.pop("ids_per_object")
    s.pop("static_as_moving_ids")
    s["seeds"] = [r["seed"] for r in rows]
    return s


def evaluate(
    scenes,
    seeds,
    variants,
    levels=("points",),
    frames: int | None = None,
    jobs: int = 1,
    progress: bool = False,
) -> dict:
    """Runs every (scene, seed, variant, level) and pools them. Returns ``{"runs": [...],
    "pooled": [...]}``: one row per run, and per (scene, level, variant) the pooled scores over
    the training seeds, the held-out seeds and all seeds (``group`` = train / held_out / all)."""
    tasks = [
        (sc, int(sd), list(variants), lv, frames if lv == "adc" else None)
        for lv in levels
        for sc in scenes
        for sd in seeds
    ]
    if jobs > 1:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            groups = list(_progress(pool.map(_run_task, tasks), progress, len(tasks)))
    else:
        groups = [_run_task(t) for t in _progress(tasks, progress, len(tasks))]
    results = [row for g in groups for row in g]
    pooled = []
    for lv in levels:
        for sc in scenes:
            for v in variants:
                rows = [
                    r for r in results if (r["scene"], r["level"], r["variant"]) == (sc, lv, v.name)
                ]
                groups = {
                    "train": [r for r in rows if r["seed"] in TRAIN_SEEDS],
                    "held_out": [r for r in rows if r["seed"] in HELD_OUT_SEEDS],
                    "all": rows,
                }
                for g, rs in groups.items():
                    p = _pooled(rs, sc)
                    if p is not None:
                        pooled.append(
                            {
                                "scene": sc,
                                "level": lv,
                                "variant": v.name,
                                "group": g,
                                "wall_s": sum(r["wall_s"] for r in rs),
                                **p,
                            }
                        )
    runs = [{k: v for k, v in r.items() if k != "_runs"} for r in results]
    return {"runs": runs, "pooled": pooled}


def _progress(it, enabled: bool, total: int):
    if not enabled:
        return it
    from tqdm import tqdm

    return tqdm(it, total=total, file=sys.stderr, leave=False, unit="run")


# ---------------------------------------------------------------------------------------------
# Tables


def _f(v, spec=".3f"):
    if v is None:
        return "n/a"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    return format(float(v), spec)


def _cells(r: dict | None) -> list[str]:
    if r is None:
        return ["", "", "", "", ""]
    return [
        _f(r["mota"]),
        _f(r["idf1"]),
        _f(r["id_switches"]),
        _f(r["max_ids"]),
        _f(r["static_as_moving"]),
    ]


def _loses(a: dict | None, b: dict | None) -> bool:
    """The first variant's IDF1 is below the baseline's."""
    if a is None or b is None or a["idf1"] is None or b["idf1"] is None:
        return False
    return a["idf1"] < b["idf1"] - 1e-9


def _seed_label(seed: int) -> str:
    if seed in TRAIN_SEEDS:
        return f"seed {seed} (train)"
    if seed in HELD_OUT_SEEDS:
        return f"seed {seed} (held out)"
    return f"seed {seed}"


_GROUP_LABEL = {"train": "pooled, train", "held_out": "pooled, held out", "all": "pooled, all"}

#: The motion acceptance lines, checked on every run (seed) of the first variant (the
#: defaults): (key, comparison, bound) per scene. Every scene also needs the first variant's
#: IDF1 >= the baseline's on every seed.
_STOP_GOALS = (
    ("id_switches", "<=", 1),
    ("idf1", ">=", 0.95),
    ("mota", ">=", 0.90),
    ("static_as_moving", "<=", 0),
)
GOALS: dict[str, tuple[tuple[str, str, float], ...]] = {
    "stop_and_go": _STOP_GOALS,
    "stop_and_go-moving": _STOP_GOALS,
    "standing_people": _STOP_GOALS,
    # One track per object: no object split over several ids, none without a track.
    "parked": (("mota", ">=", 0.95), ("max_ids", "<=", 1), ("missed_objects", "<=", 0)),
    "parked_pair": (("max_ids", "<=", 1), ("missed_objects", "<=", 0)),
}


def acceptance(result: dict, first: str = "defaults", ref: str = "baseline") -> list[dict]:
    """Every acceptance line per scene and level: ``check``, ``met`` (on every seed) and the
    ``failing`` seeds with their values."""
    runs = result["runs"]
    out = []
    keys = list(dict.fromkeys((r["scene"], r["level"]) for r in runs))
    for sc, lv in keys:
        mine = sorted(
            (r for r in runs if (r["scene"], r["level"], r["variant"]) == (sc, lv, first)),
            key=lambda r: r["seed"],
        )
        checks = []
        for key, op, bound in GOALS.get(sc, ()):
            bad = [
                (r["seed"], r[key])
                for r in mine
                if r[key] is None or not (r[key] <= bound if op == "<=" else r[key] >= bound)
            ]
            checks.append((f"{key} {op} {bound:g} per run", bad))
        theirs = {
            r["seed"]: r
            for r in runs
            if (r["scene"], r["level"], r["variant"]) == (sc, lv, ref) and ref != first
        }
        if theirs:
            bad = [(r["seed"], r["idf1"]) for r in mine if _loses(r, theirs.get(r["seed"]))]
            checks.append((f"IDF1 >= {ref}'s per run", bad))
        for check, bad in checks:
            out.append({"scene": sc, "level": lv, "check": check, "met": not bad, "failing": bad})
    return out


def format_acceptance(rows: list[dict]) -> str:
    head = [
        "## Acceptance (every seed)",
        "",
        "| scene | level | check | met | failing seeds (value) |",
    ]
    head.append("|---|---|---|---|---|")
    for r in rows:
        fails = ", ".join(f"{s} ({_f(v)})" for s, v in r["failing"])
        head.append(
            f"| {r['scene']} | {r['level']} | {r['check']} | {'yes' if r['met'] else 'no'} "
            f"| {fails} |"
        )
    return "\n".join(head)


def format_tables(result: dict, variants: list[str]) -> str:
    """Markdown: a summary (pooled IDF1 per scene, level, group and variant), then one table per
    scene and level with every seed and the pooled groups; ``<`` marks a row where the first
    variant's (the defaults') IDF1 is below the baseline's."""
    runs, pooled = result["runs"], result["pooled"]
    ref = "baseline" if "baseline" in variants else variants[-1]
    first = variants[0]
    out = []
    scenes = list(dict.fromkeys(r["scene"] for r in runs))
    levels = list(dict.fromkeys(r["level"] for r in runs))

    def pick(rows, **kw):
        for r in rows:
            if all(r.get(k) == v for k, v in kw.items()):
                return r
        return None

    head = (
        "| scene | level | "
        + " | ".join(
            f"{v} MOTA train / held out | {v} IDF1 train / held out | {v} IDsw | {v} static mov"
            for v in variants
        )
        + f" | seeds {first} IDF1 < {ref} |"
    )
    out += [
        "## Summary (pooled over seeds; IDsw and static mov: all seeds)",
        "",
        head,
        "|" + "---|" * (head.count("|") - 1),
    ]
    for lv in levels:
        for sc in scenes:
            cells, loses = [], []
            for v in variants:
                tr = pick(pooled, scene=sc, level=lv, variant=v, group="train")
                ho = pick(pooled, scene=sc, level=lv, variant=v, group="held_out")
                al = pick(pooled, scene=sc, level=lv, variant=v, group="all")
                for key in ("mota", "idf1"):
                    a = _f(tr[key]) if tr else "-"
                    b = _f(ho[key]) if ho else "-"
                    cells.append(f"{a} / {b}")
                cells.append(_f(al["id_switches"]) if al else "-")
                cells.append(_f(al["static_as_moving"]) if al else "-")
            if first != ref:
                seeds = sorted({r["seed"] for r in runs if r["scene"] == sc and r["level"] == lv})
                for sd in seeds:
                    a = pick(runs, scene=sc, level=lv, variant=first, seed=sd)
                    b = pick(runs, scene=sc, level=lv, variant=ref, seed=sd)
                    if _loses(a, b):
                        loses.append(str(sd))
            mark = ", ".join(loses) if loses else "none"
            out.append(f"| {sc} | {lv} | " + " | ".join(cells) + f" | {mark} |")
    out.append("")
    sub = ["MOTA", "IDF1", "IDsw", "max ids", "static mov"]
    for lv in levels:
        for sc in scenes:
            rows = [r for r in runs if r["scene"] == sc and r["level"] == lv]
            frames = max((r["frames"] for r in rows), default=0)
            wall = sum(r["wall_s"] for r in rows)
            chain = [r["chain_wall_s"] / max(r["frames"], 1) for r in rows if r["variant"] == first]
            ms = 1e3 * float(np.mean(chain)) if chain else 0.0
            out += [
                f"### {sc}, {lv} level ({frames} frames per run; {wall:.1f} s wall for "
                f"{len(rows)} runs, whole chain {ms:.1f} ms per frame)",
                "",
            ]
            head = "| run | " + " | ".join(f"{v} {s}" for v in variants for s in sub) + " | < |"
            out += [head, "|" + "---|" * (head.count("|") - 1)]
            for sd in sorted({r["seed"] for r in rows}):
                rs = [pick(rows, variant=v, seed=sd) for v in variants]
                a, b = pick(rows, variant=first, seed=sd), pick(rows, variant=ref, seed=sd)
                mark = "<" if first != ref and _loses(a, b) else ""
                cells = [c for r in rs for c in _cells(r)]
                out.append(f"| {_seed_label(sd)} | " + " | ".join(cells) + f" | {mark} |")
            for g in ("train", "held_out", "all"):
                rs = [pick(pooled, scene=sc, level=lv, variant=v, group=g) for v in variants]
                if all(r is None for r in rs):
                    continue
                a = pick(pooled, scene=sc, level=lv, variant=first, group=g)
                b = pick(pooled, scene=sc, level=lv, variant=ref, group=g)
                mark = "<" if first != ref and _loses(a, b) else ""
                cells = [c for r in rs for c in _cells(r)]
                out.append(f"| {_GROUP_LABEL[g]} | " + " | ".join(cells) + f" | {mark} |")
            out.append("")
    return "\n".join(out)


# ---------------------------------------------------------------------------------------------
# Command line


def build_parser() -> argparse.ArgumentParser:
    from .. import sim

    ap = argparse.ArgumentParser(
        prog="evaluate_motion",
        description=__doc__.splitlines()[0],
        epilog=f"Scenes: {', '.join(sim.names())}; groups: {', '.join(sim.GROUPS)}.",
    )
    ap.add_argument(
        "--scenes",
        nargs="+",
        metavar="NAME",
        help="scene names or groups (default: every built-in scene)",
    )
    ap.add_argument(
        "--seeds",
        type=int,
        nargs="+",
        metavar="SEED",
        help="seeds (default 1-6: 1-3 training, 4-6 held out; --quick: 1 and 4)",
    )
    ap.add_argument(
        "--level",
        choices=("points", "adc", "both"),
        default="points",
        help="points: the point simulator's plots; adc: raw-ADC cubes -> detector; both "
        "(default: points)",
    )
    ap.add_argument(
        "--frames",
        type=int,
        metavar="N",
        help=f"raw-ADC level: shorten each run to N frames (default: the whole scene; "
        f"--quick: {QUICK_ADC_FRAMES})",
    )
    ap.add_argument("--jobs", type=int, default=1, metavar="N", help="worker processes (default 1)")
    ap.add_argument(
        "--quick", action="store_true", help="seeds 1 and 4, short raw-ADC runs (a smoke test)"
    )
    ap.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="TABLE.KEY=VALUE",
        help="a further variant: the defaults with these overrides (track.KEY or cluster.KEY)",
    )
    ap.add_argument("--params", metavar="FILE", help="a further variant: a parameter file")
    ap.add_argument("--preset", metavar="NAME", help="a further variant: a shipped preset")
    ap.add_argument("--json", metavar="OUT", help="write every run and the pooled scores as JSON")
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    return ap


def _variants(args) -> list[Variant]:
    from .defaults import parse_overrides

    out = [defaults_variant(), baseline_variant()]
    if args.set:
        track, cluster = parse_overrides(args.set)
        out.append(Variant("defaults+" + ",".join(args.set), track, cluster))
    if args.params:
        out.append(file_variant(args.params))
    if args.preset:
        out.append(preset_variant(args.preset))
    for v in out:
        v.params()  # bad keys or values fail here, before any run
    return out


def main(argv=None) -> int:
    from .. import sim
    from ..errors import FmcwtrackError

    ap = build_parser()
    args = ap.parse_args(argv)
    try:
        if args.jobs < 1:
            raise FmcwtrackError(f"--jobs must be >= 1, got {args.jobs}")
        if args.frames is not None and args.frames < 1:
            raise FmcwtrackError(f"--frames must be >= 1, got {args.frames}")
        if args.seeds and any(s < 0 for s in args.seeds):
            raise FmcwtrackError("--seeds must be >= 0")
        seeds = args.seeds or ([1, 4] if args.quick else [*TRAIN_SEEDS, *HELD_OUT_SEEDS])
        scenes = []
        for n in args.scenes or sim.names():
            scenes.extend(sim.expand(n))
        scenes = list(dict.fromkeys(scenes))
        levels = LEVELS if args.level == "both" else (args.level,)
        frames = args.frames if args.frames else (QUICK_ADC_FRAMES if args.quick else None)
        variants = _variants(args)
    except FmcwtrackError as e:
        print(f"evaluate_motion: error: {e}", file=sys.stderr)
        return 2
    except SystemExit as e:  # defaults.parse_overrides: a malformed --set
        if isinstance(e.code, str):
            print(f"evaluate_motion: error: {e.code}", file=sys.stderr)
            return 2
        raise
    t0 = time.perf_counter()
    progress = not args.quiet and sys.stderr.isatty()
    result = evaluate(scenes, seeds, variants, levels, frames, args.jobs, progress)
    elapsed = time.perf_counter() - t0
    names = [v.name for v in variants]
    print(format_tables(result, names))
    accept = acceptance(result, names[0], names[1])
    print(format_acceptance(accept))
    print()
    print(
        f"{len(scenes)} scenes x {len(seeds)} seeds x {len(variants)} variants x "
        f"{len(levels)} levels in {elapsed:.1f} s wall ({args.jobs} process(es))"
    )
    if args.json:
        from ..io.atomic import atomic_write

        payload = {
            "seeds": seeds,
            "train_seeds": list(TRAIN_SEEDS),
            "held_out_seeds": list(HELD_OUT_SEEDS),
            "levels": list(levels),
            "adc_frames": frames,
            "variants": [
                {"name": v.name, "track": v.track, "cluster": v.cluster} for v in variants
            ],
            "elapsed_s": elapsed,
            "acceptance": accept,
            **result,
        }
        with atomic_write(args.json) as f:
            f.write(json.dumps(payload, indent=2, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())
