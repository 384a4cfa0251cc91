"""TI mmWave demo UART (TLV) reader. Test vectors are built here from TI's documented format
(frame header, TLV header, point structs), independently of the parser."""

from __future__ import annotations

import struct

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fmcwtrack
from fmcwtrack import cli
from fmcwtrack.errors import FmcwtrackError
from fmcwtrack.io.csv import read_detections
from fmcwtrack.io.ti_tlv import (
    TlvStreamParser,
    doppler_resolution_from_config,
    frame_times,
    read_tlv_file,
    tlv_detections,
)

MAGIC = struct.pack("<4H", 0x0102, 0x0304, 0x0506, 0x0708)
V3 = (3 << 24) | (6 << 16)  # SDK 3.6.0.0
V2 = (2 << 24) | (1 << 16)  # SDK 2.1.0.0


def tlv(ttype: int, payload: bytes) -> bytes:
    return struct.pack("<II", ttype, len(payload)) + payload


def frame(version, number, tlvs, n_obj, cycles=0, sub=0, header40=True, platform=0xA1843):
    body = b"".join(tlvs)
    hdr_len = 40 if header40 else 36
    total = hdr_len + len(body)
    total += -total % 32  # padded to a multiple of 32 bytes
    fields = [version, total, platform, number, cycles, n_obj, len(tlvs)]
    if header40:
        fields.append(sub)
    out = MAGIC + struct.pack(f"<{len(fields)}I", *fields) + body
    return out + bytes(total - len(out))


def v3_frame(number, pts, side=None, cycles=0, extra_tlvs=()):
    tl = []
    if len(pts):
        tl.append(tlv(1, np.asarray(pts, "<f4").tobytes()))
    tl.extend(extra_tlvs)
    if side is not None:
        tl.append(tlv(7, np.asarray(side, "<i2").tobytes()))
    return frame(V3, number, tl, len(pts), cycles)


def v2_frame(number, objs, q=7, header40=True):
    """objs: (rangeIdx, dopplerIdx, peakVal, x_m, y_m, z_m)."""
    payload = struct.pack("<HH", len(objs), q)
    for r, d, p, x, y, z in objs:
        payload += struct.pack(
            "<HhHhhh", r, d, p, round(x * (1 << q)), round(y * (1 << q)), round(z * (1 << q))
        )
    return frame(V2, number, [tlv(1, payload)], len(objs), header40=header40)


def parse(data: bytes, chunk=None, **kw):
    p = TlvStreamParser(**kw)
    out = []
    if chunk is None:
        out += p.feed(data)
    else:
        for i in range(0, len(data), chunk):
            out += p.feed(data[i : i + chunk])
    out += p.finish()
    return out, p.report


def test_hand_written_sdk3_vector():
    """One SDK 3.x frame written byte by byte from the documented layout: 1 point at
    x = 1.0, y = 2.0, z = -0.5, v = 0.25 (float32 LE), side info snr 12.3 dB, noise 4.5 dB."""
    hexdata = (
        "0201040306050807"  # magic
        "00000603"
        "60000000"
        "43180a00"  # version 3.6.0.0, totalPacketLen 96, platform 0xA1843
        "2a000000"
        "10270000"
        "01000000"  # frame 42, 10000 cycles, 1 point
        "02000000"
        "00000000"  # 2 TLVs, subframe 0
        "01000000"
        "10000000"  # TLV type 1, 16 bytes
        "0000803f"
        "00000040"
        "000000bf"
        "0000803e"  # 1.0, 2.0, -0.5, 0.25
        "07000000"
        "04000000"
        "7b002d00"  # TLV type 7, 4 bytes: 123, 45
    )
    data = bytes.fromhex(hexdata)
    data += bytes(96 - len(data))
    frames, rep = parse(data)
    assert rep.frames == 1 and rep.bad_frames == 0 and rep.skipped_bytes == 0
    f = frames[0]
    assert (f.sdk, f.header_bytes, f.frame_number, f.time_cpu_cycles) == (3, 40, 42, 10000)
    assert f.platform == 0xA1843 and f.version_string == "3.6.0.0" and f.sub_frame_number == 0
    p = f.points[0]
    assert (p["x"], p["y"], p["z"], p["velocity"]) == (1.0, 2.0, -0.5, 0.25)
    assert p["snr_db"] == pytest.approx(12.3) and p["noise_db"] == pytest.approx(4.5)
    det = tlv_detections(frames)
    assert det["range"][0] == pytest.approx(np.hypot(1, 2))
    assert det["azimuth"][0] == pytest.approx(np.arctan2(1, 2))
    assert det["amplitude"][0] == pytest.approx(12.3) and det["velocity"][0] == 0.25


