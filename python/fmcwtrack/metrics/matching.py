"""Per-frame gated one-to-one matching (scipy's linear_sum_assignment) and frame grouping."""

from __future__ import annotations

import numpy as np

from ..errors import FmcwtrackError


def linear_sum_assignment(cost, maximize=False):
    """scipy.optimize.linear_sum_assignment, imported on first use (scipy is needed by the
    metrics only)."""
    try:
        from scipy.optimize import linear_sum_assignment as lsa
    except ImportError:
        raise FmcwtrackError("the metrics need scipy (pip install scipy)") from None
    return lsa(cost, maximize=maximize)


def pairwise_distance(a_xy: np.ndarray, b_xy: np.ndarray) -> np.ndarray:
    """Euclidean distances between the rows of (N, 2) and (M, 2): an (N, M) matrix."""
    d = a_xy[:, None, :] - b_xy[None, :, :]
    return np.hypot(d[..., 0], d[..., 1])


def gated_assignment(dist: np.ndarray, gate: float, valid: np.ndarray | None = None):
    """One-to-one matching of rows to columns with ``dist <= gate``: first the largest number
    of pairs, then, among those, the smallest total distance. Returns (rows, cols)."""
    ok = dist <= gate if valid is None else valid & (dist <= gate)
    if dist.size == 0 or not ok.any():
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    # An invalid edge costs more than any set of valid ones (as py-motmetrics does), so the
    # solver maximises the number of valid pairs before minimising their distance.
    c = float(np.abs(dist[ok]).max()) + 1.0
    big = 2.0 * min(dist.shape) * c + 1.0
    cost = np.where(ok, dist, big)
    r, k = linear_sum_assignment(cost)
    keep = ok[r, k]
    return r[keep].astype(np.int64), k[keep].astype(np.int64)


def clear_mot_step(dist, gate, row_ids, col_ids, last_match: dict):
    """One frame of the CLEAR-MOT correspondence rule (py-motmetrics'): a row (truth object or
    reference track) keeps the column (track) it was last matched to if that column is present
    and within ``gate``; the remaining rows and columns are matched by :func:`gated_assignment`.
    ``row_ids`` / ``col_ids`` are this frame's ids; ``last_match`` (row id -> column id) is
    updated in place. Returns (pairs as a list of (row, col) indices, continued ones first;
    ID switches: rows matched to a different column than their last one)."""
    within = dist <= gate
    row_done = np.zeros(len(row_ids), bool)
    col_done = np.zeros(len(col_ids), bool)
    pairs = []
    for i in range(len(row_ids)):
        prev = last_match.get(int(row_ids[i]))
        if prev is None:
            continue
        j = np.flatnonzero(~col_done & (col_ids == prev))
        if len(j) and within[i, j[0]]:
            row_done[i] = col_done[j[0]] = True
            pairs.append((i, int(j[0])))
    valid = within & ~row_done[:, None] & ~col_done[None, :]
    r, k = gated_assignment(dist, gate, valid)
    switches = 0
    for i, j in zip(r.tolist(), k.tolist(), strict=True):
        o, h = int(row_ids[i]), int(col_ids[j])
        if o in last_match and last_match[o] != h:
            switches += 1
        last_match[o] = h
        pairs.append((i, j))
    return pairs, switches


def frame_slices(frames_sorted: np.ndarray, wanted: np.ndarray):
    """For each frame in ``wanted``: (lo, hi) into the sorted ``frames_sorted``."""
    lo = np.searchsorted(frames_sorted, wanted, "left")
    hi = np.searchsorted(frames_sorted, wanted, "right")
    return lo, hi
