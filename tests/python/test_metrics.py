"""Metrics: axioms, hand-computed cases, and cross-checks against py-motmetrics and a brute-force
GOSPA."""

from __future__ import annotations

import itertools
import json
import math

import motmetrics as mm
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fmcwtrack import sim
from fmcwtrack.cli import main
from fmcwtrack.errors import FmcwtrackError
from fmcwtrack.io import csv as csvio
from fmcwtrack.io.schema import TRACKS_DTYPE, TRUTH_DTYPE, TRUTH_TRACK_COLUMNS
from fmcwtrack.metrics import METRIC_KEYS, box_iou, evaluate, evaluate_detailed, gospa_frame


def tracks_from_truth(truth, id_offset=100, status="confirmed"):
    tr = np.zeros(len(truth), TRACKS_DTYPE)
    for k in TRUTH_TRACK_COLUMNS:
        tr[k] = truth[k]
    tr["track_id"] = truth["id"] + id_offset
    tr["status"] = status
    return tr


def make_truth(frames, objects):
    """objects: {id: (x0, y0, vx, vy, w, h, moving)} present in every frame."""
    rows = []
    for f in range(frames):
        for oid, (x0, y0, vx, vy, w, h, mv) in objects.items():
            x, y = x0 + vx * f, y0 + vy * f
            rows.append(
                (
                    f,
                    0.05 * f,
                    oid,
                    "sedan",
                    x,
                    y,
                    vx,
                    vy,
                    x - w / 2,
                    x + w / 2,
                    y - h / 2,
                    y + h / 2,
                    x + 1.0,
                    y + 2.0,
                    mv,
                )
            )
    return np.array(rows, dtype=TRUTH_DTYPE)


@st.composite
def truth_sets(draw):
    n_frames = draw(st.integers(1, 12))
    n_obj = draw(st.integers(1, 6))
    objs = {}
    for i in range(n_obj):
        objs[i + 1] = (
            draw(st.floats(-20, 20)),
            draw(st.floats(2, 30)),
            draw(st.floats(-0.5, 0.5)),
            draw(st.floats(-0.5, 0.5)),
            draw(st.floats(0.2, 5)),
            draw(st.floats(0.2, 5)),
            draw(st.integers(0, 1)),
        )
    t = make_truth(n_frames, objs)
    keep = draw(st.lists(st.booleans(), min_size=len(t), max_size=len(t)))
    keep = np.array(keep) | (t["frame"] == 0)
    return t[keep]


@settings(max_examples=60, deadline=None)
@given(truth_sets())
def test_perfect_tracks_score_perfectly(truth):
    m = evaluate(tracks_from_truth(truth), truth)
    assert m["mota"] == 1.0 and m["idf1"] == 1.0 and m["f1"] == 1.0
    assert m["precision"] == 1.0 and m["recall"] == 1.0 and m["id_switches"] == 0
    assert m["cme"] == pytest.approx(0.0, abs=1e-12) and m["bbor"] == pytest.approx(1.0)
    assert m["gospa"] == pytest.approx(0.0, abs=1e-9) and m["motp"] == pytest.approx(0.0, abs=1e-12)
    assert tuple(m) == METRIC_KEYS


@settings(max_examples=40, deadline=None)
@given(st.floats(0.01, 1.9), st.floats(0, 2 * math.pi))
def test_shifted_track_raises_cme_by_the_shift(shift, angle):
    truth = make_truth(
        20, {1: (0.0, 10.0, 0.1, 0.2, 1.8, 4.5, 1), 2: (8.0, 20.0, -0.1, 0.0, 0.5, 0.5, 1)}
    )
    tr = tracks_from_truth(truth)
    dx, dy = shift * math.cos(angle), shift * math.sin(angle)
    for k, d in (
        ("x", dx),
        ("xmin", dx),
        ("xmax", dx),
        ("world_x", dx),
        ("y", dy),
        ("ymin", dy),
        ("ymax", dy),
        ("world_y", dy),
    ):
        tr[k] += d
    m = evaluate(tr, truth)
    assert m["cme"] == pytest.approx(shift) and m["motp"] == pytest.approx(shift)
    assert m["f1"] == 1.0 and m["mota"] == 1.0
    # BBOR of a shifted w x h box: (w - |dx|)(h - |dy|) / (2 w h - that).
    ious = []
    for w, h in ((1.8, 4.5), (0.5, 0.5)):
        inter = max(w - abs(dx), 0) * max(h - abs(dy), 0)
        ious.append(inter / (2 * w * h - inter))
    assert m["bbor"] == pytest.approx(np.mean(ious))
    # GOSPA with every object matched: sqrt(n * shift^2).
    assert m["gospa"] == pytest.approx(math.sqrt(2) * shift)


