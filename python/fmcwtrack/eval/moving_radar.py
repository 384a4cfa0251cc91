"""Evaluation of tracking from a moving radar on the simulator (docs/ego.md): a simulated run
tracked frame by frame with the ego-motion stage, and the acceptance numbers against its truth.
"""

from __future__ import annotations

from collections import Counter, defaultdict

import numpy as np

from ..ego import EgoParams, align_ego
from ..io.csv import frames_of
from ..track import Tracker


def track_simulated_run(run, ego_params: EgoParams | None = None, *, use_ego: bool = True):
    """Tracks a simulated run (``fmcwtrack.sim.simulate_points``) frame by frame with
    ``Tracker(ego_params=...)``, giving it the run's ego motion when ``use_ego`` (else the
    pipeline estimates it from the radar when ``ego_params.estimate_from_radar``). Returns
    ``(rows, lasts)``: per frame the tracker's output rows and a copy of ``Tracker.last``."""
    tr = Tracker(ego_params=ego_params if ego_params is not None else EgoParams())
    ego = align_ego(run.ego, run.detections)
    rows, lasts = [], []
    for k, (frame, time, det) in enumerate(frames_of(run.detections)):
        e = (ego["vx"][k], ego["vy"][k], ego["yaw_rate"][k]) if use_ego else None
        rows.append(tr.step(det, time, ego=e, frame=frame))
        lasts.append(dict(tr.last))
    return rows, lasts


def moving_radar_scores(run, rows, lasts) -> dict[str, float]:
    """The acceptance numbers of a moving radar (docs/ego.md) for one tracked simulated run,
    against the simulator's truth (``run.truth``, ``run.detection_source``):

    - ``static_plots_static`` / ``moving_plots_moving`` (and ``<class>_plots_moving`` per
      mover): per-plot rates of the two-stage classification (``Tracker.last["plot_moving"]``);
      the same with the suffix ``_doppler`` for eq. (12) alone (``plot_moving_doppler``);
    - ``static_objects_as_moving_tracks``: tracks reported moving at least once whose object is
      static; a track's object is the one contributing most of its clusters' plots over its life;
    - ``<class>_world_error_m``: mean distance of the mover's tracks (world_x, world_y) to its
      true world position, over ``<class>_track_rows`` rows;
    - ``ego_error_median_mps``: median over frames of |ego used - ego true|.
    """

    truth, src = run.truth, run.detection_source
    cls = dict(zip(truth["id"].tolist(), truth["class"].tolist(), strict=False))
    moving_ids = sorted(set(truth["id"][truth["moving"] == 1].tolist()))
    static_ids = sorted(set(cls) - set(moving_ids))
    masks = {
        key: np.concatenate([np.asarray(last[key], bool) for last in lasts])
        for key in ("plot_moving", "plot_moving_doppler")
    }
    owner = defaultdict(Counter)
    start = 0
    for (_, _, det), last in zip(frames_of(run.detections), lasts, strict=True):
        s = src[start : start + det.size]
        for tid, c in zip(last["id"].tolist(), last["cluster"].tolist(), strict=True):
            if c >= 0:
                owner[tid][int(np.bincount(s[last["labels"] == c]).argmax())] += 1
        start += det.size
    obj = {t: c.most_common(1)[0][0] for t, c in owner.items()}
    tracks = np.concatenate(rows)
    bad = {
        int(t)
        for t, m in zip(tracks["track_id"], tracks["moving"], strict=True)
        if m and obj.get(int(t)) in static_ids
    }
    is_static, is_moving = np.isin(src, static_ids), np.isin(src, moving_ids)
    out: dict[str, float] = {}
    for key, suffix in (("plot_moving", ""), ("plot_moving_doppler", "_doppler")):
        pm = masks[key]
        out["static_plots_static" + suffix] = float((~pm[is_static]).mean())
        out["moving_plots_moving" + suffix] = float(pm[is_moving].mean())
        for i in moving_ids:
            out[f"{cls[i]}_plots_moving{suffix}"] = float(pm[src == i].mean())
    out["static_objects_as_moving_tracks"] = len(bad)
    track_obj = np.array([obj.get(int(t), -1) for t in tracks["track_id"]])
    for i in moving_ids:
        t = truth[truth["id"] == i]
        sel = tracks[track_obj == i]
        idx = np.searchsorted(t["frame"], sel["frame"])
        ok = (idx < t.size) & (t["frame"][np.minimum(idx, t.size - 1)] == sel["frame"])
        tt = t[idx[ok]]
        err = np.hypot(tt["world_x"] - sel["world_x"][ok], tt["world_y"] - sel["world_y"][ok])
        out[f"{cls[i]}_world_error_m"] = float(err.mean()) if err.size else float("nan")
        out[f"{cls[i]}_track_rows"] = int(err.size)
    ego = align_ego(run.ego, run.detections)
    est = np.array([(s["ego"]["vx"], s["ego"]["vy"]) for s in lasts])
    out["ego_error_median_mps"] = float(
        np.median(np.hypot(est[:, 0] - ego["vx"], est[:, 1] - ego["vy"]))
    )
    return out
