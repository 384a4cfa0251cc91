"""The DCA1000EVM Ethernet protocol: command packets (UDP port 4096) and data-packet checks.

Command request (host -> FPGA, little-endian)::

    uint16 0xA55A  header        (bytes 5A A5)
    uint16 code    command code  (table below)
    uint16 size    number of data bytes that follow (0..504)
    ...    data
    uint16 0xEEAA  footer        (bytes AA EE)

Command response (FPGA -> host), 8 bytes: header, the command code, a uint16 status (0 = success;
for READ_FPGA_VERSION the version bits) and the footer. The FPGA also sends such packets on its
own (asynchronous events, e.g. code 0x0A with a system status such as "LVDS buffer full").

Data packets (FPGA -> host port 4098) are parsed by ``fmcwtrack.io.pcap``; ``PacketGuard`` here
rejects the ones no DCA1000 sends (longer than the configured packet size, a sequence number or
byte count that jumps implausibly far, either way) before they reach the reassembler.
"""

from __future__ import annotations

import dataclasses
import struct

HEADER = 0xA55A
FOOTER = 0xEEAA
MAX_DATA_BYTES = 504

# Command codes (TI DCA1000EVM CLI / RF_API).
RESET_FPGA = 0x01
RESET_AR_DEV = 0x02
CONFIG_FPGA_GEN = 0x03
CONFIG_EEPROM = 0x04
RECORD_START = 0x05
RECORD_STOP = 0x06
PLAYBACK_START = 0x07
PLAYBACK_STOP = 0x08
SYSTEM_CONNECT = 0x09
SYSTEM_STATUS = 0x0A
CONFIG_PACKET_DATA = 0x0B
CONFIG_DATA_MODE_AR_DEV = 0x0C
INIT_FPGA_PLAYBACK = 0x0D
READ_FPGA_VERSION = 0x0E

COMMAND_NAMES = {
    RESET_FPGA: "RESET_FPGA",
    RESET_AR_DEV: "RESET_AR_DEV",
    CONFIG_FPGA_GEN: "CONFIG_FPGA_GEN (FPGA configuration)",
    CONFIG_EEPROM: "CONFIG_EEPROM",
    RECORD_START: "RECORD_START",
    RECORD_STOP: "RECORD_STOP",
    PLAYBACK_START: "PLAYBACK_START",
    PLAYBACK_STOP: "PLAYBACK_STOP",
    SYSTEM_CONNECT: "SYSTEM_CONNECT (system-alive check)",
    SYSTEM_STATUS: "SYSTEM_STATUS",
    CONFIG_PACKET_DATA: "CONFIG_PACKET_DATA (record-packet configuration)",
    CONFIG_DATA_MODE_AR_DEV: "CONFIG_DATA_MODE_AR_DEV",
    INIT_FPGA_PLAYBACK: "INIT_FPGA_PLAYBACK",
    READ_FPGA_VERSION: "READ_FPGA_VERSION",
}

# Asynchronous system statuses (code SYSTEM_STATUS), TI's SYS_STATUS enumeration.
SYSTEM_STATUS_NAMES = {
    0: "no LVDS data",
    1: "no header",
    2: "EEPROM failure",
    3: "SD card detected",
    4: "SD card removed",
    5: "SD card full",
    6: "mode configuration failure",
    7: "DDR full",
    8: "record completed",
    9: "LVDS buffer full",
    10: "playback completed",
    11: "playback out of sequence",
}

# Fields of CONFIG_FPGA_GEN (one byte each).
LOG_RAW = 1
LOG_MULTI = 2
LVDS_4_LANES = 1  # "AR1243" mode: xWR12xx/14xx, 4 LVDS lanes
LVDS_2_LANES = 2  # "AR1642" mode: xWR16xx/18xx/68xx, 2 LVDS lanes
TRANSFER_CAPTURE = 1
CAPTURE_ETHERNET = 2
FORMAT_BITS = {12: 1, 14: 2, 16: 3}
DEFAULT_TIMER_S = 30

