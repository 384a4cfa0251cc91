"""Metrics over every frame of the run: frames without truth count their false tracks, empty
truth is valid, ``frames=`` / ``--frames A:B`` / ``--detections`` choose the run; one matching
(CLEAR-MOT's) behind every count; finite gates; GOSPA's p = inf and large p.

References: py-motmetrics' own ``test_mota_motp`` fixture and its precision/recall; Stone Soup's
OSPA p = inf cases (0.5, 0.2 and 10) and its GOSPA; an exact log-domain brute force for p = 400.
"""

from __future__ import annotations

import itertools
import json
import math
import re

import motmetrics as mm
import numpy as np
import pytest

from fmcwtrack.cli import main
from fmcwtrack.errors import FmcwtrackError
from fmcwtrack.io import csv as csvio
from fmcwtrack.io.schema import DETECTIONS_DTYPE, TRACKS_DTYPE, TRUTH_DTYPE
from fmcwtrack.metrics import evaluate, evaluate_detailed, gospa_frame


def rows(dtype, items):
    """items: (frame, id, x, y) -> rows of ``dtype`` with 1 x 1 m boxes."""
    out = np.zeros(len(items), dtype)
    for k, (f, i, x, y) in enumerate(items):
        out[k]["frame"], out[k]["time"] = f, 0.1 * f
        out[k]["track_id" if "track_id" in dtype.names else "id"] = i
        out[k]["x"], out[k]["y"] = x, y
        out[k]["world_x"], out[k]["world_y"] = x, y
        out[k]["xmin"], out[k]["xmax"] = x - 0.5, x + 0.5
        out[k]["ymin"], out[k]["ymax"] = y - 0.5, y + 0.5
    if "status" in dtype.names:
        out["status"] = "confirmed"
    if "class" in dtype.names:
        out["class"] = "pedestrian"
    return out


def motmetrics_fixture():
    """py-motmetrics' test_mota_motp, as its accumulator sees it."""
    acc = mm.MOTAccumulator()
    acc.update([], [1, 2], [], frameid=0)  # all FP
    acc.update([1, 2], [], [], frameid=1)  # all miss
    acc.update([1, 2], [1, 2], [[1, 0.5], [0.3, 1]], frameid=2)  # match
    acc.update([1, 2], [1, 2], [[0.2, np.nan], [np.nan, 0.1]], frameid=3)  # switch
    acc.update([1, 2], [1, 2], [[5, 1], [1, 5]], frameid=4)  # history beats a better match
    acc.update([], [], [], frameid=5)  # no data
    names = ["num_false_positives", "num_misses", "num_switches", "num_matches", "mota"]
    names += ["precision", "recall", "num_frames"]
    return mm.metrics.create().compute(acc, metrics=names, return_dataframe=False)


def fixture_as_positions():
    """The same events from positions, with our 2 m gate: frame 2 pairs truth 1 with track 2
    and truth 2 with track 1; frame 3 swaps both; frame 4 keeps frame 3's pairs (1.9 m each)
    although the crossed pairs are 0.1 m."""
    truth = rows(
        TRUTH_DTYPE,
        [(f, 1, 0.0, 10.0) for f in (1, 2, 3, 4)] + [(f, 2, 2.0, 10.0) for f in (1, 2, 3, 4)],
    )
    tracks = rows(
        TRACKS_DTYPE,
        [(0, 1, -20.0, 30.0), (0, 2, 20.0, 30.0)]
        + [(2, 1, 2.3, 10.0), (2, 2, 0.5, 10.0)]
        + [(3, 1, -0.2, 10.0), (3, 2, 2.1, 10.0)]
        + [(4, 1, 1.9, 10.0), (4, 2, 0.1, 10.0)],
    )
    return tracks, truth


