"""The CSV interchange schemas: column names, dtypes and which columns are required on input.

All files are CSV with a header row and SI units (angles in radians, amplitudes in dB); extra
columns are ignored on input. Frames and signs: ``fmcwtrack.conventions``.
"""

from __future__ import annotations

import numpy as np

DETECTIONS_COLUMNS = ("frame", "time", "x", "y", "range", "azimuth", "velocity", "amplitude")
# Height above the radar [m]: an optional last column, written only when measured (a board with
# an elevated antenna row); arrays then have DETECTIONS_Z_DTYPE. Absent = 0 (detection_z).
DETECTIONS_Z_COLUMNS = (*DETECTIONS_COLUMNS, "z")
EGO_COLUMNS = ("frame", "time", "vx", "vy", "yaw_rate")
TRUTH_COLUMNS = (
    "frame",
    "time",
    "id",
    "class",
    "x",
    "y",
    "vx",
    "vy",
    "xmin",
    "xmax",
    "ymin",
    "ymax",
    "world_x",
    "world_y",
    "moving",
)
TRACKS_COLUMNS = (
    "frame",
    "time",
    "track_id",
    "status",
    "moving",
    "motion",
    "x",
    "y",
    "vx",
    "vy",
    "xmin",
    "xmax",
    "ymin",
    "ymax",
    "world_x",
    "world_y",
)
TRACK_STATUSES = ("tentative", "confirmed", "coasting")
#: The ``motion`` column (the C++ MotionState, by value): never seen moving, moving over the
#: ground, was moving and now at rest (docs/track.md).
TRACK_MOTIONS = ("static", "moving", "stopped")
# The columns truth and tracks share (same names, same meaning): a truth row read as a track.
TRUTH_TRACK_COLUMNS = tuple(c for c in TRUTH_COLUMNS if c in TRACKS_COLUMNS)

_INT = {"frame", "id", "track_id", "moving"}
_STR = {"class": "U16", "status": "U10", "motion": "U8"}


def dtype_for(columns) -> np.dtype:
    fields = []
    for c in columns:
        if c in _STR:
            fields.append((c, _STR[c]))
        elif c in _INT:
            fields.append((c, np.int64))
        else:
            fields.append((c, np.float64))
    return np.dtype(fields)


DETECTIONS_DTYPE = dtype_for(DETECTIONS_COLUMNS)
DETECTIONS_Z_DTYPE = dtype_for(DETECTIONS_Z_COLUMNS)


def detection_z(arr) -> np.ndarray:
    """The z column of a detections array, or zeros when it has none."""
    names = arr.dtype.names or ()
    return np.asarray(arr["z"]) if "z" in names else np.zeros(len(arr))


EGO_DTYPE = dtype_for(EGO_COLUMNS)
TRUTH_DTYPE = dtype_for(TRUTH_COLUMNS)
TRACKS_DTYPE = dtype_for(TRACKS_COLUMNS)
