"""`fmcwtrack report`, end to end on a short run: every table, figure and JSON key it promises."""

import json
import os
import subprocess
import sys

import fmcwtrack

ENV = dict(os.environ, PYTHONPATH=os.path.dirname(os.path.dirname(fmcwtrack.__file__)))


def test_report_writes_tables_figures_and_json(tmp_path):
    out = tmp_path / "rep"
    p = subprocess.run(
        [sys.executable, "-m", "fmcwtrack", "report", "--quick", "--frames", "12", "-o", str(out)],
        capture_output=True,
        text=True,
        env=ENV,
        timeout=600,
    )
    assert p.returncode == 0, p.stderr
    md = (out / "report.md").read_text()
    # The paper's table: one row per class x direction of B, plus A and the harder scenes.
    for row in ("| A | static |", "| sedan | radial |", "| bicycle | tangential |", "| dense |"):
        assert row in md, row
    assert "| 0.193 | 0.788 |" in md  # the paper's own figures beside ours
    # The ablation: the default, the baseline and each weight removed in turn.
    for v in ("weighted similarity (default)", "Mahalanobis GNN baseline", "without velocity"):
        assert v in md, v
    assert "first 12 frames" in md
    # The baseline preset beside the defaults on every scene, the motion scenes included.
    assert "## Defaults and the baseline preset" in md
    for scene in ("A", "crossing", "stop_and_go", "standing_people", "parked_pair"):
        assert f"| {scene} | 1 |" in md, scene
    # Experiment A per object: all six objects, the posts among them.
    assert "## Experiment A per object" in md
    assert md.count("| post | 0.15 x 0.15 |") == 2 and "| sedan | 1.80 x 4.50 |" in md
    for fig in ("metrics.png", "ablation.png", "bev_crossing.png", "range_doppler.png"):
        assert (out / fig).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", fig
        assert f"]({fig})" in md
    assert (out / "crossing.gif").read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    rep = json.loads((out / "report.json").read_text())
    assert {r["scenario"] for r in rep["runs"]} >= {"A", "C", "crossing", "dense", "default"}
    keys = {"mota", "motp", "idf1", "id_switches", "precision", "recall", "f1", "cme", "bbor"}
    assert all(keys <= set(r["metrics"]) for r in rep["runs"])
    assert all(r["timings"]["frames"] == 12 for r in rep["runs"])
    assert {(r["scenario"], r["seed"]) for r in rep["baseline"]} == {
        (r["scenario"], r["seed"]) for r in rep["runs"]
    }
    assert all(keys <= set(r["baseline"]) and keys <= set(r["defaults"]) for r in rep["baseline"])
    assert "runs in" in p.stdout  # says how long it took


def test_report_rejects_bad_frame_count(tmp_path):
    p = subprocess.run(
        [sys.executable, "-m", "fmcwtrack", "report", "--frames", "0", "-o", str(tmp_path / "r")],
        capture_output=True,
        text=True,
        env=ENV,
    )
    assert p.returncode == 2
    assert p.stderr.strip() == "fmcwtrack: error: --frames must be in [1, 100000], got 0"
