"""mmWave Studio captures: multi-file raw streams and the JSON setup files.

mmWave Studio (with the DCA1000) splits a long capture into ``adc_data_Raw_0.bin``,
``adc_data_Raw_1.bin``, ... (1 GB each by default): the parts are one byte stream, and a frame
may span two files. ``capture_files`` resolves a path, a directory or a glob into that list;
``MultiFileCapture`` reads it frame by frame.

Its JSON setup (``<name>.setup.json``, whose ``configUsed`` names ``<name>.mmwave.json``)
describes the chirp. ``json_to_ti_cfg`` turns the ``rfConfig`` of the first device into the
equivalent TI mmWave SDK CLI .cfg text, which the one C++ parser then reads: channelCfg from
``rlChanCfg_t``, adcCfg from ``rlAdcOutCfg_t``, adcbufCfg's sample swap from
``rlDevDataFmtCfg_t.iqSwapSel``, profileCfg from ``rlProfiles[].rlProfileCfg_t``, chirpCfg
from ``rlChirps[].rlChirpCfg_t``, frameCfg from ``rlFrameCfg_t``.
"""

from __future__ import annotations

import glob
import json
import os
import re

import numpy as np

from .. import _core
from ..errors import FmcwtrackError

_PART = re.compile(r"^(?P<stem>.*)_Raw_(?P<n>\d+)\.bin$", re.IGNORECASE)


def _natural_key(path: str):
    return [int(t) if t.isdigit() else t.lower() for t in re.split(r"(\d+)", path)]


def _parts_after(path: str) -> list[str]:
    """``x_Raw_0.bin`` -> [x_Raw_0.bin, x_Raw_1.bin, ...] (the consecutive parts that exist)."""
    m = _PART.match(path)
    if not m or int(m.group("n")) != 0:
        return [path]
    out, n = [], 0
    while os.path.isfile(f"{m.group('stem')}_Raw_{n}.bin"):
        out.append(f"{m.group('stem')}_Raw_{n}.bin")
        n += 1
    return out or [path]


def capture_files(path: str | os.PathLike) -> list[str]:
    """The capture files a CAPTURE argument names, in stream order.

    A file: itself, or with ``*_Raw_0.bin`` every consecutive ``_Raw_<n>.bin`` part. A
    directory: its mmWave Studio ``*_Raw_<n>.bin`` parts if it has any, else its ``*.bin``
    files (natural order). A glob (``*``, ``?``, ``[``): the matching files, natural order.
    """
    name = os.fspath(path)
    if os.path.isdir(name):
        parts = sorted(glob.glob(os.path.join(glob.escape(name), "*_Raw_*.bin")), key=_natural_key)
        files = parts or sorted(
            glob.glob(os.path.join(glob.escape(name), "*.bin")), key=_natural_key
        )
        if not files:
            raise FmcwtrackError(f"{name}: is a directory with no .bin capture files")
        return files
    if any(c in name for c in "*?[") and not os.path.exists(name):
        files = sorted((f for f in glob.glob(name) if os.path.isfile(f)), key=_natural_key)
        if not files:
            raise FmcwtrackError(f"{name}: no file matches")
        return files
    return _parts_after(name)