def test_sdk3_stream_with_garbage_and_other_tlvs(rng):
    frames_in = []
    data = b"\x00\x02\x01garbage-before" + b"\x02\x01\x04\x03"  # a partial magic word too
    for k in range(6):
        n = int(rng.integers(0, 9))
        pts = rng.normal(0, 3, (n, 4)).astype(np.float32)
        side = rng.integers(0, 400, (n, 2)) if k % 2 == 0 else None
        extra = (tlv(2, bytes(64)),) if k == 3 else ()  # a range profile, skipped
        frames_in.append((pts, side))
        data += v3_frame(100 + k, pts, side, cycles=1000 + k * 20_000_000, extra_tlvs=extra)
    for chunk in (None, 1, 7, 64):
        frames, rep = parse(data, chunk)
        assert [f.frame_number for f in frames] == list(range(100, 106))
        assert rep.skipped_bytes == len(b"\x00\x02\x01garbage-before") + 4
        assert rep.bad_frames == 0 and rep.skipped_tlvs == 1
        for f, (pts, side) in zip(frames, frames_in, strict=True):
            np.testing.assert_array_equal(f.points["x"], pts[:, 0])
            np.testing.assert_array_equal(f.points["velocity"], pts[:, 3])
            assert f.has_side_info == (side is not None)
            if side is not None and len(pts):
                np.testing.assert_allclose(f.points["snr_db"], side[:, 0] * 0.1)
    t = frame_times(frames, cpu_clock_hz=200e6)
    np.testing.assert_allclose(t, np.arange(6) * 0.1)
    np.testing.assert_allclose(frame_times(frames, frame_period_s=0.05), np.arange(6) * 0.05)


def test_cpu_cycle_counter_wraps():
    frames, _ = parse(v3_frame(1, [], cycles=2**32 - 1000) + v3_frame(2, [], cycles=1000))
    np.testing.assert_allclose(frame_times(frames, cpu_clock_hz=1000.0), [0.0, 2.0])


@pytest.mark.parametrize("header40", [True, False])
def test_sdk2_q_format_points(header40):
    objs = [(10, -3, 500, 1.5, 2.25, 0.0), (40, 5, 900, -0.75, 4.0, 0.5)]
    data = v2_frame(7, objs, q=7, header40=header40) + v2_frame(8, objs + objs[:1], q=9)
    frames, rep = parse(data, velocity_resolution_m_per_s=0.1)
    assert rep.bad_frames == 0 and [f.frame_number for f in frames] == [7, 8]
    f = frames[0]
    assert f.sdk == 2 and f.header_bytes == (40 if header40 else 36)
    assert f.sub_frame_number == (0 if header40 else -1)
    np.testing.assert_allclose(f.points["x"], [1.5, -0.75])
    np.testing.assert_allclose(f.points["y"], [2.25, 4.0])
    np.testing.assert_array_equal(f.points["range_idx"], [10, 40])
    np.testing.assert_array_equal(f.points["doppler_idx"], [-3, 5])
    np.testing.assert_allclose(f.points["velocity"], [-0.3, 0.5])
    np.testing.assert_array_equal(f.points["peak_val"], [500, 900])
    assert frames[1].points["x"][0] == 1.5  # Q9
    # Without a resolution the velocity is unknown: NaN in the points, 0 in detections.
    frames, _ = parse(data)
    assert np.isnan(frames[0].points["velocity"]).all()
    assert (tlv_detections(frames)["velocity"] == 0).all()
    # Forcing the wrong layout fails cleanly (a bad frame each), forcing the right one works.
    assert parse(data, sdk=3)[1].bad_frames == 2
    assert len(parse(data, sdk=2)[0]) == 2


