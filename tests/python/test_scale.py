"""Batch evaluation, sweeps and tuning on Dask (fmcwtrack.scale): a real LocalCluster with two
worker processes, against the same units run serially here."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

pytest.importorskip("distributed")
pytest.importorskip("pyarrow")

import fmcwtrack  # noqa: E402
from fmcwtrack import sim  # noqa: E402
from fmcwtrack.errors import FmcwtrackError  # noqa: E402
from fmcwtrack.scale import discover, engine  # noqa: E402
from fmcwtrack.scale.space import load_space  # noqa: E402
from fmcwtrack.sim.output import write_run  # noqa: E402

SCENES = ("crossing", "B-pedestrian-radial", "B-bicycle-tangential", "C")
#: Columns that differ between two runs of the same unit (wall time), or are bookkeeping.
VOLATILE = ("seconds",)


def _simulate(root, n_per_scene=3, frames=30):
    paths = []
    for scene in SCENES:
        for seed in range(1, n_per_scene + 1):
            scen = sim.load_scenario(scene).with_(frames=frames)
            out = os.path.join(root, f"{scene}-s{seed}")
            write_run(sim.simulate_points(scen, seed=seed), out, "points")
            paths.append(out)
    return paths


@pytest.fixture(scope="module")
def recordings(tmp_path_factory):
    root = tmp_path_factory.mktemp("recs")
    _simulate(str(root))
    return str(root)


@pytest.fixture(scope="module")
def client():
    c = engine.open_client(workers=2, quiet=True)
    yield c
    engine.close_client(c)


def _stable(rows):
    return [{k: v for k, v in r.items() if k not in VOLATILE} for r in rows]


@pytest.fixture(scope="module")
def serial(recordings, tmp_path_factory):
    recs = discover([recordings])
    units = engine.make_units(recs, [("default", {}, {})], 2.0, return_tracks=True)
    out = tmp_path_factory.mktemp("serial")
    rows, skipped = engine.run_units(
        None, units, str(out / "parts"), str(out / "tracks"), progress=False
    )
    assert skipped == 0
    return rows, out


def test_discovers_every_simulated_recording(recordings):
    recs = discover([recordings])
    assert len(recs) == 12
    assert all(r.truth and r.ego and r.kind == "detections" for r in recs)
    assert sorted(r.name for r in recs) == sorted(f"{s}-s{i}" for s in SCENES for i in (1, 2, 3))


def test_batch_on_two_workers_equals_a_serial_loop(recordings, client, serial, tmp_path):
    recs = discover([recordings])
    units = engine.make_units(recs, [("default", {}, {})], 2.0, return_tracks=True)
    rows, skipped = engine.run_units(
        client, units, str(tmp_path / "parts"), str(tmp_path / "tracks"), progress=False
    )
    ref_rows, ref_out = serial
    assert skipped == 0
    assert _stable(rows) == _stable(ref_rows)
    assert all(r["error"] is None and r["idf1"] is not None for r in rows)
    for r in recs:
        a = (tmp_path / "tracks" / f"{r.name}.csv").read_bytes()
        assert a == (ref_out / "tracks" / f"{r.name}.csv").read_bytes()
    # The merged table holds each row once, in input order, as Parquet and CSV.
    pq_path, csv_path = engine.write_table(rows, str(tmp_path / "results"))
    back = engine.read_table(pq_path)
    assert [b["recording"] for b in back] == [r.name for r in recs]
    assert [b["idf1"] for b in back] == [r["idf1"] for r in rows]
    assert [b["recording"] for b in engine.read_table(csv_path)] == [r.name for r in recs]


def test_a_worker_killed_mid_batch_loses_and_duplicates_no_row(
    recordings, client, serial, tmp_path
):
    recs = discover([recordings])
    units = engine.make_units(recs, [("default", {}, {})], 2.0)
    pids = list(client.run(os.getpid).values())
    killed = []

    def kill_one(_row):
        if not killed:
            os.kill(pids[0], signal.SIGKILL)
            killed.append(pids[0])

    rows, _ = engine.run_units(
        client, units, str(tmp_path / "parts"), progress=False, on_row=kill_one
    )
    assert killed
    keys = [r["key"] for r in rows]
    assert len(keys) == len(set(keys)) == 12
    assert len(os.listdir(tmp_path / "parts")) == 12
    assert _stable(rows) == _stable([dict(r) for r in serial[0]])
    # The nanny restarts the worker: the cluster has two again for the next test.
    deadline = time.time() + 60
    while len(client.scheduler_info()["workers"]) < 2 and time.time() < deadline:
        time.sleep(0.2)


def test_a_bad_recording_gives_an_error_row_and_the_batch_goes_on(recordings, tmp_path):
    bad = tmp_path / "broken"
    bad.mkdir()
    (bad / "detections.csv").write_text("frame,time,x,y,velocity,amplitude\n0,0.0,1.0,oops,0,1\n")
    recs = discover([recordings, str(bad)])
    units = engine.make_units(recs, [("default", {}, {})], 2.0)
    rows, _ = engine.run_units(None, units, str(tmp_path / "parts"), progress=False)
    errors = {r["recording"]: r["error"] for r in rows if r["error"]}
    assert list(errors) == ["broken"]
    assert "detections.csv" in errors["broken"] and "line 2" in errors["broken"]
    assert sum(r["error"] is None for r in rows) == 12


def _batch_cli(args, **kw):
    # The package this test imported (an in-tree build or the installed one), not the source tree.
    env = dict(os.environ, PYTHONPATH=os.path.dirname(os.path.dirname(fmcwtrack.__file__)))
    return subprocess.Popen(
        [sys.executable, "-m", "fmcwtrack", "batch", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        **kw,
    )


def test_an_interrupted_batch_resumes_where_it_stopped(recordings, client, serial, tmp_path):
    out = tmp_path / "out"
    sched = ["--scheduler", client.scheduler.address]
    p = _batch_cli([recordings, "-o", str(out), "--quiet", *sched])
    parts = out / "parts"
    deadline = time.time() + 120
    while time.time() < deadline and p.poll() is None:
        if parts.is_dir() and len([n for n in os.listdir(parts) if n.endswith(".json")]) >= 3:
            break
        time.sleep(0.05)
    assert p.poll() is None, p.communicate()
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 130, err
    done = len([n for n in os.listdir(parts) if n.endswith(".json")])
    assert 3 <= done < 12
    p = _batch_cli([recordings, "-o", str(out), "--quiet", *sched])
    so, err = p.communicate(timeout=300)
    assert p.returncode == 0, err
    assert f"skipped {done} of 12" in so
    rows = engine.read_table(str(out / "results.parquet"))
    assert len(rows) == 12 and len({r["key"] for r in rows}) == 12
    ref = {r["key"]: r for r in serial[0]}
    for r in rows:
        assert r["idf1"] == ref[r["key"]]["idf1"]
        assert (out / "tracks" / f"{r['recording']}.csv").read_bytes() == (
            serial[1] / "tracks" / f"{r['recording']}.csv"
        ).read_bytes()


def test_manifest_csv_and_toml(recordings, tmp_path):
    names = sorted(os.listdir(recordings))
    csv_m = tmp_path / "m.csv"
    lines = ["recording,tags,name"] + [
        f"{os.path.join(recordings, n)},{'train' if i % 2 else 'test'},{n}"
        for i, n in enumerate(names)
    ]
    csv_m.write_text("\n".join(lines) + "\n")
    recs = discover([str(csv_m)])
    assert [r.name for r in recs] == names
    assert [r.tags for r in recs][:2] == [("test",), ("train",)]
    toml_m = tmp_path / "m.toml"
    toml_m.write_text(
        "".join(
            f'[[recording]]\nrecording = "{os.path.join(recordings, n)}"\ntags = ["train"]\n'
            for n in names[:2]
        )
    )
    assert [r.tags for r in discover([str(toml_m)])] == [("train",), ("train",)]


@pytest.mark.parametrize(
    "text, message",
    [
        ("recording,colour\nx,red\n", "unknown column 'colour'"),
        ("path,tags\nx,train\n", "needs a 'recording' column"),
        ("recording,kind\n{rec},video\n", "kind must be one of"),
    ],
)
def test_bad_manifests_name_the_file_and_line(recordings, tmp_path, text, message):
    rec = os.path.join(recordings, sorted(os.listdir(recordings))[0])
    m = tmp_path / "m.csv"
    m.write_text(text.replace("{rec}", rec))
    if text.startswith("path"):
        # Without a 'recording' header the file is not a manifest: it is read as detections.
        units = engine.make_units(discover([str(m)]), [("default", {}, {})], 2.0)
        row = engine.run_units(None, units, str(tmp_path / "p"), progress=False)[0][0]
        assert "m.csv" in row["error"]
        return
    with pytest.raises(FmcwtrackError, match=message) as e:
        discover([str(m)])
    assert "m.csv" in str(e.value)


def test_space_grid_random_and_errors(tmp_path):
    s = tmp_path / "space.toml"
    s.write_text(
        "[track]\nd_thres_m = [1.5, 2.0]\nacceptance_gate = { low = 0.2, high = 0.4, step = 0.1 }\n"
        "[cluster]\neps_m = { low = 0.8, high = 2.0, log = true }\n"
    )
    space = load_space(s)
    with pytest.raises(FmcwtrackError, match="cluster.eps_m: a grid needs"):
        space.grid()
    pts = space.random(5, seed=3)
    assert pts == space.random(5, seed=3)
    assert all(0.8 <= p["cluster.eps_m"] <= 2.0 and p["track.d_thres_m"] in (1.5, 2.0) for p in pts)
    s.write_text(
        "[track]\nd_thres_m = [1.5, 2.0]\nacceptance_gate = { low = 0.2, high = 0.4, step = 0.1 }\n"
    )
    grid = load_space(s).grid()
    assert len(grid) == 6 and {g["track.acceptance_gate"] for g in grid} == {0.2, 0.3, 0.4}
    s.write_text("[track]\nd_thres = [1.5]\n")
    with pytest.raises(FmcwtrackError, match="d_thres"):
        load_space(s).check({})
    s.write_text("[tracker]\nd_thres_m = [1.5]\n")
    with pytest.raises(FmcwtrackError, match=r"unknown table \[tracker\]"):
        load_space(s)


def _cli(*args):
    from fmcwtrack.cli import main

    return main(list(args))


def test_sweep_writes_one_row_per_configuration_and_recording(recordings, client, tmp_path, capsys):
    space = tmp_path / "space.toml"
    space.write_text("[track]\nd_thres_m = [1.5, 2.5]\n")
    rec = [os.path.join(recordings, n) for n in sorted(os.listdir(recordings))[:2]]
    out = tmp_path / "sweep"
    assert (
        _cli(
            "sweep",
            *rec,
            "--space",
            str(space),
            "-o",
            str(out),
            "--scheduler",
            client.scheduler.address,
            "--quiet",
        )
        == 0
    )
    rows = engine.read_table(str(out / "sweep.parquet"))
    assert len(rows) == 6
    assert sorted({r["config"] for r in rows}) == ["base", "c1", "c2"]
    assert {r["param.track.d_thres_m"] for r in rows if r["config"] != "base"} == {1.5, 2.5}
    assert (out / "configs" / "c2.toml").read_text().count("d_thres_m = 2.5") == 1
    assert "3 configurations x 2 recordings = 6 runs" in capsys.readouterr().out


def test_tune_finds_no_worse_than_base_and_resumes(recordings, client, tmp_path, capsys):
    names = sorted(os.listdir(recordings))
    m = tmp_path / "m.csv"
    train = [n for n in names if n.endswith(("-s1", "-s2"))][:3]
    test = [n for n in names if n.endswith("-s3")][:2]
    m.write_text(
        "recording,tags\n"
        + "".join(f"{os.path.join(recordings, n)},train\n" for n in train)
        + "".join(f"{os.path.join(recordings, n)},test\n" for n in test)
    )
    space = tmp_path / "space.toml"
    space.write_text("[track]\nacceptance_gate = { low = 0.1, high = 0.6 }\n")
    out = tmp_path / "tune"
    args = [str(m), "--space", str(space), "-o", str(out), "--quiet", "--seed", "1"]
    args += ["--scheduler", client.scheduler.address]
    assert _cli("tune", *args, "--trials", "3") == 0
    trials = engine.read_table(str(out / "trials.parquet"))
    assert len(trials) == 3
    values = [t["value"] for t in trials]
    assert max(values) >= values[0]  # trial 0 is the base parameters
    rows = engine.read_table(str(out / "tune.parquet"))
    assert {(r["split"], r["config"]) for r in rows} == {
        ("train", "base"),
        ("train", "best"),
        ("test", "base"),
        ("test", "best"),
    }
    assert (out / "history.png").stat().st_size > 0 and (out / "report.md").is_file()
    # The best parameters are a valid --params file for track.
    det = os.path.join(recordings, test[0], "detections.csv")
    assert (
        _cli("track", det, "--params", str(out / "best.toml"), "-o", str(tmp_path / "t.csv")) == 0
    )
    capsys.readouterr()
    assert _cli("tune", *args, "--trials", "4") == 0
    assert len(engine.read_table(str(out / "trials.parquet"))) == 4
    assert "3 of 4 trials done" in capsys.readouterr().out


def test_worst_group_value_is_the_smallest_group_gain():
    from fmcwtrack.scale.tune import group_means, worst_group_value

    groups = {"a1": "A", "a2": "A", "b1": "B"}
    base = {"a1": 0.8, "a2": 0.6, "b1": 0.9}
    now = {"a1": 0.9, "a2": 0.7, "b1": 0.85}  # A +0.10, B -0.05
    assert group_means(now, groups) == pytest.approx({"A": 0.8, "B": 0.85})
    assert worst_group_value(now, base, groups) == pytest.approx(-0.05 + 1e-3 * 0.025)
    assert worst_group_value(base, base, groups) == 0.0
    assert worst_group_value({**now, "b1": None}, base, groups) < -0.8  # a failure counts 0


@pytest.mark.parametrize("aggregate", ["worst-group", "worst-recording", "constrained"])
def test_tune_worst_group_never_lowers_a_training_group(
    recordings, client, tmp_path, capsys, aggregate
):
    names = sorted(os.listdir(recordings))
    scenes = sorted({n.rsplit("-s", 1)[0] for n in names})[:2]
    m = tmp_path / "m.csv"
    rows = ["recording,tags"]
    for n in names:
        scene, seed = n.rsplit("-s", 1)
        if scene in scenes and seed in ("1", "2", "3"):
            rows.append(
                f"{os.path.join(recordings, n)},{'test' if seed == '3' else 'train'} {scene}"
            )
    m.write_text("\n".join(rows) + "\n")
    space = tmp_path / "space.toml"
    space.write_text("[track]\nacceptance_gate = { low = 0.1, high = 0.9 }\n")
    out = tmp_path / "tune"
    args = [str(m), "--space", str(space), "-o", str(out), "--quiet", "--seed", "2"]
    args += ["--scheduler", client.scheduler.address, "--aggregate", aggregate]
    assert _cli("tune", *args, "--trials", "4") == 0
    printed = capsys.readouterr().out
    assert "smallest IDF1 gain over 2 groups" in printed
    trials = engine.read_table(str(out / "trials.parquet"))
    if aggregate != "constrained":  # a gain: the base trial scores 0 (constrained: its mean)
        assert trials[0]["value"] == 0.0
    report = (out / "report.md").read_text()
    assert "## train groups" in report and "## test groups" in report
    table = engine.read_table(str(out / "tune.parquet"))
    for scene in scenes:
        per = {
            cfg: np.mean(
                [
                    r["idf1"]
                    for r in table
                    if r["split"] == "train"
                    and r["config"] == cfg
                    and r["recording"].startswith(scene)
                ]
            )
            for cfg in ("base", "best")
        }
        assert per["best"] >= per["base"] - 1e-12
    if aggregate == "worst-recording":  # and every training recording on its own
        train = [r for r in table if r["split"] == "train"]
        for rec in {r["recording"] for r in train}:
            got = {r["config"]: r["idf1"] for r in train if r["recording"] == rec}
            assert got["best"] >= got["base"] - 1e-12, rec


def test_tune_refuses_an_unknown_aggregate(recordings, tmp_path, capsys):
    space = tmp_path / "space.toml"
    space.write_text("[track]\nacceptance_gate = { low = 0.1, high = 0.9 }\n")
    args = [recordings, "--space", str(space), "-o", str(tmp_path / "t"), "--quiet"]
    with pytest.raises(SystemExit) as e:
        _cli("tune", *args, "--aggregate", "median")
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert "--aggregate" in err and "constrained" in err and "Traceback" not in err
    from fmcwtrack.errors import FmcwtrackError
    from fmcwtrack.scale.tune import run_tune

    with pytest.raises(FmcwtrackError, match="aggregate must be one of"):
        run_tune(None, None, {}, [], [], str(tmp_path), 1, aggregate="median")


def test_batch_refuses_an_output_folder_holding_an_input(recordings, capsys):
    rec = os.path.join(recordings, sorted(os.listdir(recordings))[0])
    assert _cli("batch", rec, "-o", recordings, "--quiet") == 2
    assert "holds an input" in capsys.readouterr().err


def test_parts_written_atomically_are_reused_only_for_the_same_params(recordings, tmp_path):
    recs = discover([recordings])[:2]
    u1 = engine.make_units(recs, [("a", {}, {})], 2.0)
    u2 = engine.make_units(recs, [("b", {"track": {"d_thres_m": 1.5}}, {})], 2.0)
    assert {u["key"] for u in u1}.isdisjoint({u["key"] for u in u2})
    rows, skipped = engine.run_units(None, u1, str(tmp_path / "p"), progress=False)
    assert skipped == 0
    again, skipped = engine.run_units(None, u1, str(tmp_path / "p"), progress=False)
    assert skipped == 2 and _stable(again) == _stable(rows)
    assert not [n for n in os.listdir(tmp_path / "p") if n.endswith(".tmp")]
    assert (
        json.loads((tmp_path / "p" / f"{u1[0]['key']}.json").read_text())["recording"]
        == recs[0].name
    )
    assert np.isfinite(rows[0]["idf1"])


def test_report_batch_lists_every_recording_with_a_plot(recordings, serial, tmp_path):
    rows = serial[0]
    pq_path, _ = engine.write_table(rows, str(tmp_path / "results"))
    assert _cli("report", "--batch", pq_path, "-o", str(tmp_path / "rep")) == 0
    text = (tmp_path / "rep" / "report.md").read_text()
    for r in rows:
        assert f"| {r['recording']} | default |" in text
    assert (
        "## Summary by configuration" in text
        and (tmp_path / "rep" / "batch.png").stat().st_size > 0
    )
    assert (
        _cli("report", "--batch", str(tmp_path / "missing.parquet"), "-o", str(tmp_path / "r2"))
        == 2
    )


def test_a_space_over_an_unset_optional_parameter_still_starts_from_the_base(tmp_path):
    import optuna

    from fmcwtrack.scale.tune import _enqueue_base

    space_file = tmp_path / "s.toml"
    space_file.write_text(
        "[cluster]\nvelocity_scale_s = { low = 0.5, high = 8.0 }\neps_m = { low = 1.0, high = 3.0 }\n"
    )
    space = load_space(space_file)
    study = optuna.create_study(direction="maximize")
    _enqueue_base(study, space, {})
    trial = study.ask()
    assert trial.suggest_float("cluster.eps_m", 1.0, 3.0) == 2.0  # the default, from the base
