"""fmcwtrack report: the paper's three experiments and the harder scenes, at the raw-ADC level,
as a Markdown report with figures.

Every scene (the paper's, the harder ones and the motion scenes: stops, standing people,
parked objects) is simulated into raw ADC cubes, detected, clustered and tracked with the
defaults (``fmcwtrack.eval.experiments.run_adc_experiment``). Every run's detections are
clustered and tracked again with the ``baseline`` preset (standard DBSCAN, Mahalanobis GNN,
constant velocity, no extended-object rules), listed beside the defaults per scene and seed.
The ablation re-tracks the same detections with the Mahalanobis GNN associator and with the
weighted similarity minus each term in turn (the other weights renormalised), so only the
association differs.
"""

from __future__ import annotations

import dataclasses
import json
import os
import time

NAME = "report"
HELP = (
    "run experiments A, B, C, the harder and the motion scenes (raw ADC), defaults beside the "
    "baseline preset, and write a Markdown report"
)
DESCRIPTION = __doc__
ORDER = 50
#: Output arguments (fmcwtrack.commands._paths).
OUTPUTS = ()
OUTPUT_DIRS = ("out",)

ABLATION_SCENES = ("crossing", "default", "B-pedestrian-tangential", "dense")


def add_arguments(p):
    p.add_argument("-o", "--out", default="report", help="output folder (default: report)")
    p.add_argument(
        "--batch",
        metavar="RESULTS",
        help="instead of the experiments: a report across the recordings of a batch, sweep or "
        "tune results table (.parquet or .csv)",
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help="one seed per scene and 40 frames (a smoke run, minutes -> seconds)",
    )
    p.add_argument(
        "--seeds",
        type=int,
        default=None,
        metavar="N",
        help="seeds per scene of experiment B (default: the scenario's runs, 5)",
    )
    p.add_argument(
        "--frames",
        type=int,
        default=None,
        metavar="N",
        help="only the first N frames of every scene (default: all; 40 with --quick)",
    )


def _variants():
    """(name, TrackParams) of the ablation: the default, the GNN baseline, minus each term."""
    from ..track import WEIGHTS, TrackParams

    base = TrackParams()
    out = [
        ("weighted similarity (default)", base),
        (
            "Mahalanobis GNN baseline",
            dataclasses.replace(base, associator="mahalanobis_gnn"),
        ),
    ]
    for w in WEIGHTS:
        rest = sum(getattr(base, x) for x in WEIGHTS if x != w)
        if getattr(base, w) == 0.0 or rest <= 0.0:
            continue
        kw = {x: (0.0 if x == w else getattr(base, x) / rest) for x in WEIGHTS}
        # Renormalised weights must sum to 1 exactly enough for the validation.
        kw[next(x for x in WEIGHTS if x != w)] += 1.0 - sum(kw.values())
        out.append((f"without {w.removeprefix('w_')}", dataclasses.replace(base, **kw)))
    return out


def _retrack(run, params, cluster_params=None):
    """Tracks a run's detections again with other parameters; returns the metrics."""
    from ..eval.experiments import retrack_experiment

    return retrack_experiment(run, cluster_params=cluster_params, track_params=params)["metrics"]


