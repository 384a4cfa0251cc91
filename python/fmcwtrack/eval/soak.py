"""Point-level soak test: a long stream of simulated frames through cluster + track (C++).

The stream is a chain of ``fmcwtrack.sim`` scenes (``--segment`` frames each, a new seed per
scene), each with a random set of pedestrians, bicycles and cars that appear and leave at
random times inside the scene, static clutter and Poisson false alarms. Time runs on across
scenes, so one ``fmcwtrack.Tracker`` sees one continuous run; whatever it tracks at the end
of a scene simply disappears (the objects leave).

Checked on every frame: resident memory (sampled), track IDs (a track never gets an ID that
was used before: new IDs are strictly increasing), finite state and covariance, and every
track's covariance P symmetric positive-definite (checked in vectorised batches). Reported:
resident memory start/end/max, the per-frame time of ``Tracker.step`` (p50/p99/max) and the
counts. Exit code 1 when a check fails.

    tools/soak                      # one hour at 20 Hz: 72,000 frames
    tools/soak --frames 20000 --json soak.json
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import sys
import time

import numpy as np

_PAGE = os.sysconf("SC_PAGE_SIZE")


def _malloc_trim():
    try:
        import ctypes

        return ctypes.CDLL("libc.so.6").malloc_trim
    except (OSError, AttributeError):  # not glibc
        return None


_TRIM = _malloc_trim()


def rss_bytes(trim: bool = True) -> int:
    """Current resident set size, from /proc/self/statm (Linux), else ru_maxrss. With ``trim``,
    glibc first returns freed heap to the OS (malloc_trim), so the number is live memory, not
    the high-water mark of the simulator's temporary arrays."""
    if trim and _TRIM is not None:
        _TRIM(0)
    try:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * _PAGE
    except OSError:  # pragma: no cover - not Linux
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def _fov_point(rng: np.random.Generator) -> np.ndarray:
    r, az = rng.uniform(4.0, 25.0), rng.uniform(-0.9, 0.9)  # inside the default radar's view
    return np.array([r * math.sin(az), r * math.cos(az)])


def random_scene(rng: np.random.Generator, frames: int, seed: int, false_alarm_rate: float):
    """One scene: 2-12 objects, each appearing at a random time, walking/riding/driving a few
    legs between random points of the field of view, then leaving; posts; false alarms."""
    from fmcwtrack import sim

    period = sim.Scenario().frame_period_s
    duration = frames * period
    objects = []
    for _ in range(int(rng.integers(2, 13))):
        cls = str(rng.choice(["pedestrian", "bicycle", "sedan"]))
        speed = {"pedestrian": 1.4, "bicycle": 4.0, "sedan": 7.0}[cls] * rng.uniform(0.3, 1.3)
        t = float(rng.uniform(0, duration * 0.8))
        p = _fov_point(rng)
        waypoints = [(t, float(p[0]), float(p[1]))]
        for _ in range(int(rng.integers(1, 7))):  # a few legs, then it leaves (or the scene ends)
            q = _fov_point(rng)
            t += max(float(np.hypot(*(q - p))) / speed, 0.5)
            p = q
            waypoints.append((t, float(p[0]), float(p[1])))
            if t >= duration:
                break
        objects.append(sim.ObjectSpec(cls=cls, waypoints=tuple(waypoints)))
    clutter = tuple(
        sim.ObjectSpec(
            cls="post", position=(float(rng.uniform(-10, 10)), float(rng.uniform(5, 30)))
        )
        for _ in range(int(rng.integers(0, 4)))
    )
    return sim.Scenario(
        name=f"soak-{seed}",
        frames=frames,
        objects=tuple(objects),
        clutter=clutter,
        noise=sim.NoiseSpec(false_alarm_rate=false_alarm_rate),
        seed=seed,
    )


def frame_stream(total: int, segment: int, seed: int, false_alarm_rate: float):
    """Yields (frame, time, detections of the frame) for ``total`` frames of chained scenes."""
    from fmcwtrack import sim

    rng = np.random.default_rng(seed)
    frame = 0
    k = 0
    while frame < total:
        n = min(segment, total - frame)
        scen = random_scene(rng, n, seed * 100_003 + k, false_alarm_rate)
        res = sim.simulate_points(scen)
        det = res.detections
        period = scen.frame_period_s
        cuts = np.searchsorted(det["frame"], np.arange(n + 1))
        for i in range(n):
            yield frame + i, (frame + i) * period, det[cuts[i] : cuts[i + 1]]
        frame += n
        k += 1


