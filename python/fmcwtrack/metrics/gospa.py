"""GOSPA: the generalised optimal sub-pattern assignment metric (Rahmathullah, Garcia-Fernandez
and Svensson, 2017), per frame, between the set X of truth centres and the set Y of track centres.

    d_p^(c, alpha)(X, Y) = ( min_gamma sum_(i,j) in gamma d^(c)(x_i, y_j)^p
                             + c^p / alpha (|X| + |Y| - 2 |gamma|) )^(1/p)

with d^(c) = min(d, c) the Euclidean distance cut off at ``c``. ``c`` (metres) is the largest
error a matched pair can contribute and, with alpha = 2, twice the cost of one missed or false
object to the p-th power; ``p`` >= 1 weights large errors (p = 2: RMS-like); ``alpha`` in (0, 2]
(2 is the value for which GOSPA splits into localisation, missed and false terms).
"""

from __future__ import annotations

import numpy as np

from .matching import linear_sum_assignment, pairwise_distance


def gospa_frame(
    truth_xy: np.ndarray, track_xy: np.ndarray, c: float = 2.0, p: float = 2.0, alpha: float = 2.0
) -> float:
    """GOSPA between two point sets (N, 2) and (M, 2) of one frame, in metres."""
    if not c > 0 or not p >= 1 or not 0 < alpha <= 2:
        raise ValueError(
            f"GOSPA needs c > 0, p >= 1 and 0 < alpha <= 2 (got c={c}, p={p}, alpha={alpha})"
        )
    n, m = len(truth_xy), len(track_xy)
    if n == 0 or m == 0:
        return float((c**p / alpha * (n + m)) ** (1.0 / p))
    d = np.minimum(pairwise_distance(np.asarray(truth_xy, float), np.asarray(track_xy, float)), c)
    # Assigning a pair costs d^p; leaving both unassigned costs 2 c^p / alpha. Pairs with
    # d^p >= 2 c^p / alpha are better left unassigned.
    unassigned_pair = 2.0 * c**p / alpha
    cost = np.minimum(d**p, unassigned_pair)
    r, k = linear_sum_assignment(cost)
    assigned = d[r, k] ** p < unassigned_pair
    n_assigned = int(assigned.sum())
    total = float((d[r, k][assigned] ** p).sum()) + c**p / alpha * (n + m - 2 * n_assigned)
    return float(total ** (1.0 / p))
