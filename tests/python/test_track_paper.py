"""The paper mode (TrackParams.paper(), ``[track] preset = "paper"``) is the paper's Algorithm 2.

An independent reference of Algorithm 2, written here in float64 numpy with scipy's optimal
assignment: the constant-velocity prediction of the 8-D state, the weighted similarity of eqs.
(2)-(7) with the acceptance gate, linear_sum_assignment on the whole score matrix, the
measurement of eqs. (8)-(10) and the Kalman update, M-of-N confirmation, K misses, the coasting
time and the field of view, and births from every unassigned cluster. On simulated point-level
scenes it gives the C++ tracker's tracks: the same ids, status and matched cluster every frame,
and states equal to float32 precision.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from fmcwtrack import sim
from fmcwtrack.cluster import cluster_points
from fmcwtrack.errors import FmcwtrackError
from fmcwtrack.track import Tracker, TrackParams

scipy_optimize = pytest.importorskip("scipy.optimize")

PX, PY, VX, VY, BXMAX, BXMIN, BYMAX, BYMIN = range(8)
FEATURES = ("px", "py", "vr", "area", "amplitude", "bx_max", "bx_min", "by_max", "by_min")


def _col(f, name):
    for n in (name, name + "_m", name + "_mps", name + "_m2", name + "_db"):
        if n in f.dtype.names:
            return np.asarray(f[n], np.float64)
    raise KeyError(name)


class Reference:
    """Algorithm 2 of the paper, eqs. (2)-(10), with the tracker's documented conventions."""

    def __init__(self, p: TrackParams):
        self.p = p
        self.tracks: list[dict] = []
        self.next_id = 1
        self.last_time = None

    # --- the model --------------------------------------------------------------------------
    def transition(self, dt):
        a = np.eye(8)
        for i in (PX, BXMAX, BXMIN):
            a[i, VX] = dt
        for i in (PY, BYMAX, BYMIN):
            a[i, VY] = dt
        return a

    def process_noise(self, dt):
        p = self.p
        q = np.zeros((8, 8))
        for pos, vel, edges in ((PX, VX, (BXMAX, BXMIN)), (PY, VY, (BYMAX, BYMIN))):
            group = (pos, *edges)
            for i in group:
                for j in group:
                    q[i, j] = p.accel_psd_m2_per_s3 * dt**3 / 3
                q[i, vel] = q[vel, i] = p.accel_psd_m2_per_s3 * dt**2 / 2
            q[vel, vel] = p.accel_psd_m2_per_s3 * dt
            for e in edges:
                q[e, e] += p.shape_psd_m2_per_s * dt
        return q

    @staticmethod
    def velocity_cov(az, sr, st):
        ur, ut = np.array([math.sin(az), math.cos(az)]), np.array([math.cos(az), -math.sin(az)])
        return sr**2 * np.outer(ur, ur) + st**2 * np.outer(ut, ut)

    def similarity(self, t, c):
        p, x = self.p, t["x"]
        r = math.hypot(x[PX], x[PY])
        vr = (x[VX] * x[PX] + x[VY] * x[PY]) / r if r > 0 else 0.0
        area = max(0.0, x[BXMAX] - x[BXMIN]) * max(0.0, x[BYMAX] - x[BYMIN])
        dist = math.hypot(x[PX] - c["px"], x[PY] - c["py"])
        if dist > p.d_thres_m:
            return 0.0  # the distance gate
        clip = lambda v: min(1.0, max(0.0, v))  # noqa: E731
        s_dis = clip(1 - dist / p.d_thres_m)  # (3)
        s_vel = clip(1 - abs(vr - c["vr"]) / p.v_thres_mps)  # (4)
        s_area = clip(1 - abs(area - c["area"]) / p.area_thres_m2)  # (5)
        ix = min(x[BXMAX], c["bx_max"]) - max(x[BXMIN], c["bx_min"])
        iy = min(x[BYMAX], c["by_max"]) - max(x[BYMIN], c["by_min"])
        inter = ix * iy if ix > 0 and iy > 0 else 0.0
        cbox = max(0.0, c["bx_max"] - c["bx_min"]) * max(0.0, c["by_max"] - c["by_min"])
        union = area + cbox - inter
        s_ov = clip(inter / union) if union > 0 else 0.0  # (6)
        amax, damp = max(t["amp"], c["amplitude"]), abs(t["amp"] - c["amplitude"])
        s_amp = clip(1 - damp / amax) if amax > 0 else float(damp == 0)  # (7)
        return (
            p.w_distance * s_dis
            + p.w_velocity * s_vel
            + p.w_area * s_area
            + p.w_overlap * s_ov
            + p.w_amplitude * s_amp
        )  # (2)

    def measurement(self, t, c, time):
        p = self.p
        r, az = math.hypot(c["px"], c["py"]), math.atan2(c["px"], c["py"])
        r0, az0, t0 = t["last"]
        dt = time - t0
        theta = (az - az0 + math.pi) % (2 * math.pi) - math.pi
        vt = r0 * math.sin(theta) / dt if dt > 0 else 0.0  # (8)
        z = np.array(
            [
                c["px"],
                c["py"],
                c["vr"] * math.sin(az) + p.xi * vt * math.cos(az),  # (9)
                c["vr"] * math.cos(az) - p.xi * vt * math.sin(az),  # (10)
                c["bx_max"],
                c["bx_min"],
                c["by_max"],
                c["by_min"],
            ]
        )
        vp, vb = p.meas_pos_sigma_m**2, p.meas_box_sigma_m**2
        st = math.hypot(p.xi * math.sqrt(2) * p.meas_pos_sigma_m / max(dt, 1e-6),
                        (1 - p.xi) * p.tangential_prior_sigma_mps)  # fmt: skip
        R = np.zeros((8, 8))
        for g in ((PX, BXMAX, BXMIN), (PY, BYMAX, BYMIN)):
            for i in g:
                for j in g:
                    R[i, j] = vp
            R[g[1], g[1]] += vb
            R[g[2], g[2]] += vb
        R[VX : VY + 1, VX : VY + 1] = self.velocity_cov(az, p.meas_vr_sigma_mps, st)
        return z, R, (r, az, time)

    def in_fov(self, x, y):
        p = self.p
        r = math.hypot(x, y)
        return (
            p.fov_min_range_m <= r <= p.fov_max_range_m
            and y >= r * math.cos(p.fov_max_azimuth_rad) - 1e-9
        )

    def window_hits(self, t):
        return bin(t["history"] & ((1 << self.p.confirm_window) - 1)).count("1")

    # --- Algorithm 2 ------------------------------------------------------------------------
    def step(self, feats: list[dict], time: float):
        p = self.p
        dt = 0.0 if self.last_time is None else time - self.last_time
        if dt > 0:  # steps 1-2
            a, q = self.transition(dt), self.process_noise(dt)
            for t in self.tracks:
                t["x"] = a @ t["x"]
                t["P"] = a @ t["P"] @ a.T + q
        nt, nc = len(self.tracks), len(feats)
        score = np.zeros((nt, nc))
        for i, t in enumerate(self.tracks):  # step 3
            for j, c in enumerate(feats):
                s = self.similarity(t, c)
                score[i, j] = s if s >= p.acceptance_gate and s > 0 else 0.0  # step 4
        match = [-1] * nt
        taken = set()
        if nt and nc:
            rows, cols = scipy_optimize.linear_sum_assignment(score, maximize=True)
            for i, j in zip(rows, cols, strict=True):
                if score[i, j] > 0:
                    match[i], _ = j, taken.add(j)
        for i, t in enumerate(self.tracks):  # steps 5-10
            t["cluster"] = match[i]
            if match[i] >= 0:
                c = feats[match[i]]
                z, R, last = self.measurement(t, c, time)
                S = t["P"] + R
                K = t["P"] @ np.linalg.inv(S)
                ikh = np.eye(8) - K
                t["x"] = t["x"] + K @ (z - t["x"])
                t["P"] = ikh @ t["P"] @ ikh.T + K @ R @ K.T
                t["last"] = last
                weight = 1.0 - math.exp(-dt / p.amplitude_tau_s)  # time constant, frame period dt
                t["amp"] += weight * (c["amplitude"] - t["amp"])
                t["history"] = (t["history"] << 1) | 1
                t["hits"] += 1
                t["misses"] = 0
                if t["status"] != 0 or self.window_hits(t) >= p.confirm_hits:
                    t["status"] = 1
            else:
                t["history"] <<= 1
                t["misses"] += 1
                if t["status"] == 1:
                    t["status"] = 2
            t["age"] += 1
        keep = []
        for t in self.tracks:  # management
            x = t["x"]
            if not self.in_fov(x[PX], x[PY]):
                continue
            if t["status"] == 0:
                if time - t["born"] > p.confirm_max_s:
                    continue
                if self.window_hits(t) + max(p.confirm_window - t["age"], 0) < p.confirm_hits:
                    continue
            elif t["misses"] > 0 and time - t["last"][2] >= p.max_coast_s - 1e-6:
                continue  # unmatched for max_coast_s (time stamps equal within 1 us)
            keep.append(t)
        self.tracks = keep
        order = sorted(
            (j for j in range(nc) if j not in taken and self.in_fov(feats[j]["px"], feats[j]["py"])),
            key=lambda j: tuple(feats[j][k] for k in (*FEATURES[:2], "vr", "amplitude", "area",
                                                      *FEATURES[5:], "count")),
        )  # fmt: skip
        for j in order:  # births
            c = feats[j]
            r, az = math.hypot(c["px"], c["py"]), math.atan2(c["px"], c["py"])
            P = np.diag([p.init_pos_sigma_m**2] * 2 + [0, 0] + [p.init_box_sigma_m**2] * 4)
            P[VX : VY + 1, VX : VY + 1] = self.velocity_cov(
                az, p.meas_vr_sigma_mps, p.tangential_prior_sigma_mps
            )
            x = np.array(
                [c["px"], c["py"], c["vr"] * math.sin(az), c["vr"] * math.cos(az)]
                + [c[k] for k in FEATURES[5:]]
            )
            self.tracks.append(
                dict(id=self.next_id, x=x, P=P, amp=c["amplitude"], last=(r, az, time),
                     history=1, age=1, hits=1, misses=0, cluster=j, born=time,
                     status=1 if p.confirm_hits <= 1 else 0)
            )  # fmt: skip
            self.next_id += 1
        self.last_time = time


