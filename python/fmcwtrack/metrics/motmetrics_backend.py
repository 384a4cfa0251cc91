"""CLEAR-MOT and IDF1 through py-motmetrics, for ``evaluate(..., mot_backend="motmetrics")`` and
as the reference our own implementation is tested against. Same inputs, gate and distance
(Euclidean centre distance, pairs beyond the gate forbidden) as ``metrics.evaluate``."""

from __future__ import annotations

import numpy as np

from ..errors import FmcwtrackError
from .matching import frame_slices, pairwise_distance


def clear_mot_motmetrics(gt_frames, gt_ids, gt_xy, tr_frames, tr_ids, tr_xy, frames, gate) -> dict:
    """MOTA, MOTP, IDF1 and ID switches from py-motmetrics. Frame arrays must be sorted."""
    try:
        import motmetrics as mm
    except ImportError:
        raise FmcwtrackError(
            "mot_backend='motmetrics' needs py-motmetrics (pip install motmetrics)"
        ) from None
    acc = mm.MOTAccumulator(auto_id=False)
    g_lo, g_hi = frame_slices(gt_frames, frames)
    t_lo, t_hi = frame_slices(tr_frames, frames)
    for f, frame in enumerate(frames):
        gs, ts = slice(g_lo[f], g_hi[f]), slice(t_lo[f], t_hi[f])
        d = pairwise_distance(gt_xy[gs], tr_xy[ts])
        d[d > gate] = np.nan
        acc.update(gt_ids[gs].tolist(), tr_ids[ts].tolist(), d, frameid=int(frame))
    s = mm.metrics.create().compute(
        acc, metrics=["mota", "motp", "idf1", "num_switches", "num_objects"], name="run"
    )
    motp = float(s["motp"].iloc[0])
    return {
        "mota": float(s["mota"].iloc[0]) if int(s["num_objects"].iloc[0]) else 0.0,
        "motp": None if np.isnan(motp) else motp,
        "idf1": float(np.nan_to_num(s["idf1"].iloc[0])),
        "id_switches": int(s["num_switches"].iloc[0]),
    }
