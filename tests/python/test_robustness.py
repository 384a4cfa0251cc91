"""Robustness of the command line and the readers (docs/reliability.md): no command overwrites
one of its inputs, files that are clearly not captures are named as what they are, bad values
(out of float32 or int64 range, non-finite parameters, conflicting times, misplaced keys, TI
configs no device runs) are one-line errors naming the file, line and field, and CSVs written
by spreadsheets (BOM, upper-case header) are read."""

from __future__ import annotations

import os
import pathlib

import numpy as np
import pytest

from fmcwtrack import cli
from fmcwtrack.errors import FmcwtrackError
from fmcwtrack.io import csv as csvio


def run(capsys, *argv):
    """Exit code and the stderr lines of one in-process CLI run."""
    capsys.readouterr()
    try:
        code = cli.main([str(a) for a in argv])
    except SystemExit as e:  # argparse's usage errors
        code = e.code
    return code, capsys.readouterr().err.strip().splitlines()


def one_error(lines, *words):
    assert len(lines) == 1 and lines[0].startswith("fmcwtrack: error: "), lines
    for w in words:
        assert str(w) in lines[0], (w, lines[0])
    return lines[0]


@pytest.fixture(scope="module")
def d(tmp_path_factory):
    from fmcwtrack import sim
    from fmcwtrack.io import write_dca1000
    from fmcwtrack.track import Tracker

    d = tmp_path_factory.mktemp("robust")
    res = sim.simulate_points(sim.load_scenario("A").with_(frames=8), seed=1)
    csvio.write_detections(d / "det.csv", res.detections)
    csvio.write_truth(d / "truth.csv", res.truth)
    csvio.write_ego(d / "ego.csv", res.ego)
    tr = Tracker()
    rows = [tr.step(res.frame_detections(k), k * 0.05, frame=k) for k in range(8)]
    csvio.write_tracks(d / "tracks.csv", np.concatenate(rows))
    cfg = res.scenario.radar
    cube = np.zeros((cfg.chirps_per_frame, cfg.num_rx, cfg.samples_per_chirp), np.complex64)
    write_dca1000(d / "cap.bin", [cube], cfg)
    return d


def _copy(src: pathlib.Path, dst: pathlib.Path) -> pathlib.Path:
    dst.parent.mkdir(parents=True, exist_ok=True)
    dst.write_bytes(src.read_bytes())
    return dst


# -- data safety ------------------------------------------------------------------------------

# (input file of the fixture, argv with {i}: the input, {o}: the output that is the same file)
SAME_FILE = [
    ("cap.bin", ["detect", "{i}", "-o", "{o}"]),
    ("det.csv", ["cluster", "{i}", "-o", "{o}"]),
    ("det.csv", ["track", "{i}", "-o", "{o}"]),
    ("det.csv", ["ego", "{i}", "-o", "{o}"]),
    ("truth.csv", ["evaluate", "--tracks", "TRACKS", "--truth", "{i}", "--json", "{o}"]),
    ("tracks.csv", ["compare", "--tracks", "{i}", "--reference", "TRACKS", "--json", "{o}"]),
    ("det.csv", ["plot", "bev", "--detections", "{i}", "-o", "{o}"]),
    ("det.csv", ["plot", "bev", "--detections", "{i}", "-o", "OUT/b.png", "--gif", "{o}"]),
    ("cap.bin", ["plot", "rd", "{i}", "-o", "{o}"]),
    ("det.csv", ["track", "DET", "--ego", "{i}", "-o", "{o}"]),
]


