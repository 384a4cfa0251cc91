"""Compare two sets of tracks frame by frame: ours against a reference tracker's (no ground truth).

Written for TI's on-chip group tracker (gtrack) output imported by ``fmcwtrack import ti-pc3``
(``ti_tracks.csv``), but any two files in the tracks schema work. The reference is *another
tracker's estimate*, not truth: the numbers say how closely we agree with it.

Matching (the CLEAR-MOT rule of py-motmetrics, tested equal to it): in each frame a reference
track keeps the track of ours it was matched to last, if that track is present and within the
gate; the remaining pairs are matched one-to-one, first the largest number of pairs within the
gate, then the smallest total centre distance (``scipy.optimize.linear_sum_assignment`` through
``fmcwtrack.metrics.gated_assignment``). Distances are Euclidean between centres (x, y; or
world_x, world_y with ``world=True``), in metres.

Summary keys (``Comparison.summary``, the JSON of ``fmcwtrack compare``), in this order:

- ``frames``: frames evaluated; ``reference_frames`` / ``track_frames``: frames in which the
  reference / we have at least one counted track; ``both_frames``: frames in which both have
  one; ``coverage`` = both_frames / reference_frames ("frames with a track of ours where the
  reference has one").
- ``matched_frames``: frames with at least one matched pair; ``matched_coverage`` =
  matched_frames / reference_frames.
- ``matches``: matched pairs; ``mean_distance_m``, ``median_distance_m``, ``max_distance_m``
  over them (``None`` when nothing matched).
- ``reference_ids``, ``track_ids``: distinct ids in the evaluated frames; ``matched_track_ids``:
  distinct ids of ours matched to some reference track.
- ``id_switches``: CLEAR-MOT identity switches (a reference track matched to another id of ours
  than the last one it was matched to).
- ``fragmentations``: py-motmetrics' ``num_fragmentations``: per reference track, between its
  first and last matched frame, the number of times it goes from matched to unmatched (counted
  over the frames in which that reference track exists).
- ``fragmented_references``: reference tracks matched to more than one id of ours or with a
  fragmentation; ``unmatched_references``: reference tracks never matched.
- ``gate_m``, ``reference_lag``: the settings.

``Comparison.per_reference`` has one dict per reference id: ``reference_id``, ``frames``,
``matched_frames``, ``track_ids`` (ours matched to it, by first match), ``fragmentations``,
``mean_distance_m``, ``first_frame``, ``last_frame``.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .errors import FmcwtrackError
from .metrics.matching import clear_mot_step, frame_slices, pairwise_distance

#: Statuses that count as tracks (tentative tracks are never compared).
COUNTED_STATUSES = ("confirmed", "coasting")

SUMMARY_KEYS = (
    "frames",
    "reference_frames",
    "track_frames",
    "both_frames",
    "coverage",
    "matched_frames",
    "matched_coverage",
    "matches",
    "mean_distance_m",
    "median_distance_m",
    "max_distance_m",
    "reference_ids",
    "track_ids",
    "matched_track_ids",
    "id_switches",
    "fragmentations",
    "fragmented_references",
    "unmatched_references",
    "gate_m",
    "reference_lag",
)

MATCH_DTYPE = np.dtype(
    [
        ("frame", np.int64),  # frame of ours (the reference's frame is frame + reference_lag)
        ("reference_id", np.int64),
        ("track_id", np.int64),
        ("distance", np.float64),
    ]
)


@dataclasses.dataclass(frozen=True)
class Comparison:
    """The result of :func:`compare_tracks`."""

    summary: dict
    per_reference: list
    matches: np.ndarray  # MATCH_DTYPE, one row per matched pair, by frame


def _counted(a: np.ndarray, name: str) -> np.ndarray:
    for field in ("frame", "track_id", "status", "x", "y"):
        if a.dtype.names is None or field not in a.dtype.names:
            raise FmcwtrackError(f"{name}: missing field '{field}' (tracks schema expected)")
    if len(a) == 0:
        return a
    status = np.char.strip(np.asarray(a["status"]).astype(str))
    return a[np.isin(status, COUNTED_STATUSES)]


def compare_tracks(
    tracks: np.ndarray,
    reference: np.ndarray,
    *,
    gate_m: float = 1.0,
    frames=None,
    reference_lag: int = 0,
    world: bool = False,
) -> Comparison:
    """Compares ``tracks`` (ours) with ``reference`` (both structured arrays in the tracks
    schema; only confirmed and coasting rows count).

    ``gate_m``: the largest centre distance of a matched pair (default 1 m: about two person
    widths, wider than the 0.2-0.5 m between TI's track and its own points, narrower than the
    spacing of two people side by side). ``frames``: the frame numbers to evaluate (e.g. every
    frame of the recording, so that frames where neither has a track count); default: every
    frame in which either has a row. ``reference_lag``: the reference row of frame ``f + lag``
    is compared with our row of frame ``f`` (gtrack reports in frame k the tracks it updated
    with the points of frame k - 1, so 1 aligns the two on the same points).
    """
    if not isinstance(gate_m, (int, float)):
        raise FmcwtrackError(f"gate_m must be a number > 0 m, got {gate_m!r}")
    if not math.isfinite(gate_m):
        raise FmcwtrackError(f"gate_m must be finite, got {gate_m!r}")
    if not gate_m > 0:
        raise FmcwtrackError(f"gate_m must be a number > 0 m, got {gate_m!r}")
    if isinstance(reference_lag, bool) or not isinstance(reference_lag, (int, np.integer)):
        raise FmcwtrackError(f"reference_lag must be an integer, got {reference_lag!r}")
    ours = _counted(tracks, "tracks")
    ref = _counted(reference, "reference")
    if len(reference) == 0:
        raise FmcwtrackError("reference has no rows: nothing to compare against")
    ref = ref.copy()
    if len(ref):
        lo = int(ref["frame"].min()) - int(reference_lag)
        hi = int(ref["frame"].max()) - int(reference_lag)
        if lo < -(2**63) or hi >= 2**63:
            raise FmcwtrackError(
                f"reference_lag {reference_lag} shifts the reference's frames beyond the "
                "64-bit frame numbers"
            )
    ref["frame"] = ref["frame"] - int(reference_lag)
    if frames is None:
        frames = np.union1d(np.unique(ours["frame"]), np.unique(ref["frame"]))
    else:
        frames = np.unique(np.asarray(frames, dtype=np.int64))
        if len(frames) == 0:
            raise FmcwtrackError("frames: no frame to evaluate")
    ours = ours[np.isin(ours["frame"], frames)]
    ref = ref[np.isin(ref["frame"], frames)]
    ours = ours[np.argsort(ours["frame"], kind="stable")]
    ref = ref[np.argsort(ref["frame"], kind="stable")]
    px, py = ("world_x", "world_y") if world else ("x", "y")
    o_xy = np.stack([ours[px], ours[py]], axis=1).astype(float)
    r_xy = np.stack([ref[px], ref[py]], axis=1).astype(float)
    o_ids = ours["track_id"].astype(np.int64)
    r_ids = ref["track_id"].astype(np.int64)
    o_lo, o_hi = frame_slices(ours["frame"], frames)
    r_lo, r_hi = frame_slices(ref["frame"], frames)

    last_match: dict[int, int] = {}  # reference id -> our id it was last matched to
    matched_seq: dict[int, list[bool]] = {}  # reference id -> matched?, per frame it exists
    rows = []
    idsw = 0
    n_ref_frames = n_our_frames = n_both = n_matched_frames = 0
    for f, frame in enumerate(frames):
        rs = np.arange(r_lo[f], r_hi[f])
        os_ = np.arange(o_lo[f], o_hi[f])
        n_ref_frames += len(rs) > 0
        n_our_frames += len(os_) > 0
        n_both += len(rs) > 0 and len(os_) > 0
        D = pairwise_distance(r_xy[rs], o_xy[os_])
        here = o_ids[os_]
        pairs, switches = clear_mot_step(D, gate_m, r_ids[rs], here, last_match)
        idsw += switches
        r_done = np.zeros(len(rs), bool)
        r_done[[i for i, _ in pairs]] = True
        n_matched_frames += len(pairs) > 0
        for i, j in pairs:
            rows.append((int(frame), int(r_ids[rs[i]]), int(here[j]), float(D[i, j])))
        for i in range(len(rs)):
            matched_seq.setdefault(int(r_ids[rs[i]]), []).append(bool(r_done[i]))

    matches = np.array(rows, dtype=MATCH_DTYPE) if rows else np.zeros(0, MATCH_DTYPE)
    per_ref = []
    frag_total = fragmented = unmatched = 0
    for rid in sorted(matched_seq):
        seq = np.array(matched_seq[rid], bool)
        m = matches[matches["reference_id"] == rid]
        frag = 0
        if seq.any():
            hit = np.flatnonzero(seq)
            span = seq[hit[0] : hit[-1] + 1]
            frag = int(np.count_nonzero(span[:-1] & ~span[1:]))
        _, first = np.unique(m["track_id"], return_index=True)
        ids = [int(m["track_id"][i]) for i in sorted(first)]
        frag_total += frag
        fragmented += len(ids) > 1 or frag > 0
        unmatched += len(m) == 0
        rf = ref["frame"][r_ids == rid]
        per_ref.append(
            {
                "reference_id": rid,
                "frames": int(len(seq)),
                "matched_frames": int(len(m)),
                "track_ids": ids,
                "fragmentations": frag,
                "mean_distance_m": float(m["distance"].mean()) if len(m) else None,
                "first_frame": int(rf.min()),
                "last_frame": int(rf.max()),
            }
        )
    d = matches["distance"]
    summary = {
        "frames": int(len(frames)),
        "reference_frames": int(n_ref_frames),
        "track_frames": int(n_our_frames),
        "both_frames": int(n_both),
        "coverage": n_both / n_ref_frames if n_ref_frames else 0.0,
        "matched_frames": int(n_matched_frames),
        "matched_coverage": n_matched_frames / n_ref_frames if n_ref_frames else 0.0,
        "matches": int(len(matches)),
        "mean_distance_m": float(d.mean()) if len(d) else None,
        "median_distance_m": float(np.median(d)) if len(d) else None,
        "max_distance_m": float(d.max()) if len(d) else None,
        "reference_ids": int(len(np.unique(r_ids))),
        "track_ids": int(len(np.unique(o_ids))),
        "matched_track_ids": int(len(np.unique(matches["track_id"]))),
        "id_switches": int(idsw),
        "fragmentations": int(frag_total),
        "fragmented_references": int(fragmented),
        "unmatched_references": int(unmatched),
        "gate_m": float(gate_m),
        "reference_lag": int(reference_lag),
    }
    return Comparison(summary=summary, per_reference=per_ref, matches=matches)


def _fmt(v, pct=False):
    if v is None:
        return "n/a"
    if isinstance(v, float):
        return f"{100 * v:.1f} %" if pct else f"{v:.3f}"
    return str(v)


def format_comparison(c: Comparison, ours: str = "ours", reference: str = "reference") -> str:
    """A plain-text table of the summary and the per-reference-track rows."""
    s = c.summary
    items = [
        ("frames evaluated", s["frames"]),
        (f"frames with a {reference} track", s["reference_frames"]),
        (f"frames with a track of {ours}", s["track_frames"]),
        ("frames with both", f"{s['both_frames']} ({_fmt(s['coverage'], True)} of {reference}'s)"),
        (
            "frames with a matched pair",
            f"{s['matched_frames']} ({_fmt(s['matched_coverage'], True)})",
        ),
        ("matched pairs", s["matches"]),
        (
            "distance mean / median / max, m",
            f"{_fmt(s['mean_distance_m'])} / {_fmt(s['median_distance_m'])} / "
            f"{_fmt(s['max_distance_m'])}",
        ),
        (
            f"track ids {reference} / {ours} / {ours} matched",
            f"{s['reference_ids']} / {s['track_ids']} / {s['matched_track_ids']}",
        ),
        ("id switches", s["id_switches"]),
        ("fragmentations", s["fragmentations"]),
        (
            f"{reference} tracks fragmented / unmatched",
            f"{s['fragmented_references']} / {s['unmatched_references']}",
        ),
        ("gate, m / reference lag, frames", f"{s['gate_m']:g} / {s['reference_lag']}"),
    ]
    width = max(len(k) for k, _ in items) + 2
    lines = [f"{k:<{width}}{v}" for k, v in items]
    lines.append("")
    lines.append(f"{reference} id  frames  matched  {ours} ids  fragmentations  mean distance, m")
    for r in c.per_reference:
        ids = ",".join(str(i) for i in r["track_ids"]) or "-"
        lines.append(
            f"{r['reference_id']:>{len(reference) + 3}}  {r['frames']:>6}  {r['matched_frames']:>7}  "
            f"{ids:>{len(ours) + 4}}  {r['fragmentations']:>14}  {_fmt(r['mean_distance_m'])}"
        )
    return "\n".join(lines)


__all__ = [
    "COUNTED_STATUSES",
    "MATCH_DTYPE",
    "SUMMARY_KEYS",
    "Comparison",
    "compare_tracks",
    "format_comparison",
]
