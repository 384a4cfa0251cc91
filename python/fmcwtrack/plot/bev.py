"""Bird's-eye view: detections, clusters (boxes), tracks (trails + boxes, by id) and truth."""

from __future__ import annotations

import contextlib
import os
import tempfile

import numpy as np

from ..io.atomic import atomic_write
from ._mpl import pyplot, save

_COUNTED = ("confirmed", "coasting")

#: Colours and layers, named once so that titles and legends say what the picture shows.
TRUTH_COLOR = "black"
REFERENCE_COLOR = "crimson"
DETECTION_CMAP = "viridis"
_Z_DETECTIONS, _Z_CLUSTERS, _Z_REFERENCE, _Z_TRACKS, _Z_TRUTH, _Z_LABELS = 1, 2, 3, 4, 6, 7
#: A track takes the class of the truth object nearest to it in most of its frames, within this.
CLASS_GATE_M = 2.0

DEFAULT_TITLE = "detections (colour: amplitude), tracks (colour: id), truth (black, on top)"


def _xy(arr, world):
    if world and "world_x" in arr.dtype.names:
        return arr["world_x"], arr["world_y"]
    return arr["x"], arr["y"]


#: tab10 without its red (the reference tracker's colour) and grey: dark enough for text.
_TRACK_PALETTE = (0, 1, 2, 4, 5, 6, 8, 9)


def _color(track_id: int):
    plt = pyplot()
    return plt.get_cmap("tab10")(_TRACK_PALETTE[int(track_id) % len(_TRACK_PALETTE)])


def _box(ax, x0, x1, y0, y1, **style):
    from matplotlib.patches import Rectangle

    ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, **style))


def _outlined(**style):
    """Text style legible on any background: a white outline around the glyphs."""
    import matplotlib.patheffects as pe

    return dict(path_effects=[pe.withStroke(linewidth=2.5, foreground="white")], **style)


def track_classes(tracks, truth, world=False, gate_m: float = CLASS_GATE_M) -> dict[int, str]:
    """{track_id: class} for the tracks that follow a truth object with a class: in most of the
    frames where a truth object lies within ``gate_m`` of the track, the nearest one has it."""
    if tracks is None or truth is None or not len(tracks) or not len(truth):
        return {}
    if "class" not in truth.dtype.names:
        return {}
    votes: dict[int, dict[str, int]] = {}
    tx, ty = _xy(tracks, world)
    gx, gy = _xy(truth, world)
    order = np.argsort(truth["frame"], kind="stable")
    frames = truth["frame"][order]
    for i in range(len(tracks)):
        lo, hi = (
            np.searchsorted(frames, tracks["frame"][i], side="left"),
            np.searchsorted(frames, tracks["frame"][i], side="right"),
        )
        if lo == hi:
            continue
        rows = order[lo:hi]
        d2 = (gx[rows] - tx[i]) ** 2 + (gy[rows] - ty[i]) ** 2
        k = int(np.argmin(d2))
        if d2[k] > gate_m * gate_m:
            continue
        cls = str(truth["class"][rows[k]]).strip()
        if cls:
            v = votes.setdefault(int(tracks["track_id"][i]), {})
            v[cls] = v.get(cls, 0) + 1
    return {tid: max(v, key=lambda c: (v[c], c)) for tid, v in votes.items()}