def frames_of(name: str, seed: int, n_frames: int):
    res = sim.simulate_points(sim.load_scenario(name), seed)
    period = res.scenario.radar.frame_period_s
    out = []
    for k in range(min(n_frames, res.num_frames)):
        _, f = cluster_points(res.frame_detections(k))
        out.append((k * period, f))
    return out


def as_dicts(f) -> list[dict]:
    cols = {k: _col(f, k) for k in FEATURES}
    cols["count"] = np.asarray(f["count"], np.float64)
    # The core takes float32 features: the reference starts from the same numbers.
    return [{k: float(np.float32(v[i])) for k, v in cols.items()} for i in range(len(f))]


@pytest.mark.parametrize(
    "name,seed", [("B-pedestrian-radial", 1), ("B-sedan-tangential", 2), ("default", 3)]
)
def test_paper_mode_equals_the_reference_algorithm_2(name, seed):
    p = TrackParams.paper()
    ours = Tracker(p, include_tentative=True)
    ref = Reference(p)
    frames = frames_of(name, seed, 120)
    n_tracks = 0
    for k, (time, f) in enumerate(frames):
        ours.step_clusters(f, time)
        ref.step(as_dicts(f), time)
        last = ours.last
        assert list(last["id"]) == [t["id"] for t in ref.tracks], f"frame {k}: ids"
        assert list(last["status"]) == [t["status"] for t in ref.tracks], f"frame {k}: status"
        assert list(last["cluster"]) == [t["cluster"] for t in ref.tracks], f"frame {k}: match"
        for got, t in zip(last["state"], ref.tracks, strict=True):
            np.testing.assert_allclose(got, t["x"], rtol=2e-4, atol=2e-3, err_msg=f"frame {k}")
        n_tracks += len(ref.tracks)
    assert n_tracks > len(frames)  # tracks exist on most frames: the comparison is not vacuous


