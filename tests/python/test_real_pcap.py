"""The real DCA1000 pcap fragment (IWR1843, mmwave-capture-std test fixture)."""

from __future__ import annotations

import numpy as np
import pytest

import fmcwtrack
from fmcwtrack.errors import FmcwtrackError
from fmcwtrack.io import open_capture
from fmcwtrack.io.pcap import decode_samples, iter_pcap_udp, read_pcap_bytes

FOLDER = "dca1000-udp-pcap-iwr1843"
CFG = "xwr18xx_profile_2023_01_01T00_00_00_000.cfg"
GOLDEN = {
    4065: 223 + 120j,
    3293: -90 - 615j,
    415: -88 + 193j,
    1255: 366 - 21j,
    671: -55 + 205j,
    1736: -127 - 238j,
    3474: 268 - 48j,
    2394: 745 - 301j,
    1262: 582 + 30j,
}


@pytest.fixture
def pcap_dir(real_data):
    return real_data / FOLDER


def test_reassembled_stream_and_report(pcap_dir):
    data, rep = read_pcap_bytes(pcap_dir / "test_one_frame.pcap")
    assert len(data) == 16384
    assert rep.packets == 12 and rep.first_sequence == 1 and rep.last_sequence == 12
    assert rep.complete and rep.gaps == [] and rep.duplicate_packets == 0
    assert rep.other_packets == 6  # command responses on port 4096: first 5 and the last one


def test_command_pcap_has_only_port_4096(pcap_dir):
    recs = list(iter_pcap_udp(pcap_dir / "test_cmd.pcap"))
    assert len(recs) == 10
    assert all(d == 4096 and p[:2] == b"\x5a\xa5" and p[-2:] == b"\xaa\xee" for _, d, p in recs)
    with pytest.raises(FmcwtrackError, match="no DCA1000 data packets"):
        read_pcap_bytes(pcap_dir / "test_cmd.pcap")


def test_golden_samples_decode_exactly_q_first(pcap_dir):
    cfg = fmcwtrack.RadarConfig.from_ti_cfg(pcap_dir / CFG)
    assert cfg.iq_swap is True  # adcbufCfg -1 0 1 1 1: sample swap = 1
    data, _ = read_pcap_bytes(pcap_dir / "test_one_frame.pcap")
    sig = decode_samples(data, cfg.iq_swap)
    assert sig.shape == (4096,)
    for k, v in GOLDEN.items():
        assert sig[k] == np.complex64(v), k
    # The other order matches none of them.
    wrong = decode_samples(data, not cfg.iq_swap)
    assert not any(wrong[k] == np.complex64(v) for k, v in GOLDEN.items())


def test_range_spectrum_confirms_iq_order(pcap_dir):
    """Independent numpy check: with Q-first decoding the beat signal is on positive
    frequencies (image rejection > 30 dB) and the two reflectors are at bins 59 and 39."""
    cfg = fmcwtrack.RadarConfig.from_ti_cfg(pcap_dir / CFG)
    data, _ = read_pcap_bytes(pcap_dir / "test_one_frame.pcap")
    rows = decode_samples(data, cfg.iq_swap).reshape(16, 256).astype(np.complex128)
    rows -= rows.mean(axis=1, keepdims=True)
    spec = np.abs(np.fft.fft(rows * np.hanning(256), axis=1)) ** 2
    power = spec.sum(axis=0)
    pos, neg = power[1:128].sum(), power[129:].sum()
    assert 10 * np.log10(pos / neg) > 30
    top = np.argsort(power[:128])[::-1]
    peaks = []
    for b in top:
        if all(abs(b - p) > 3 for p in peaks):
            peaks.append(int(b))
        if len(peaks) == 2:
            break
    assert sorted(peaks) == [39, 59]
    assert cfg.range_resolution_m == pytest.approx(0.0436, abs=2e-4)
    wrong = decode_samples(data, False).reshape(16, 256)
    wspec = np.abs(np.fft.fft((wrong - wrong.mean(axis=1, keepdims=True)) * np.hanning(256))) ** 2
    assert wspec.sum(axis=0)[129:].sum() > 1000 * wspec.sum(axis=0)[1:128].sum()


def test_fragment_is_shorter_than_a_frame(pcap_dir):
    cfg = fmcwtrack.RadarConfig.from_ti_cfg(pcap_dir / CFG)
    assert cfg.frame_bytes == 131072
    with pytest.raises(FmcwtrackError, match="16384 bytes is shorter than one frame"):
        open_capture(pcap_dir / "test_one_frame.pcap", cfg)


def test_fragment_as_frames_of_a_smaller_config(pcap_dir):
    """A config whose frame is the fragment's size (2 loops x 2 TX x 4 RX x 256 samples) reads
    it as one frame; its samples equal the flat decode."""
    cfg = fmcwtrack.RadarConfig.from_ti_cfg(pcap_dir / CFG)
    cfg.loops_per_frame = 2
    cap = open_capture(pcap_dir / "test_one_frame.pcap", cfg)
    assert len(cap) == 1 and cap.tail_bytes == 0
    cube = next(iter(cap))
    assert cube.shape == (4, 4, 256)
    data, _ = read_pcap_bytes(pcap_dir / "test_one_frame.pcap")
    np.testing.assert_array_equal(cube.reshape(-1), decode_samples(data, True))