def test_per_object_breakdown_adds_up_to_the_pooled_metrics():
    # Object 1 matched 0.3 m off in every frame; object 2 matched only in its first 4 frames,
    # 0.5 m off, then 2.5 m off (outside the gate).
    truth = make_truth(10, {1: (0.0, 10.0, 0, 0, 1, 1, 1), 2: (5.0, 10.0, 0, 0, 1, 1, 0)})
    tr = tracks_from_truth(truth)
    one = tr["track_id"] == 101
    shift = np.where(one, 0.3, np.where(tr["frame"] < 4, 0.5, 2.5))
    for f in ("x", "xmin", "xmax"):
        tr[f] += shift
    ev = evaluate_detailed(tr, truth)
    per = {o["id"]: o for o in ev.per_object}
    assert per[1]["rows"] == 10 and per[1]["tp"] == 10 and per[1]["cme"] == pytest.approx(0.3)
    assert per[2]["tp"] == 4 and per[2]["cme"] == pytest.approx(0.5)
    # 1 x 1 m boxes shifted by d: IoU (1 - d) / (1 + d).
    assert per[1]["bbor"] == pytest.approx(0.7 / 1.3)
    assert per[2]["bbor"] == pytest.approx(0.5 / 1.5)
    tp = sum(o["tp"] for o in ev.per_object)
    assert tp == ev.counts["tp"]
    assert ev.metrics["cme"] == pytest.approx(sum(o["tp"] * o["cme"] for o in ev.per_object) / tp)
    assert ev.metrics["bbor"] == pytest.approx(sum(o["tp"] * o["bbor"] for o in ev.per_object) / tp)


def test_hand_computed_counts_gate_and_status():
    truth = make_truth(10, {1: (0.0, 10.0, 0, 0, 1, 1, 1), 2: (5.0, 10.0, 0, 0, 1, 1, 0)})
    tr = tracks_from_truth(truth)
    tr["x"][tr["track_id"] == 102] += 2.5  # object 2's track is 2.5 m off: outside the 2 m gate
    m = evaluate_detailed(tr, truth)
    assert m.counts["tp"] == 10 and m.counts["fp"] == 10 and m.counts["fn"] == 10
    assert m.metrics["precision"] == 0.5 and m.metrics["recall"] == 0.5 and m.metrics["f1"] == 0.5
    assert m.metrics["mota"] == pytest.approx(1 - 20 / 20)
    # GOSPA per frame: one matched at 0, one missed and one false: (2 * c^2 / 2)^(1/2) = c.
    assert m.metrics["gospa"] == pytest.approx(2.0)
    wide = evaluate(tr, truth, gate=3.0)
    assert wide["f1"] == 1.0 and wide["cme"] == pytest.approx(1.25)
    # Tentative tracks do not count; coasting ones do.
    tent = tr.copy()
    tent["status"][tent["track_id"] == 102] = "tentative"
    e = evaluate_detailed(tent, truth).counts
    assert e["track_rows"] == 10 and e["fp"] == 0 and e["fn"] == 10
    coast = tracks_from_truth(truth, status="coasting")
    assert evaluate(coast, truth)["f1"] == 1.0
    # Moving only: object 2 (static) and its track leave.
    mv = tracks_from_truth(truth)
    mv["moving"] = truth["moving"]
    only = evaluate_detailed(mv, truth, moving_only=True)
    assert (
        only.counts["truth_rows"] == 10
        and only.counts["track_rows"] == 10
        and only.metrics["f1"] == 1.0
    )


def test_world_flag_uses_world_coordinates():
    truth = make_truth(5, {1: (0.0, 10.0, 0, 0, 1, 1, 1)})
    tr = tracks_from_truth(truth)
    tr["world_x"] += 0.7  # only the world position is off
    assert evaluate(tr, truth)["cme"] == pytest.approx(0.0)
    w = evaluate(tr, truth, world=True)
    assert w["cme"] == pytest.approx(0.7)
    assert w["bbor"] == pytest.approx(
        box_iou(np.array([[0, 1, 0, 1.0]]), np.array([[0.7, 1.7, 0, 1.0]]))[0]
    )


