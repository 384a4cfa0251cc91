"""Property-based fuzzing (hypothesis) of the Python readers and the CLI argument handling:
arbitrary bytes or text give either a valid result or ``FmcwtrackError`` (for the
CLI: exit code 0 or 2 with one ``fmcwtrack: error:`` line), never another exception type, never
a hang. Regressions for the bugs this found are at the end.
"""

from __future__ import annotations

import contextlib
import io
import os
import signal
import tomllib

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from fmcwtrack import cli, sim
from fmcwtrack.cluster import ClusterParams
from fmcwtrack.detect import DetectParams
from fmcwtrack.errors import FmcwtrackError
from fmcwtrack.io import csv as csvio
from fmcwtrack.io import schema
from fmcwtrack.params import load_params_file
from fmcwtrack.track import TrackParams

FUZZ = settings(
    max_examples=60,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)


@contextlib.contextmanager
def time_limit(seconds: int = 5):
    """Fails (TimeoutError) if the body runs longer than ``seconds``: a hang is a bug."""

    def _raise(signum, frame):
        raise TimeoutError(f"no result after {seconds} s")

    old = signal.signal(signal.SIGALRM, _raise)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


READERS = {
    "detections": (csvio.read_detections, schema.DETECTIONS_DTYPE, schema.DETECTIONS_COLUMNS),
    "ego": (csvio.read_ego, schema.EGO_DTYPE, schema.EGO_COLUMNS),
    "truth": (csvio.read_truth, schema.TRUTH_DTYPE, schema.TRUTH_COLUMNS),
    "tracks": (csvio.read_tracks, schema.TRACKS_DTYPE, schema.TRACKS_COLUMNS),
}


def _read_or_user_error(reader, dtype, path, **kw):
    with time_limit():
        try:
            out = reader(path, **kw)
        except FmcwtrackError as e:
            msg = str(e)
            assert msg and "\n" not in msg.strip(), msg  # one line
            assert str(path) in msg, msg  # names the file
            return None
    arr = out[0] if kw.get("skip_bad_rows") else out
    assert isinstance(arr, np.ndarray) and arr.dtype == dtype
    for name in dtype.names:
        if dtype[name].kind == "f":
            assert np.isfinite(arr[name]).all()
    if arr.size:
        assert (np.diff(arr["frame"]) >= 0).all() and (arr["frame"] >= 0).all()
    return arr


@pytest.mark.parametrize("kind", sorted(READERS))
@FUZZ
@given(data=st.binary(max_size=600))
@example(data=b"\x00\xff\xfe")
@example(data=b"frame,time\n1,2\n\x00")
def test_csv_readers_on_arbitrary_bytes(tmp_path, kind, data):
    reader, dtype, _ = READERS[kind]
    path = tmp_path / f"{kind}.csv"
    path.write_bytes(data)
    _read_or_user_error(reader, dtype, path)
    _read_or_user_error(reader, dtype, path, skip_bad_rows=True)


_CELL = st.one_of(
    st.sampled_from(
        ["0", "1", "-1", "2.5", "1e308", "1e309", "-inf", "nan", "NaN", "", " ", "0x10", "1_0",
         "tentative", "confirmed", "coasting", "car", "9" * 400, "1.0", "3e-320", "+5", "ä"]
    ),
    st.text(max_size=8),
)  # fmt: skip


@pytest.mark.parametrize("kind", sorted(READERS))
@FUZZ
@given(data=st.data())
def test_csv_readers_on_wellformed_header_random_cells(tmp_path, kind, data):
    """A valid header (a random subset and order of the columns, maybe extras) with random
    cells: the fuzzing that gets past the header check."""
    reader, dtype, columns = READERS[kind]
    cols = data.draw(st.permutations(list(columns) + ["extra"]))
    cols = cols[: data.draw(st.integers(len(cols) - 3, len(cols)))]
    rows = data.draw(
        st.lists(st.lists(_CELL, min_size=0, max_size=len(cols) + 1), min_size=0, max_size=6)
    )
    sep = data.draw(st.sampled_from([",", ",", ";", "\t"]))
    text = sep.join(cols) + "\n" + "".join(sep.join(r) + "\n" for r in rows)
    path = tmp_path / f"{kind}.csv"
    path.write_text(text, encoding="utf-8")
    strict = _read_or_user_error(reader, dtype, path)
    loose = _read_or_user_error(reader, dtype, path, skip_bad_rows=True)
    if strict is not None:  # a file that reads strictly reads the same when skipping
        assert loose is not None and np.array_equal(strict, loose)


def _toml_or_user_error(fn, path):
    with time_limit():
        try:
            return fn(path)
        except FmcwtrackError as e:
            assert str(e) and str(path) in str(e), str(e)
            return None


@FUZZ
@given(data=st.binary(max_size=400))
@example(data=b"[detect]\n[detect]\n")
@example(data=b"detect = 3\n")
def test_toml_readers_on_arbitrary_bytes(tmp_path, data):
    path = tmp_path / "p.toml"
    path.write_bytes(data)
    _toml_or_user_error(load_params_file, path)
    _toml_or_user_error(sim.load_scenario_file, path)


