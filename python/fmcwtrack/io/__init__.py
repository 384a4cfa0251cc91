"""File formats: DCA1000 raw captures, DCA1000 UDP packet captures, and the CSV schemas."""

from __future__ import annotations

import os

from ..errors import FmcwtrackError
from .dca1000 import Dca1000Reader, read_dca1000, write_dca1000


def open_capture(path: str | os.PathLike, config, iq_swap: bool | None = None):
    """Opens a raw capture by its extension: ``.bin`` (DCA1000 file), ``.pcap`` (DCA1000 UDP
    packets) or ``.mcap`` (raw frames recorded by ``live --mcap-raw``). A directory, a glob, or
    an mmWave Studio ``*_Raw_0.bin`` with further parts is read as one stream of ``.bin`` files
    (see ``mmwave_studio.capture_files``). Returns an object with ``len()`` and iteration over
    complex64 cubes ``(chirp, rx, sample)``."""
    from .mmwave_studio import MultiFileCapture, capture_files

    if os.fspath(path).lower().endswith(".mcap") and not os.path.isdir(path):
        from .mcap import McapRawCapture

        return McapRawCapture(path, config, iq_swap=iq_swap)
    if os.fspath(path).lower().endswith((".pcap", ".pcapng")):
        from .pcap import read_pcap_capture

        if os.path.isdir(path):
            raise FmcwtrackError(f"{os.fspath(path)}: is a directory, expected a capture file")

        return read_pcap_capture(path, config, iq_swap=iq_swap)
    files = capture_files(path)
    if len(files) == 1 and os.fspath(files[0]) == os.fspath(path):
        return read_dca1000(path, config, iq_swap=iq_swap)
    if len(files) == 1:
        return open_capture(files[0], config, iq_swap=iq_swap)
    pcaps = [f for f in files if f.lower().endswith((".pcap", ".pcapng"))]
    if pcaps:
        raise FmcwtrackError(f"{pcaps[0]}: a multi-file capture must be raw .bin files")
    return MultiFileCapture(files, config, iq_swap=iq_swap)


__all__ = ["Dca1000Reader", "open_capture", "read_dca1000", "write_dca1000"]
