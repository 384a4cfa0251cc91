"""CI-sized soak: 20,000 simulated frames (16.7 min at 20 Hz) through cluster + track.

The full hour is ``tools/soak`` (docs/reliability.md). Here the same harness runs on 20,000
frames and every check must hold: no track ID reused, finite state, every covariance symmetric
positive-definite, resident memory flat, per-frame time steady.
"""

from __future__ import annotations

import importlib.machinery
import importlib.util
import pathlib

import numpy as np
import pytest

TOOL = pathlib.Path(__file__).resolve().parents[2] / "tools" / "soak"


def _soak_module():
    loader = importlib.machinery.SourceFileLoader("fmcwtrack_soak", str(TOOL))
    spec = importlib.util.spec_from_loader("fmcwtrack_soak", loader)
    mod = importlib.util.module_from_spec(spec)
    loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def soak():
    return _soak_module()


@pytest.mark.slow
def test_soak_20000_frames(soak):
    r = soak.run_soak(frames=20_000, segment=1200, seed=7)
    assert r["failures"] == []
    # The stream really exercises the tracker: births and deaths all along, several live tracks.
    assert r["tracks_created"] > 1000
    assert r["max_live_tracks"] >= 5
    assert r["covariances_checked"] > 20_000
    assert np.isfinite(r["min_eigenvalue"]) and r["min_eigenvalue"] > 0
    # Memory flat: the live set after warm-up grows by less than a few MiB (the simulator's
    # numpy temporaries make a couple of MiB of noise; a per-frame leak of 1 kB would be 20 MB).
    assert abs(r["rss_growth_mib"]) < 4.0, r
    # Time steady: the median step of the second half is not slower than the first's (no growth
    # with run time; 1.5x allows for other processes on the machine).
    assert r["step_us_p50_second_half"] < 1.5 * r["step_us_p50_first_half"], r


def test_checker_catches_asymmetric_and_indefinite(soak):
    """The covariance check is not vacuous: it flags an asymmetric P, a non-PD P and a NaN."""
    good = np.eye(8, dtype=np.float32)[None] * 2.0
    asym = good.copy()
    asym[0, 0, 1] = 0.5
    indef = good.copy()
    indef[0, 3, 3] = -1.0
    nan = good.copy()
    nan[0, 2, 2] = np.nan
    for bad, word in ((asym, "asymmetric"), (indef, "positive-definite"), (nan, "non-finite")):
        c = soak.CovarianceChecker(batch=1)
        c.add(5, good)
        c.add(6, bad)
        c.flush()
        assert len(c.failures) == 1 and word in c.failures[0] and "frame 6" in c.failures[0]


def test_stream_has_targets_appearing_and_leaving(soak):
    """The generated stream is continuous in time and objects come and go inside scenes."""
    from fmcwtrack import sim

    rng = np.random.default_rng(3)
    scen = soak.random_scene(rng, 1200, 11, 8.0)
    res = sim.simulate_points(scen)
    per_frame = np.bincount(res.truth["frame"][res.truth["moving"] == 1], minlength=1200)
    assert per_frame.max() > per_frame.min()  # the number of moving objects changes
    frames = [f for f, _, _ in soak.frame_stream(2500, 1000, 2, 8.0)]
    assert frames == list(range(2500))


@pytest.mark.slow
def test_replayed_scene_memory_is_flat(soak):
    """Without the simulator's temporaries (one scene replayed, time running on), the process's
    resident memory does not move: the tracker allocates nothing per frame that it keeps."""
    r = soak.run_soak(frames=12_000, segment=1200, seed=3, replay=True)
    assert r["failures"] == []
    assert abs(r["rss_growth_mib"]) < 0.5, r
