"""The paper's experiments, run end to end: scenario -> (raw-ADC cubes -> detector | point
simulator) -> clustering + tracking -> metrics.

``run_adc_experiment`` synthesises one cube per frame (never holding more than one in memory),
runs ``fmcwtrack.Detector`` on it, converts the detections to the CSV schema with the SNR as
amplitude, steps ``fmcwtrack.Tracker`` (clustering inside) and scores the confirmed and
coasting tracks with ``fmcwtrack.metrics.evaluate``. ``run_points_experiment`` does the same
from the point-level simulator. ``paper_table`` lays the results out as the paper's table
(CME, BBOR and F1 per class x direction) beside the figures the paper gives.
"""

from __future__ import annotations

import dataclasses
import math
import time as _time
from typing import Any

import numpy as np

__all__ = [
    "PAPER_FIGURES",
    "format_paper_table",
    "paper_table",
    "radar_moves",
    "retrack_experiment",
    "run_adc_experiment",
    "run_points_experiment",
]

#: The paper's own numbers (Section IV). Experiment A: "an average CME of 0.193 m, and an
#: average BBOR of 78.8 %". Experiment B's per-class, per-direction values exist only as the bar
#: chart of the paper's Fig. 5, which we do not have: they are None here, never guessed.
PAPER_FIGURES: dict[tuple[str, str], dict[str, float | None]] = {
    ("A", "static"): {"cme": 0.193, "bbor": 0.788, "f1": None},
}


def _scenario(scenario):
    from .. import sim

    if isinstance(scenario, sim.Scenario):
        return scenario
    return sim.load_scenario(scenario)


def _track_params(track_params, associator):
    from ..track import TrackParams

    tp = track_params if track_params is not None else TrackParams()
    if isinstance(tp, dict):
        tp = TrackParams.from_mapping(tp)
    if associator is not None:
        tp = dataclasses.replace(tp, associator=associator)
    return tp


def _cluster_params(cluster_params):
    from ..cluster import ClusterParams

    if cluster_params is None or isinstance(cluster_params, ClusterParams):
        return cluster_params
    return ClusterParams.from_mapping(cluster_params)


def _progress(it, enabled: bool, desc: str, total: int):
    if not enabled:
        return it
    import sys

    from tqdm import tqdm

    return tqdm(it, desc=desc, total=total, file=sys.stderr, leave=False, unit="frame")


def _empty(dtype) -> np.ndarray:
    return np.zeros(0, dtype)


def _concat(parts: list, dtype) -> np.ndarray:
    return np.concatenate(parts) if parts else _empty(dtype)


def _evaluate_all(tracks, truth, frames) -> tuple[dict, dict]:
    from .. import metrics

    m = metrics.evaluate(tracks, truth, frames=frames)
    if np.any(truth["moving"] == 1):
        mm = metrics.evaluate(tracks, truth, moving_only=True, frames=frames)
    else:
        mm = None
    return m, mm


def radar_moves(ego) -> bool:
    """Whether a run's ego rows (EGO_DTYPE) say the radar moves: only then is the ego motion
    given to the tracker (a static radar stays on the plain tracker path)."""
    return ego.size > 0 and bool(
        np.any(ego["vx"] != 0.0) or np.any(ego["vy"] != 0.0) or np.any(ego["yaw_rate"] != 0.0)
    )


def _track_frames(tracker, frames, result, timings):
    """Steps the tracker over (frame, time, detections) and collects the tracks. The ego motion
    is passed only when the radar moves (scenario C): a static radar stays on the plain tracker
    path (with ego motion given, the tracker runs its ego-motion pipeline, docs/ego.md)."""
    ego = result.ego
    moving = radar_moves(ego)
    parts = []
    for k, t, dets in frames:
        t0 = _time.perf_counter()
        tr = tracker.step(dets, t, ego=ego[k] if moving and k < len(ego) else None, frame=k)
        timings["track_s"] += _time.perf_counter() - t0
        parts.append(tr)
    return parts


