"""Renders one frame of an fmcwtrack MCAP (``live --mcap``, ``export mcap``) with matplotlib:
the bird's-eye view of /radar/points (coloured by velocity) and /fmcwtrack/tracks (boxes, ids,
velocity arrows, motion state), and /radar/range_doppler when recorded. This is a picture of the
same topics Foxglove shows, drawn by matplotlib; it is not a Foxglove screenshot.

    python3 tools/live/render_mcap.py RUN.mcap OUT.png [--frame N] [--trail 10]
"""

from __future__ import annotations

import argparse
import sys

import numpy as np


def range_doppler(path, frame_time_ns):
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory

    best = None
    with open(path, "rb") as f:
        r = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, _, m, img in r.iter_decoded_messages(topics=["/radar/range_doppler"]):
            if best is None or abs(m.log_time - frame_time_ns) < abs(best[0] - frame_time_ns):
                best = (
                    m.log_time,
                    np.frombuffer(img.data, np.uint8).reshape(img.height, img.width),
                )
    return None if best is None else best[1]


def main() -> int:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("mcap")
    p.add_argument("out")
    p.add_argument("--frame", type=int, help="frame to draw (default: the one with most tracks)")
    p.add_argument("--trail", type=int, default=10, help="frames of earlier points to show faded")
    a = p.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    from fmcwtrack.io.mcap import read_mcap_detections, read_mcap_tracks

    det = read_mcap_detections(a.mcap)
    trk = read_mcap_tracks(a.mcap)
    if a.frame is None:
        frames, counts = np.unique(trk["frame"], return_counts=True)
        frame = (
            int(frames[np.argmax(counts + frames * 1e-6)])
            if frames.size
            else int(det["frame"].max())
        )
    else:
        frame = a.frame
    d = det[det["frame"] == frame]
    old = det[(det["frame"] < frame) & (det["frame"] >= frame - a.trail)]
    t = trk[trk["frame"] == frame]
    time_s = float(d["time"][0]) if d.size else float(t["time"][0])
    from mcap.reader import make_reader

    with open(a.mcap, "rb") as f:
        s = make_reader(f).get_summary()
    base = s.statistics.message_start_time
    first = float(det["time"].min()) if det.size else 0.0
    rd = range_doppler(a.mcap, base + int(round((time_s - first) * 1e9)))
    ncol = 2 if rd is not None else 1
    fig, axes = plt.subplots(1, ncol, figsize=(6 * ncol + 1, 6), squeeze=False)
    ax = axes[0, 0]
    ax.scatter(old["x"], old["y"], s=4, c="0.8", label=f"points, {a.trail} earlier frames")
    sc = ax.scatter(
        d["x"], d["y"], s=14, c=d["velocity"], cmap="turbo", vmin=-5, vmax=5, label="/radar/points"
    )
    fig.colorbar(sc, ax=ax, label="radial velocity (m/s)")
    for r in t:
        col = "tab:red" if r["moving"] else "tab:blue"
        ax.add_patch(
            Rectangle(
                (r["xmin"], r["ymin"]),
                r["xmax"] - r["xmin"],
                r["ymax"] - r["ymin"],
                fill=False,
                ec=col,
                lw=1.8,
            )
        )
        if r["moving"]:
            ax.annotate(
                "",
                (r["x"] + r["vx"], r["y"] + r["vy"]),
                (r["x"], r["y"]),
                arrowprops={"arrowstyle": "->", "color": "goldenrod", "lw": 2},
            )
        state = "moving" if r["moving"] else "static"
        ax.text(
            r["xmax"] + 0.2,
            r["ymax"],
            f"{int(r['track_id'])} {state} {r['status']}",
            fontsize=8,
            color=col,
        )
    ax.set_xlabel("x (m, right)")
    ax.set_ylabel("y (m, forward)")
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    ax.set_title(f"frame {frame}, t = {time_s:.2f} s: {d.size} points, {t.size} tracks")
    ax.legend(loc="lower left", fontsize=8)
    if rd is not None:
        ax2 = axes[0, 1]
        ax2.imshow(rd, cmap="gray", aspect="auto")
        ax2.set_title("/radar/range_doppler (far range at the top)")
        ax2.set_xlabel("Doppler bin (FFT order)")
        ax2.set_ylabel("range bin (reversed)")
    fig.suptitle(
        "fmcwtrack MCAP topics drawn with matplotlib (not a Foxglove screenshot)", fontsize=10
    )
    fig.tight_layout()
    fig.savefig(a.out, dpi=90)
    print(a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