def test_paper_mode_is_the_defaults_with_every_extended_rule_off():
    p = TrackParams.paper()
    flags = [f for f in vars(p) if f.endswith("_enabled")]
    assert len(flags) == 14 and not any(getattr(p, f) for f in flags)
    assert all(getattr(TrackParams(), f) for f in flags)
    # The paper's own terms keep their defaults.
    for f in ("w_distance", "acceptance_gate", "confirm_hits", "max_coast_s", "xi"):
        assert getattr(p, f) == getattr(TrackParams(), f)
    # Differs from the defaults in behaviour on a scene with an extended object (a car).
    frames = frames_of("B-sedan-tangential", 1, 60)
    a, b = Tracker(p, include_tentative=True), Tracker(include_tentative=True)
    differ = 0
    for time, f in frames:
        a.step_clusters(f, time)
        b.step_clusters(f, time)
        same = a.last["state"].shape == b.last["state"].shape and np.array_equal(
            a.last["state"], b.last["state"]
        )
        differ += not same
    assert differ > 10


def test_paper_preset_from_a_params_table():
    assert TrackParams.from_mapping({"preset": "paper"}) == TrackParams.paper()
    p = TrackParams.from_mapping({"preset": "paper", "fragments_enabled": True, "xi": 0.5})
    assert p == TrackParams.paper(fragments_enabled=True, xi=0.5)
    with pytest.raises(FmcwtrackError, match=r"\[track\]: preset = 'papr': must be one of paper"):
        TrackParams.from_mapping({"preset": "papr"})
    with pytest.raises(FmcwtrackError, match="xi"):
        TrackParams.from_mapping({"preset": "paper", "xi": "high"})


def test_a_disabled_rule_is_its_documented_zero():
    """paper() (every rule's enabled flag off) tracks bit for bit like the flat "0 = off"
    values of every rule, so a params file that turned rules off by zeros keeps its meaning."""
    zeros = TrackParams(
        box_centre_weight=0.0,
        birth_exclusion_m=0.0,
        fragment_margin_m=0.0,
        moving_merge_margin_m=0.0,
        static_merge_margin_m=0.0,
        static_extent_max_length_m=0.0,
        extent_match_min_area_m2=0.0,
        extent_memory_s=0.0,
        merged_coast_s=0.0,
        hold_out_max_speed_mps=0.0,
        containment_weight=0.0,
        motion_enabled=False,  # the motion states are not an extended-object rule
    )
    a, b = (
        Tracker(TrackParams.paper(), include_tentative=True),
        Tracker(zeros, include_tentative=True),
    )
    for time, f in frames_of("dense", 1, 60):
        a.step_clusters(f, time)
        b.step_clusters(f, time)
        for k in ("id", "status", "state", "covariance", "cluster"):
            assert a.last[k].tobytes() == b.last[k].tobytes(), k
    assert a.last["id"].size > 0 and int(a.last["id"].max()) > 10