def _result_dict(scen, seed, level, detections, tracks, result, timings, extra) -> dict:
    from ..io.schema import TRACKS_DTYPE

    tracks = _concat(tracks, TRACKS_DTYPE)
    t0 = _time.perf_counter()
    frames = range(result.num_frames)  # every frame of the run, with or without truth
    m, mm = _evaluate_all(tracks, result.truth, frames)
    timings["evaluate_s"] = _time.perf_counter() - t0
    n = max(result.num_frames, 1)
    timings["frames"] = result.num_frames
    chain = timings.get("synthesize_s", 0.0) + timings.get("detect_s", 0.0) + timings["track_s"]
    timings["per_frame_ms"] = 1e3 * chain / n
    out = {
        "scenario": scen.name,
        "seed": seed,
        "level": level,
        "detections": detections,
        "tracks": tracks,
        "truth": result.truth,
        "ego": result.ego,
        "frames": frames,
        "metrics": m,
        "metrics_moving": mm,
        "timings": timings,
        "detections_per_frame": detections.size / n,
    }
    out.update(extra)
    return out


def run_adc_experiment(
    scenario,
    seed: int | None = None,
    detect_params=None,
    cluster_params=None,
    track_params=None,
    associator: str | None = None,
    progress: bool = False,
    frames: int | None = None,
) -> dict[str, Any]:
    """Runs one scenario through the whole raw-ADC chain.

    ``scenario``: a built-in name, a TOML path or a ``sim.Scenario``; ``seed`` overrides its
    seed; ``frames`` (optional) shortens the run. ``detect_params`` (``DetectParams`` or dict),
    ``cluster_params`` (``ClusterParams`` or dict), ``track_params`` (``TrackParams`` or dict):
    None means the library defaults. ``associator`` overrides ``track_params.associator``.

    Returns a dict: ``scenario`` (name), ``seed``, ``level`` ("adc"), ``detections``
    (DETECTIONS_DTYPE, amplitude = SNR dB), ``tracks`` (TRACKS_DTYPE, confirmed and coasting),
    ``truth``, ``ego``, ``metrics`` (the 10 keys of ``metrics.evaluate``, all objects),
    ``metrics_moving`` (moving tracks vs moving truth, None when nothing moves), ``timings``
    (seconds per stage: simulate_s, synthesize_s, detect_s, track_s, evaluate_s; frames;
    per_frame_ms = synthesis + detection + tracking per frame), ``detections_per_frame`` and
    ``detect_stats`` (mean CFAR hits, pooled peaks and detections per frame, overflow frames).
    """
    from .. import sim
    from ..detect import Detector, to_detections_schema
    from ..io.schema import DETECTIONS_DTYPE
    from ..sim.adc import synthesize_cube
    from ..track import Tracker

    scen = _scenario(scenario)
    if frames is not None:
        scen = scen.with_(frames=int(frames))
    timings = {"simulate_s": 0.0, "synthesize_s": 0.0, "detect_s": 0.0, "track_s": 0.0}
    t0 = _time.perf_counter()
    result = sim.simulate_points(scen, seed=seed)
    timings["simulate_s"] = _time.perf_counter() - t0
    seed = result.seed
    cfg = scen.radar
    detector = Detector(cfg, detect_params)
    tracker = Tracker(_track_params(track_params, associator), _cluster_params(cluster_params))
    rng = np.random.default_rng(result.seed + 0x5EED)  # as sim.adc_cubes / `simulate --level adc`
    period = float(cfg.frame_period_s)
    det_parts: list[np.ndarray] = []
    stats_sum = {"cfar_hits": 0, "peaks": 0, "detections": 0, "overflow_frames": 0}

    def frames_iter():
        for k in _progress(range(result.num_frames), progress, scen.name, result.num_frames):
            ts = _time.perf_counter()
            sc = result.frame_scatterers(k)
            sc = {f: sc[f] for f in ("range", "velocity", "azimuth", "amplitude")}
            cube = synthesize_cube(cfg, sc, result.adc_noise_std, rng)
            td = _time.perf_counter()
            timings["synthesize_s"] += td - ts
            d = detector.process(cube)
            st = detector.stats
            rows = to_detections_schema(d, k, k * period, amplitude="snr")
            timings["detect_s"] += _time.perf_counter() - td
            stats_sum["cfar_hits"] += int(st["cfar_hits"])
            stats_sum["peaks"] += int(st["peaks"])
            stats_sum["detections"] += int(st["detections"])
            stats_sum["overflow_frames"] += int(bool(st["overflow"]))
            det_parts.append(rows)
            yield k, k * period, rows

    tracks = _track_frames(tracker, frames_iter(), result, timings)
    n = max(result.num_frames, 1)
    detect_stats = {
        "cfar_hits_per_frame": stats_sum["cfar_hits"] / n,
        "peaks_per_frame": stats_sum["peaks"] / n,
        "detections_per_frame": stats_sum["detections"] / n,
        "overflow_frames": stats_sum["overflow_frames"],
    }
    detections = _concat(det_parts, DETECTIONS_DTYPE)
    return _result_dict(
        scen, seed, "adc", detections, tracks, result, timings, {"detect_stats": detect_stats}
    )


