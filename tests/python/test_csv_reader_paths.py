"""The CSV readers' two paths: numpy's parser for plainly valid files and the exact row-by-row
reader for everything else give the same arrays, and a bad file still gets the exact message."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fmcwtrack.errors import FmcwtrackError
from fmcwtrack.io import csv as fcsv

CELL = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False, width=32).map(repr),
    st.integers(-(10**6), 10**6).map(str),
    st.sampled_from(["1e3", " 2.5", "-0", "0.1 ", "1_0", "nan", "inf", "1e39", "x", "", "0x10"]),
)


def _read_both(path, reader, monkeypatch):
    fast = reader(path)
    with monkeypatch.context() as m:
        m.setattr(fcsv, "_read_fast", lambda *a: None)
        slow = reader(path)
    return fast, slow


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    frames=st.lists(st.integers(0, 5), min_size=0, max_size=12),
    cells=st.lists(st.lists(CELL, min_size=4, max_size=4), min_size=12, max_size=12),
    header_case=st.booleans(),
    extra=st.booleans(),
)
def test_fast_and_exact_readers_agree(tmp_path, monkeypatch, frames, cells, header_case, extra):
    frames = sorted(frames)
    head = ["frame", "time", "x", "y", "velocity", "amplitude"] + (["note"] if extra else [])
    if header_case:
        head = [h.upper() for h in head]
    lines = [",".join(head)]
    for k, f in enumerate(frames):
        row = [str(f), repr(0.05 * f), *cells[k]] + (["n"] if extra else [])
        lines.append(",".join(row))
    p = tmp_path / "d.csv"
    p.write_text("\n".join(lines) + "\n")
    try:
        fast = fcsv.read_detections(p)
    except FmcwtrackError as e:
        fast_err = str(e)
        with monkeypatch.context() as m:
            m.setattr(fcsv, "_read_fast", lambda *a: None)
            with pytest.raises(FmcwtrackError) as slow_err:
                fcsv.read_detections(p)
        assert str(slow_err.value) == fast_err
        return
    with monkeypatch.context() as m:
        m.setattr(fcsv, "_read_fast", lambda *a: None)
        slow = fcsv.read_detections(p)
    assert fast.dtype == slow.dtype
    assert fast.tobytes() == slow.tobytes()


def test_tracks_with_statuses_agree_and_a_bad_status_names_its_line(tmp_path, monkeypatch):
    from fmcwtrack.io import schema

    rows = np.zeros(5, dtype=schema.TRACKS_DTYPE)
    rows["frame"] = [0, 0, 1, 2, 2]
    rows["time"] = rows["frame"] * 0.05
    rows["track_id"] = [1, 2, 1, 1, 3]
    rows["status"] = ["confirmed", "coasting", "confirmed", "tentative", "confirmed"]
    rows["x"] = np.linspace(-3, 3, 5)
    p = tmp_path / "t.csv"
    fcsv.write_tracks(p, rows)
    fast, slow = _read_both(p, fcsv.read_tracks, monkeypatch)
    assert fast.tobytes() == slow.tobytes()
    text = p.read_text().replace("tentative", "gone")
    p.write_text(text)
    with pytest.raises(FmcwtrackError, match=r"line 5: column 'status'"):
        fcsv.read_tracks(p)
