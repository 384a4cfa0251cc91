"""Property tests: standard mode equals scikit-learn's DBSCAN, partitions do not depend on input
order, and features equal an independent numpy computation.

Coordinates are drawn on a 1/64 m lattice and eps off it ((2j+1)/128 m), so no pair distance
ever equals eps: the comparison with float64 scikit-learn is exact, not a tolerance game. Border
points with core neighbours in two clusters are the documented tie: scikit-learn gives them to
the cluster found first, we to the cluster of the nearest core neighbour (ties: smallest
(x, y, V, A)); the test checks our rule for them independently.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from sklearn.cluster import DBSCAN

import fmcwtrack
from fmcwtrack.cluster import compute_features

LATTICE = 64.0


@st.composite
def point_sets(draw, max_points=60, span=256):
    n = draw(st.integers(0, max_points))
    ints = st.integers(-span, span)
    x = np.array(draw(st.lists(ints, min_size=n, max_size=n)), dtype=np.float64) / LATTICE
    y = np.array(draw(st.lists(ints, min_size=n, max_size=n)), dtype=np.float64) / LATTICE
    v = np.array(draw(st.lists(st.integers(-64, 64), min_size=n, max_size=n))) / 16.0
    a = np.array(draw(st.lists(st.integers(0, 400), min_size=n, max_size=n))) / 10.0
    if n and draw(st.booleans()):  # exact duplicates
        k = draw(st.integers(1, n))
        idx = draw(st.lists(st.integers(0, n - 1), min_size=k, max_size=k))
        x, y, v, a = (np.concatenate([c, c[idx]]) for c in (x, y, v, a))
    arr = np.zeros(len(x), dtype=[(f, "f8") for f in ("x", "y", "velocity", "amplitude")])
    arr["x"], arr["y"], arr["velocity"], arr["amplitude"] = x, y, v, a
    return arr


def _features_matrix(p, alpha):
    cols = [p["x"], p["y"]]
    if alpha > 0:
        cols.append(alpha * p["velocity"])
    return np.column_stack(cols).astype(np.float64)


def _same_partition(a, b):
    """a and b label the same points as noise and induce the same partition of the rest."""
    assert ((a < 0) == (b < 0)).all()
    fwd, back = {}, {}
    for la, lb in zip(a.tolist(), b.tolist(), strict=True):
        if la < 0:
            continue
        assert fwd.setdefault(la, lb) == lb
        assert back.setdefault(lb, la) == la


@settings(max_examples=100, deadline=None)
@given(
    p=point_sets(),
    j=st.integers(5, 90),
    min_pts=st.integers(1, 6),
    alpha=st.sampled_from([0.0, 0.25, 1.0]),
)
def test_standard_mode_equals_sklearn_dbscan(p, j, min_pts, alpha):
    eps = (2 * j + 1) / 128.0
    params = fmcwtrack.ClusterParams(
        mode="standard", eps_m=eps, min_pts=min_pts, velocity_scale_s=alpha
    )
    ours, feats = fmcwtrack.cluster_points(p, params)
    assert len(feats) == (ours.max() + 1 if ours.size else 0)
    if len(p) == 0:
        return
    X = _features_matrix(p, alpha)
    ref = DBSCAN(eps=eps, min_samples=min_pts, algorithm="kd_tree").fit(X)
    theirs = ref.labels_
    core = np.zeros(len(p), bool)
    core[ref.core_sample_indices_] = True

    assert ((ours < 0) == (theirs < 0)).all()
    d2 = ((X[:, None, :] - X[None, :, :]) ** 2).sum(-1)
    near = d2 <= eps * eps
    mapping = {}
    for i in np.flatnonzero(core):  # core points: the same partition
        assert mapping.setdefault(theirs[i], ours[i]) == ours[i]
    assert len(set(mapping.values())) == len(mapping)
    for i in np.flatnonzero(~core & (theirs >= 0)):
        nbrs = np.flatnonzero(near[i] & core)
        clusters = set(theirs[nbrs].tolist())
        if len(clusters) == 1:
            assert ours[i] == mapping[theirs[i]]
        else:  # a border tie: nearest core neighbour, then smallest (x, y, V, A)
            keys = [(d2[i, k], p["x"][k], p["y"][k], p["velocity"][k], p["amplitude"][k], k)
                    for k in nbrs]  # fmt: skip
            best = min(keys)[-1]
            assert ours[i] == ours[best]
    # Numbering: clusters in order of their first plot in input order.
    firsts = [int(np.flatnonzero(ours == k)[0]) for k in range(ours.max() + 1)]
    assert firsts == sorted(firsts)


param_sets = st.builds(
    fmcwtrack.ClusterParams,
    mode=st.sampled_from(["paper", "standard"]),
    eps_m=st.sampled_from([0.3 + 1 / 128, 0.75 + 1 / 128, 1.5 + 1 / 128]),
    min_pts=st.integers(1, 5),
    velocity_threshold_mps=st.sampled_from([0.5, 1.0, 2.0]),
    amplitude_threshold_db=st.sampled_from([5.0, 10.0, 20.0]),
    gate_reference=st.sampled_from(["reaching", "seed"]),
    amplitude_noise_rule=st.booleans(),
    min_strong_cluster_size=st.integers(1, 3),
    velocity_scale_s=st.sampled_from([0.0, 0.5]),
)


@settings(max_examples=100, deadline=None)
@given(p=point_sets(max_points=80, span=192), params=param_sets, data=st.data())
def test_permutation_changes_labels_not_partition(p, params, data):
    perm = np.array(data.draw(st.permutations(range(len(p)))), dtype=np.intp)
    a, fa = fmcwtrack.cluster_points(p, params)
    b, fb = fmcwtrack.cluster_points(p[perm], params)
    _same_partition(a[perm], b)
    # The same clusters, so the same multiset of features (up to float summation order).
    # Sort by every compared field: clusters can tie on (count, px, py) (duplicate positions
    # split by the velocity gate) and still differ in their boxes.
    keys = ("by_max", "by_min", "bx_max", "bx_min", "py", "px", "count")
    order_a = np.lexsort(tuple(fa[k] for k in keys))
    order_b = np.lexsort(tuple(fb[k] for k in keys))
    for name in ("count", "bx_min", "bx_max", "by_min", "by_max"):
        np.testing.assert_array_equal(fa[name][order_a], fb[name][order_b])


@settings(max_examples=60, deadline=None)
@given(
    n=st.integers(1, 300),
    k=st.integers(1, 12),
    seed=st.integers(0, 2**32 - 1),
    rule=st.booleans(),
)
def test_features_equal_numpy(n, k, seed, rule):
    rng = np.random.default_rng(seed)
    p = np.zeros(n, dtype=[(f, "f8") for f in ("x", "y", "velocity", "amplitude")])
    p["x"] = rng.uniform(-30, 30, n)
    p["y"] = rng.uniform(0.5, 40, n)
    p["velocity"] = rng.normal(0, 5, n)
    p["amplitude"] = rng.uniform(0, 40, n)
    labels = rng.integers(-1, k, n).astype(np.int32)
    params = fmcwtrack.ClusterParams(
        min_box_range_m=0.24 if rule else 0.0, min_box_azimuth_rad=0.03 if rule else 0.0
    )
    feats = compute_features(p, labels, params)
    q = {f: p[f].astype(np.float32).astype(np.float64) for f in p.dtype.names}
    assert len(feats) == (labels.max() + 1 if (labels >= 0).any() else 0)
    for c in range(len(feats)):
        m = labels == c
        f = feats[c]
        assert f["count"] == m.sum()
        if not m.any():
            assert f["area"] == 0
            continue
        px, py = q["x"][m].mean(), q["y"][m].mean()
        np.testing.assert_allclose(
            [f["px"], f["py"], f["vr"], f["amplitude"]],
            [px, py, q["velocity"][m].mean(), q["amplitude"][m].mean()],
            rtol=1e-5, atol=1e-5,
        )  # fmt: skip
        r, az = np.hypot(px, py), np.arctan2(px, py)
        np.testing.assert_allclose([f["range"], f["azimuth"]], [r, az], rtol=1e-5, atol=1e-6)
        lo_x, hi_x, lo_y, hi_y = q["x"][m].min(), q["x"][m].max(), q["y"][m].min(), q["y"][m].max()
        if rule:
            r32, az32 = float(f["range"]), float(f["azimuth"])
            ex = 0.24 * abs(np.sin(az32)) + r32 * 0.03 * abs(np.cos(az32))
            ey = 0.24 * abs(np.cos(az32)) + r32 * 0.03 * abs(np.sin(az32))
            if hi_x - lo_x < ex:
                lo_x, hi_x = (lo_x + hi_x) / 2 - ex / 2, (lo_x + hi_x) / 2 + ex / 2
            if hi_y - lo_y < ey:
                lo_y, hi_y = (lo_y + hi_y) / 2 - ey / 2, (lo_y + hi_y) / 2 + ey / 2
        np.testing.assert_allclose(
            [f["bx_min"], f["bx_max"], f["by_min"], f["by_max"]],
            [lo_x, hi_x, lo_y, hi_y],
            rtol=1e-6, atol=1e-5,
        )  # fmt: skip
        np.testing.assert_allclose(f["area"], (hi_x - lo_x) * (hi_y - lo_y), rtol=1e-4, atol=1e-6)


@settings(max_examples=50, deadline=None)
@given(p=point_sets(max_points=80), params=param_sets)
def test_cluster_features_equal_features_of_returned_labels(p, params):
    labels, feats = fmcwtrack.cluster_points(p, params)
    np.testing.assert_array_equal(feats, compute_features(p, labels, params))
    assert (feats["count"] >= 1).all()
    if params.mode == "paper" and len(feats):
        # Every surviving cluster has a core point or at least min_strong_cluster_size plots.
        X = _features_matrix(p, params.velocity_scale_s).astype(np.float32).astype(np.float64)
        d2 = ((X[:, None, :] - X[None, :, :]) ** 2).sum(-1)
        core = (d2 <= np.float64(np.float32(params.eps_m)) ** 2).sum(1) >= params.min_pts
        for k in range(len(feats)):
            m = labels == k
            assert core[m].any() or m.sum() >= params.min_strong_cluster_size


@st.composite
def float32_frames(draw, max_points=80):
    """Plots in float32, as the CSV reader gives them, with velocities spread over +-10 m/s
    (so that any velocity term in the distance would change the clustering)."""
    n = draw(st.integers(0, max_points))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    span = draw(st.sampled_from([2.0, 5.0, 15.0]))
    arr = np.zeros(n, dtype=[(f, "f4") for f in ("x", "y", "velocity", "amplitude")])
    arr["x"] = rng.uniform(-span, span, n)
    arr["y"] = rng.uniform(0, 2 * span, n)
    arr["velocity"] = rng.uniform(-10, 10, n)
    arr["amplitude"] = rng.uniform(0, 40, n)
    return arr


@settings(max_examples=60, deadline=None)
@given(p=float32_frames(), eps=st.floats(0.25, 3.0, width=32), min_pts=st.integers(1, 6))
def test_standard_mode_with_nothing_else_set_is_sklearn_dbscan(p, eps, min_pts):
    params = fmcwtrack.ClusterParams(mode="standard", eps_m=eps, min_pts=min_pts)
    ours, _ = fmcwtrack.cluster_points(p, params)
    if len(p) == 0:
        return
    X = np.column_stack([p["x"], p["y"]]).astype(np.float64)
    ref = DBSCAN(eps=float(eps), min_samples=min_pts).fit(X)
    theirs = ref.labels_
    core = np.zeros(len(p), bool)
    core[ref.core_sample_indices_] = True
    assert ((ours < 0) == (theirs < 0)).all()  # the same noise
    mapping = {}
    for i in np.flatnonzero(core):  # core points: exactly the same partition
        assert mapping.setdefault(theirs[i], ours[i]) == ours[i]
    assert len(set(mapping.values())) == len(mapping)
    # Border points: in the cluster of one of their core neighbours (sklearn's definition;
    # which one, when several clusters reach a border point, depends on visiting order).
    d2 = ((X[:, None, :] - X[None, :, :]) ** 2).sum(-1)
    near = d2 <= float(eps) ** 2
    for i in np.flatnonzero(~core & (theirs >= 0)):
        reach = {mapping[t] for t in theirs[np.flatnonzero(near[i] & core)].tolist()}
        assert ours[i] in reach
