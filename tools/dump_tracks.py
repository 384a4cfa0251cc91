"""Dumps every tracker output of the named scenes, and compares two dumps byte for byte.

    PYTHONPATH=python python3 tools/dump_tracks.py dump OUT_DIR [--build build/dev]
        [--seeds 1 2 3 4 5] [--scenes NAME ...] [--adc-frames 24] [--no-adc]
    python3 tools/dump_tracks.py compare A_DIR B_DIR

``dump`` runs, for every named scenario of ``fmcwtrack.sim`` and every seed:

- point level: the simulated plots of every frame through the C++ ``Tracker`` (clustering +
  tracking) in several parameter sets (``CONFIGS``: the defaults, every extended-object rule on,
  the GNN associator, the greedy solver, the paper's Algorithm 2 by overrides and by the
  ``paper`` preset), with the ego motion given to
  the tracker for a moving radar, and the similarity diagnostics of every frame; for a moving
  radar also the ego-motion pipeline (``fmcwtrack.Tracker`` with ego) in the defaults;
- raw-ADC level: the first ``--adc-frames`` frames synthesised as cubes, through the Python
  chain (``Detector`` then ``Tracker``, detection SNR as plot amplitude) and through the C API
  (``tools/dump_c_api.c``, compiled against the build directory's static core library) on the
  same cubes.

Every frame's full output is written: ids, status, moving flags, states, covariances, world
positions, amplitudes, age/hits/misses, matched cluster, the stats and the diagnostics (the C
API: its track records, frame stats and detections). One file per run, a fixed binary layout
(each array: name, dtype, shape, bytes), plus ``MANIFEST`` (sha256 of every file).

``compare`` checks that two dumps hold the same files with the same bytes and, for the files
that differ, names the first frame and array that differ and the largest difference per array.
Exit 0 when identical, 1 when not, 2 on a usage error.
"""

from __future__ import annotations

import argparse
import hashlib
import os
import pathlib
import struct
import subprocess
import sys
import tempfile

import numpy as np

REPO = pathlib.Path(__file__).resolve().parents[1]

#: Parameter sets of the point-level runs (overrides of the TrackParams defaults).
CONFIGS: dict[str, dict] = {
    "default": {},
    # Every extended-object rule on, including those off by default.
    "extended": {
        "hold_out_max_speed_mps": 1.0,
        "merged_coast_s": 1.0,
        "static_merge_margin_m": 2.0,
        "containment_weight": 0.5,
        "containment_moving_only": True,
        "containment_min_area_m2": 1.0,
        "meas_azimuth_sigma_rad": 0.01,
        "xi": 0.7,
    },
    "gnn": {"associator": "mahalanobis_gnn"},
    "greedy": {"solver": "greedy", "box_centre_weight": 0.5},
    # The paper's Algorithm 2 alone: every extended-object rule off.
    "plain": {
        "box_centre_weight": 0.0,
        "birth_exclusion_m": 0.0,
        "fragment_margin_m": 0.0,
        "moving_merge_margin_m": 0.0,
        "static_merge_margin_m": 0.0,
        "extent_match_min_area_m2": 0.0,
        "extent_memory_s": 0.0,
        "merged_coast_s": 0.0,
        "hold_out_max_speed_mps": 0.0,
        "containment_weight": 0.0,
    },
    # TrackerParams::paper() (`[track] preset = "paper"`).
    "paper": {"preset": "paper"},
}

MAGIC = b"FMCWTRK1"


# --- The dump format: per frame a record of named arrays --------------------------------------


def _put_array(f, name: str, a: np.ndarray) -> None:
    a = np.ascontiguousarray(a)
    if a.dtype.hasobject:
        raise TypeError(f"{name}: object arrays have no stable bytes")
    nb = name.encode()
    dt = a.dtype.str.encode()
    f.write(struct.pack("<H", len(nb)) + nb + struct.pack("<H", len(dt)) + dt)
    f.write(struct.pack("<B", a.ndim) + struct.pack(f"<{a.ndim}Q", *a.shape))
    f.write(a.tobytes())


def _write_frame(f, frame: int, arrays: dict[str, np.ndarray]) -> None:
    f.write(struct.pack("<IH", frame, len(arrays)))
    for name in sorted(arrays):
        _put_array(f, name, arrays[name])