def run_points_experiment(
    scenario,
    seed: int | None = None,
    cluster_params=None,
    track_params=None,
    associator: str | None = None,
    progress: bool = False,
    frames: int | None = None,
) -> dict[str, Any]:
    """The same as :func:`run_adc_experiment` from the point-level simulator (its detections
    go straight to the tracker). Same keys, ``level`` = "points", no ``detect_stats``."""
    from .. import sim
    from ..track import Tracker

    scen = _scenario(scenario)
    if frames is not None:
        scen = scen.with_(frames=int(frames))
    timings = {"simulate_s": 0.0, "track_s": 0.0}
    t0 = _time.perf_counter()
    result = sim.simulate_points(scen, seed=seed)
    timings["simulate_s"] = _time.perf_counter() - t0
    tracker = Tracker(_track_params(track_params, associator), _cluster_params(cluster_params))
    period = float(scen.radar.frame_period_s)

    def frames_iter():
        for k in _progress(range(result.num_frames), progress, scen.name, result.num_frames):
            yield k, k * period, result.frame_detections(k)

    tracks = _track_frames(tracker, frames_iter(), result, timings)
    return _result_dict(scen, result.seed, "points", result.detections, tracks, result, timings, {})


def retrack_experiment(run, cluster_params=None, track_params=None, associator=None):
    """A result of :func:`run_adc_experiment` or :func:`run_points_experiment` tracked again
    from its own detections with other clustering / tracking parameters (every frame stepped,
    the ego motion passed as in the run): the same keys, with new ``tracks``, ``metrics``,
    ``metrics_moving`` and ``timings`` (``track_s``, ``evaluate_s``). Equal to running the
    experiment with those parameters, without simulating and detecting again."""
    from types import SimpleNamespace

    from ..track import Tracker

    det = run["detections"]
    frames = run["frames"]
    result = SimpleNamespace(truth=run["truth"], ego=run["ego"], num_frames=len(frames))
    tracker = Tracker(_track_params(track_params, associator), _cluster_params(cluster_params))
    period = float(run["ego"]["time"][1] - run["ego"]["time"][0]) if len(run["ego"]) > 1 else 0.0
    lo = np.searchsorted(det["frame"], np.asarray(frames), side="left")
    hi = np.searchsorted(det["frame"], np.asarray(frames), side="right")

    def frames_iter():
        for k, a, b in zip(frames, lo, hi, strict=True):
            yield int(k), int(k) * period, det[a:b]

    timings = {"track_s": 0.0}
    tracks = _track_frames(tracker, frames_iter(), result, timings)
    extra = {k: v for k, v in run.items() if k not in _RESULT_KEYS}
    scen = SimpleNamespace(name=run["scenario"])
    return _result_dict(scen, run["seed"], run["level"], det, tracks, result, timings, extra)