def test_id_swap_hand_computed():
    # Two objects 3 m apart for 10 frames; their tracks swap ids at frame 5.
    truth = make_truth(10, {1: (0.0, 10.0, 0, 0, 0.5, 0.5, 1), 2: (3.0, 10.0, 0, 0, 0.5, 0.5, 1)})
    tr = tracks_from_truth(truth)
    late = tr["frame"] >= 5
    tr["track_id"][late] = np.where(tr["track_id"][late] == 101, 102, 101)
    m = evaluate(tr, truth)
    assert m["id_switches"] == 2 and m["mota"] == pytest.approx(1 - 2 / 20)
    assert m["idf1"] == pytest.approx(0.5) and m["f1"] == 1.0
    # Within the gate of each other, CLEAR-MOT keeps the earlier pairs: no switch, and the kept
    # pairs are 1 m apart from frame 5 on (CME and MOTP measure the same matches).
    near = make_truth(10, {1: (0.0, 10.0, 0, 0, 0.5, 0.5, 1), 2: (1.0, 10.0, 0, 0, 0.5, 0.5, 1)})
    tn = tracks_from_truth(near)
    tn["track_id"][late] = np.where(tn["track_id"][late] == 101, 102, 101)
    m = evaluate(tn, near)
    assert m["id_switches"] == 0 and m["motp"] == pytest.approx(0.5) and m["cme"] == m["motp"]


def test_errors():
    truth = make_truth(5, {1: (0.0, 10.0, 0, 0, 1, 1, 1)})
    tr = tracks_from_truth(truth)
    tr["frame"] += 100
    with pytest.raises(FmcwtrackError, match="share no frames"):
        evaluate(tr, truth)
    with pytest.raises(FmcwtrackError, match="no frames to evaluate"):
        evaluate(tracks_from_truth(truth)[:0], truth[:0])
    with pytest.raises(FmcwtrackError, match="gate"):
        evaluate(tracks_from_truth(truth), truth, gate=0.0)
    empty = evaluate(tracks_from_truth(truth)[:0], truth)  # a tracker that found nothing
    assert (
        empty["recall"] == 0.0
        and empty["f1"] == 0.0
        and empty["cme"] is None
        and empty["mota"] == 0.0
    )


# ----------------------------------------------------------------------------------------------
# Cross-check against py-motmetrics.


def motmetrics_reference(tracks, truth, gate):
    acc = mm.MOTAccumulator(auto_id=False)
    tr = tracks[np.isin(tracks["status"], ("confirmed", "coasting"))]
    for f in np.union1d(truth["frame"], tr["frame"]):
        g = truth[truth["frame"] == f]
        h = tr[tr["frame"] == f]
        d = np.hypot(g["x"][:, None] - h["x"][None, :], g["y"][:, None] - h["y"][None, :])
        d[d > gate] = np.nan
        acc.update(g["id"].tolist(), h["track_id"].tolist(), d, frameid=int(f))
    mh = mm.metrics.create()
    names = ["mota", "motp", "idf1", "num_switches", "num_matches", "precision", "recall"]
    s = mh.compute(acc, metrics=names, name="x")
    return {k: float(s[k].iloc[0]) for k in s.columns}


