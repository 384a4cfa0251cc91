"""Bird's-eye view: detections, clusters (boxes), tracks (trails + boxes, by id) and truth."""

from __future__ import annotations

import contextlib
import os
import tempfile

import numpy as np

from ..io.atomic import atomic_write
from ._mpl import pyplot, save

_COUNTED = ("confirmed", "coasting")


def _xy(arr, world):
    if world and "world_x" in arr.dtype.names:
        return arr["world_x"], arr["world_y"]
    return arr["x"], arr["y"]


def _color(track_id: int):
    plt = pyplot()
    return plt.get_cmap("tab20")(int(track_id) % 20)


def _box(ax, x0, x1, y0, y1, **style):
    from matplotlib.patches import Rectangle

    ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, **style))


def draw_bev(
    ax,
    detections=None,
    tracks=None,
    truth=None,
    clusters=None,
    frame=None,
    world=False,
    trail=True,
    title=None,
    adjustable="datalim",
):
    """Draws onto ``ax``. ``frame`` restricts points/boxes to one frame (trails stay up to it)."""
    if detections is not None and len(detections):
        d = detections if frame is None else detections[detections["frame"] == frame]
        ax.scatter(
            d["x"],
            d["y"],
            s=6,
            c=d["amplitude"],
            cmap="viridis",
            alpha=0.6,
            label="detections",
            linewidths=0,
        )
    if clusters is not None and len(clusters):
        c = clusters if frame is None else clusters[clusters["frame"] == frame]
        for row in c:
            _box(
                ax,
                row["bx_min"],
                row["bx_max"],
                row["by_min"],
                row["by_max"],
                ec="0.4",
                lw=0.8,
                ls=":",
            )
    if truth is not None and len(truth):
        t = truth if frame is None else truth[truth["frame"] <= frame]
        tx, ty = _xy(t, world)
        for oid in np.unique(t["id"]):
            m = t["id"] == oid
            ax.plot(tx[m], ty[m], color="k", lw=1.0, ls="--", alpha=0.6)
        now = truth[truth["frame"] == frame] if frame is not None else truth[:0]
        for row in now:
            _box(ax, row["xmin"], row["xmax"], row["ymin"], row["ymax"], ec="k", lw=1.0)
        ax.plot([], [], color="k", ls="--", label="truth")
    if tracks is not None and len(tracks):
        tr = tracks[np.isin(tracks["status"], _COUNTED)]
        if frame is not None:
            tr = tr[tr["frame"] <= frame]
        x, y = _xy(tr, world)
        for tid in np.unique(tr["track_id"]):
            m = tr["track_id"] == tid
            col = _color(tid)
            if trail:
                ax.plot(x[m], y[m], color=col, lw=1.6)
            last = np.flatnonzero(m)[-1]
            if frame is None or tr["frame"][last] == frame:
                r = tr[last]
                _box(ax, r["xmin"], r["xmax"], r["ymin"], r["ymax"], ec=col, lw=1.4)
                ax.annotate(
                    str(int(tid)),
                    (x[last], y[last]),
                    color=col,
                    fontsize=7,
                    xytext=(3, 3),
                    textcoords="offset points",
                )
        ax.plot([], [], color="C0", lw=1.6, label="tracks")
    ax.plot([0], [0], marker="^", color="r", ms=8, ls="none", label="radar")
    ax.set_xlabel("world x [m]" if world else "x [m] (right)")
    ax.set_ylabel("world y [m]" if world else "y [m] (boresight)")
    ax.set_aspect("equal", adjustable=adjustable)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right", fontsize=7)
    if title:
        ax.set_title(title)


def bev_png(
    path: str | os.PathLike,
    detections=None,
    tracks=None,
    truth=None,
    clusters=None,
    frame=None,
    world=False,
    title=None,
) -> str:
    """Writes a bird's-eye-view PNG and returns its path."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 7))
    draw_bev(ax, detections, tracks, truth, clusters, frame, world, title=title)
    return save(fig, path)


def animate_bev(
    path: str | os.PathLike,
    detections,
    tracks=None,
    truth=None,
    fps: int = 10,
    step: int = 1,
    world=False,
    title=None,
) -> str:
    """Writes an animated GIF, one image per ``step`` frames, and returns its path."""
    plt = pyplot()
    from matplotlib.animation import FuncAnimation, PillowWriter

    frames = np.unique(detections["frame"])[::step]
    fig, ax = plt.subplots(figsize=(6, 6))
    allx = [detections["x"]] + ([tracks["x"]] if tracks is not None and len(tracks) else [])
    ally = [detections["y"]] + ([tracks["y"]] if tracks is not None and len(tracks) else [])
    xs, ys = np.concatenate(allx), np.concatenate(ally)
    lim = (np.percentile(xs, 1) - 2, np.percentile(xs, 99) + 2, -0.5, np.percentile(ys, 99) + 2)

    def draw(i):
        ax.clear()
        f = int(frames[i])
        draw_bev(
            ax,
            detections,
            tracks,
            truth,
            frame=f,
            world=world,
            title=f"{title or 'fmcwtrack'}: frame {f}",
            adjustable="box",
        )
        ax.set_xlim(lim[0], lim[1])
        ax.set_ylim(lim[2], lim[3])

    anim = FuncAnimation(fig, draw, frames=len(frames))
    path = os.fspath(path)
    # Pillow writes to a named file: render in the system temp folder, then copy atomically,
    # so that an error names ``path`` and nothing is left beside it.
    fd, tmp = tempfile.mkstemp(prefix="fmcwtrack-", suffix=".gif")
    os.close(fd)
    try:
        anim.save(tmp, writer=PillowWriter(fps=fps), dpi=70)
        with open(tmp, "rb") as src, atomic_write(path, "wb") as dst:
            dst.write(src.read())
    finally:
        plt.close(fig)
        with contextlib.suppress(OSError):
            os.unlink(tmp)
    return path
