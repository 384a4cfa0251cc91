"""Determinism of the whole chain: the same cubes give bit-identical detections and tracks across
two Python runs, and across the Python path (fmcwtrack.Detector + fmcwtrack.Tracker.step, with the
detection SNR as plot amplitude, as the CLI does) and the C++ PerceptionChain (the chain_dump tool
built with the C++ tests: build/dev or build/test-host (tools/test) tests/cpp/chain_dump, or
$FMCWTRACK_CHAIN_DUMP)."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import fmcwtrack
from fmcwtrack.cluster import ClusterParams
from fmcwtrack.detect import Detector, DetectParams
from fmcwtrack.sim.adc import synthesize_cube

ROOT = Path(__file__).resolve().parents[2]
SAMPLES, LOOPS, FRAMES, PERIOD = 128, 32, 25, 0.05


def radar():
    cfg = fmcwtrack.RadarConfig.default()
    cfg.samples_per_chirp = SAMPLES
    cfg.loops_per_frame = LOOPS
    return cfg


def cubes(cfg) -> list[np.ndarray]:
    """A car (two points) crossing and a walker, with noise, seeded."""
    out = []
    for f in range(FRAMES):
        t = f * PERIOD
        sc = np.zeros(
            3, dtype=[("range", "f8"), ("velocity", "f8"), ("azimuth", "f8"), ("amplitude", "c16")]
        )
        sc["range"] = [14.0 - 3.0 * t, 15.2 - 3.0 * t, 6.0 + 0.8 * t]
        sc["velocity"] = [-3.0, -3.0, 0.8]
        sc["azimuth"] = [0.25 - 0.1 * t, 0.27 - 0.1 * t, -0.3]
        sc["amplitude"] = [1.0, 0.8, 0.4]
        out.append(synthesize_cube(cfg, sc, noise_std=0.05, rng=f))
    return out


def python_chain(cfg, frames):
    # The small radar's settings, as in chain_dump: pooling over 3 range bins, clusters of 1+
    # plots within 1.5 m; everything else is the default.
    det = Detector(cfg, DetectParams(pool_range=3))
    tr = fmcwtrack.Tracker(cluster_params=ClusterParams(eps_m=1.5, min_pts=1))
    res = []
    for f, cube in enumerate(frames):
        d = det.process(cube)
        plots = {"x": d["x"], "y": d["y"], "velocity": d["velocity"], "amplitude": d["snr"]}
        tr.step(plots, f * PERIOD)
        last = tr.last
        res.append(
            (
                d.copy(),
                np.asarray(last["id"]).astype(np.uint64),
                np.asarray(last["state"], np.float32),
                np.asarray(last["covariance"], np.float32),
            )
        )
    return res


def read_dump(path: Path):
    buf = memoryview(path.read_bytes())
    pos, res = 0, []
    dt = fmcwtrack.detect.DETECTION_DTYPE
    assert dt.itemsize == 48
    for _ in range(FRAMES):
        nd = int(np.frombuffer(buf, np.uint32, 1, pos)[0])
        pos += 4
        dets = np.frombuffer(buf, dt, nd, pos).copy()
        pos += 48 * nd
        nt = int(np.frombuffer(buf, np.uint32, 1, pos)[0])
        pos += 4
        ids = np.frombuffer(buf, np.uint64, nt, pos).copy()
        pos += 8 * nt
        st = np.frombuffer(buf, np.float32, 8 * nt, pos).reshape(nt, 8).copy()
        pos += 32 * nt
        cov = np.frombuffer(buf, np.float32, 64 * nt, pos).reshape(nt, 64).copy()
        pos += 256 * nt
        res.append((dets, ids, st, cov))
    assert pos == len(buf)
    return res


def same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and a.tobytes() == b.tobytes()


def test_python_chain_twice_is_bit_identical():
    cfg = radar()
    frames = cubes(cfg)
    a, b = python_chain(cfg, frames), python_chain(cfg, frames)
    n_tracks = n_dets = 0
    for (da, ia, sa, ca), (db, ib, sb, cb) in zip(a, b, strict=True):
        assert same_bits(da, db) and same_bits(ia, ib)
        assert same_bits(sa, sb) and same_bits(ca.reshape(-1), cb.reshape(-1))
        n_tracks += len(ia)
        n_dets += len(da)
    assert (
        n_dets > 0 and n_tracks > 0
    )  # the scenario produces tracks, so the comparison is not vacuous


def chain_dump() -> Path | None:
    """$FMCWTRACK_CHAIN_DUMP, else the tool of the dev build or of tools/test's build."""
    env = os.environ.get("FMCWTRACK_CHAIN_DUMP")
    if env:
        return Path(env) if Path(env).is_file() else None
    for build in ("dev", "test-host"):
        p = ROOT / "build" / build / "tests" / "cpp" / "chain_dump"
        if p.is_file():
            return p
    return None


@pytest.mark.skipif(
    chain_dump() is None, reason="chain_dump not built (tools/dev-build or tools/test)"
)
def test_cpp_and_python_chains_are_bit_identical(tmp_path):
    cfg = radar()
    frames = cubes(cfg)
    src = tmp_path / "cubes.c64"
    src.write_bytes(b"".join(np.ascontiguousarray(c, np.complex64).tobytes() for c in frames))
    out = tmp_path / "out.bin"
    subprocess.run(
        [str(chain_dump()), str(SAMPLES), str(LOOPS), str(FRAMES), str(PERIOD), str(src), str(out)],
        check=True,
        timeout=60,
    )
    cpp = read_dump(out)
    py = python_chain(cfg, frames)
    confirmed = n_dets = 0
    for f, ((dc, ic, sc, cc), (dp, ip, sp, cp)) in enumerate(zip(cpp, py, strict=True)):
        assert len(dc) == len(dp), f"frame {f}: detections"
        for name in dp.dtype.names:
            assert same_bits(dc[name], dp[name]), f"frame {f}: detection field {name}"
        assert same_bits(ic, ip), f"frame {f}: track ids"
        assert same_bits(sc, sp), f"frame {f}: track states"
        assert same_bits(cc, cp.reshape(len(ip), 64)), f"frame {f}: covariances"
        confirmed += len(ic)
        n_dets += len(dc)
    assert n_dets > 0 and confirmed > 0