@pytest.mark.parametrize("link", ["same path", "symlink", "hard link"])
@pytest.mark.parametrize("name,argv", SAME_FILE, ids=lambda v: v if isinstance(v, str) else v[0])
def test_an_output_that_is_an_input_is_refused(capsys, d, tmp_path, link, name, argv):
    victim = _copy(d / name, tmp_path / f"in_{name}")
    before = victim.read_bytes()
    if link == "same path":
        given = victim
    elif link == "symlink":
        given = tmp_path / f"link_{name}"
        os.symlink(victim, given)
    else:
        given = tmp_path / f"hard_{name}"
        os.link(victim, given)
    # The input is named by the link, the output by the original path (and vice versa).
    sub = {"TRACKS": d / "tracks.csv", "DET": d / "det.csv", "OUT": tmp_path}
    args = [str(given) if a == "{i}" else str(victim) if a == "{o}" else a for a in argv]
    args = [str(sub[a.split("/")[0]]) + a[len(a.split("/")[0]) :] if a.split("/")[0] in sub
            else a for a in args]  # fmt: skip
    code, err = run(capsys, *args)
    assert code == 2
    one_error(err, "same file", victim, given)
    assert victim.read_bytes() == before
    assert not (tmp_path / "b.png").exists()


def test_folder_outputs_refuse_their_inputs(capsys, d, tmp_path):
    out = tmp_path / "sim"
    code, _ = run(capsys, "simulate", "A", "--frames", "3", "-o", out)
    assert code == 0
    scen = out / "scenario.toml"
    before = scen.read_bytes()
    code, err = run(capsys, "simulate", scen, "--frames", "3", "-o", out)
    assert code == 2
    one_error(err, "same file", scen)
    assert scen.read_bytes() == before
    pc3 = tmp_path / "imp" / "detections.csv"
    _copy(d / "det.csv", pc3)
    code, err = run(capsys, "import", "ti-pc3", pc3, "-o", pc3.parent)
    assert code == 2
    one_error(err, "same file", pc3)


def test_atomic_write_refuses_a_protected_input(tmp_path):
    from fmcwtrack.io.atomic import atomic_write, protect_inputs

    p = tmp_path / "a.csv"
    p.write_text("keep\n")
    with protect_inputs([p]), pytest.raises(FmcwtrackError, match="same file as input"):
        with atomic_write(tmp_path / "a.csv") as f:
            f.write("lost\n")
    assert p.read_text() == "keep\n"
    with atomic_write(p) as f:  # outside the block: written
        f.write("new\n")
    assert p.read_text() == "new\n"


@pytest.mark.parametrize(
    "name,content,words",
    [
        ("x.npy", None, ("x.npy", "numpy array")),
        ("x.npz", None, ("x.npz", "zip archive", ".npz")),
        ("x.bin", b"\xd4\xc3\xb2\xa1" + bytes(2000), ("x.bin", "pcap", "fmcwtrack detect", ".pcap")),
        ("x.bin", b"frame,time,x,y\n0,0,1,2\n" * 200, ("x.bin", "text file")),
    ],
    ids=["npy", "npz", "pcap", "text"],
)  # fmt: skip
def test_captures_that_are_clearly_something_else(capsys, tmp_path, name, content, words):
    p = tmp_path / name
    if name == "x.npy":
        np.save(p, np.zeros(600_000, np.int16))
    elif name == "x.npz":
        np.savez(p, a=np.zeros(600_000, np.int16))
    else:
        p.write_bytes(content)
    code, err = run(capsys, "detect", p, "-o", tmp_path / "d.csv")
    assert code == 2
    one_error(err, *words, "not a DCA1000")
    assert not (tmp_path / "d.csv").exists()


def test_numpy_files_can_be_let_through_by_a_numpy_reader(tmp_path, d):
    from fmcwtrack.io.sniff import check_raw_capture

    p = tmp_path / "x.npy"
    np.save(p, np.zeros(10, np.int16))
    with pytest.raises(FmcwtrackError, match="numpy"):
        check_raw_capture(p)
    check_raw_capture(p, allow_numpy=True)
    check_raw_capture(d / "cap.bin")  # zeros: raw data


def test_a_directory_as_capture_is_named_as_one(capsys, tmp_path):
    (tmp_path / "folder").mkdir()
    for ext in ("", ".pcap"):
        target = tmp_path / f"folder{ext}"
        target.mkdir(exist_ok=True)
        code, err = run(capsys, "detect", target, "-o", tmp_path / "d.csv")
        assert code == 2
        one_error(err, target, "is a directory")


# -- no tracebacks ----------------------------------------------------------------------------