def test_motmetrics_mota_motp_fixture():
    ref = motmetrics_fixture()
    assert ref["num_false_positives"] == 2 and ref["mota"] == pytest.approx(0.25)
    tracks, truth = fixture_as_positions()
    for kw in ({}, {"frames": range(0, 6)}, {"mot_backend": "motmetrics"}):
        ev = evaluate_detailed(tracks, truth, **kw)
        assert ev.counts["fp"] == ref["num_false_positives"] == 2, kw
        assert ev.counts["fn"] == ref["num_misses"] == 2, kw
        assert ev.metrics["id_switches"] == ref["num_switches"] == 2, kw
        assert ev.counts["tp"] == ref["num_matches"] + ref["num_switches"], kw
        assert ev.metrics["mota"] == pytest.approx(ref["mota"], abs=1e-12), kw
        assert ev.metrics["precision"] == pytest.approx(ref["precision"], abs=1e-12), kw
        assert ev.metrics["recall"] == pytest.approx(ref["recall"], abs=1e-12), kw
    assert evaluate_detailed(tracks, truth, frames=range(6)).counts["frames"] == ref["num_frames"]
    assert evaluate_detailed(tracks, truth).counts["frames"] == 5  # frames 0..4 have rows


def test_false_tracks_after_every_object_left_are_counted():
    truth = rows(TRUTH_DTYPE, [(f, 1, 0.0, 10.0) for f in range(5)])
    tracks = rows(TRACKS_DTYPE, [(f, 7, 0.1, 10.0) for f in range(5)])
    lingering = rows(TRACKS_DTYPE, [(f, 8, 5.0, 20.0) for f in range(5, 10)])
    m = evaluate_detailed(np.concatenate([tracks, lingering]), truth)
    assert m.counts["frames"] == 10 and m.counts["fp"] == 5 and m.counts["tp"] == 5
    assert m.metrics["mota"] == pytest.approx(1 - 5 / 5)
    assert m.metrics["precision"] == pytest.approx(0.5) and m.metrics["recall"] == 1.0
    # GOSPA: 0.1 m in frames 0-4, one false object, (c^2 / 2)^(1/2) = sqrt(2), in frames 5-9.
    assert m.metrics["gospa"] == pytest.approx((5 * 0.1 + 5 * math.sqrt(2)) / 10)
    # An explicit run: only its frames count; frames without any rows still count for GOSPA.
    first = evaluate_detailed(np.concatenate([tracks, lingering]), truth, frames=range(0, 5))
    assert first.counts["fp"] == 0 and first.metrics["mota"] == 1.0
    longer = evaluate(tracks, truth, frames=range(0, 20))
    assert longer["gospa"] == pytest.approx(5 * 0.1 / 20)
    listed = evaluate(np.concatenate([tracks, lingering]), truth, frames=np.arange(3, 7))
    assert listed["precision"] == pytest.approx(0.5)


def test_empty_truth_is_valid_and_all_false_positives():
    tracks = rows(TRACKS_DTYPE, [(f, 3, 1.0, 8.0) for f in range(4)])
    ev = evaluate_detailed(tracks, np.zeros(0, TRUTH_DTYPE))
    assert ev.counts["fp"] == 4 and ev.counts["tp"] == 0 and ev.counts["truth_rows"] == 0
    assert ev.metrics["mota"] is None and ev.metrics["precision"] == 0.0
    assert ev.metrics["gospa"] == pytest.approx(math.sqrt(2.0))
    nothing = evaluate_detailed(tracks[:0], np.zeros(0, TRUTH_DTYPE), frames=range(3))
    assert nothing.counts["frames"] == 3 and nothing.metrics["gospa"] == 0.0
    with pytest.raises(FmcwtrackError, match="frames"):
        evaluate(tracks, np.zeros(0, TRUTH_DTYPE), frames=range(0))
    with pytest.raises(FmcwtrackError, match="frames"):
        evaluate(tracks, np.zeros(0, TRUTH_DTYPE), frames=[0.5, 1.5])


