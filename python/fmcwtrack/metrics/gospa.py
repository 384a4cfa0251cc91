"""GOSPA: the generalised optimal sub-pattern assignment metric (Rahmathullah, Garcia-Fernandez
and Svensson, 2017), per frame, between the set X of truth centres and the set Y of track centres.

    d_p^(c, alpha)(X, Y) = ( min_gamma sum_(i,j) in gamma d^(c)(x_i, y_j)^p
                             + c^p / alpha (|X| + |Y| - 2 |gamma|) )^(1/p)

with d^(c) = min(d, c) the Euclidean distance cut off at ``c``. ``c`` (metres) is the largest
error a matched pair can contribute and, with alpha = 2, twice the cost of one missed or false
object to the p-th power; ``p`` >= 1 weights large errors (p = 2: RMS-like); ``alpha`` in (0, 2]
(2 is the value for which GOSPA splits into localisation, missed and false terms).

``p = inf`` is the limit p -> inf, the max form: 0 for two empty sets, ``c`` when the sets differ
in size (some object is always left over), otherwise the smallest, over one-to-one assignments,
of the largest cut-off distance of a pair (the bottleneck assignment); it equals OSPA's p = inf
form and does not depend on alpha.

The sum is formed relative to a scale (the largest term, or for p > 8 the bottleneck distance),
so no power overflows and no relevant term underflows for any finite p and c: p = 400 and
c = 1e308 give correct values. The result is ``inf`` only when the value itself exceeds the float range (c near 1e308
with several objects left over).
"""

from __future__ import annotations

import math

import numpy as np

from .matching import linear_sum_assignment, pairwise_distance


def _bottleneck(e: np.ndarray) -> float:
    """The smallest t such that every row of ``e`` (rows <= columns) can be assigned its own
    column with e <= t: a binary search over the values of ``e``, each step a feasibility check
    (an assignment of zero cost on the 0/1 matrix e > t)."""
    values = np.unique(e)
    lo, hi = 0, len(values) - 1
    while lo < hi:
        mid = (lo + hi) // 2
        blocked = (e > values[mid]).astype(np.float64)
        r, k = linear_sum_assignment(blocked)
        if blocked[r, k].sum() == 0:
            hi = mid
        else:
            lo = mid + 1
    return float(values[lo])


def gospa_frame(
    truth_xy: np.ndarray, track_xy: np.ndarray, c: float = 2.0, p: float = 2.0, alpha: float = 2.0
) -> float:
    """GOSPA between two point sets (N, 2) and (M, 2) of one frame, in metres. ``c`` finite and
    > 0, ``p`` >= 1 (``float('inf')`` for the max form), 0 < ``alpha`` <= 2; ValueError
    otherwise."""
    if not (math.isfinite(c) and c > 0) or not p >= 1 or not 0 < alpha <= 2:
        raise ValueError(
            "GOSPA needs a finite c > 0, p >= 1 (or inf) and 0 < alpha <= 2 "
            f"(got c={c}, p={p}, alpha={alpha})"
        )
    n, m = len(truth_xy), len(track_xy)
    if n == 0 and m == 0:
        return 0.0
    if math.isinf(p):
        if n != m:
            return float(c)
        d = np.minimum(
            pairwise_distance(np.asarray(truth_xy, float), np.asarray(track_xy, float)), c
        )
        return _bottleneck(d)
    left_over = c * (1.0 / alpha) ** (1.0 / p)  # c^p / alpha = left_over^p: one object unassigned
    if n == 0 or m == 0:
        return float(left_over * (n + m) ** (1.0 / p))
    d = pairwise_distance(np.asarray(truth_xy, float), np.asarray(track_xy, float))
    # A pair costs e^p, e = min(d, c, 2^(1/p) left_over): leaving both unassigned costs 2 c^p /
    # alpha, so a pair is never worth more. With rows <= columns every row takes one column.
    e = np.minimum(np.minimum(d, c), 2.0 ** (1.0 / p) * left_over)
    if n > m:
        e = e.T
        n, m = m, n
    # The sum is taken relative to a scale s^p, so that no power overflows. For p <= 8, s is the
    # largest term (every ratio <= 2^(1/p)); a ratio that underflows is then below 1e-38 of s.
    # For larger p, s is the bottleneck: the optimum is at least s^p (some term is at least the
    # bottleneck, and with n < m a left-over object costs left_over^p) and at most m s^p, so the
    # relative sum lies in [1, m] and terms that underflow are negligible; a pair above
    # (m + 1)^(1/p) s is never in the optimum, and clipping there keeps every power finite.
    if p <= 8:
        s = float(e.max())
        cap = np.inf
    else:
        s = _bottleneck(e)
        cap = (m + 1.0) ** (1.0 / p)
    if n < m:
        s = max(s, left_over)
    if s == 0.0:
        return 0.0
    ratio = np.minimum(e / s, cap)
    with np.errstate(under="ignore"):
        cost = ratio**p
        r, k = linear_sum_assignment(cost)
        total = float(cost[r, k].sum())
        if m > n:  # then s >= left_over: the ratio is at most 1
            total += (m - n) * (left_over / s) ** p
    return float(s * total ** (1.0 / p))