_KEYS = st.sampled_from(
    ["detect", "cluster", "track", "ego", "noise", "detection", "radar", "objects", "clutter",
     "name", "duration_s", "frames", "seed", "runs", "class", "position", "velocity",
     "waypoints", "vy", "cfg", "eps_m", "min_points", "w_distance", "max_tracks", "x", "bogus"]
)  # fmt: skip
_SCALAR = st.one_of(
    st.booleans(),
    st.integers(-(2**70), 2**70),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=6),
    st.sampled_from(["pedestrian", "sedan", "post", "a.cfg"]),
)
_VALUE = st.recursive(
    _SCALAR,
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(_KEYS, inner, max_size=4),
    max_leaves=12,
)


def _to_toml(value, key="") -> str:
    """A minimal TOML writer for hypothesis' nested values (inline tables and arrays)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if value != value:
            return "nan"
        if value in (float("inf"), float("-inf")):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return '"' + value.encode("unicode_escape").decode("ascii").replace('"', '\\"') + '"'
    if isinstance(value, list):
        return "[" + ", ".join(_to_toml(v) for v in value) + "]"
    return "{" + ", ".join(f"{k} = {_to_toml(v)}" for k, v in value.items()) + "}"


@FUZZ
@given(doc=st.dictionaries(_KEYS, _VALUE, max_size=5))
@example(doc={"frames": 2**62})
@example(doc={"duration_s": 1e300})
@example(doc={"objects": [{"class": "sedan", "waypoints": [[0.0, 1.0, 2.0]] * 2}]})
def test_toml_readers_on_random_documents(tmp_path, doc):
    """Valid TOML with random keys and values: the fuzzing that gets past the TOML parser."""
    text = "".join(f"{k} = {_to_toml(v)}\n" for k, v in doc.items())
    try:
        tomllib.loads(text)
    except tomllib.TOMLDecodeError:  # our writer is minimal; such docs are covered above
        return
    path = tmp_path / "doc.toml"
    path.write_text(text, encoding="utf-8")
    params = _toml_or_user_error(load_params_file, path)
    _toml_or_user_error(sim.load_scenario_file, path)
    if params is not None:
        for cls, table in ((TrackParams, "track"), (ClusterParams, "cluster")):
            with time_limit():
                try:
                    cls.from_mapping(params.get(table), f"{path}: [{table}]")
                except FmcwtrackError as e:
                    assert str(path) in str(e)
        with time_limit():
            try:
                DetectParams.from_toml(path)
            except FmcwtrackError as e:
                assert str(path) in str(e)


_TOKENS = st.sampled_from(
    ["detect", "cluster", "track", "simulate", "evaluate", "import", "info", "demo", "ti-pc3",
     "ti-tlv", "--help", "-h", "--version", "-o", "--out", "--output", "out", "out.csv",
     "--frames", "0", "1", "-1", "2", "nan", "1e9", "--seed", "--level", "points", "adc",
     "--params", "p.toml", "--cfg", "r.cfg", "--gate", "--tracks", "--truth", "det.csv",
     "missing.csv", "--ego", "--skip-bad-rows", "--json", "A", "crossing", "nope", "B",
     "--amplitude", "snr", "--iq-swap", "--no-iq-swap", "capture.bin", "--", "-", "", "é"]
)  # fmt: skip


@settings(FUZZ, max_examples=40)
@given(argv=st.lists(_TOKENS, max_size=7))
@example(argv=["simulate", "A", "--frames", "1e9", "-o", "out"])
@example(argv=["demo", "--frames", "-1"])
@example(argv=["evaluate", "--tracks", "det.csv", "--truth", "det.csv", "--gate", "nan"])
def test_cli_argument_handling(tmp_path, monkeypatch, argv):
    """Random argument lists (in a scratch folder holding a few small inputs): the CLI returns
    0, 1 or 2, or exits through argparse with 0 (--help, --version) or 2; a user error is one
    line. Nothing else escapes, nothing hangs (huge --frames values included)."""
    monkeypatch.chdir(tmp_path)
    _scratch_inputs(tmp_path)
    out, err = io.StringIO(), io.StringIO()
    # A valid `demo` is the whole raw-ADC chain (~16 s quiet, more on a loaded CI machine): it
    # gets a longer limit; any other command is small here, and 20 s means a hang.
    limit = 180 if "demo" in argv else 20
    with time_limit(limit), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = cli.main(argv)
        except SystemExit as e:
            code = e.code
    assert code in (0, 1, 2), (argv, code, err.getvalue())
    if code == 2:
        lines = [ln for ln in err.getvalue().splitlines() if ln.startswith("fmcwtrack: error:")]
        usage = "usage:" in out.getvalue() or not err.getvalue()  # bare `fmcwtrack`: help
        assert lines or usage, (argv, err.getvalue())
    assert "Traceback" not in err.getvalue()


def _scratch_inputs(d):
    if (d / "det.csv").exists():
        return
    (d / "det.csv").write_text(
        "frame,time,x,y,velocity,amplitude\n0,0,1,5,0.5,20\n0,0,1.2,5.1,0.5,21\n1,0.05,1,5,0.5,20\n"
    )
    (d / "p.toml").write_text("[track]\nconfirm_hits = 2\n")
    (d / "r.cfg").write_text("channelCfg 15 3 0\n")
    (d / "capture.bin").write_bytes(b"\x00" * 1000)


# --- Regressions for what the fuzzing found ---------------------------------------------------


def test_regression_huge_frames_is_a_user_error_not_a_hang(tmp_path):
    """Found by fuzzing: `simulate A --frames 1000000000` ran out of time and memory (the point
    level is vectorised over frames); --frames is now bounded, with a one-line error."""
    code, err = _run_cli(["simulate", "A", "--frames", "1000000000", "-o", str(tmp_path / "o")])
    assert code == 2 and "--frames" in err
    assert not (tmp_path / "o").exists()


def _run_cli(argv):
    err = io.StringIO()
    with time_limit(20), contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            code = cli.main(argv)
        except SystemExit as e:
            code = e.code
    return code, err.getvalue()


def test_readers_accept_the_files_their_writers_write(tmp_path):
    """Round trip through every writer and reader (the positive side of the fuzzed contract)."""
    rng = np.random.default_rng(0)
    for kind, (reader, dtype, _) in READERS.items():
        arr = np.zeros(5, dtype)
        for name in dtype.names:
            if dtype[name].kind == "f":
                arr[name] = rng.normal(size=5)
        arr["frame"] = np.arange(5)
        if "status" in dtype.names:
            arr["status"] = "confirmed"
        if "motion" in dtype.names:
            arr["motion"] = "stopped"
        if "class" in dtype.names:
            arr["class"] = "sedan"
        if kind == "detections":  # derived columns must agree with x, y
            arr["range"] = np.hypot(arr["x"], arr["y"])
            arr["azimuth"] = np.arctan2(arr["x"], arr["y"])
        getattr(csvio, f"write_{kind}")(tmp_path / f"{kind}.csv", arr)
        back = reader(tmp_path / f"{kind}.csv")
        for name in dtype.names:
            if dtype[name].kind == "f":
                np.testing.assert_allclose(back[name], arr[name], rtol=1e-8)
            else:
                assert (back[name] == arr[name]).all()
    assert sorted(os.listdir(tmp_path)) == sorted(f"{k}.csv" for k in READERS)


@pytest.mark.parametrize("loader", [load_params_file, sim.load_scenario_file])
def test_regression_non_utf8_toml_is_a_user_error(tmp_path, loader):
    """Found by fuzzing: a TOML file that is not UTF-8 raised UnicodeDecodeError (a traceback
    from the CLI) instead of a one-line error naming the file."""
    path = tmp_path / "p.toml"
    path.write_bytes(b"\x80")
    with pytest.raises(FmcwtrackError, match=r"p\.toml: not a UTF-8 text file \(byte 0\)"):
        loader(path)


def test_regression_non_utf8_byte_names_its_line_and_column(tmp_path):
    """Found by fuzzing: a byte that is not UTF-8 anywhere in a CSV was reported as
    "line 1: not a CSV file" (the decoder works on whole chunks). Now the row and the column
    holding it are named, and --skip-bad-rows can skip that row like any other bad row."""
    path = tmp_path / "d.csv"
    path.write_bytes(
        b"frame,time,x,y,velocity,amplitude\n0,0,1,2,3,4\n0,0,1,\xff,3,4\n1,1,1,2,3,4\n"
    )
    with pytest.raises(FmcwtrackError, match=r"d\.csv: line 3: column 'y': not a number"):
        csvio.read_detections(path)
    arr, skipped = csvio.read_detections(path, skip_bad_rows=True)
    assert len(arr) == 2 and skipped.count == 1
    tracks = tmp_path / "t.csv"
    cols = ",".join(schema.TRACKS_COLUMNS)
    tracks.write_bytes(cols.encode() + b"\n0,0,1,confirm\xe9d,1,0,0,0,0,0,0,0,0,0,0\n")
    with pytest.raises(FmcwtrackError, match=r"line 2: column 'status'"):
        csvio.read_tracks(tracks)


def test_regression_csv_error_names_the_failing_line(tmp_path):
    """Found by fuzzing: a csv.Error on line N (here a field over the csv module's size limit)
    was reported on line N-1 (the last line read)."""
    path = tmp_path / "d.csv"
    path.write_text(
        'frame,time,x,y,velocity,amplitude\n0,0,1,2,3,4\n0,0,1,"' + "9" * 200_000 + "\n"
    )
    with pytest.raises(FmcwtrackError, match=r"d\.csv: line 3: not valid CSV"):
        csvio.read_detections(path)