def _baseline_table(runs) -> tuple[str, list[dict]]:
    """Markdown: per scene, the defaults' and the baseline preset's MOTA / IDF1 / ID switches
    (mean over seeds) and the seeds where the defaults' IDF1 is below the baseline's; and the
    rows (one per run) for report.json."""
    from ..eval.motion import baseline_variant

    tp, cp = baseline_variant().params()
    rows = []
    for r in runs:
        b = _retrack(r, tp, cp)
        rows.append(
            {"scenario": r["scenario"], "seed": r["seed"], "defaults": r["metrics"], "baseline": b}
        )
    table = []
    for name in dict.fromkeys(x["scenario"] for x in rows):
        rs = [x for x in rows if x["scenario"] == name]

        def mean(variant, key, rs=rs):
            vals = [x[variant][key] for x in rs if x[variant][key] is not None]
            return sum(vals) / len(vals) if vals else None

        lose = [
            str(x["seed"])
            for x in rs
            if x["defaults"]["idf1"] is not None
            and x["baseline"]["idf1"] is not None
            and x["defaults"]["idf1"] < x["baseline"]["idf1"]
        ]
        cells = [name, str(len(rs))]
        for variant in ("defaults", "baseline"):
            m, i = mean(variant, "mota"), mean(variant, "idf1")
            sw = mean(variant, "id_switches")
            cells.append(
                f"{'n/a' if m is None else f'{m:.3f}'} / {'n/a' if i is None else f'{i:.3f}'}"
                f" / {sw:.1f}"
            )
        cells.append(", ".join(lose) if lose else "none")
        table.append(cells)
    md = _md_table(
        [
            "scene",
            "seeds",
            "defaults MOTA / IDF1 / IDSW",
            "baseline MOTA / IDF1 / IDSW",
            "seeds where defaults IDF1 < baseline",
        ],
        table,
    )
    return md, rows


def _md_table(header, rows) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(lines)


def _per_object_table(a_runs) -> str:
    """Markdown table of experiment A per truth object (CME, BBOR, frames matched), pooled over
    the runs (matches weighted equally); empty when there is no A run."""
    from ..metrics import evaluate_detailed

    pooled: dict[int, dict] = {}
    for r in a_runs:
        truth = r["truth"]
        for o in evaluate_detailed(r["tracks"], truth, frames=r["frames"]).per_object:
            p = pooled.setdefault(
                o["id"], {"class": o.get("class", ""), "rows": 0, "tp": 0, "d": 0.0, "iou": 0.0}
            )
            if "size" not in p:
                t = truth[truth["id"] == o["id"]][0]
                p["size"] = f"{t['xmax'] - t['xmin']:.2f} x {t['ymax'] - t['ymin']:.2f}"
            p["rows"] += o["rows"]
            p["tp"] += o["tp"]
            if o["tp"]:
                p["d"] += o["tp"] * o["cme"]
                p["iou"] += o["tp"] * o["bbor"]
    rows = []
    for oid in sorted(pooled):
        p = pooled[oid]
        n = p["tp"]
        rows.append(
            [
                str(oid),
                p["class"],
                p["size"],
                f"{n} / {p['rows']}",
                f"{p['d'] / n:.3f}" if n else "n/a",
                f"{p['iou'] / n:.3f}" if n else "n/a",
            ]
        )
    if not rows:
        return ""
    return _md_table(
        ["id", "class", "truth box x by y (m)", "matched frames", "CME (m)", "BBOR"], rows
    )


def validate(args) -> None:
    """The numeric options, checked before any work (fmcwtrack.cli)."""
    from ..errors import FmcwtrackError

    if args.seeds is not None and not 1 <= args.seeds <= 50:
        raise FmcwtrackError(f"--seeds must be in [1, 50], got {args.seeds}")
    if args.frames is not None and not 1 <= args.frames <= 100_000:
        raise FmcwtrackError(f"--frames must be in [1, 100000], got {args.frames}")