class MultiFileCapture:
    """The whole frames of several raw files read as one DCA1000 byte stream (memory-mapped);
    a frame that spans a file boundary is joined. ``tail_bytes``: bytes after the last frame."""

    def __init__(self, paths, config, iq_swap: bool | None = None):
        self.paths = [os.fspath(p) for p in paths]
        self.path = self.paths[0]
        self.config = config
        self.iq_swap = bool(config.iq_swap if iq_swap is None else iq_swap)
        config.validate()
        if config.samples_per_chirp % 2:
            raise FmcwtrackError(f"{self.path}: samples_per_chirp must be even for DCA1000 data")
        self.sizes = []
        for p in self.paths:
            try:
                self.sizes.append(os.path.getsize(p))
            except OSError as e:
                raise FmcwtrackError(f"{p}: cannot open capture: {e.strerror or e}") from None
        self.starts = np.concatenate([[0], np.cumsum(self.sizes)]).astype(np.int64)
        total = int(self.starts[-1])
        self.frame_bytes = int(config.frame_bytes)
        self.num_frames, self.tail_bytes = divmod(total, self.frame_bytes)
        if self.num_frames == 0:
            raise FmcwtrackError(
                f"{self.path}: {len(self.paths)} file(s) of {total} bytes are shorter than one "
                f"frame ({self.frame_bytes} bytes)"
            )
        self.shape = (config.chirps_per_frame, config.num_rx, config.samples_per_chirp)
        self._maps = [
            np.memmap(p, dtype=np.uint8, mode="r") if s else np.zeros(0, np.uint8)
            for p, s in zip(self.paths, self.sizes, strict=True)
        ]

    def __len__(self) -> int:
        return self.num_frames

    def _bytes(self, start: int, stop: int) -> np.ndarray:
        chunks = []
        i = int(np.searchsorted(self.starts, start, side="right") - 1)
        while start < stop:
            lo = start - int(self.starts[i])
            hi = min(stop, int(self.starts[i + 1])) - int(self.starts[i])
            chunks.append(self._maps[i][lo:hi])
            start = int(self.starts[i]) + hi
            i += 1
        return chunks[0] if len(chunks) == 1 else np.concatenate(chunks)

    def frame(self, index: int) -> np.ndarray:
        if not 0 <= index < self.num_frames:
            raise IndexError(f"frame {index} out of range [0, {self.num_frames})")
        raw = self._bytes(index * self.frame_bytes, (index + 1) * self.frame_bytes)
        samples = np.frombuffer(np.ascontiguousarray(raw).tobytes(), dtype="<i2")
        return _core.decode_dca1000_frame(samples, *self.shape, self.iq_swap)

    def __iter__(self):
        for i in range(self.num_frames):
            yield self.frame(i)


def _get(d, key, where):
    if not isinstance(d, dict) or key not in d:
        raise FmcwtrackError(f"{where}: missing key {key!r}")
    return d[key]


def _int(v, where) -> int:
    try:
        return int(v, 0) if isinstance(v, str) else int(v)
    except (TypeError, ValueError):
        raise FmcwtrackError(f"{where}: not an integer: {v!r}") from None


def _num(v, where) -> float:
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise FmcwtrackError(f"{where}: not a number: {v!r}") from None
    if not np.isfinite(x):
        raise FmcwtrackError(f"{where}: must be finite")
    return x


def _load_json(path: str):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except OSError as e:
        raise FmcwtrackError(f"{path}: cannot read: {e.strerror or e}") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise FmcwtrackError(f"{path}: not valid JSON: {e}") from None


