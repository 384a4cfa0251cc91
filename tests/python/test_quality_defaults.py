"""Quality of the default clustering + tracking parameters on the point-level simulator.

The tracking issue's goal for the defaults (what ``fmcwtrack track detections.csv`` gives with
no flags): MOTA >= 0.85 and IDF1 >= 0.90 on experiment B (every member), crossing pedestrians
and static targets (A), counting every object, static clutter included (gate 2 m). This is the
fast subset (seed 1 of each scene) of ``tools/tune/evaluate_defaults.py``; docs/tuning.md has
the full table over 5 seeds. Thresholds are the goal where seed 1 meets it, else what seed 1
measured minus 0.02 (the runs are deterministic: same seed, same numbers).
"""

from __future__ import annotations

import importlib.util
import os

import pytest

from fmcwtrack.cluster import ClusterParams
from fmcwtrack.track import TrackParams

_PATH = os.path.join(
    os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "tune", "evaluate_defaults.py"
)
_spec = importlib.util.spec_from_file_location("evaluate_defaults", _PATH)
ed = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(ed)

GOAL = (ed.GOAL_MOTA, ed.GOAL_IDF1)
#: (MOTA, IDF1) floors for seed 1 with the defaults, weighted similarity.
FLOORS = {
    "A": GOAL,
    "crossing": GOAL,
    "B-pedestrian-radial": GOAL,
    "B-pedestrian-tangential": GOAL,
    "B-bicycle-radial": GOAL,
    "B-bicycle-tangential": GOAL,
    # Seed 1 measures 0.931 / 0.965 with the rigid-body rules and the extent match, 0.825 / 0.914
    # without them.
    "B-sedan-radial": GOAL,
    "B-sedan-tangential": GOAL,
}
#: Reported scenes (not in the goal): floors at what seed 1 measured minus 0.02.
#: dense: 0.673 / 0.797 (0.722 / 0.774 without the rigid-body rules, which merge some
#: pedestrians walking beside a car into its track; docs/tuning.md).
REPORTED = {"default": (0.945, 0.91), "dense": (0.653, 0.777)}


@pytest.mark.parametrize("scene", list(FLOORS) + list(REPORTED))
def test_defaults_reach_the_quality_goal(scene):
    row = ed.evaluate_scene(scene, [1], TrackParams(), ClusterParams())
    mota, idf1 = (FLOORS | REPORTED)[scene]
    assert row["mota"] >= mota, (scene, row)
    assert row["idf1"] >= idf1, (scene, row)
    if scene in FLOORS:
        assert row["f1"] >= 0.9, (scene, row)


def test_script_uses_the_defaults_and_both_associators(tmp_path, capsys):
    out = tmp_path / "q.json"
    assert ed.main(["--seeds", "1", "--scenes", "crossing", "--json", str(out)]) == 0
    import json

    data = json.loads(out.read_text())
    assert data["overrides"] == {"track": {}, "cluster": {}}
    ws = data["results"]["weighted_similarity"][0]
    gnn = data["results"]["mahalanobis_gnn"][0]
    assert ws["scene"] == gnn["scene"] == "crossing"
    # The baseline runs the same pipeline with only the associator changed, and still tracks.
    assert gnn["f1"] > 0.8
    assert ws["mota"] >= GOAL[0] and ws["idf1"] >= GOAL[1]
    text = capsys.readouterr().out
    assert "| crossing |" in text and "mahalanobis_gnn" in text


def test_overrides_change_the_result():
    # The evaluation is not blind to the parameters: the old clustering defaults (eps 1 m, no
    # velocity scaling, single strong plots dropped) lose the pedestrians and split the rail.
    old = ClusterParams(eps_m=1.0, velocity_scale_s=0.0, min_strong_cluster_size=2)
    row = ed.evaluate_scene("B-pedestrian-tangential", [1], TrackParams(), old)
    assert row["mota"] < 0.7


@pytest.mark.parametrize(
    "field, value",
    [
        ("box_centre_weight", -0.1),
        ("box_centre_weight", 1.5),
        ("static_merge_margin_m", -1.0),
        ("static_merge_speed_mps", float("nan")),
        ("extent_memory_s", -0.5),
        ("moving_merge_margin_m", -1.0),
        ("moving_merge_speed_mps", float("inf")),
        ("moving_duplicate_max_hits", -1),
        ("moving_merge_min_doppler_mps", -0.1),
        ("hold_out_max_speed_mps", -1.0),
        ("extent_match_min_area_m2", -4.0),
        ("extent_match_anchor_speed_mps", float("nan")),
        ("extent_match_min_speed_mps", -2.0),
    ],
)
def test_new_tracker_parameters_are_validated(field, value):
    from fmcwtrack.errors import FmcwtrackError

    with pytest.raises(FmcwtrackError, match=field):
        TrackParams(**{field: value})


def test_each_extended_target_rule_matters_on_its_scene():
    # Switching one rule off loses what it is there for (seed 1, the sedan approaching
    # radially, seen from the front): the box-centre measurement point and the extent memory.
    base = ed.evaluate_scene("B-sedan-radial", [1], TrackParams(), ClusterParams())
    for off in (TrackParams(box_centre_weight=0.0), TrackParams(extent_memory_s=0.0)):
        row = ed.evaluate_scene("B-sedan-radial", [1], off, ClusterParams())
        assert row["mota"] < base["mota"] - 0.04, (off, row, base)