def test_precision_and_recall_use_the_clear_mot_matches():
    # Frame 0: truth 1 with track 1. Frame 1: track 1 stays with truth 1 (history) although the
    # per-frame optimum would pair truth 1 with track 2 and truth 2 with track 1.
    truth = rows(TRUTH_DTYPE, [(0, 1, 0.0, 10.0), (1, 1, 0.0, 10.0), (1, 2, 3.0, 10.0)])
    tracks = rows(TRACKS_DTYPE, [(0, 1, 0.0, 10.0), (1, 1, 1.5, 10.0), (1, 2, -1.0, 10.0)])
    ev = evaluate_detailed(tracks, truth)
    acc = mm.MOTAccumulator(auto_id=False)
    for f in (0, 1):
        g, h = truth[truth["frame"] == f], tracks[tracks["frame"] == f]
        d = np.hypot(g["x"][:, None] - h["x"][None, :], g["y"][:, None] - h["y"][None, :])
        d[d > 2.0] = np.nan
        acc.update(g["id"].tolist(), h["track_id"].tolist(), d, frameid=f)
    ref = mm.metrics.create().compute(
        acc, metrics=["precision", "recall", "mota"], return_dataframe=False
    )
    assert ev.counts["tp"] == 2  # the per-frame optimum would have 3
    assert ev.metrics["precision"] == pytest.approx(ref["precision"]) == pytest.approx(2 / 3)
    assert ev.metrics["recall"] == pytest.approx(ref["recall"])
    assert ev.metrics["mota"] == pytest.approx(ref["mota"])
    assert ev.metrics["f1"] == pytest.approx(2 * 2 / (3 + 3))


def test_gate_must_be_finite_and_huge_gates_work():
    truth = rows(TRUTH_DTYPE, [(0, 1, 0.0, 10.0), (1, 1, 0.0, 10.0)])
    tracks = rows(TRACKS_DTYPE, [(0, 5, 0.5, 10.0), (1, 5, 0.5, 10.0), (1, 6, 9.0, 10.0)])
    for bad in (math.inf, -math.inf, math.nan):
        with pytest.raises(FmcwtrackError, match="must be finite"):
            evaluate(tracks, truth, gate=bad)
    m = evaluate(tracks, truth, gate=1e308)
    assert m["precision"] == pytest.approx(2 / 3) and math.isfinite(m["gospa"])
    assert m["gospa"] == pytest.approx((0.5 + 1e308 / math.sqrt(2)) / 2, rel=1e-12)


def _rc(argv) -> int:
    """The CLI's exit code, whether main returns it or argparse exits."""
    try:
        return main(argv)
    except SystemExit as e:
        return int(e.code)


def _write_case(tmp_path):
    truth = rows(TRUTH_DTYPE, [(f, 1, 0.0, 10.0) for f in range(3)])
    tracks = rows(TRACKS_DTYPE, [(f, 4, 0.2, 10.0) for f in range(6)])
    dets = np.zeros(8, DETECTIONS_DTYPE)
    dets["frame"] = np.arange(8)
    dets["time"] = 0.1 * np.arange(8)
    dets["y"] = dets["range"] = 10.0
    csvio.write_truth(tmp_path / "g.csv", truth)
    csvio.write_tracks(tmp_path / "t.csv", tracks)
    csvio.write_detections(tmp_path / "d.csv", dets)
    return ["evaluate", "--tracks", str(tmp_path / "t.csv"), "--truth", str(tmp_path / "g.csv")]