@st.composite
def noisy_tracks(draw):
    truth = make_truth(
        draw(st.integers(3, 15)),
        {
            i + 1: (
                draw(st.floats(-6, 6)),
                draw(st.floats(5, 12)),
                draw(st.floats(-0.3, 0.3)),
                draw(st.floats(-0.3, 0.3)),
                1.0,
                1.0,
                1,
            )
            for i in range(draw(st.integers(1, 5)))
        },
    )
    rng = np.random.default_rng(draw(st.integers(0, 2**31)))
    tr = tracks_from_truth(truth)
    tr["x"] += rng.normal(0, draw(st.floats(0.0, 1.5)), len(tr))
    tr["y"] += rng.normal(0, 0.5, len(tr))
    # Random id swaps, drop-outs, false tracks and tentative rows.
    swap = rng.random(len(tr)) < 0.15
    tr["track_id"][swap] = rng.integers(101, 106, swap.sum())
    keep = rng.random(len(tr)) > 0.15
    tr = tr[keep]
    n_false = int(rng.integers(0, 8))
    fa = np.zeros(n_false, TRACKS_DTYPE)
    fa["frame"] = rng.integers(0, truth["frame"].max() + 1, n_false)
    fa["x"], fa["y"] = rng.uniform(-7, 7, n_false), rng.uniform(4, 13, n_false)
    fa["track_id"] = rng.integers(200, 204, n_false)
    fa["status"] = rng.choice(["confirmed", "tentative", "coasting"], n_false)
    tr = np.concatenate([tr, fa])
    tr = tr[np.argsort(tr["frame"], kind="stable")]
    # Unique track ids within a frame (a track is one object per frame).
    _, first = np.unique(np.stack([tr["frame"], tr["track_id"]], 1), axis=0, return_index=True)
    return tr[np.sort(first)], truth


@settings(max_examples=50, deadline=None)
@given(noisy_tracks(), st.sampled_from([1.0, 2.0]))
def test_clear_mot_and_idf1_match_motmetrics(case, gate):
    tr, truth = case
    ours = evaluate_detailed(tr, truth, gate=gate)
    ref = motmetrics_reference(tr, truth, gate)
    assert ours.metrics["mota"] == pytest.approx(ref["mota"], abs=1e-12)
    assert ours.metrics["idf1"] == pytest.approx(ref["idf1"], abs=1e-12)
    assert ours.metrics["id_switches"] == ref["num_switches"]
    assert ours.counts["tp"] == ref["num_matches"] + ref["num_switches"]
    # Precision and recall come from the same (CLEAR-MOT) matches as MOTA.
    assert ours.metrics["precision"] == pytest.approx(np.nan_to_num(ref["precision"]), abs=1e-12)
    assert ours.metrics["recall"] == pytest.approx(ref["recall"], abs=1e-12)
    if ours.metrics["motp"] is None:
        assert math.isnan(ref["motp"])
    else:
        assert ours.metrics["motp"] == pytest.approx(ref["motp"], abs=1e-12)


# ----------------------------------------------------------------------------------------------
# GOSPA.


def gospa_brute(X, Y, c, p, alpha):
    """GOSPA from its definition: the minimum over all partial assignments gamma."""
    X, Y = list(map(tuple, X)), list(map(tuple, Y))
    best = math.inf
    for k in range(min(len(X), len(Y)) + 1):
        for xs in itertools.combinations(range(len(X)), k):
            for ys in itertools.permutations(range(len(Y)), k):
                cost = sum(min(math.dist(X[i], Y[j]), c) ** p for i, j in zip(xs, ys, strict=True))
                cost += c**p / alpha * (len(X) + len(Y) - 2 * k)
                best = min(best, cost)
    return best ** (1 / p)


def test_gospa_hand_cases():
    assert gospa_frame(np.zeros((0, 2)), np.zeros((0, 2))) == 0.0
    assert gospa_frame(np.array([[0.0, 0.0]]), np.zeros((0, 2))) == pytest.approx(
        math.sqrt(2.0)
    )  # (c^2/2)^(1/2)
    X = np.array([[0.0, 0.0], [10.0, 0.0]])
    Y = np.array([[0.5, 0.0]])
    assert gospa_frame(X, Y) == pytest.approx(math.sqrt(0.25 + 2.0))  # one at 0.5 m, one missed
    assert gospa_frame(X, Y, c=1.0, p=1.0) == pytest.approx(0.5 + 0.5)
    with pytest.raises(ValueError):
        gospa_frame(X, Y, alpha=3.0)


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.tuples(st.floats(-5, 5), st.floats(-5, 5)), max_size=4),
    st.lists(st.tuples(st.floats(-5, 5), st.floats(-5, 5)), max_size=4),
    st.sampled_from([0.5, 2.0, 5.0]),
    st.sampled_from([1.0, 2.0, 3.0]),
    st.sampled_from([1.0, 2.0]),
)
def test_gospa_matches_brute_force(X, Y, c, p, alpha):
    Xa = np.array(X, float).reshape(-1, 2)
    Ya = np.array(Y, float).reshape(-1, 2)
    assert gospa_frame(Xa, Ya, c, p, alpha) == pytest.approx(
        gospa_brute(X, Y, c, p, alpha), rel=1e-9, abs=1e-9
    )