def test_doppler_resolution_from_cfg():
    cfg = fmcwtrack.RadarConfig.default()
    cfg.loops_per_frame = 100  # the demo's Doppler FFT is 128 long
    expect = cfg.wavelength_m / (2 * 128 * cfg.loop_period_s)
    assert doppler_resolution_from_config(cfg) == pytest.approx(expect)


def test_damaged_frames_resync():
    good = [v3_frame(k, [[k, 1.0, 0.0, 0.0]], [[100, 10]]) for k in range(5)]
    # Frame 1 cut short (a byte dropout): the parser must drop it and resync on frame 2.
    cut = good[1][:50]
    # Frame 3 with a point TLV length that disagrees with numDetectedObj.
    bad = bytearray(good[3])
    struct.pack_into("<I", bad, 44, 20)
    # A header with an absurd totalPacketLen.
    absurd = MAGIC + struct.pack("<7I", V3, 1 << 30, 0, 99, 0, 0, 0) + bytes(20)
    data = good[0] + cut + good[2] + bytes(bad) + absurd + good[4] + good[0][:30]
    frames, rep = parse(data, chunk=13)
    assert [f.frame_number for f in frames] == [0, 2, 4]
    assert rep.bad_frames == 3
    assert rep.truncated_bytes == 30
    assert any("totalPacketLen" in p for p in rep.problems)
    with pytest.raises(FmcwtrackError, match=r"byte 96: frame cut short"):
        parse(data, strict=True)
    with pytest.raises(FmcwtrackError, match=r"byte 0: bad frame: detected-points TLV"):
        parse(bytes(bad), strict=True)
    with pytest.raises(FmcwtrackError, match=r"byte 0: 5 bytes before the magic word"):
        parse(b"12345" + good[0], strict=True)
    with pytest.raises(FmcwtrackError, match=r"truncated frame \(30 bytes at the end\)"):
        parse(good[0][:30], strict=True)


def test_side_info_length_mismatch_is_a_bad_frame():
    f = v3_frame(1, [[1, 2, 3, 4], [1, 2, 3, 4]], [[1, 2]])  # 2 points, 1 side-info entry
    frames, rep = parse(f)
    assert frames == [] and rep.bad_frames == 1 and "side-info" in rep.problems[0]


def test_file_reader_and_cli(tmp_path, capsys):
    data = b"\xff" * 5 + b"".join(
        v3_frame(10 + k, [[0.5 * k, 2.0, 0.1, -0.2]], [[150, 20]]) for k in range(4)
    )
    path = tmp_path / "uart.bin"
    path.write_bytes(data)
    frames, rep = read_tlv_file(path)
    assert len(frames) == 4 and rep.skipped_bytes == 5
    out = tmp_path / "out"
    assert cli.main(["import", "ti-tlv", str(path), "-o", str(out), "--frame-period", "0.05"]) == 0
    assert "4 frames, 4 points" in capsys.readouterr().out
    det = read_detections(out / "detections.csv")
    np.testing.assert_array_equal(det["frame"], [10, 11, 12, 13])
    np.testing.assert_allclose(det["time"], [0, 0.05, 0.1, 0.15])
    np.testing.assert_allclose(det["x"], [0, 0.5, 1.0, 1.5])
    np.testing.assert_allclose(det["amplitude"], 15.0)
    np.testing.assert_allclose(det["velocity"], -0.2, rtol=1e-6)