def test_cli_evaluate_run_frames(tmp_path, capsys):
    base = _write_case(tmp_path)
    out = tmp_path / "m.json"
    assert main([*base, "--json", str(out)]) == 0  # frames 0..5: three false rows
    m = json.loads(out.read_text())
    assert m["precision"] == pytest.approx(0.5) and m["mota"] == pytest.approx(1 - 3 / 3)
    assert main([*base, "--frames", "0:3", "--json", str(out)]) == 0
    assert json.loads(out.read_text())["precision"] == 1.0
    assert main([*base, "--detections", str(tmp_path / "d.csv"), "--json", str(out)]) == 0
    assert json.loads(out.read_text())["gospa"] == pytest.approx(
        (3 * 0.2 + 3 * math.sqrt(8.0) / 2) / 8
    )  # 8 frames: 3 matched at 0.2 m, 3 with one false track ((c^2/2)^(1/2) = 2/sqrt(2))
    # An empty truth file is valid: every track row is a false positive.
    csvio.write_truth(tmp_path / "empty.csv", np.zeros(0, TRUTH_DTYPE))
    assert main([*base[:3], "--truth", str(tmp_path / "empty.csv"), "--json", str(out)]) == 0
    m = json.loads(out.read_text())
    assert m["mota"] is None and m["precision"] == 0.0 and m["recall"] == 0.0
    assert re.search(r"TP / FP / FN +0 / 6 / 0", capsys.readouterr().out)
    for bad in ("3", "a:b", "5:2", "-1:4", "1:2:3"):
        assert _rc([*base, f"--frames={bad}"]) == 2, bad
        err = capsys.readouterr().err
        assert err.startswith("fmcwtrack: error: --frames") and err.count("\n") == 1, err


@pytest.mark.parametrize("gate", ["inf", "-inf", "nan"])
def test_cli_gate_inf_is_rejected_as_not_finite(tmp_path, capsys, gate):
    base = _write_case(tmp_path)
    assert _rc([*base, f"--gate={gate}"]) == 2
    err = capsys.readouterr().err
    assert "--gate" in err and "must be finite" in err and err.count("\n") == 1
    compare = ["compare", "--tracks", base[2], "--reference", base[2], f"--gate={gate}"]
    assert _rc(compare) == 2
    err = capsys.readouterr().err
    assert "--gate" in err and "must be finite" in err and err.count("\n") == 1


def test_cli_huge_gate_no_overflow(tmp_path, capsys):
    base = _write_case(tmp_path)
    out = tmp_path / "m.json"
    assert main([*base, "--gate", "1e15", "--json", str(out)]) == 0  # the largest CLI value
    m = json.loads(out.read_text())
    assert math.isfinite(m["gospa"]) and m["mota"] == pytest.approx(0.0)
    capsys.readouterr()
    assert _rc([*base, "--gate", "1e308"]) == 2  # beyond the CLI's range: one line
    err = capsys.readouterr().err
    assert "--gate" in err and err.count("\n") == 1 and "Traceback" not in err


# ----------------------------------------------------------------------------------------------
# GOSPA: p = inf, large p, huge c.


def gospa_log_brute(X, Y, c, p, alpha):
    """GOSPA from its definition with every power taken in logs (exact for any p)."""
    best_log = math.inf
    for k in range(min(len(X), len(Y)) + 1):
        for xs in itertools.combinations(range(len(X)), k):
            for ys in itertools.permutations(range(len(Y)), k):
                logs = [p * math.log(max(min(math.dist(X[i], Y[j]), c), 1e-300))
                        for i, j in zip(xs, ys, strict=True)]  # fmt: skip
                left = len(X) + len(Y) - 2 * k
                if left:
                    logs.append(p * math.log(c) - math.log(alpha) + math.log(left))
                if not logs:
                    return 0.0
                top = max(logs)
                total = top + math.log(sum(math.exp(v - top) for v in logs))
                best_log = min(best_log, total)
    return math.exp(best_log / p)


def line(values):
    return np.array([[v, 0.0] for v in values], float)


