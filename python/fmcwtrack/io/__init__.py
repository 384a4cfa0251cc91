"""File formats: DCA1000 raw captures, DCA1000 UDP packet captures, and the CSV schemas."""

from __future__ import annotations

import os

from .dca1000 import Dca1000Reader, read_dca1000, write_dca1000


def open_capture(path: str | os.PathLike, config, iq_swap: bool | None = None):
    """Opens a raw capture by its extension: ``.bin`` (DCA1000 file) or ``.pcap`` (DCA1000 UDP
    packets). Returns an object with ``len()`` and iteration over complex64 cubes
    ``(chirp, rx, sample)``."""
    if os.path.isdir(path):
        from ..errors import FmcwtrackError

        raise FmcwtrackError(f"{os.fspath(path)}: is a directory, expected a capture file")
    if os.fspath(path).lower().endswith((".pcap", ".pcapng")):
        from .pcap import read_pcap_capture

        return read_pcap_capture(path, config, iq_swap=iq_swap)
    return read_dca1000(path, config, iq_swap=iq_swap)


__all__ = ["Dca1000Reader", "open_capture", "read_dca1000", "write_dca1000"]