@pytest.mark.parametrize("frames", [1, 3])
def test_demo_with_very_few_frames(capsys, tmp_path, frames):
    code, err = run(capsys, "demo", "--frames", frames, "-o", tmp_path / "demo")
    assert code == 0, err
    assert (tmp_path / "demo" / "metrics.png").stat().st_size > 0


@pytest.mark.parametrize("kind", ["detections", "truth", "tracks", "ego"])
@pytest.mark.parametrize("frame", ["9223372036854775808", "1e19", "-9223372036854775809"])
def test_a_frame_number_beyond_int64_is_a_row_error(d, tmp_path, kind, frame):
    src = {"detections": "det.csv", "truth": "truth.csv", "tracks": "tracks.csv", "ego": "ego.csv"}
    lines = (d / src[kind]).read_text().splitlines(keepends=True)
    rest = lines[2][lines[2].index(",") :]
    p = tmp_path / "big.csv"
    p.write_text("".join([lines[0], lines[1], frame + rest, *lines[3:]]))
    reader = getattr(csvio, f"read_{kind}")
    with pytest.raises(FmcwtrackError, match=r"line 3: column 'frame': .* out of range"):
        reader(p)
    arr, skipped = reader(p, skip_bad_rows=True)
    assert skipped.count == 1 and len(arr) == len(lines) - 2


def test_huge_frame_number_in_the_cli_with_skip_bad_rows(capsys, d, tmp_path):
    lines = (d / "det.csv").read_text().splitlines(keepends=True)
    p = tmp_path / "big.csv"
    p.write_text("".join([*lines, "18446744073709551616" + lines[-1][lines[-1].index(",") :]]))
    code, err = run(capsys, "track", p, "-o", tmp_path / "t.csv")
    assert code == 2
    one_error(err, "big.csv", f"line {len(lines) + 1}", "frame")
    code, err = run(capsys, "track", p, "-o", tmp_path / "t.csv", "--skip-bad-rows")
    assert code == 0 and "skipped 1 bad row" in err[0]


def test_compare_reference_lag_beyond_the_frame_numbers(capsys, d, tmp_path):
    t = d / "tracks.csv"
    code, err = run(capsys, "compare", "--tracks", t, "--reference", t,
                    "--reference-lag", "-100000000000000000000")  # fmt: skip
    assert code == 2
    one_error(err, "--reference-lag", "out of range")
    # Within the option's range but beyond the frames' 64-bit range after the shift.
    lines = t.read_text().splitlines(keepends=True)
    big = tmp_path / "big.csv"
    big.write_text(
        lines[0]
        + "".join(
            str(2**63 - 100 + int(ln.split(",")[0])) + ln[ln.index(",") :] for ln in lines[1:]
        )
    )
    code, err = run(capsys, "compare", "--tracks", big, "--reference", big,
                    f"--reference-lag=-{2**53}")  # fmt: skip
    assert code == 2
    one_error(err, "reference_lag", "64-bit")
    code, err = run(capsys, "compare", "--tracks", t, "--reference", t, "--reference-lag", "1")
    assert code == 0


@pytest.mark.parametrize(
    "option,value,words",
    [
        ("--gate", "inf", ("--gate", "must be finite")),
        ("--gate", "nan", ("--gate", "must be finite")),
        ("--gate", "1e308", ("--gate", "out of range")),
        ("--gate", "abc", ("--gate", "not a number")),
    ],
)
def test_numeric_options_are_checked_in_one_place(capsys, d, option, value, words):
    for cmd in (
        ["evaluate", "--truth", d / "truth.csv"],
        ["compare", "--reference", d / "tracks.csv"],
    ):
        code, err = run(capsys, *cmd, "--tracks", d / "tracks.csv", f"{option}={value}")
        assert code == 2
        one_error(err, *words)


# -- bad values -------------------------------------------------------------------------------


@pytest.mark.parametrize("column", ["x", "velocity", "amplitude"])
@pytest.mark.parametrize("value", ["1e308", "-1e39"])
def test_a_value_beyond_float32_names_row_and_column(d, tmp_path, column, value):
    lines = (d / "det.csv").read_text().splitlines(keepends=True)
    names = lines[0].strip().split(",")
    parts = lines[3].rstrip("\n").split(",")
    parts[names.index(column)] = value
    p = tmp_path / "v.csv"
    p.write_text("".join([*lines[:3], ",".join(parts) + "\n", *lines[4:]]))
    with pytest.raises(FmcwtrackError, match=rf"v.csv: line 4: column '{column}': non-finite"):
        csvio.read_detections(p)