# ----------------------------------------------------------------------------------------------
# Command line.


def test_cli_evaluate_table_and_json(tmp_path, capsys):
    r = sim.simulate_points(sim.load_scenario("default").with_(frames=40), seed=2)
    tr = tracks_from_truth(r.truth)
    tr["x"] += 0.1
    csvio.write_truth(tmp_path / "truth.csv", r.truth)
    csvio.write_tracks(tmp_path / "tracks.csv", tr)
    out = tmp_path / "m.json"
    rc = main(
        [
            "evaluate",
            "--tracks",
            str(tmp_path / "tracks.csv"),
            "--truth",
            str(tmp_path / "truth.csv"),
            "--json",
            str(out),
        ]
    )
    assert rc == 0
    text = capsys.readouterr().out
    assert "MOTA" in text and "IDF1" in text and "GOSPA" in text and "CME (m)" in text
    m = json.loads(out.read_text())
    assert list(m) == [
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
    ]
    assert m["cme"] == pytest.approx(0.1, abs=1e-6) and m["f1"] == 1.0
    rc = main(
        [
            "evaluate",
            "--tracks",
            str(tmp_path / "tracks.csv"),
            "--truth",
            str(tmp_path / "truth.csv"),
            "--moving-only",
            "--gate",
            "0.05",
            "--json",
            str(out),
        ]
    )
    assert rc == 0
    m = json.loads(out.read_text())
    assert m["f1"] == 0.0 and m["cme"] is None and m["motp"] is None
    # The tracks' world positions were not shifted: in the world frame they match.
    rc = main(
        [
            "evaluate",
            "--tracks",
            str(tmp_path / "tracks.csv"),
            "--truth",
            str(tmp_path / "truth.csv"),
            "--world",
            "--gate",
            "0.05",
            "--json",
            str(out),
        ]
    )
    assert rc == 0 and json.loads(out.read_text())["f1"] == 1.0


def test_cli_evaluate_no_shared_frames(tmp_path, capsys):
    truth = make_truth(5, {1: (0.0, 10.0, 0, 0, 1, 1, 1)})
    tr = tracks_from_truth(truth)
    tr["frame"] += 50
    csvio.write_truth(tmp_path / "g.csv", truth)
    csvio.write_tracks(tmp_path / "t.csv", tr)
    assert (
        main(["evaluate", "--tracks", str(tmp_path / "t.csv"), "--truth", str(tmp_path / "g.csv")])
        == 2
    )
    err = capsys.readouterr().err
    assert err.startswith("fmcwtrack: error:") and "share no frames" in err and "t.csv" in err


@settings(max_examples=30, deadline=None)
@given(noisy_tracks(), st.integers(0, 2**31))
def test_row_order_within_frames_does_not_matter(case, seed):
    tr, truth = case
    rng = np.random.default_rng(seed)
    a = evaluate(tr, truth)
    b = evaluate(tr[rng.permutation(len(tr))], truth[rng.permutation(len(truth))])
    for k in ("precision", "recall", "f1", "idf1", "gospa"):
        assert a[k] == pytest.approx(b[k], abs=1e-12), k
    for k in ("cme", "bbor"):
        assert (a[k] is None and b[k] is None) or a[k] == pytest.approx(b[k], abs=1e-9), k


def test_motmetrics_backend_agrees_on_a_simulated_run():
    r = sim.simulate_points(sim.load_scenario("dense").with_(frames=30), seed=3)
    rng = np.random.default_rng(1)
    tr = tracks_from_truth(r.truth)
    tr["x"] += rng.normal(0, 0.6, len(tr))
    swap = rng.random(len(tr)) < 0.05
    tr["track_id"][swap] += 1000
    tr = tr[rng.random(len(tr)) > 0.1]
    ours = evaluate(tr, r.truth)
    ref = evaluate(tr, r.truth, mot_backend="motmetrics")
    for k in METRIC_KEYS:
        assert ours[k] == pytest.approx(ref[k], abs=1e-12), k
    assert ours["id_switches"] > 0
    with pytest.raises(FmcwtrackError, match="mot_backend"):
        evaluate(tr, r.truth, mot_backend="trackeval")