def json_to_ti_cfg(path: str | os.PathLike) -> tuple[str, str]:
    """(cfg text, name of the .mmwave.json read) for a ``*.setup.json`` or ``*.mmwave.json``."""
    name = os.fspath(path)
    data = _load_json(name)
    if isinstance(data, dict) and "configUsed" in data and "mmWaveDevices" not in data:
        used = str(data["configUsed"])
        # Setup files store Windows paths of the capture PC: look next to the setup file.
        candidates = [used, os.path.join(os.path.dirname(name), re.split(r"[\\/]", used)[-1])]
        target = next((c for c in candidates if os.path.isfile(c)), None)
        if target is None:
            raise FmcwtrackError(f"{name}: configUsed {used!r} not found next to the setup file")
        name, data = target, _load_json(target)
    devices = _get(data, "mmWaveDevices", name)
    if not isinstance(devices, list) or not devices:
        raise FmcwtrackError(f"{name}: mmWaveDevices: must be a non-empty list")
    rf = _get(devices[0], "rfConfig", f"{name}: mmWaveDevices[0]")
    w = f"{name}: rfConfig"
    chan = _get(rf, "rlChanCfg_t", w)
    rx_mask = _int(_get(chan, "rxChannelEn", f"{w}.rlChanCfg_t"), f"{w}.rlChanCfg_t.rxChannelEn")
    tx_mask = _int(_get(chan, "txChannelEn", f"{w}.rlChanCfg_t"), f"{w}.rlChanCfg_t.txChannelEn")
    adc = _get(_get(rf, "rlAdcOutCfg_t", w), "fmt", f"{w}.rlAdcOutCfg_t")
    bits = _int(
        _get(adc, "b2AdcBits", f"{w}.rlAdcOutCfg_t.fmt"), f"{w}.rlAdcOutCfg_t.fmt.b2AdcBits"
    )
    fmt = _int(
        _get(adc, "b2AdcOutFmt", f"{w}.rlAdcOutCfg_t.fmt"), f"{w}.rlAdcOutCfg_t.fmt.b2AdcOutFmt"
    )
    swap = 0
    if isinstance(rf.get("rlDevDataFmtCfg_t"), dict):
        swap = _int(rf["rlDevDataFmtCfg_t"].get("iqSwapSel", 0), f"{w}.rlDevDataFmtCfg_t.iqSwapSel")
    profiles = _get(rf, "rlProfiles", w)
    if not isinstance(profiles, list) or not profiles:
        raise FmcwtrackError(f"{w}.rlProfiles: must be a non-empty list")
    lines = [
        f"% converted from {os.path.basename(name)}",
        f"channelCfg {rx_mask} {tx_mask} 0",
        f"adcCfg {bits} {fmt}",
        f"adcbufCfg -1 0 {swap} 1 1",
    ]
    for i, prof in enumerate(profiles):
        p = _get(prof, "rlProfileCfg_t", f"{w}.rlProfiles[{i}]")
        pw = f"{w}.rlProfiles[{i}].rlProfileCfg_t"
        vals = [
            _int(p.get("profileId", i), f"{pw}.profileId"),
            _num(_get(p, "startFreqConst_GHz", pw), f"{pw}.startFreqConst_GHz"),
            _num(_get(p, "idleTimeConst_usec", pw), f"{pw}.idleTimeConst_usec"),
            _num(_get(p, "adcStartTimeConst_usec", pw), f"{pw}.adcStartTimeConst_usec"),
            _num(_get(p, "rampEndTime_usec", pw), f"{pw}.rampEndTime_usec"),
            _num(_get(p, "freqSlopeConst_MHz_usec", pw), f"{pw}.freqSlopeConst_MHz_usec"),
            _int(_get(p, "numAdcSamples", pw), f"{pw}.numAdcSamples"),
            _num(_get(p, "digOutSampleRate", pw), f"{pw}.digOutSampleRate"),
        ]
        pid, f0, idle, adc_start, ramp, slope, n, fs = vals
        lines.append(
            f"profileCfg {pid} {f0!r} {idle!r} {adc_start!r} {ramp!r} 0 0 {slope!r} 0 {n} "
            f"{fs!r} 0 0 30"
        )
    chirps = _get(rf, "rlChirps", w)
    if not isinstance(chirps, list) or not chirps:
        raise FmcwtrackError(f"{w}.rlChirps: must be a non-empty list")
    for i, ch in enumerate(chirps):
        c = _get(ch, "rlChirpCfg_t", f"{w}.rlChirps[{i}]")
        cw = f"{w}.rlChirps[{i}].rlChirpCfg_t"
        lines.append(
            f"chirpCfg {_int(_get(c, 'chirpStartIdx', cw), cw)} {_int(_get(c, 'chirpEndIdx', cw), cw)} "
            f"{_int(c.get('profileId', 0), cw)} 0 0 0 0 {_int(_get(c, 'txEnable', cw), cw + '.txEnable')}"
        )
    fr = _get(rf, "rlFrameCfg_t", w)
    fw = f"{w}.rlFrameCfg_t"
    lines.append(
        f"frameCfg {_int(_get(fr, 'chirpStartIdx', fw), fw)} {_int(_get(fr, 'chirpEndIdx', fw), fw)} "
        f"{_int(_get(fr, 'numLoops', fw), fw + '.numLoops')} {_int(fr.get('numFrames', 0), fw)} "
        f"{_num(_get(fr, 'framePeriodicity_msec', fw), fw + '.framePeriodicity_msec')!r} 1 0"
    )
    return "\n".join(lines) + "\n", name


__all__ = ["MultiFileCapture", "capture_files", "json_to_ti_cfg"]