# CONFIG_PACKET_DATA: packet size in bytes (header included) and inter-packet delay in FPGA
# clock ticks (8 ns).
MAX_PACKET_BYTES = 1472
DEFAULT_PACKET_DELAY_US = 25.0
TICKS_PER_US = 125

DEFAULT_FPGA_IP = "192.168.33.180"
DEFAULT_HOST_IP = "192.168.33.30"
COMMAND_PORT = 4096
DATA_PORT = 4098


class ProtocolError(ValueError):
    """A packet on the command port that is not a DCA1000 command or response."""


def fpga_version(status: int) -> str:
    """READ_FPGA_VERSION's status: major in bits 0-6, minor in bits 7-13, bit 14 playback."""
    return f"{status & 0x7F}.{(status >> 7) & 0x7F}" + (" (playback)" if status & 0x4000 else "")


def command_name(code: int) -> str:
    return COMMAND_NAMES.get(code, f"command 0x{code:02X}")


def encode_request(code: int, data: bytes = b"") -> bytes:
    if not 0 <= code <= 0xFFFF:
        raise ValueError(f"command code {code} out of range")
    if len(data) > MAX_DATA_BYTES:
        raise ValueError(f"{len(data)} data bytes exceed the protocol's {MAX_DATA_BYTES}")
    return struct.pack("<HHH", HEADER, code, len(data)) + bytes(data) + struct.pack("<H", FOOTER)


def decode_request(packet: bytes) -> tuple[int, bytes]:
    """(code, data) of a request; ``ProtocolError`` if it is not one."""
    if len(packet) < 8:
        raise ProtocolError(f"{len(packet)}-byte packet is shorter than a command (8 bytes)")
    head, code, size = struct.unpack_from("<HHH", packet, 0)
    if head != HEADER:
        raise ProtocolError(f"header 0x{head:04X} is not 0x{HEADER:04X}")
    if size > MAX_DATA_BYTES or len(packet) != 8 + size:
        raise ProtocolError(f"data size {size} does not match the {len(packet)}-byte packet")
    (foot,) = struct.unpack_from("<H", packet, 6 + size)
    if foot != FOOTER:
        raise ProtocolError(f"footer 0x{foot:04X} is not 0x{FOOTER:04X}")
    return code, bytes(packet[6 : 6 + size])


def encode_response(code: int, status: int) -> bytes:
    return struct.pack("<HHHH", HEADER, code, status & 0xFFFF, FOOTER)


def decode_response(packet: bytes) -> tuple[int, int]:
    """(code, status) of a response or asynchronous event; ``ProtocolError`` otherwise."""
    if len(packet) < 8:
        raise ProtocolError(f"{len(packet)}-byte response is shorter than 8 bytes")
    head, code, status, foot = struct.unpack_from("<HHHH", packet, 0)
    if head != HEADER or foot != FOOTER:
        raise ProtocolError(f"response framing 0x{head:04X}..0x{foot:04X} is not A55A..EEAA")
    return code, status


@dataclasses.dataclass(frozen=True)
class FpgaConfig:
    """CONFIG_FPGA_GEN fields. Defaults: raw logging, 2 LVDS lanes (xWR16xx/18xx), capture over
    Ethernet, 16-bit samples, 30 s timer (TI's CLI defaults)."""

    log_mode: int = LOG_RAW
    lvds_mode: int = LVDS_2_LANES
    transfer_mode: int = TRANSFER_CAPTURE
    capture_mode: int = CAPTURE_ETHERNET
    format_mode: int = FORMAT_BITS[16]
    timer_s: int = DEFAULT_TIMER_S

    def encode(self) -> bytes:
        return bytes(
            [
                self.log_mode,
                self.lvds_mode,
                self.transfer_mode,
                self.capture_mode,
                self.format_mode,
                self.timer_s,
            ]
        )

    @classmethod
    def decode(cls, data: bytes) -> FpgaConfig:
        if len(data) != 6:
            raise ProtocolError(f"FPGA configuration has {len(data)} bytes, expected 6")
        return cls(*data)