def _draw_tracks(ax, tr, world, frame, trail, color_of, label_of, style, z):
    x, y = _xy(tr, world)
    for tid in np.unique(tr["track_id"]):
        m = tr["track_id"] == tid
        col = color_of(tid)
        if trail:
            ax.plot(x[m], y[m], color=col, zorder=z, **style)
        last = np.flatnonzero(m)[-1]
        if frame is None or tr["frame"][last] == frame:
            r = tr[last]
            _box(ax, r["xmin"], r["xmax"], r["ymin"], r["ymax"], ec=col, lw=1.4, zorder=z)
            ax.annotate(
                label_of(tid),
                (x[last], y[last]),
                xytext=(4, 4),
                textcoords="offset points",
                zorder=_Z_LABELS,
                **_outlined(color=col, fontsize=9, fontweight="bold"),
            )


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
    reference=None,
    amplitude_range=None,
    reference_name="reference",
    legend_loc="upper right",
):
    """Draws onto ``ax`` and returns the detections' scatter (for a colour bar) or None.

    Layers, bottom to top: detections (coloured by amplitude), cluster boxes, a reference
    tracker's tracks (``reference``, crimson dash-dot, ids prefixed ``R``), our tracks (trail,
    box and id, coloured by id, labelled with the truth's class where the truth gives one), then
    the truth (black, on top). ``frame`` restricts points and boxes to one frame (trails stay up
    to it). ``amplitude_range`` fixes the detections' colour scale (an animation's frames)."""
    points = None
    if detections is not None and len(detections):
        d = detections if frame is None else detections[detections["frame"] == frame]
        vmin, vmax = amplitude_range if amplitude_range is not None else (None, None)
        points = ax.scatter(
            d["x"],
            d["y"],
            s=6,
            c=d["amplitude"],
            cmap=DETECTION_CMAP,
            vmin=vmin,
            vmax=vmax,
            alpha=0.6,
            label="detections",
            linewidths=0,
            zorder=_Z_DETECTIONS,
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
                zorder=_Z_CLUSTERS,
            )
    if reference is not None and len(reference):
        ref = reference[np.isin(reference["status"], _COUNTED)]
        if frame is not None:
            ref = ref[ref["frame"] <= frame]
        _draw_tracks(
            ax,
            ref,
            world,
            frame,
            trail,
            lambda tid: REFERENCE_COLOR,
            lambda tid: f"R{int(tid)}",
            dict(lw=1.4, ls="-."),
            _Z_REFERENCE,
        )
        ax.plot([], [], color=REFERENCE_COLOR, lw=1.4, ls="-.", label=f"{reference_name} tracks")
    if tracks is not None and len(tracks):
        tr = tracks[np.isin(tracks["status"], _COUNTED)]
        classes = track_classes(tr, truth, world)
        if frame is not None:
            tr = tr[tr["frame"] <= frame]
        _draw_tracks(
            ax,
            tr,
            world,
            frame,
            trail,
            _color,
            lambda tid: f"{int(tid)} {classes[int(tid)]}" if int(tid) in classes else str(int(tid)),
            dict(lw=1.6),
            _Z_TRACKS,
        )
        ax.plot([], [], color="C0", lw=1.6, label="tracks (colour: id)")
    if truth is not None and len(truth):
        t = truth if frame is None else truth[truth["frame"] <= frame]
        tx, ty = _xy(t, world)
        for oid in np.unique(t["id"]):
            m = t["id"] == oid
            ax.plot(tx[m], ty[m], color=TRUTH_COLOR, lw=1.0, ls="--", alpha=0.8, zorder=_Z_TRUTH)
        now = truth[truth["frame"] == frame] if frame is not None else truth[:0]
        for row in now:
            _box(
                ax,
                row["xmin"],
                row["xmax"],
                row["ymin"],
                row["ymax"],
                ec=TRUTH_COLOR,
                lw=1.0,
                zorder=_Z_TRUTH,
            )
        ax.plot([], [], color=TRUTH_COLOR, ls="--", label="truth")
    ax.plot([0], [0], marker="^", color="r", ms=8, ls="none", label="radar", zorder=_Z_LABELS)
    ax.set_xlabel("world x [m]" if world else "x [m] (right)")
    ax.set_ylabel("world y [m]" if world else "y [m] (boresight)")
    ax.set_aspect("equal", adjustable=adjustable)
    ax.grid(True, alpha=0.3)
    ax.legend(loc=legend_loc, fontsize=7)
    if title:
        ax.set_title(title, fontsize=10)
    return points


def _amplitude_colorbar(fig, ax, mappable):
    return fig.colorbar(mappable, ax=ax, label="detection amplitude [dB]", shrink=0.8, pad=0.02)


def bev_png(
    path: str | os.PathLike,
    detections=None,
    tracks=None,
    truth=None,
    clusters=None,
    frame=None,
    world=False,
    title=None,
    reference=None,
    reference_name="reference",
    xlim=None,
    ylim=None,
) -> str:
    """Writes a bird's-eye-view PNG (see :func:`draw_bev`) and returns its path. ``xlim``,
    ``ylim``: (min, max) in metres, or None for the data's extent."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.8, 7))
    points = draw_bev(
        ax,
        detections,
        tracks,
        truth,
        clusters,
        frame,
        world,
        title=DEFAULT_TITLE if title is None else title,
        reference=reference,
        reference_name=reference_name,
        adjustable="box" if xlim is not None or ylim is not None else "datalim",
    )
    if xlim is not None:
        ax.set_xlim(*xlim)
    if ylim is not None:
        ax.set_ylim(*ylim)
    if points is not None:
        _amplitude_colorbar(fig, ax, points)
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
    reference=None,
    frame_period_s: float | None = None,
    on_frame=None,
) -> str:
    """Writes an animated GIF, one image per ``step`` frames at ``fps`` images per second, and
    returns its path. Each image's title gives its frame, the step and the playback speed
    (seconds of data per second of GIF; the frame period is taken from the detections' times
    when ``frame_period_s`` is not given). ``on_frame(i, total)`` is called after each image."""
    plt = pyplot()
    from matplotlib.animation import FuncAnimation, PillowWriter

    frames = np.unique(detections["frame"])[::step]
    if frame_period_s is None:
        frame_period_s = _frame_period(detections)
    speed = f", {fps * step * frame_period_s:.2g}x real time" if frame_period_s is not None else ""
    amp = detections["amplitude"]
    amplitude_range = (float(np.min(amp)), float(np.max(amp))) if len(amp) else None
    fig, ax = plt.subplots(figsize=(6.8, 6))
    if amplitude_range is not None:
        from matplotlib.cm import ScalarMappable
        from matplotlib.colors import Normalize

        _amplitude_colorbar(
            fig, ax, ScalarMappable(Normalize(*amplitude_range), cmap=DETECTION_CMAP)
        )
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
            title=f"{title or 'fmcwtrack'}: frame {f}\n(every {step} frame{'s' if step != 1 else ''}"
            f" at {fps} fps{speed})",
            adjustable="box",
            reference=reference,
            amplitude_range=amplitude_range,
            legend_loc="lower left",
        )
        ax.set_xlim(lim[0], lim[1])
        ax.set_ylim(lim[2], lim[3])
        if on_frame is not None:
            on_frame(i + 1, len(frames))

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


def _frame_period(detections) -> float | None:
    """The median time per frame of a detections array, or None when it cannot tell."""
    f, first = np.unique(detections["frame"], return_index=True)
    if len(f) < 2:
        return None
    t = detections["time"][first]
    dt = np.diff(t) / np.diff(f)
    dt = dt[np.isfinite(dt) & (dt > 0)]
    return float(np.median(dt)) if len(dt) else None
