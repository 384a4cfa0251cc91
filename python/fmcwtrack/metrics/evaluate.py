"""Tracks vs truth: the paper's CME, BBOR and F1, CLEAR-MOT, IDF1 and GOSPA in one pass.

Definitions (docs/metrics.md has the full text):

- Frames evaluated: every frame of the run. By default the run is every frame from the first to
  the last frame that appears in the truth or in the tracks (any status); ``frames=`` gives it
  explicitly (a ``range`` or the frame numbers, e.g. every frame of the detections file), and
  rows outside it are ignored. A frame without truth rows still counts its tracks as false
  positives; empty truth is valid (every counted track row is a false positive). Only
  ``confirmed`` and ``coasting`` tracks count.
- Distance: Euclidean distance between centres (radar frame ``x, y``; with ``world`` the world
  frame ``world_x, world_y``). A pair can match only when the distance is <= ``gate`` (2 m).
- Matching: one per frame, CLEAR-MOT's (py-motmetrics' rule): keep last frame's pairs that are
  still within the gate, then the optimal assignment for the rest (the most pairs within the
  gate, then the least total distance; ``scipy.optimize.linear_sum_assignment``). TP = matched
  pairs, FP = unmatched counted tracks, FN = unmatched truth. Every count-based metric below
  uses these matches.
- MOTA = 1 - (FN + FP + IDSW) / #truth (None without truth rows); MOTP = mean distance of the
  matched pairs in metres (lower is better); an ID switch is a truth object matched to a
  different track than it last was.
- Precision = TP / #track rows, recall = TP / #truth rows, F1 = 2 TP / (#truth + #track rows).
- CME (eq. 11): the mean centre distance over the TP pairs (equal to MOTP); BBOR (eq. 12): the
  mean IoU of their axis-aligned boxes (with ``world``, each box is moved with its centre into
  the world frame). Both pooled over all TP pairs of all frames.
- IDF1 = 2 IDTP / (#truth + #track rows), IDTP from the best one-to-one truth-id to track-id
  assignment counting frames in which the pair is within the gate (py-motmetrics' definition).
- GOSPA: the per-frame GOSPA (c = gate unless given, p = 2, alpha = 2) averaged over all the
  evaluated frames (a frame with neither truth nor tracks contributes 0).

Undefined values (MOTA without truth; CME, BBOR and MOTP without any match) are None (JSON
null). Precision, recall and F1 with an empty denominator are 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import FmcwtrackError
from .gospa import gospa_frame
from .matching import (
    clear_mot_step,
    frame_slices,
    linear_sum_assignment,
    pairwise_distance,
)

#: The metric keys, in table and JSON order.
METRIC_KEYS = (
    "mota",
    "motp",
    "idf1",
    "id_switches",
    "precision",
    "recall",
    "f1",
    "cme",
    "bbor",
    "gospa",
)
COUNTED_STATUSES = ("confirmed", "coasting")
MATCH_DTYPE = np.dtype([("frame", np.int64), ("id", np.int64), ("track_id", np.int64)])


@dataclass
class Evaluation:
    metrics: dict
    counts: dict = field(default_factory=dict)
    #: One dict per truth object (by id): ``id``, ``class`` (if the truth has it), ``rows``
    #: (frames it is present), ``tp`` (frames it is matched), ``cme`` and
    #: ``bbor`` over those matches (None when never matched). CME and BBOR above are the
    #: tp-weighted means of these.
    per_object: list = field(default_factory=list)
    #: The CLEAR-MOT matches, one row per matched pair: ``frame``, truth ``id``, ``track_id``
    #: (MATCH_DTYPE, sorted by frame).
    matches: np.ndarray = field(default_factory=lambda: np.zeros(0, MATCH_DTYPE))


def _boxes(a, world: bool) -> np.ndarray:
    b = np.stack([a["xmin"], a["xmax"], a["ymin"], a["ymax"]], axis=1).astype(float)
    if world:
        dx = a["world_x"] - a["x"]
        dy = a["world_y"] - a["y"]
        b += np.stack([dx, dx, dy, dy], axis=1)
    return b


def box_iou(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """IoU of paired axis-aligned boxes (N, 4) as (xmin, xmax, ymin, ymax)."""
    iw = np.clip(np.minimum(a[:, 1], b[:, 1]) - np.maximum(a[:, 0], b[:, 0]), 0, None)
    ih = np.clip(np.minimum(a[:, 3], b[:, 3]) - np.maximum(a[:, 2], b[:, 2]), 0, None)
    inter = iw * ih
    area_a = np.clip(a[:, 1] - a[:, 0], 0, None) * np.clip(a[:, 3] - a[:, 2], 0, None)
    area_b = np.clip(b[:, 1] - b[:, 0], 0, None) * np.clip(b[:, 3] - b[:, 2], 0, None)
    union = area_a + area_b - inter
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(union > 0, inter / union, 0.0)


def _sorted_by_frame(a, key):
    """Rows by frame, then by id: matching ties then resolve the same whatever the row order."""
    return a[np.lexsort((a[key], a["frame"]))]


def _ratio(num, den):
    return float(num) / float(den) if den > 0 else 0.0


def _frame_set(frames, tracks, truth):
    """The evaluated frames as (``inside``: a function frame numbers -> bool mask, ``count``)."""
    if frames is None:
        both = np.concatenate(
            [np.asarray(truth["frame"], np.int64), np.asarray(tracks["frame"], np.int64)]
        )
        if both.size == 0:
            raise FmcwtrackError(
                "no frames to evaluate: truth and tracks are both empty (give frames=)"
            )
        frames = range(int(both.min()), int(both.max()) + 1)
    if isinstance(frames, range):
        if len(frames) == 0:
            raise FmcwtrackError(f"frames: {frames} is empty")
        r = frames

        def inside(f):
            f = np.asarray(f, np.int64)
            ok = (f >= r.start) & (f < r.stop) if r.step > 0 else (f <= r.start) & (f > r.stop)
            return ok & ((f - r.start) % r.step == 0)

        return inside, len(r)
    wanted = np.asarray(frames)
    if wanted.dtype.kind not in "iu":
        raise FmcwtrackError(f"frames: expected a range or integer frame numbers, got {frames!r}")
    wanted = np.unique(wanted.astype(np.int64))
    if wanted.size == 0:
        raise FmcwtrackError("frames: no frame given")
    return (lambda f: np.isin(np.asarray(f, np.int64), wanted)), int(wanted.size)


def select(tracks: np.ndarray, truth: np.ndarray, moving_only: bool = False, frames=None):
    """The rows that count: confirmed/coasting tracks (moving ones with ``moving_only``) and
    truth (moving only with ``moving_only``) in the evaluated frames; plus the sorted frames
    that have such rows and the number of evaluated frames (see the module docstring)."""
    if frames is None and len(truth) and len(tracks):
        shared = np.intersect1d(np.unique(truth["frame"]), np.unique(tracks["frame"]))
        if len(shared) == 0:
            raise FmcwtrackError(
                f"tracks (frames {int(tracks['frame'].min())}..{int(tracks['frame'].max())}) and "
                f"truth (frames {int(truth['frame'].min())}..{int(truth['frame'].max())}) share "
                "no frames"
            )
    inside, n_frames = _frame_set(frames, tracks, truth)
    status = (
        np.char.strip(np.asarray(tracks["status"]).astype(str)) if len(tracks) else np.zeros(0, str)
    )
    keep = np.isin(status, COUNTED_STATUSES) & inside(tracks["frame"])
    truth = truth[inside(truth["frame"])]
    if moving_only:
        keep &= tracks["moving"] != 0
        truth = truth[truth["moving"] != 0]
    trk, gt = _sorted_by_frame(tracks[keep], "track_id"), _sorted_by_frame(truth, "id")
    with_rows = np.union1d(gt["frame"].astype(np.int64), trk["frame"].astype(np.int64))
    return trk, gt, with_rows, n_frames


def evaluate_detailed(
    tracks: np.ndarray,
    truth: np.ndarray,
    gate: float = 2.0,
    moving_only: bool = False,
    world: bool = False,
    gospa_c: float | None = None,
    gospa_p: float = 2.0,
    gospa_alpha: float = 2.0,
    mot_backend: str = "fmcwtrack",
    frames=None,
) -> Evaluation:
    """Every metric and the underlying counts. ``tracks`` in TRACKS_DTYPE, ``truth`` in
    TRUTH_DTYPE (structured arrays with at least those fields). ``frames``: the frames of the
    run (a ``range`` or frame numbers; default: first to last frame of truth and tracks).
    ``mot_backend="motmetrics"`` takes MOTA, MOTP, IDF1 and ID switches from py-motmetrics
    instead of our (equal, faster) implementation."""
    if not math.isfinite(gate):
        raise FmcwtrackError(f"gate must be finite, got {gate!r}")
    if not gate > 0:
        raise FmcwtrackError(f"gate must be > 0 m, got {gate!r}")
    if mot_backend not in ("fmcwtrack", "motmetrics"):
        raise FmcwtrackError(
            f"mot_backend must be 'fmcwtrack' or 'motmetrics', got {mot_backend!r}"
        )
    c = gate if gospa_c is None else gospa_c
    trk, gt, frames_with_rows, n_frames = select(tracks, truth, moving_only, frames)
    px, py = ("world_x", "world_y") if world else ("x", "y")
    gt_xy = np.stack([gt[px], gt[py]], axis=1).astype(float)
    tr_xy = np.stack([trk[px], trk[py]], axis=1).astype(float)
    gt_box, tr_box = _boxes(gt, world), _boxes(trk, world)
    gt_ids = gt["id"].astype(np.int64)
    tr_ids = trk["track_id"].astype(np.int64)
    u_gt, gt_idx = np.unique(gt_ids, return_inverse=True)
    u_tr, tr_idx = np.unique(tr_ids, return_inverse=True)
    pair_counts = np.zeros((len(u_gt), len(u_tr)), dtype=np.int64)

    g_lo, g_hi = frame_slices(gt["frame"], frames_with_rows)
    t_lo, t_hi = frame_slices(trk["frame"], frames_with_rows)
    tp_gt, tp_tr = [], []  # CLEAR-MOT matches (global row indices)
    idsw = 0
    last_match: dict[int, int] = {}  # truth id -> track id it was last matched to
    gospa_sum = 0.0  # frames without rows contribute 0
    for f in range(len(frames_with_rows)):
        gs = np.arange(g_lo[f], g_hi[f])
        ts = np.arange(t_lo[f], t_hi[f])
        D = pairwise_distance(gt_xy[gs], tr_xy[ts])
        if D.size:
            gi, ti = np.nonzero(D <= gate)
            np.add.at(pair_counts, (gt_idx[gs[gi]], tr_idx[ts[ti]]), 1)
        # CLEAR-MOT: continue last frame's correspondences, then assign the rest.
        pairs, switches = clear_mot_step(D, gate, gt_ids[gs], tr_ids[ts], last_match)
        idsw += switches
        if pairs:
            r, k = np.asarray(pairs, dtype=np.int64).T
            tp_gt.append(gs[r])
            tp_tr.append(ts[k])
        gospa_sum += gospa_frame(gt_xy[gs], tr_xy[ts], c, gospa_p, gospa_alpha) / n_frames

    tp_gt = np.concatenate(tp_gt) if tp_gt else np.zeros(0, np.int64)
    tp_tr = np.concatenate(tp_tr) if tp_tr else np.zeros(0, np.int64)
    n_gt, n_tr, n_tp = len(gt), len(trk), len(tp_gt)
    fn, fp = n_gt - n_tp, n_tr - n_tp
    if n_tp:
        dist = np.hypot(*(gt_xy[tp_gt] - tr_xy[tp_tr]).T)
        iou = box_iou(gt_box[tp_gt], tr_box[tp_tr])
        cme = float(dist.mean())
        bbor = float(iou.mean())
    else:
        dist = iou = np.zeros(0)
        cme = bbor = None
    if pair_counts.size and pair_counts.any():
        r, k = linear_sum_assignment(pair_counts, maximize=True)
        idtp = int(pair_counts[r, k].sum())
    else:
        idtp = 0
    metrics = {
        "mota": 1.0 - (fn + fp + idsw) / n_gt if n_gt else None,
        "motp": cme,
        "idf1": _ratio(2 * idtp, n_gt + n_tr),
        "id_switches": int(idsw),
        "precision": _ratio(n_tp, n_tr),
        "recall": _ratio(n_tp, n_gt),
        "f1": _ratio(2 * n_tp, n_gt + n_tr),
        "cme": cme,
        "bbor": bbor,
        "gospa": float(gospa_sum),
    }
    if mot_backend == "motmetrics":
        from .motmetrics_backend import clear_mot_motmetrics

        metrics.update(
            clear_mot_motmetrics(
                gt["frame"], gt_ids, gt_xy, trk["frame"], tr_ids, tr_xy, frames_with_rows, gate
            )
        )
    counts = {
        "frames": int(n_frames),
        "truth_rows": int(n_gt),
        "track_rows": int(n_tr),
        "tp": int(n_tp),
        "fp": int(fp),
        "fn": int(fn),
        "id_switches": int(idsw),
        "idtp": idtp,
        "truth_ids": int(len(u_gt)),
        "track_ids": int(len(u_tr)),
        "gate": float(gate),
        "gospa_c": float(c),
        "gospa_p": float(gospa_p),
        "gospa_alpha": float(gospa_alpha),
    }
    per_object = []
    tp_obj = gt_idx[tp_gt]
    rows_per_obj = np.bincount(gt_idx, minlength=len(u_gt))
    for o, oid in enumerate(u_gt):
        sel = tp_obj == o
        n = int(sel.sum())
        entry = {"id": int(oid), "rows": int(rows_per_obj[o]), "tp": n}
        if "class" in (gt.dtype.names or ()):
            entry["class"] = str(gt["class"][np.flatnonzero(gt_idx == o)[0]])
        entry["cme"] = float(dist[sel].mean()) if n else None
        entry["bbor"] = float(iou[sel].mean()) if n else None
        per_object.append(entry)
    matches = np.zeros(n_tp, MATCH_DTYPE)
    matches["frame"] = gt["frame"][tp_gt]
    matches["id"] = gt_ids[tp_gt]
    matches["track_id"] = tr_ids[tp_tr]
    return Evaluation(metrics=metrics, counts=counts, per_object=per_object, matches=matches)


def evaluate(
    tracks,
    truth,
    gate: float = 2.0,
    moving_only: bool = False,
    world: bool = False,
    frames=None,
    **gospa,
) -> dict:
    """The metrics dict with exactly the keys ``METRIC_KEYS`` (see the module docstring)."""
    return evaluate_detailed(
        tracks, truth, gate=gate, moving_only=moving_only, world=world, frames=frames, **gospa
    ).metrics


def _fmt(v, pct=False):
    if v is None:
        return "n/a"
    if isinstance(v, int):
        return str(v)
    return f"{v:.3f}"


_LABELS = {
    "mota": "MOTA",
    "motp": "MOTP (m)",
    "idf1": "IDF1",
    "id_switches": "ID switches",
    "precision": "precision",
    "recall": "recall",
    "f1": "F1",
    "cme": "CME (m)",
    "bbor": "BBOR",
    "gospa": "GOSPA (m)",
}


def format_table(metrics: dict, counts: dict | None = None) -> str:
    """A two-column text table of the metrics (and, if given, the counts)."""
    rows = [(_LABELS[k], _fmt(metrics[k])) for k in METRIC_KEYS]
    if counts:
        rows.append(("", ""))
        rows.append(("frames", str(counts["frames"])))
        rows.append(("truth / track rows", f"{counts['truth_rows']} / {counts['track_rows']}"))
        rows.append(("TP / FP / FN", f"{counts['tp']} / {counts['fp']} / {counts['fn']}"))
        rows.append(("gate (m)", f"{counts['gate']:g}"))
        rows.append(
            (
                "GOSPA c, p, alpha",
                f"{counts['gospa_c']:g}, {counts['gospa_p']:g}, {counts['gospa_alpha']:g}",
            )
        )
    w = max(len(a) for a, _ in rows)
    return "\n".join(f"  {a:<{w}}  {b}" if a else "" for a, b in rows)
