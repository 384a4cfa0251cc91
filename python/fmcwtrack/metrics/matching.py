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


def frame_slices(frames_sorted: np.ndarray, wanted: np.ndarray):
    """For each frame in ``wanted``: (lo, hi) into the sorted ``frames_sorted``."""
    lo = np.searchsorted(frames_sorted, wanted, "left")
    hi = np.searchsorted(frames_sorted, wanted, "right")
    return lo, hi
