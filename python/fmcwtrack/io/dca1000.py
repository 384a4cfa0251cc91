"""DCA1000EVM raw capture files (.bin) from xWR16xx/xWR18xx: frame-by-frame, memory-mapped.

The byte layout is decoded by the C++ core (``fmcwtrack/io/dca1000.hpp``): per chirp, per RX,
groups of four int16 ``[I(n), I(n+1), Q(n), Q(n+1)]`` (or Q first with ``iq_swap``).
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator

import numpy as np

from .. import _core
from ..errors import FmcwtrackError
from .atomic import atomic_write
from .sniff import check_raw_capture


class Dca1000Reader:
    """Iterates the whole frames of a capture as complex64 cubes ``(chirp, rx, sample)``.

    The file is memory-mapped, never loaded whole. ``tail_bytes`` counts the bytes after the last
    whole frame (a truncated capture); they are not read. A capture shorter than one frame is an
    error, and so is a folder or a file that is clearly something else (a numpy array, a pcap, a
    text file: ``fmcwtrack.io.sniff``; ``allow_numpy`` lets a ``.npy`` through). ``iq_swap`` overrides the config's adcbufCfg sample-swap setting when not None.
    """

    def __init__(
        self,
        path: str | os.PathLike,
        config,
        iq_swap: bool | None = None,
        allow_numpy: bool = False,
    ):
        self.path = os.fspath(path)
        self.config = config
        self.iq_swap = bool(config.iq_swap if iq_swap is None else iq_swap)
        config.validate()
        check_raw_capture(self.path, allow_numpy=allow_numpy)
        if config.samples_per_chirp % 2:
            raise FmcwtrackError(f"{self.path}: samples_per_chirp must be even for DCA1000 data")
        try:
            size = os.path.getsize(self.path)
        except OSError as e:
            raise FmcwtrackError(f"{self.path}: cannot open capture: {e.strerror or e}") from None
        self.frame_bytes = int(config.frame_bytes)
        self.num_frames, self.tail_bytes = divmod(size, self.frame_bytes)
        if self.num_frames == 0:
            raise FmcwtrackError(
                f"{self.path}: capture of {size} bytes is shorter than one frame ({self.frame_bytes} bytes)"
            )
        self.shape = (config.chirps_per_frame, config.num_rx, config.samples_per_chirp)
        self._map = np.memmap(
            self.path, dtype="<i2", mode="r", shape=(self.num_frames * self.frame_bytes // 2,)
        )

    def __len__(self) -> int:
        return self.num_frames

    def frame(self, index: int) -> np.ndarray:
        if not 0 <= index < self.num_frames:
            raise IndexError(f"frame {index} out of range [0, {self.num_frames})")
        n = self.frame_bytes // 2
        raw = self._map[index * n : (index + 1) * n]
        return _core.decode_dca1000_frame(raw, *self.shape, self.iq_swap)

    def __iter__(self) -> Iterator[np.ndarray]:
        for i in range(self.num_frames):
            yield self.frame(i)


def read_dca1000(path: str | os.PathLike, config, iq_swap: bool | None = None) -> Dca1000Reader:
    """Opens a DCA1000 capture; iterate it for complex64 cubes ``(chirp, rx, sample)``."""
    return Dca1000Reader(path, config, iq_swap)


def write_dca1000(
    path: str | os.PathLike, cubes: Iterable[np.ndarray], config, iq_swap: bool | None = None
) -> int:
    """Writes cubes ``(chirp, rx, sample)`` in the DCA1000 layout, atomically. Returns the frame count."""
    swap = bool(config.iq_swap if iq_swap is None else iq_swap)
    shape = (config.chirps_per_frame, config.num_rx, config.samples_per_chirp)
    if isinstance(cubes, np.ndarray) and cubes.ndim == 3:
        cubes = [cubes]
    count = 0
    with atomic_write(path, "wb") as f:
        for cube in cubes:
            cube = np.asarray(cube)
            if cube.shape != shape:
                raise FmcwtrackError(
                    f"{path}: cube {count} has shape {cube.shape}, expected {shape}"
                )
            raw = _core.encode_dca1000_frame(np.ascontiguousarray(cube, dtype=np.complex64), swap)
            f.write(raw.astype("<i2", copy=False).tobytes())
            count += 1
    return count