def replay_stream(total: int, segment: int, seed: int, false_alarm_rate: float):
    """Like frame_stream, but one scene replayed over and over (time running on): no simulator
    work or memory during the run, so the resident memory is the tracker's alone."""
    frames = list(frame_stream(segment, segment, seed, false_alarm_rate))
    period = frames[1][1] - frames[0][1] if len(frames) > 1 else 0.05
    for k in range(total):
        yield k, k * period, frames[k % segment][2]


class CovarianceChecker:
    """Collects per-track covariances and checks them in batches: finite, symmetric, PD."""

    def __init__(self, batch: int = 4096):
        self.batch = batch
        self.buf: list[np.ndarray] = []
        self.frames: list[np.ndarray] = []
        self.n = 0
        self.checked = 0
        self.failures: list[str] = []
        self.max_asym = 0.0
        self.min_eig = math.inf

    def add(self, frame: int, cov: np.ndarray) -> None:
        if cov.size == 0:
            return
        self.buf.append(cov)
        self.frames.append(np.full(len(cov), frame))
        self.n += len(cov)
        if self.n >= self.batch:
            self.flush()

    def flush(self) -> None:
        if not self.buf:
            return
        P = np.concatenate(self.buf).astype(np.float64)
        fr = np.concatenate(self.frames)
        self.buf, self.frames, self.n = [], [], 0
        self.checked += len(P)
        finite = np.isfinite(P).all(axis=(1, 2))
        if not finite.all():
            self.failures.append(f"frame {int(fr[~finite][0])}: non-finite covariance")
            P, fr = P[finite], fr[finite]
        if not len(P):
            return
        scale = np.abs(P).max(axis=(1, 2))
        asym = np.abs(P - P.transpose(0, 2, 1)).max(axis=(1, 2)) / np.maximum(scale, 1e-30)
        self.max_asym = max(self.max_asym, float(asym.max()))
        bad = asym > 1e-5
        if bad.any():
            self.failures.append(f"frame {int(fr[bad][0])}: asymmetric P ({asym.max():.3g})")
        eig = np.linalg.eigvalsh(0.5 * (P + P.transpose(0, 2, 1)))
        rel = eig[:, 0] / np.maximum(scale, 1e-30)
        self.min_eig = min(self.min_eig, float(eig[:, 0].min()))
        notpd = rel <= 0
        if notpd.any():
            self.failures.append(
                f"frame {int(fr[notpd][0])}: P not positive-definite (min eigenvalue "
                f"{eig[notpd, 0].min():.3g})"
            )


def _slope(values, dx) -> float:
    """Least-squares slope of equally spaced samples (per unit of x)."""
    if len(values) < 3:
        return 0.0
    x = np.arange(len(values)) * dx
    return float(np.polyfit(x, np.asarray(values, float), 1)[0])