def read_dump(path: pathlib.Path) -> list[tuple[int, dict[str, np.ndarray]]]:
    """The frames of one dump file: [(frame, {name: array})]."""
    buf = path.read_bytes()
    if not buf.startswith(MAGIC):
        raise ValueError(f"{path}: not a track dump")
    pos, frames = len(MAGIC), []
    while pos < len(buf):
        frame, n = struct.unpack_from("<IH", buf, pos)
        pos += 6
        arrays = {}
        for _ in range(n):
            (ln,) = struct.unpack_from("<H", buf, pos)
            name = buf[pos + 2 : pos + 2 + ln].decode()
            pos += 2 + ln
            (ld,) = struct.unpack_from("<H", buf, pos)
            dt = np.dtype(buf[pos + 2 : pos + 2 + ld].decode())
            pos += 2 + ld
            (nd,) = struct.unpack_from("<B", buf, pos)
            shape = struct.unpack_from(f"<{nd}Q", buf, pos + 1)
            pos += 1 + 8 * nd
            size = int(np.prod(shape, dtype=np.int64)) * dt.itemsize
            arrays[name] = np.frombuffer(buf, dt, size // dt.itemsize, pos).reshape(shape)
            pos += size
        frames.append((frame, arrays))
    return frames


def _flatten(prefix: str, v, arrays: dict[str, np.ndarray]) -> None:
    """Numbers, arrays and (nested) dicts of them as named arrays; nothing else."""
    if isinstance(v, dict):
        for k in sorted(v):
            _flatten(f"{prefix}.{k}" if prefix else str(k), v[k], arrays)
        return
    a = np.asarray(v)
    if a.dtype.kind not in "biufc?":
        raise TypeError(f"dump_tracks: {prefix}: cannot dump a {a.dtype} value")
    arrays[prefix] = a


def _frame_arrays(out: dict, diag: dict | None) -> dict[str, np.ndarray]:
    arrays: dict[str, np.ndarray] = {}
    for k, v in out.items():
        if k == "stats":
            keys = sorted(v)
            arrays["stats"] = np.array([int(v[s]) for s in keys], np.int64)
            arrays["stats_names"] = np.frombuffer(",".join(keys).encode(), np.uint8)
        else:
            _flatten(k, v, arrays)
    for k, v in (diag or {}).items():
        _flatten("diag." + k, v, arrays)
    return arrays


# --- The runs -----------------------------------------------------------------------------------


def _moving_radar(res) -> bool:
    e = res.ego
    return len(e) > 0 and bool(np.any((e["vx"] != 0) | (e["vy"] != 0) | (e["yaw_rate"] != 0)))


def _ego_rows(res):
    """Per frame: (vx, vy, yaw_rate) or None for a static radar."""
    if not _moving_radar(res):
        return [None] * res.num_frames
    e = res.ego
    by_frame = {int(r["frame"]): (float(r["vx"]), float(r["vy"]), float(r["yaw_rate"])) for r in e}
    return [by_frame.get(k) for k in range(res.num_frames)]


def _plots(d):
    return (
        np.ascontiguousarray(d["x"], np.float32),
        np.ascontiguousarray(d["y"], np.float32),
        np.ascontiguousarray(d["velocity"], np.float32),
        np.ascontiguousarray(d["amplitude"], np.float32),
    )


def run_points(res, config: str, f) -> int:
    """The C++ Tracker over the plots of every frame (ego given to the tracker); frames written."""
    from fmcwtrack import _core
    from fmcwtrack.track import TrackParams

    params = TrackParams.from_mapping(CONFIGS[config])
    cap, core = params.to_core(diagnostics=True)
    # The chain of stages (clustering + tracking); _core.Tracker in builds before it existed.
    chain = getattr(_core, "PerceptionChain", None) or _core.Tracker
    tr = chain(cap, core)
    period = res.scenario.radar.frame_period_s
    egos = _ego_rows(res)
    for k in range(res.num_frames):
        x, y, v, a = _plots(res.frame_detections(k))
        out = tr.step_plots(x, y, v, a, k * period, egos[k])
        _write_frame(f, k, _frame_arrays(out, tr.diagnostics()))
    return res.num_frames


def run_points_ego(res, f) -> int:
    """fmcwtrack.Tracker with ego motion (the ego-motion pipeline), defaults."""
    import fmcwtrack

    tr = fmcwtrack.Tracker(include_tentative=True)
    period = res.scenario.radar.frame_period_s
    egos = _ego_rows(res)
    for k in range(res.num_frames):
        tr.step(res.frame_detections(k), k * period, ego=egos[k])
        _write_frame(f, k, _frame_arrays(dict(tr.last), None))
    return res.num_frames


def _radar_header(cfg) -> bytes:
    order = list(cfg.tx_order) + [0] * (4 - len(cfg.tx_order))
    return struct.pack(
        "<5di d 2i 4i i d 2i",
        cfg.start_freq_hz,
        cfg.slope_hz_per_s,
        cfg.idle_time_s,
        cfg.adc_start_time_s,
        cfg.ramp_end_time_s,
        int(cfg.samples_per_chirp),
        cfg.sample_rate_hz,
        int(cfg.loops_per_frame),
        int(cfg.num_tx),
        *[int(t) for t in order[:4]],
        int(cfg.num_rx),
        cfg.frame_period_s,
        int(cfg.azimuth_sign),
        1 if cfg.iq_swap else 0,
    )


def run_adc(res, frames: int, f_py, c_api: pathlib.Path | None, tmp: pathlib.Path) -> int:
    """Python chain and C API over the same cubes; returns the frames run."""
    import fmcwtrack
    from fmcwtrack import sim
    from fmcwtrack.detect import Detector

    cfg = res.scenario.radar
    det = Detector(cfg)
    tr = fmcwtrack.Tracker(include_tentative=True, diagnostics=True)
    period = cfg.frame_period_s
    egos = _ego_rows(res)
    n = min(frames, res.num_frames)
    cube_file = tmp / "cubes.bin"
    with open(cube_file, "wb") as cf:
        cf.write(b"FMCWDMP1" + _radar_header(cfg))
        header_written = False
        for k, cube in enumerate(sim.adc_cubes(res)):
            if k >= n:
                break
            cube = np.ascontiguousarray(cube, np.complex64)
            if not header_written:
                cf.write(struct.pack("<IQ", n, cube.size))
                header_written = True
            e = egos[k]
            cf.write(struct.pack("<di3f", k * period, 0 if e is None else 1, *(e or (0, 0, 0))))
            cf.write(cube.tobytes())
            d = det.process(cube)
            plots = {"x": d["x"], "y": d["y"], "velocity": d["velocity"], "amplitude": d["snr"]}
            tr.step(plots, k * period, ego=e)
            ego_path = getattr(tr, "_ego_pipe", None) is not None or getattr(
                tr._core, "ego_motion", False
            )
            diag = None if ego_path else tr.diagnostics()
            arrays = _frame_arrays(dict(tr.last), diag)
            arrays["detections"] = np.frombuffer(d.tobytes(), np.uint8)
            _write_frame(f_py, k, arrays)
    if c_api is not None:
        out = tmp / "c_api.bin"
        subprocess.run([str(c_api), str(cube_file), str(out)], check=True)
        return n, out.read_bytes()
    return n, None


def build_c_api(build: pathlib.Path, tmp: pathlib.Path) -> pathlib.Path:
    lib = build / "libfmcwtrack_core.a"
    if not lib.exists():
        raise SystemExit(f"dump_tracks: {lib}: not found (run tools/dev-build first)")
    exe = tmp / "dump_c_api"
    fft = subprocess.run(
        ["pkg-config", "--libs", "fftw3f"], capture_output=True, text=True, check=False
    ).stdout.split() or ["-lfftw3f"]
    cc = os.environ.get("CC", "cc")
    subprocess.run(
        [cc, "-std=c99", "-O1", "-c", str(REPO / "tools" / "dump_c_api.c"), "-I",
         str(REPO / "cpp" / "include"), "-o", str(tmp / "dump_c_api.o")],
        check=True,
    )  # fmt: skip
    cxx = os.environ.get("CXX", "c++")
    subprocess.run(
        [cxx, str(tmp / "dump_c_api.o"), str(lib), *fft, "-lm", "-o", str(exe)], check=True
    )
    return exe


def dump(args) -> int:
    from fmcwtrack import sim

    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    names = args.scenes or list(sim.names())
    with tempfile.TemporaryDirectory() as t:
        tmp = pathlib.Path(t)
        c_api = None if args.no_adc else build_c_api(pathlib.Path(args.build), tmp)
        for name in names:
            sc = sim.load_scenario(name)
            for seed in args.seeds:
                res = sim.simulate_points(sc, seed)
                d = out / "points" / name
                d.mkdir(parents=True, exist_ok=True)
                for config in CONFIGS:
                    with open(d / f"seed{seed}-{config}.bin", "wb") as f:
                        f.write(MAGIC)
                        run_points(res, config, f)
                if _moving_radar(res):
                    with open(d / f"seed{seed}-ego_pipeline.bin", "wb") as f:
                        f.write(MAGIC)
                        run_points_ego(res, f)
                if not args.no_adc:
                    d = out / "adc" / name
                    d.mkdir(parents=True, exist_ok=True)
                    with open(d / f"seed{seed}-python.bin", "wb") as f:
                        f.write(MAGIC)
                        _, c_bytes = run_adc(res, args.adc_frames, f, c_api, tmp)
                    (d / f"seed{seed}-c_api.raw").write_bytes(c_bytes)
                print(f"{name} seed {seed}: {res.num_frames} frames", file=sys.stderr, flush=True)
    files = sorted(p for p in out.rglob("*") if p.is_file() and p.name != "MANIFEST")
    with open(out / "MANIFEST", "w") as m:
        for p in files:
            m.write(f"{hashlib.sha256(p.read_bytes()).hexdigest()}  {p.relative_to(out)}\n")
    print(f"{len(files)} files in {out}", file=sys.stderr)
    return 0


def _describe(a: pathlib.Path, b: pathlib.Path) -> str:
    if a.suffix != ".bin":
        ba, bb = a.read_bytes(), b.read_bytes()
        i = next((k for k in range(min(len(ba), len(bb))) if ba[k] != bb[k]), min(len(ba), len(bb)))
        return f"sizes {len(ba)} / {len(bb)} bytes, first difference at byte {i}"
    try:
        fa, fb = read_dump(a), read_dump(b)
    except (ValueError, struct.error) as e:
        return f"not readable as a dump ({e})"
    if len(fa) != len(fb):
        return f"{len(fa)} / {len(fb)} frames"
    worst: dict[str, float] = {}
    first = None
    for (ka, xa), (_, xb) in zip(fa, fb, strict=True):
        for name in sorted(set(xa) | set(xb)):
            va, vb = xa.get(name), xb.get(name)
            if va is not None and vb is not None and va.tobytes() == vb.tobytes():
                continue
            if first is None:
                first = (ka, name)
            if va is None or vb is None or va.shape != vb.shape or va.dtype != vb.dtype:
                worst[name] = float("inf")
                continue
            if va.dtype.kind == "f":
                dif = float(np.max(np.abs(va.astype(np.float64) - vb.astype(np.float64))))
            else:
                dif = float(np.count_nonzero(va != vb))
            worst[name] = max(worst.get(name, 0.0), dif)
    where = f"first at frame {first[0]} in {first[1]}" if first else "?"
    detail = ", ".join(f"{k}: {v:.3g}" for k, v in sorted(worst.items()))
    return f"{where}; max |diff| (or count) per array: {detail}"


def compare(args) -> int:
    a, b = pathlib.Path(args.a), pathlib.Path(args.b)
    for d in (a, b):
        if not d.is_dir():
            print(f"dump_tracks: {d}: not a directory", file=sys.stderr)
            return 2
    fa = {p.relative_to(a) for p in a.rglob("*") if p.is_file() and p.name != "MANIFEST"}
    fb = {p.relative_to(b) for p in b.rglob("*") if p.is_file() and p.name != "MANIFEST"}
    only_a, only_b = sorted(fa - fb), sorted(fb - fa)
    differ = [p for p in sorted(fa & fb) if (a / p).read_bytes() != (b / p).read_bytes()]
    for p in only_a:
        print(f"only in {a}: {p}")
    for p in only_b:
        print(f"only in {b}: {p}")
    for p in differ:
        print(f"DIFFERS {p}: {_describe(a / p, b / p)}")
    same = len(fa & fb) - len(differ)
    print(
        f"{same} of {len(fa | fb)} files byte-identical; {len(differ)} differ, "
        f"{len(only_a) + len(only_b)} missing on one side"
    )
    return 0 if not (differ or only_a or only_b) else 1


def main() -> int:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    sub = p.add_subparsers(dest="cmd", required=True)
    d = sub.add_parser("dump", help="write every tracker output of the named scenes")
    d.add_argument("out", help="output directory")
    d.add_argument("--build", default=str(REPO / "build" / "dev"), help="build dir (C API)")
    d.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    d.add_argument("--scenes", nargs="+", help="scenario names (default: every named one)")
    d.add_argument("--adc-frames", type=int, default=24, help="raw-ADC frames per run")
    d.add_argument("--no-adc", action="store_true", help="point level only")
    c = sub.add_parser("compare", help="compare two dump directories byte for byte")
    c.add_argument("a")
    c.add_argument("b")
    args = p.parse_args()
    if args.cmd == "dump":
        if args.adc_frames < 1:
            p.error("--adc-frames must be >= 1")
        return dump(args)
    return compare(args)


if __name__ == "__main__":
    sys.exit(main())
