#!/usr/bin/env python3
"""Our tracker against TI's gtrack on the Joybien PC3 recordings: the table and the BEV plot of
docs/real_data.md.

    python3 tools/real_pc3_report.py [--shared ../shared] [--png docs/img/real_pc3_bev.png]
                                     [--json OUT.json]

Runs, per file and input variant, the same steps as the commands

    fmcwtrack import ti-pc3 FILE.csv -o DIR [--drop-static | --inside-boundary]
    fmcwtrack track DIR/detections.csv [--preset indoor-people] -o DIR/tracks.csv
    fmcwtrack compare --tracks DIR/tracks.csv --reference DIR/ti_tracks.csv \
        --detections DIR/detections.csv --reference-lag 1 [--json C.json]

and prints the markdown table (one row per file and variant).
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import sys
import tempfile

import numpy as np

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "python"))

from fmcwtrack.cluster import ClusterParams  # noqa: E402
from fmcwtrack.eval.compare import compare_tracks  # noqa: E402
from fmcwtrack.io import csv as fcsv  # noqa: E402
from fmcwtrack.io import schema  # noqa: E402
from fmcwtrack.io.ti_pc3 import import_pc3  # noqa: E402
from fmcwtrack.presets import load_params  # noqa: E402
from fmcwtrack.track import Tracker, TrackParams  # noqa: E402

FOLDER = "joybien-pc3-iwr6843"
FILES = (
    ("pc3_v2_2023-06-21-12-27-01.csv", "PC3_v2 (1 person; tuning file)"),
    ("pc3_v3_2025-02-13-13-40-12.csv", "PC3_v3 (2 people; held out)"),
    ("pos_pc3Aop2021-04-07-23-52-34.csv", "POS (1 person, overhead; held out)"),
)
#: (label, importer options, preset)
VARIANTS = (
    ("static dropped, indoor-people", {"drop_static": True}, "indoor-people"),
    ("static dropped, defaults", {"drop_static": True}, None),
    ("all points, indoor-people", {}, "indoor-people"),
    ("inside TI boundary, indoor-people", {"drop_outside_boundary": True}, "indoor-people"),
)
LAG = 1  # gtrack's output of frame k used the points of frame k - 1
GATE = 1.0


def track(det: np.ndarray, preset: str | None) -> np.ndarray:
    tables = load_params(None, preset)
    cp = ClusterParams.from_mapping(tables["cluster"]) if "cluster" in tables else None
    tr = Tracker(TrackParams.from_mapping(tables.get("track")), cp)
    out = [tr.step(rows, t, frame=f) for f, t, rows in fcsv.frames_of(det)]
    return np.concatenate(out) if out else np.zeros(0, schema.TRACKS_DTYPE)


def run_one(path: pathlib.Path, opts: dict, preset: str | None, work: str):
    out = os.path.join(work, path.stem + "_" + "_".join(sorted(opts)) + f"_{preset}")
    import_pc3(path, out, **opts)
    det = fcsv.read_detections(os.path.join(out, "detections.csv"))
    ti = fcsv.read_tracks(os.path.join(out, "ti_tracks.csv"))
    ours = track(det, preset)
    frames = np.unique(det["frame"])
    c = compare_tracks(ours, ti, gate_m=GATE, frames=frames, reference_lag=LAG)
    c0 = compare_tracks(ours, ti, gate_m=GATE, frames=frames, reference_lag=0)
    return det, ti, ours, c, c0


def fmt_row(name, label, det, c, c0):
    s = c.summary
    per = "; ".join(
        f"{r['reference_id']}→{','.join(map(str, r['track_ids'])) or '–'}"
        f" ({r['matched_frames']}/{r['frames']}"
        + (f", {r['fragmentations']} frag." if r["fragmentations"] else "")
        + ")"
        for r in c.per_reference
    )
    md = "–" if s["mean_distance_m"] is None else f"{s['mean_distance_m']:.3f}"
    md0 = "–" if c0.summary["mean_distance_m"] is None else f"{c0.summary['mean_distance_m']:.3f}"
    return (
        f"| {name} | {label} | {len(det)} | {s['frames']} | {s['reference_ids']} | "
        f"{s['track_ids']} | {s['both_frames']} / {s['reference_frames']} | "
        f"{s['matched_frames']} / {s['reference_frames']} | {md} ({md0}) | {per} | "
        f"{s['fragmentations']} | {s['id_switches']} |"
    )


HEADER = (
    "| file | input, parameters | points | frames | TI ids | our confirmed ids | frames both / "
    "frames TI | matched / TI | mean distance m, lag 1 (lag 0) | TI id → our ids (matched / "
    "frames) | fragmentations | id switches |\n"
    "|---|---|---|---|---|---|---|---|---|---|---|---|"
)


def plot(results, png):
    from fmcwtrack.plot._mpl import pyplot, save
    from fmcwtrack.plot.bev import _color, draw_bev

    plt = pyplot()
    n = len(results)
    fig, axes = plt.subplots(1, n + 1, figsize=(4.8 * (n + 1), 5.4))
    for ax, (title, det, ti, ours) in zip(axes[:n], results, strict=True):
        draw_bev(ax, detections=det, tracks=ours, title=title, adjustable="box")
        for tid in np.unique(ti["track_id"]):
            m = ti["track_id"] == tid
            ax.plot(
                ti["x"][m],
                ti["y"][m],
                "k--",
                lw=1.6,
                label="TI gtrack" if tid == ti["track_id"].min() else None,
            )
            ax.plot(ti["x"][m][-1:], ti["y"][m][-1:], "kx", ms=7)  # where it ends (or stays)
        xs = np.concatenate([ti["x"], ours["x"]]) if len(ours) else ti["x"]
        ys = np.concatenate([ti["y"], ours["y"]]) if len(ours) else ti["y"]
        cx, cy = (xs.min() + xs.max()) / 2, (ys.min() + ys.max()) / 2
        half = max(xs.max() - xs.min(), ys.max() - ys.min()) / 2 + 0.6
        ax.set_xlim(cx - half, cx + half)
        ax.set_ylim(max(-0.2, cy - half), cy + half)
        handles, labels = ax.get_legend_handles_labels()
        rename = {"tracks": "ours (indoor-people)"}
        ax.legend(handles, [rename.get(lb, lb) for lb in labels], loc="upper left", fontsize=7,
                  framealpha=0.85)  # fmt: skip
    # x and y over time of the first file: one track of ours through the visit.
    title, det, ti, ours = results[0]
    ax = axes[n]
    for tid in np.unique(ti["track_id"]):
        m = ti["track_id"] == tid
        lab = "TI gtrack" if tid == ti["track_id"].min() else None
        ax.plot(ti["time"][m], ti["x"][m], "k--", lw=1.4, label=lab)
        ax.plot(ti["time"][m], ti["y"][m], "k--", lw=1.4)
    for tid in np.unique(ours["track_id"]):
        m = ours["track_id"] == tid
        col = _color(tid)
        ax.plot(ours["time"][m], ours["x"][m], "-", color=col, lw=1.4, label=f"ours, id {tid}")
        ax.plot(ours["time"][m], ours["y"][m], "-", color=col, lw=1.4)
    ax.text(0.02, 0.97, "upper curves: y; lower: x", transform=ax.transAxes, fontsize=7, va="top")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("position [m]")
    ax.set_title(f"{title.split(' ')[0]}: x(t), y(t)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="center right", fontsize=7)
    fig.suptitle(
        "Static (zero-Doppler) points dropped. Our confirmed tracks (coloured by id, box of the "
        "last frame) vs TI gtrack (black dashed); points coloured by SNR (dB)",
        fontsize=9,
    )
    return save(fig, png)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--shared", default=os.environ.get("FMCWTRACK_SHARED", REPO.parent / "shared"))
    ap.add_argument("--png", help="write the BEV plot here (e.g. docs/img/real_pc3_bev.png)")
    ap.add_argument("--json", help="write every summary as JSON")
    args = ap.parse_args(argv)
    folder = pathlib.Path(args.shared) / "data" / "real" / FOLDER
    if not folder.is_dir():
        sys.stderr.write(f"real_pc3_report: {folder} is absent\n")
        return 2
    rows, plots, dump = [HEADER], [], {}
    with tempfile.TemporaryDirectory() as work:
        for label, opts, preset in VARIANTS:
            for name, title in FILES if label in (v[0] for v in VARIANTS[:2]) else FILES[:1]:
                det, ti, ours, c, c0 = run_one(folder / name, opts, preset, work)
                rows.append(fmt_row(title, label, det, c, c0))
                dump[f"{name} | {label}"] = {
                    "lag1": c.summary,
                    "lag0": c0.summary,
                    "per_reference": c.per_reference,
                }
                if label == VARIANTS[0][0]:
                    plots.append((title, det, ti, ours))
    print("\n".join(rows))
    if args.png:
        print(f"wrote {plot(plots, args.png)}", file=sys.stderr)
    if args.json:
        from fmcwtrack.io.atomic import atomic_write

        with atomic_write(args.json) as f:
            json.dump(dump, f, indent=2)
            f.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