def test_gospa_p_inf_is_the_max_form():
    # Stone Soup's OSPA p = inf cases: 5 truths at i, tracks at i + 0.5 / i + 1.2 vs i + 1, c = 10.
    truth = line(range(5))
    assert gospa_frame(truth, line(np.arange(5) + 0.5), c=10, p=math.inf) == pytest.approx(0.5)
    assert gospa_frame(line(np.arange(5) + 1), line(np.arange(5) + 1.2), 10, math.inf) == (
        pytest.approx(0.2)
    )
    assert gospa_frame(truth, line(np.arange(4) + 0.5), c=10, p=math.inf) == 10.0  # cardinality
    assert gospa_frame(line([]), line([]), c=10, p=math.inf) == 0.0
    # The bottleneck: the assignment with the smallest largest pair, not the smallest sum.
    X, Y = line([0.0, 3.0]), line([2.0, 5.0])  # sums: 2 + 2 = 4 or 5 + 1 = 6; max 2 either way
    assert gospa_frame(X, Y, c=10, p=math.inf) == pytest.approx(2.0)
    X, Y = line([0.0, 10.0]), line([4.5, 10.1])  # pairs (4.5, 0.1): max 4.5; crossed: 10.1, 5.5
    assert gospa_frame(X, Y, c=20, p=math.inf) == pytest.approx(4.5)
    # Large p tends to it.
    assert gospa_frame(X, Y, c=20, p=400) == pytest.approx(4.5, rel=1e-2)


def test_gospa_p_inf_against_stone_soup():
    ss = pytest.importorskip("stonesoup.metricgenerator.ospametric")
    from stonesoup.types.state import State

    gen = ss.OSPAMetric(c=10, p=np.inf)
    rng = np.random.default_rng(5)
    for _ in range(20):
        n = int(rng.integers(1, 5))
        X = rng.uniform(0, 6, (n, 2))
        Y = X + rng.normal(0, 0.3, (n, 2))  # near pairs: Stone Soup's min-sum pairing is the
        # bottleneck pairing here
        m = int(rng.integers(0, 2))
        Y = np.vstack([Y, rng.uniform(0, 6, (m, 2))])
        t = None
        xs = [State(state_vector=[[a], [b]], timestamp=t) for a, b in X]
        ys = [State(state_vector=[[a], [b]], timestamp=t) for a, b in Y]
        ref = gen.compute_OSPA_distance(ys, xs).value
        assert gospa_frame(X, Y, c=10, p=math.inf) == pytest.approx(ref, rel=1e-12)


def test_gospa_finite_p_against_stone_soup():
    ss = pytest.importorskip("stonesoup.metricgenerator.ospametric")
    from stonesoup.types.state import State

    rng = np.random.default_rng(9)
    for p in (1, 2):
        gen = ss.GOSPAMetric(c=3.0, p=p)
        for _ in range(15):
            X = rng.uniform(0, 8, (int(rng.integers(0, 5)), 2))
            Y = rng.uniform(0, 8, (int(rng.integers(1, 5)), 2))
            xs = [State(state_vector=[[a], [b]], timestamp=0) for a, b in X]
            ys = [State(state_vector=[[a], [b]], timestamp=0) for a, b in Y]
            ref = gen.compute_gospa_metric(ys, xs)[0].value["distance"]
            assert gospa_frame(X, Y, c=3.0, p=p) == pytest.approx(ref, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("p", [50.0, 400.0, 5000.0])
def test_gospa_large_p_is_exact_and_does_not_overflow(p):
    rng = np.random.default_rng(int(p))
    for _ in range(15):
        X = rng.uniform(0, 2, (int(rng.integers(0, 4)), 2))
        Y = rng.uniform(0, 2, (int(rng.integers(0, 4)), 2))
        c = float(rng.choice([0.5, 10.0, 1e300]))
        alpha = float(rng.choice([1.0, 2.0]))
        got = gospa_frame(X, Y, c=c, p=p, alpha=alpha)
        assert got == pytest.approx(gospa_log_brute(X, Y, c, p, alpha), rel=1e-9)


def test_gospa_rejects_bad_parameters():
    X = line([0.0])
    for kw in ({"c": math.inf}, {"c": math.nan}, {"p": math.nan}, {"p": 0.5}, {"alpha": 0}):
        with pytest.raises(ValueError, match="GOSPA"):
            gospa_frame(X, X, **kw)
    assert gospa_frame(X, line([]), c=1e308, p=2) == pytest.approx(1e308 / math.sqrt(2))