def test_file_errors(tmp_path):
    junk = tmp_path / "junk.bin"
    junk.write_bytes(b"no frames here" * 10)
    with pytest.raises(FmcwtrackError, match="no valid TI demo frame"):
        read_tlv_file(junk)
    with pytest.raises(FmcwtrackError, match="cannot open"):
        read_tlv_file(tmp_path / "missing.bin")
    back = tmp_path / "back.bin"
    back.write_bytes(v3_frame(5, []) + v3_frame(3, []))
    assert cli.main(["import", "ti-tlv", str(back), "-o", str(tmp_path / "o")]) == 2
    with pytest.raises(FmcwtrackError, match="sdk must be"):
        TlvStreamParser(sdk=4)


@settings(max_examples=60, deadline=None)
@given(
    counts=st.lists(st.integers(0, 6), min_size=1, max_size=6),
    gaps=st.lists(st.binary(max_size=40), min_size=6, max_size=6),
    chunk=st.integers(1, 200),
    seed=st.integers(0, 2**31),
)
def test_property_frames_survive_garbage_and_chunking(counts, gaps, chunk, seed):
    rng = np.random.default_rng(seed)
    data = b""
    expect = []
    for k, n in enumerate(counts):
        pts = rng.normal(0, 2, (n, 4)).astype(np.float32)
        expect.append(pts)
        junk = gaps[k].replace(b"\x02\x01", b"\x00\x00")  # no magic word in the garbage
        data += junk + v3_frame(k, pts, rng.integers(0, 300, (n, 2)))
    frames, rep = parse(data, chunk)
    assert [f.frame_number for f in frames] == list(range(len(counts)))
    for f, pts in zip(frames, expect, strict=True):
        np.testing.assert_array_equal(f.points["y"], pts[:, 1])
    assert rep.bad_frames == 0


@settings(max_examples=60, deadline=None)
@given(data=st.binary(max_size=400), flips=st.lists(st.integers(0, 10_000), max_size=8))
def test_property_corrupt_input_never_raises(data, flips):
    stream = bytearray(v3_frame(1, [[1, 2, 3, 4]], [[1, 2]]) + data + v3_frame(2, []))
    for i in flips:
        stream[i % len(stream)] ^= 0x5A
    frames, rep = parse(bytes(stream), chunk=17)
    assert all(isinstance(f.points, np.ndarray) for f in frames)
    assert rep.frames == len(frames)


def test_cli_sdk2_with_cfg(tmp_path, capsys):
    cfg_text = (
        "channelCfg 15 3 0\nadcCfg 2 1\nprofileCfg 0 77 7 6 48 0 0 30 1 256 6250 0 0 30\n"
        "chirpCfg 0 0 0 0 0 0 0 1\nchirpCfg 1 1 0 0 0 0 0 2\nframeCfg 0 1 128 0 50 1 0\n"
    )
    (tmp_path / "r.cfg").write_text(cfg_text)
    path = tmp_path / "v2.bin"
    path.write_bytes(v2_frame(1, [(10, -4, 500, 1.0, 2.0, 0.0)]))
    assert cli.main(["import", "ti-tlv", str(path), "-o", str(tmp_path / "a")]) == 0
    assert "have no velocity" in capsys.readouterr().out
    assert read_detections(tmp_path / "a" / "detections.csv")["velocity"][0] == 0.0
    argv = [
        "import",
        "ti-tlv",
        str(path),
        "-o",
        str(tmp_path / "b"),
        "--cfg",
        str(tmp_path / "r.cfg"),
    ]
    assert cli.main(argv) == 0
    cfg = fmcwtrack.RadarConfig.from_ti_cfg(tmp_path / "r.cfg")
    v = read_detections(tmp_path / "b" / "detections.csv")["velocity"][0]
    assert v == pytest.approx(-4 * cfg.velocity_resolution_m_per_s, rel=1e-6)  # 128 loops