@dataclasses.dataclass(frozen=True)
class PacketConfig:
    """CONFIG_PACKET_DATA fields: packet size (bytes, header included) and inter-packet delay."""

    packet_bytes: int = MAX_PACKET_BYTES
    delay_us: float = DEFAULT_PACKET_DELAY_US

    def encode(self) -> bytes:
        ticks = int(round(self.delay_us * TICKS_PER_US))
        if not 48 <= self.packet_bytes <= MAX_PACKET_BYTES:
            raise ValueError(f"packet size {self.packet_bytes} outside 48..{MAX_PACKET_BYTES}")
        if not 0 <= ticks <= 0xFFFF:
            raise ValueError(f"packet delay {self.delay_us} us outside 0..524 us")
        return struct.pack("<HHH", self.packet_bytes, ticks, 0)

    @classmethod
    def decode(cls, data: bytes) -> PacketConfig:
        if len(data) != 6:
            raise ProtocolError(f"packet configuration has {len(data)} bytes, expected 6")
        size, ticks, _ = struct.unpack("<HHH", data)
        return cls(size, ticks / TICKS_PER_US)


@dataclasses.dataclass
class GuardReport:
    oversize_packets: int = 0  # longer than the configured packet size
    sequence_jumps: int = 0  # sequence number implausibly far from the last accepted one
    byte_count_jumps: int = 0  # byte count implausibly far ahead of the stream
    byte_count_backwards: int = 0  # byte count far behind the stream (older than the window)
    short_packets: int = 0  # shorter than the 10-byte header

    @property
    def skipped(self) -> int:
        return (
            self.oversize_packets
            + self.sequence_jumps
            + self.byte_count_jumps
            + self.byte_count_backwards
            + self.short_packets
        )


class PacketGuard:
    """Decides per data packet whether it is plausible, before reassembly.

    A packet is skipped (and counted in ``report``) when it is longer than ``max_packet_bytes``,
    shorter than its header, or when, against the last accepted packet, its sequence number
    differs by more than ``max_sequence_jump`` or its byte count lies more than
    ``max_byte_jump`` ahead or behind. The first packet is always accepted. State is a few
    integers: memory stays bounded whatever arrives.
    """

    def __init__(
        self,
        max_packet_bytes: int = MAX_PACKET_BYTES,
        max_sequence_jump: int = 100_000,
        max_byte_jump: int = 64 << 20,
    ):
        self.max_packet_bytes = int(max_packet_bytes)
        self.max_sequence_jump = int(max_sequence_jump)
        self.max_byte_jump = int(max_byte_jump)
        self.report = GuardReport()
        self._seq: int | None = None
        self._end: int | None = None  # highest byte count + length accepted so far

    def accept(self, payload: bytes) -> bool:
        n = len(payload)
        rep = self.report
        if n > self.max_packet_bytes:
            rep.oversize_packets += 1
            return False
        if n < 10:
            rep.short_packets += 1
            return False
        seq, lo, hi = struct.unpack_from("<IIH", payload, 0)
        offset = lo | (hi << 32)
        if self._seq is not None:
            if abs(seq - self._seq) > self.max_sequence_jump:
                rep.sequence_jumps += 1
                return False
            if offset > self._end + self.max_byte_jump:
                rep.byte_count_jumps += 1
                return False
            if offset + (n - 10) < self._end - self.max_byte_jump:
                rep.byte_count_backwards += 1
                return False
            self._seq = max(self._seq, seq)
            self._end = max(self._end, offset + n - 10)
        else:
            self._seq, self._end = seq, offset + n - 10
        return True