def test_an_ego_file_with_1e308_names_the_file_and_line(capsys, d, tmp_path):
    lines = (d / "ego.csv").read_text().splitlines(keepends=True)
    parts = lines[2].rstrip("\n").split(",")
    parts[2] = "1e308"
    p = tmp_path / "ego.csv"
    p.write_text("".join([*lines[:2], ",".join(parts) + "\n", *lines[3:]]))
    code, err = run(capsys, "track", d / "det.csv", "--ego", p, "-o", tmp_path / "t.csv")
    assert code == 2
    one_error(err, p, "line 3", "column 'vx'")


def test_conflicting_times_in_one_frame_name_the_row(capsys, d, tmp_path):
    lines = (d / "det.csv").read_text().splitlines(keepends=True)
    rows = [ln.split(",") for ln in lines[1:]]
    frame = rows[len(rows) // 2][0]
    idx = [i for i, r in enumerate(rows) if r[0] == frame]
    assert len(idx) >= 2
    rows[idx[1]][1] = "7.0"
    p = tmp_path / "t7.csv"
    p.write_text(lines[0] + "".join(",".join(r) for r in rows))
    code, err = run(capsys, "track", p, "-o", tmp_path / "t.csv")
    assert code == 2
    one_error(err, "t7.csv", f"row {idx[1] + 1}", "time", f"frame {frame}")


@pytest.mark.parametrize(
    "toml,words",
    [
        ("[detect]\ncfar_treshold_db = 12\n", ("[detect]", "cfar_treshold_db", "did you mean 'cfar_threshold_db'")),
        ("[track]\neps_m = 1.0\n", ("[track]", "`eps_m` belongs in [cluster]")),
        ("[ego]\nbogus_key = 1\n", ("[ego]", "bogus_key")),
    ],
)  # fmt: skip
@pytest.mark.parametrize("command", ["track", "cluster"])
def test_parameter_files_are_checked_whole(capsys, d, tmp_path, toml, words, command):
    p = tmp_path / "p.toml"
    p.write_text(toml)
    code, err = run(capsys, command, d / "det.csv", "--params", p, "-o", tmp_path / "o.csv")
    assert code == 2
    line = one_error(err, "p.toml", *words)
    assert len(line) < 200  # one short line, not the list of every key


@pytest.mark.parametrize(
    "toml,words",
    [
        ("[track]\nd_thres_m = inf\n", ("[track]", "d_thres_m", "must be finite, got inf")),
        ("[cluster]\neps_m = nan\n", ("[cluster]", "eps_m", "must be finite, got nan")),
        ("[track]\nv_thres_mps = -inf\n", ("[track]", "v_thres_mps", "must be finite")),
    ],
)
def test_non_finite_parameters_say_so(capsys, d, tmp_path, toml, words):
    p = tmp_path / "p.toml"
    p.write_text(toml)
    code, err = run(capsys, "track", d / "det.csv", "--params", p, "-o", tmp_path / "o.csv")
    assert code == 2
    one_error(err, "p.toml", *words)


def test_detect_reads_a_typo_in_track_too(capsys, d, tmp_path):
    p = tmp_path / "p.toml"
    p.write_text("[track]\nw_distanc = 0.5\n")
    code, err = run(capsys, "detect", d / "cap.bin", "--params", p, "-o", tmp_path / "o.csv")
    assert code == 2
    one_error(err, "p.toml", "[track]", "did you mean 'w_distance'")


GOOD_CFG = (
    "channelCfg 15 3 0\nadcCfg 2 1\nadcbufCfg -1 0 0 1 1\n"
    "profileCfg 0 77 7 6 48 0 0 30 1 256 6250 0 0 30\n"
    "chirpCfg 0 0 0 0 0 0 0 1\nchirpCfg 1 1 0 0 0 0 0 2\nframeCfg 0 1 128 0 50 1 0\n"
)


@pytest.mark.parametrize(
    "old,new,where",
    [
        ("chirpCfg 1 1 0 ", "chirpCfg 1 1 3 ", ":6: chirpCfg.profileId"),
        ("frameCfg 0 1 128 0 50", "frameCfg 0 1 128 0 10", ":7: frameCfg.framePeriodicity"),
        ("0 0 30 1 256", "0 0 100 1 256", ":4: profileCfg.freqSlopeConst"),
        ("adcbufCfg -1 0 0 1 1", "adcbufCfg -1 1 0 1 1", ":3: adcbufCfg.adcOutputFmt"),
        ("adcbufCfg -1 0 0 1 1", "adcbufCfg -1 0 0 0 1", ":3: adcbufCfg.ChanInterleave"),
    ],
)
def test_ti_configs_no_device_runs(capsys, tmp_path, old, new, where):
    p = tmp_path / "radar.cfg"
    assert old in GOOD_CFG
    p.write_text(GOOD_CFG.replace(old, new))
    code, err = run(capsys, "info", "--cfg", p)
    assert code == 2
    one_error(err, f"radar.cfg{where}")
    p.write_text(GOOD_CFG)
    assert run(capsys, "info", "--cfg", p)[0] == 0


def test_plot_rd_max_range_and_legend(capsys, d, tmp_path, monkeypatch):
    code, err = run(
        capsys, "plot", "rd", d / "cap.bin", "--max-range", "-5", "-o", tmp_path / "r.png"
    )
    assert code == 2
    one_error(err, "--max-range")
    assert not (tmp_path / "r.png").exists()
    # The legend counts the same detections as the title, saying how many the crop hides.
    from fmcwtrack.plot import range_doppler

    seen = {}
    real_save = range_doppler.save

    def spy(fig, path):
        ax = fig.axes[0]
        seen["legend"] = [t.get_text() for t in ax.get_legend().get_texts()]
        return real_save(fig, path)

    monkeypatch.setattr(range_doppler, "save", spy)
    from fmcwtrack.config import RadarConfig

    cfg = RadarConfig.default()
    dets = np.zeros(5, dtype=[("range", "f8"), ("velocity", "f8")])
    dets["range"] = [1, 2, 3, 20, 25]
    rd = np.zeros((cfg.samples_per_chirp, cfg.loops_per_frame))
    range_doppler.range_doppler_png(tmp_path / "a.png", rd, cfg, dets, max_range_m=10)
    assert seen["legend"] == ["detections (3 of 5 shown, 2 beyond the range)"]
    range_doppler.range_doppler_png(tmp_path / "b.png", rd, cfg, dets)
    assert seen["legend"] == ["detections (5)"]


def test_plot_bev_gif_into_an_unwritable_folder_fails_before_the_work(capsys, d, tmp_path):
    code, err = run(capsys, "plot", "bev", "--detections", d / "det.csv", "-o", tmp_path / "b.png",
                    "--gif", "/sys/x.gif")  # fmt: skip
    assert code == 2
    line = one_error(err, "/sys/x.gif")
    assert ".tmp" not in line and ".part" not in line
    assert not (tmp_path / "b.png").exists()  # nothing drawn before the check


# -- CSV dialects -----------------------------------------------------------------------------


def test_utf8_bom_and_upper_case_header_are_read(d, tmp_path):
    text = (d / "det.csv").read_text()
    head, rest = text.split("\n", 1)
    p = tmp_path / "excel.csv"
    p.write_bytes(b"\xef\xbb\xbf" + (head.upper().replace("X", "x", 1) + "\n" + rest).encode())
    got = csvio.read_detections(p)
    np.testing.assert_array_equal(got, csvio.read_detections(d / "det.csv"))


def test_a_semicolon_separated_file_gets_a_hint(capsys, d, tmp_path):
    p = tmp_path / "semi.csv"
    p.write_text((d / "det.csv").read_text().replace(",", ";"))
    code, err = run(capsys, "track", p, "-o", tmp_path / "t.csv")
    assert code == 2
    one_error(err, "semi.csv", "the file looks semicolon-separated")