_RESULT_KEYS = (
    "scenario",
    "seed",
    "level",
    "detections",
    "tracks",
    "truth",
    "ego",
    "frames",
    "metrics",
    "metrics_moving",
    "timings",
    "detections_per_frame",
)


# ---------------------------------------------------------------------------------------------
# The paper's table


def _row_key(name: str) -> tuple[str, str]:
    """(class, direction) of a scenario name: B-sedan-radial -> (sedan, radial); A -> (A,
    static); others -> (name, "")."""
    if name.startswith("B-"):
        parts = name.split("-")
        if len(parts) == 3:
            return parts[1], parts[2]
    if name == "A":
        return "A", "static"
    return name, ""


def _mean(vals):
    vals = [v for v in vals if v is not None and not (isinstance(v, float) and math.isnan(v))]
    return float(np.mean(vals)) if vals else None


def paper_table(results) -> list[dict[str, Any]]:
    """One row per (class, direction) over a list of ``run_*_experiment`` results (several seeds
    of a scenario are averaged): ``class``, ``direction``, ``runs``, ``cme``, ``bbor``, ``f1``
    (ours; mean over runs), ``f1_min`` (worst run), ``mota``, ``idf1``, and ``paper_cme``,
    ``paper_bbor``, ``paper_f1`` (the paper's figure, None where the paper gives none).

    Experiment B rows (``B-<class>-<direction>``) score the *moving* target only
    (``metrics_moving``: moving tracks vs moving truth), as the paper scores the mover and not the
    clutter; every other scenario scores all objects (``metrics``)."""
    groups: dict[tuple[str, str], list[dict]] = {}
    for r in results:
        groups.setdefault(_row_key(r["scenario"]), []).append(r)
    rows = []
    for key, rs in groups.items():
        ms = []
        for r in rs:
            m = r["metrics_moving"] if key[1] in ("radial", "tangential") else r["metrics"]
            ms.append(m if m is not None else r["metrics"])
        paper = PAPER_FIGURES.get(key, {"cme": None, "bbor": None, "f1": None})
        f1s = [m["f1"] for m in ms]
        rows.append(
            {
                "class": key[0],
                "direction": key[1],
                "level": rs[0]["level"],
                "runs": len(rs),
                "cme": _mean([m["cme"] for m in ms]),
                "bbor": _mean([m["bbor"] for m in ms]),
                "f1": _mean(f1s),
                "f1_min": min(f1s),
                "mota": _mean([m["mota"] for m in ms]),
                "idf1": _mean([m["idf1"] for m in ms]),
                "paper_cme": paper["cme"],
                "paper_bbor": paper["bbor"],
                "paper_f1": paper["f1"],
            }
        )
    return rows


def _f(v, fmt="{:.3f}"):
    return "n/a" if v is None else fmt.format(v)


def format_paper_table(rows) -> str:
    """The rows of :func:`paper_table` as a Markdown table. The paper's experiment-B figures are
    only in its Fig. 5 (not available to us): shown as "Fig. 5 only"."""
    head = (
        "| class | direction | runs | CME (m) | BBOR | F1 (mean / min) | MOTA | IDF1 "
        "| paper CME | paper BBOR | paper F1 |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n"
    )
    lines = []
    for r in rows:
        b = r["direction"] in ("radial", "tangential")
        missing = "Fig. 5 only" if b else "n/a"
        lines.append(
            f"| {r['class']} | {r['direction']} | {r['runs']} | {_f(r['cme'])} | {_f(r['bbor'])} "
            f"| {_f(r['f1'])} / {_f(r['f1_min'])} | {_f(r['mota'])} | {_f(r['idf1'])} "
            f"| {_f(r['paper_cme']) if r['paper_cme'] is not None else missing} "
            f"| {_f(r['paper_bbor']) if r['paper_bbor'] is not None else missing} "
            f"| {_f(r['paper_f1']) if r['paper_f1'] is not None else missing} |"
        )
    return head + "\n".join(lines) + "\n"
