"""What a file holds, judged from its first bytes: for errors that say what a wrong file is.

A DCA1000 raw capture has no header, so any bytes could be one; but a few kinds of file are
clearly something else, and decoding them as ADC samples would give garbage: a numpy array
(``.npy``) or archive (``.npz``), a packet capture (pcap / pcapng), another zip file, or text.
"""

from __future__ import annotations

import os

from ..errors import FmcwtrackError

_PCAP_MAGICS = (
    b"\xa1\xb2\xc3\xd4",
    b"\xd4\xc3\xb2\xa1",
    b"\xa1\xb2\x3c\x4d",
    b"\x4d\x3c\xb2\xa1",
)
_PCAPNG_MAGIC = b"\x0a\x0d\x0d\x0a"
_TEXT_BYTES = frozenset(b"\t\n\r\x0c") | frozenset(range(32, 127))
_HEAD = 4096


def head(path: str | os.PathLike, n: int = _HEAD) -> bytes:
    """The first ``n`` bytes of ``path`` (b"" when it cannot be read)."""
    try:
        with open(path, "rb") as f:
            return f.read(n)
    except OSError:
        return b""


def is_pcap(data: bytes) -> bool:
    return data[:4] in _PCAP_MAGICS or data[:4] == _PCAPNG_MAGIC


def is_text(data: bytes) -> bool:
    """Printable UTF-8 text (a CSV, a .cfg, a TOML file), judged from its first bytes."""
    if not data:
        return False
    data = data.removeprefix(b"\xef\xbb\xbf")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        if e.start < len(data) - 3:  # not just a character cut at the end of the sample
            return False
        text = data[: e.start].decode("utf-8")
    return all(ord(c) >= 128 or ord(c) in _TEXT_BYTES for c in text)


def foreign_kind(data: bytes) -> str | None:
    """A short description of a file that is clearly not raw ADC data, or None."""
    if data.startswith(b"\x93NUMPY"):
        return "a numpy array (.npy)"
    if data.startswith(b"PK\x03\x04") or data.startswith(b"PK\x05\x06"):
        return "a zip archive (a numpy .npz file is one)"
    if is_pcap(data):
        return "a packet capture (pcap)"
    if is_text(data):
        return "a text file"
    return None


def check_raw_capture(path: str | os.PathLike, allow_numpy: bool = False) -> None:
    """Raises FmcwtrackError when ``path`` is a folder or clearly not a DCA1000 raw capture.

    ``allow_numpy`` lets a ``.npy`` array through (for a reader that handles numpy files)."""
    path = os.fspath(path)
    if os.path.isdir(path):
        raise FmcwtrackError(f"{path}: is a directory, expected a capture file")
    data = head(path)
    kind = foreign_kind(data)
    if kind is None or (allow_numpy and data.startswith(b"\x93NUMPY")):
        return
    hint = ""
    if is_pcap(data):
        hint = (
            ": fmcwtrack detect reads DCA1000 UDP packet captures named .pcap or .pcapng; rename it"
        )
    raise FmcwtrackError(f"{path}: {kind}, not a DCA1000 raw capture{hint}")