def run(args) -> int:
    if args.batch:
        from ..scale.report import write_batch_report

        print(f"wrote {write_batch_report(args.batch, args.out)}")
        return 0
    import numpy as np

    from .. import plot, sim
    from ..errors import FmcwtrackError
    from ..eval import experiments
    from ..io.atomic import atomic_write
    from . import _progress as progress

    out = args.out
    if os.path.exists(out) and not os.path.isdir(out):
        raise FmcwtrackError(f"{out}: exists and is not a folder")
    os.makedirs(out, exist_ok=True)
    t_start = time.perf_counter()
    frames = args.frames if args.frames is not None else (40 if args.quick else None)

    jobs = []  # (scenario name, seed)
    for name in ["A", *sim.expand("B"), "C", "crossing", "dense", "default", *sim.expand("motion")]:
        scen = sim.load_scenario(name)
        seeds = list(scen.runs) if getattr(scen, "runs", None) else [scen.seed]
        if name.startswith("B-") and args.seeds is not None:
            seeds = [seeds[i % len(seeds)] + 100 * (i // len(seeds)) for i in range(args.seeds)]
        if args.quick:
            seeds = seeds[:1]
        jobs += [(name, s) for s in seeds]

    runs = []
    bar = progress.bar(args, jobs, desc="report", unit="run", leave=True)
    for name, seed in bar:
        bar.set_postfix_str(f"{name} seed {seed}")
        runs.append(experiments.run_adc_experiment(name, seed=seed, frames=frames))
    t_runs = time.perf_counter() - t_start

    # The paper's table.
    table = experiments.paper_table(runs)
    paper_md = experiments.format_paper_table(table)

    # Experiment A per object: what limits its BBOR.
    a_md = _per_object_table([r for r in runs if r["scenario"] == "A"])

    # The baseline preset beside the defaults, on the same detections.
    base_md, base_rows = _baseline_table(runs)

    # Ablation on the same detections.
    variants = _variants()
    abl_runs = [r for r in runs if r["scenario"] in ABLATION_SCENES]
    seen, abl_first = set(), []
    for r in abl_runs:  # one run (the first seed) per scene keeps it quick
        if r["scenario"] not in seen:
            seen.add(r["scenario"])
            abl_first.append(r)
    ablation = {}
    for vname, params in variants:
        ablation[vname] = {r["scenario"]: _retrack(r, params) for r in abl_first}
    abl_rows = []
    for vname, per_scene in ablation.items():
        cells = [vname]
        for r in abl_first:
            m = per_scene[r["scenario"]]
            cells.append(f"{m['idf1']:.3f} / {m['mota']:.3f} / {m['id_switches']}")
        abl_rows.append(cells)
    abl_md = _md_table(
        ["association", *[f"{r['scenario']} IDF1 / MOTA / IDSW" for r in abl_first]], abl_rows
    )

    # Figures.
    figs = {}
    show = next((r for r in runs if r["scenario"] == "crossing"), runs[0])
    figs["bev"] = plot.bev_png(
        os.path.join(out, "bev_crossing.png"),
        show["detections"],
        show["tracks"],
        show["truth"],
        title="crossing: detections, tracks and truth (raw-ADC chain)",
    )
    c_run = next((r for r in runs if r["scenario"] == "C"), None)
    if c_run is not None:
        figs["bev_c"] = plot.bev_png(
            os.path.join(out, "bev_C_world.png"),
            None,
            c_run["tracks"],
            c_run["truth"],
            world=True,
            title="C: tracks and truth in the world frame",
        )
    figs["gif"] = plot.animate_bev(
        os.path.join(out, "crossing.gif"),
        show["detections"],
        show["tracks"],
        show["truth"],
        step=4,
        title="crossing",
    )
    # A range-Doppler map of one frame of the default scene, with its CFAR detections.
    from ..detect import Detector
    from ..sim.adc import synthesize_cube

    res = sim.simulate_points(sim.load_scenario("default"))
    k = res.num_frames // 2
    sc = res.frame_scatterers(k)
    cube = synthesize_cube(
        res.scenario.radar,
        {f: sc[f] for f in ("range", "velocity", "azimuth", "amplitude")},
        res.adc_noise_std,
        np.random.default_rng(1),
    )
    det = Detector(res.scenario.radar)
    d = det.process(cube)
    figs["rd"] = plot.range_doppler_png(
        os.path.join(out, "range_doppler.png"),
        det.range_doppler_map(),
        res.scenario.radar,
        d,
        title=f"default scene, frame {k}",
        max_range_m=35.0,
    )
    bars = {
        f"{t['class']} {t['direction']}".strip(): {
            "f1": t["f1"] or 0.0,
            "mota": t["mota"] or 0.0,
            "idf1": t["idf1"] or 0.0,
            "bbor": t["bbor"] or 0.0,
        }
        for t in table
    }
    figs["bars"] = plot.metric_bars(
        os.path.join(out, "metrics.png"),
        bars,
        title="raw-ADC chain: metrics per scene (mean over seeds)",
    )
    abl_bars = {v: {f"{s} idf1": m["idf1"] for s, m in per.items()} for v, per in ablation.items()}
    figs["ablation"] = plot.metric_bars(
        os.path.join(out, "ablation.png"),
        abl_bars,
        metrics=tuple(f"{r['scenario']} idf1" for r in abl_first),
        title="ablation: IDF1",
    )

    elapsed = time.perf_counter() - t_start
    per_frame = np.mean([r["timings"]["per_frame_ms"] for r in runs])
    md = [
        "# fmcwtrack report",
        "",
        f"{len(runs)} runs ({'1 seed per scene' if args.quick else 'all seeds'}, "
        f"{f'first {frames} frames' if frames else 'all frames'}), "
        f"raw-ADC level, default parameters; {elapsed:.0f} s on this machine "
        f"(chain: {per_frame:.1f} ms per frame, synthesis included).",
        "",
        "## The paper's table",
        "",
        "Experiment B rows score the moving target (moving tracks against moving truth); the other "
        "rows score every object. Gate 2 m. The paper gives per-class figures only as a chart "
        "(its Fig. 5).",
        "",
        paper_md,
        "",
        "![metrics](metrics.png)",
        "",
        *(
            [
                "## Experiment A per object",
                "",
                "CME and BBOR of each object over its matches (the CLEAR-MOT matching behind "
                "every metric), pooled over the seeds. The truth "
                "box is the object's full footprint; a box estimated from plots is limited by "
                "the range bin (0.12 m) and, across the line of sight, by the azimuth accuracy "
                "(about r x 0.03 rad, 0.6 m at 20 m), which is why a 0.15 m post cannot score a "
                "high IoU.",
                "",
                a_md,
                "",
            ]
            if a_md
            else []
        ),
        "## Defaults and the baseline preset",
        "",
        "Every run's detections clustered and tracked again with the `baseline` preset "
        "(standard DBSCAN eps 1.5 m / MinPts 2, Mahalanobis GNN, constant velocity, no "
        "extended-object rules); means over the seeds, every object scored (gate 2 m).",
        "",
        base_md,
        "",
        "## Ablation: the association",
        "",
        "The same detections re-tracked; only the association changes.",
        "",
        abl_md,
        "",
        "![ablation](ablation.png)",
        "",
        "## Figures",
        "",
        "![bird's-eye view](bev_crossing.png)",
        "",
        "![range-Doppler](range_doppler.png)",
        "",
        *(["![C in the world frame](bev_C_world.png)", ""] if "bev_c" in figs else []),
        "![animation](crossing.gif)",
        "",
    ]
    with atomic_write(os.path.join(out, "report.md")) as f:
        f.write("\n".join(md))
    summary = {
        "paper_table": table,
        "experiment_a_per_object": a_md,
        "ablation": ablation,
        "baseline": base_rows,
        "runs": [
            {
                "scenario": r["scenario"],
                "seed": r["seed"],
                "metrics": r["metrics"],
                "metrics_moving": r["metrics_moving"],
                "timings": r["timings"],
            }
            for r in runs
        ],
        "elapsed_s": elapsed,
    }
    with atomic_write(os.path.join(out, "report.json")) as f:
        json.dump(summary, f, indent=2, default=float)
    print(paper_md)
    print()
    print(base_md)
    print()
    print(abl_md)
    print(
        f"\nfmcwtrack report: {len(runs)} runs in {t_runs:.0f} s, total {elapsed:.0f} s -> "
        f"{out}/report.md"
    )
    return 0