def run_soak(
    frames: int = 72_000,
    segment: int = 1200,
    seed: int = 1,
    false_alarm_rate: float = 8.0,
    progress: bool = False,
    replay: bool = False,
) -> dict:
    """Runs the soak; returns the measurements and the list of failed checks."""
    import fmcwtrack

    tracker = fmcwtrack.Tracker(include_tentative=True)
    cov = CovarianceChecker()
    rss = [rss_bytes()]
    rss_start = None
    step_ns = np.full(frames, -1, np.int64)  # written now: its pages are resident from the start
    failures: list[str] = []
    max_id = 0
    live_prev: set[int] = set()
    ids_seen = 0
    max_live = 0
    detections = 0
    gen_s = 0.0
    t_start = time.perf_counter()
    make = replay_stream if replay else frame_stream
    stream = make(frames, segment, seed, false_alarm_rate)
    while True:
        g0 = time.perf_counter()
        item = next(stream, None)
        gen_s += time.perf_counter() - g0
        if item is None:
            break
        f, t, det = item
        detections += len(det)
        t0 = time.perf_counter_ns()
        tracker.step(det, t, frame=f)
        step_ns[f] = time.perf_counter_ns() - t0
        last = tracker.last
        ids = last["id"]
        new = [int(i) for i in ids if int(i) not in live_prev]
        if new:
            if min(new) <= max_id or len(set(new)) != len(new):
                failures.append(f"frame {f}: track id {min(new)} reused (max seen {max_id})")
            max_id = max(max_id, max(new))
            ids_seen += len(new)
        live_prev = {int(i) for i in ids}
        max_live = max(max_live, len(ids))
        if len(ids):
            state = last["state"]
            if not np.isfinite(state).all() or not np.isfinite(last["world"]).all():
                failures.append(f"frame {f}: non-finite track state")
            cov.add(f, last["covariance"])
        if f % 500 == 0:
            cov.flush()  # the checker's own buffer is empty whenever memory is sampled
            rss.append(rss_bytes())
            if f == 1000:  # after warm-up: allocator pools and caches are filled
                rss_start = rss[-1]
            if progress:
                sys.stderr.write(f"\r{f}/{frames} frames, rss {rss[-1] / 2**20:.1f} MiB")
    cov.flush()
    if progress:
        sys.stderr.write("\n")
    rss.append(rss_bytes())
    wall = time.perf_counter() - t_start
    failures.extend(cov.failures)
    us = step_ns / 1e3
    mib = 2**20
    rss_start = rss[1] if rss_start is None else rss_start
    out = {
        "frames": frames,
        "hours_at_20hz": frames / 20 / 3600,
        "segment_frames": segment,
        "seed": seed,
        "replay": replay,
        "detections": int(detections),
        "tracks_created": ids_seen,
        "max_track_id": max_id,
        "max_live_tracks": max_live,
        "covariances_checked": cov.checked,
        "max_relative_asymmetry": cov.max_asym,
        "min_eigenvalue": cov.min_eig,
        "rss_before_mib": rss[0] / mib,
        "rss_start_mib": rss_start / mib,
        "rss_end_mib": rss[-1] / mib,
        "rss_max_mib": max(rss) / mib,
        "rss_growth_mib": (rss[-1] - rss_start) / mib,
        "rss_samples": len(rss),
        "rss_slope_mib_per_hour": _slope(rss[len(rss) // 2 :], 500 / 20 / 3600) / mib,
        "ru_maxrss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "step_us_p50": float(np.percentile(us, 50)),
        "step_us_p99": float(np.percentile(us, 99)),
        "step_us_max": float(us.max()),
        "step_us_p50_first_half": float(np.percentile(us[: frames // 2], 50)),
        "step_us_p50_second_half": float(np.percentile(us[frames // 2 :], 50)),
        "step_us_p99_first_half": float(np.percentile(us[: frames // 2], 99)),
        "step_us_p99_second_half": float(np.percentile(us[frames // 2 :], 99)),
        "generate_s": gen_s,
        "wall_s": wall,
        "failures": failures,
    }
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--frames", type=int, default=72_000, help="frames (default 72000 = 1 h)")
    ap.add_argument("--segment", type=int, default=1200, help="frames per scene (default 1200)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--false-alarms", type=float, default=8.0, help="mean per frame (default 8)")
    ap.add_argument("--json", metavar="OUT", help="write the measurements as JSON")
    ap.add_argument("--quick", action="store_true", help="2,000 frames")
    ap.add_argument(
        "--replay",
        action="store_true",
        help="replay one scene (time running on): memory without the simulator's temporaries",
    )
    args = ap.parse_args(argv)
    frames = 2000 if args.quick else args.frames
    if frames < 1 or args.segment < 1:
        ap.error("--frames and --segment must be >= 1")
    r = run_soak(
        frames, args.segment, args.seed, args.false_alarms, sys.stderr.isatty(), args.replay
    )
    rows = [
        ("frames", f"{r['frames']} ({r['hours_at_20hz']:.2f} h at 20 Hz)"),
        ("detections", f"{r['detections']}"),
        ("tracks created / max id", f"{r['tracks_created']} / {r['max_track_id']}"),
        ("max live tracks", f"{r['max_live_tracks']}"),
        ("covariances checked", f"{r['covariances_checked']}"),
        ("max rel. asymmetry", f"{r['max_relative_asymmetry']:.3g}"),
        ("min eigenvalue of P", f"{r['min_eigenvalue']:.3g}"),
        (
            "RSS start / end / max",
            f"{r['rss_start_mib']:.1f} / {r['rss_end_mib']:.1f} / {r['rss_max_mib']:.1f} MiB "
            f"(growth {r['rss_growth_mib']:+.2f} MiB; 2nd-half slope "
            f"{r['rss_slope_mib_per_hour']:+.2f} MiB/h)",
        ),
        (
            "step p50 / p99 / max",
            f"{r['step_us_p50']:.1f} / {r['step_us_p99']:.1f} / {r['step_us_max']:.0f} us",
        ),
        (
            "step p99 1st / 2nd half",
            f"{r['step_us_p99_first_half']:.1f} / {r['step_us_p99_second_half']:.1f} us",
        ),
        ("wall (of which sim)", f"{r['wall_s']:.1f} s ({r['generate_s']:.1f} s)"),
    ]
    w = max(len(k) for k, _ in rows)
    for k, v in rows:
        print(f"{k:<{w}}  {v}")
    print("checks: " + ("all passed" if not r["failures"] else f"{len(r['failures'])} FAILED"))
    for msg in r["failures"][:20]:
        print(f"  {msg}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(r, f, indent=2)
            f.write("\n")
    return 1 if r["failures"] else 0


if __name__ == "__main__":
    sys.exit(main())
