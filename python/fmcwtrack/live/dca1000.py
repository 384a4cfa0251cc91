"""Talking to a DCA1000EVM: the command client (port 4096) and the raw-data receiver (port 4098).

``Dca1000Client`` sends one command at a time and waits for its response; a board that does not
answer is a ``FmcwtrackError`` naming the FPGA's IP and port, a non-zero status names the command
and the status. Asynchronous events the FPGA sends meanwhile (e.g. "LVDS buffer full") are kept
in ``events``.

``DataReceiver`` reads data packets in its own thread, filters them through a ``PacketGuard``,
reassembles them into frames with ``fmcwtrack.io.pcap.PacketReassembler`` and hands every frame
to a callback with the arrival time of the packet that completed it. It never waits for the
consumer (the callback must not block).
"""

from __future__ import annotations

import dataclasses
import socket
import sys
import threading
import time
from collections.abc import Callable

from ..errors import FmcwtrackError
from ..io.pcap import Frame, PacketReassembler
from . import protocol as P


def _bind(sock: socket.socket, addr: tuple[str, int], what: str) -> None:
    try:
        sock.bind(addr)
    except OSError as e:
        sock.close()
        hint = (
            " (give this host's Ethernet interface that IP, or pass --host-ip)"
            if e.errno == 99  # EADDRNOTAVAIL
            else ""
        )
        raise FmcwtrackError(
            f"cannot bind the {what} socket to {addr[0]}:{addr[1]}: {e.strerror or e}{hint}"
        ) from None


class Dca1000Client:
    """Command client. ``fpga`` is the board's (IP, command port), ``host`` the local address the
    command socket binds to (TI's defaults: 192.168.33.180:4096 and 192.168.33.30:4096)."""

    def __init__(
        self,
        fpga: tuple[str, int] = (P.DEFAULT_FPGA_IP, P.COMMAND_PORT),
        host: tuple[str, int] = (P.DEFAULT_HOST_IP, P.COMMAND_PORT),
        timeout_s: float = 2.0,
    ):
        self.fpga = (str(fpga[0]), int(fpga[1]))
        self.timeout_s = float(timeout_s)
        self.events: list[tuple[int, int]] = []
        self._lock = threading.Lock()
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        _bind(self.sock, host, "command")
        self.host = self.sock.getsockname()

    def close(self) -> None:
        self.sock.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    @property
    def where(self) -> str:
        return f"{self.fpga[0]}:{self.fpga[1]}"

    def command(self, code: int, data: bytes = b"", check: bool = True) -> int:
        """Sends a command and returns the status of its response."""
        name = P.command_name(code)
        with self._lock:
            try:
                self.sock.sendto(P.encode_request(code, data), self.fpga)
            except OSError as e:
                raise FmcwtrackError(
                    f"DCA1000 at {self.where}: cannot send {name}: {e.strerror or e}"
                ) from None
            deadline = time.monotonic() + self.timeout_s
            while True:
                left = deadline - time.monotonic()
                if left <= 0:
                    raise FmcwtrackError(
                        f"DCA1000 at {self.where} did not answer {name} within "
                        f"{self.timeout_s:g} s (is it powered and cabled, and is this host "
                        f"{self.host[0]}?)"
                    )
                self.sock.settimeout(left)
                try:
                    packet, src = self.sock.recvfrom(2048)
                except TimeoutError:
                    continue
                except ConnectionRefusedError:
                    raise FmcwtrackError(
                        f"DCA1000 at {self.where}: nothing listens there ({name} refused)"
                    ) from None
                try:
                    rcode, status = P.decode_response(packet)
                except P.ProtocolError:
                    continue  # not a DCA1000 packet: ignore
                if rcode != code:
                    self.events.append((rcode, status))
                    continue
                if check and status != 0 and code != P.READ_FPGA_VERSION:
                    raise FmcwtrackError(
                        f"DCA1000 at {self.where}: {name} failed with status {status} "
                        f"(0x{status:04X})"
                    )
                return status

    def connect(self) -> None:
        self.command(P.SYSTEM_CONNECT)

    def configure(self, fpga: P.FpgaConfig, packets: P.PacketConfig) -> None:
        """Resets the FPGA, then sets its mode and the packet size/delay (TI's CLI order)."""
        self.command(P.RESET_FPGA)
        self.command(P.CONFIG_FPGA_GEN, fpga.encode())
        self.command(P.CONFIG_PACKET_DATA, packets.encode())

    def read_fpga_version(self) -> str:
        return P.fpga_version(self.command(P.READ_FPGA_VERSION))

    def start(self) -> None:
        self.command(P.RECORD_START)

    def stop(self) -> None:
        self.command(P.RECORD_STOP)

    def event_messages(self) -> list[str]:
        out = []
        for code, status in self.events:
            if code == P.SYSTEM_STATUS:
                out.append(f"system status: {P.SYSTEM_STATUS_NAMES.get(status, status)}")
            else:
                out.append(f"event {P.command_name(code)} status {status}")
        return out


@dataclasses.dataclass
class ReceiverStats:
    packets: int = 0  # datagrams read
    bytes: int = 0
    frames: int = 0  # frames handed on (whole and incomplete)
    incomplete_frames: int = 0  # frames that lost bytes, or the last one cut short
    stream_stopped_mid_frame: bool = False
    rcvbuf_requested: int = 0
    rcvbuf_granted: int = 0
    first_packet_time: float | None = None
    last_packet_time: float | None = None


def open_data_socket(host: tuple[str, int], rate_bytes_per_s: float, buffer_s: float = 0.5):
    """The data socket, bound to ``host``, with a receive buffer for ``buffer_s`` of data (at
    least 4 MiB). Returns (socket, requested, granted, warning or None)."""
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    want = int(max(4 << 20, rate_bytes_per_s * buffer_s))
    try:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, want)
    except OSError:
        pass
    _bind(sock, host, "data")
    got = sock.getsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF)
    if sys.platform.startswith("linux"):
        got //= 2  # Linux reports twice the size asked for (bookkeeping overhead)
    warning = None
    if got < want:
        warning = (
            f"the kernel caps the UDP receive buffer at {got} bytes, {want} asked for "
            f"({buffer_s:g} s at {rate_bytes_per_s / 1e6:.1f} MB/s): packets may be lost "
            f"while processing is busy; raise it with: sysctl -w net.core.rmem_max={want}"
        )
    return sock, want, got, warning


class DataReceiver(threading.Thread):
    """Reads ``sock`` until ``stop()`` or until no packet came for ``idle_timeout_s`` after the
    stream started. ``on_frame(frame, arrival_time, incomplete)`` gets every frame; at the end a
    frame cut short is completed with zeros and passed with ``incomplete=True``."""

    def __init__(
        self,
        sock: socket.socket,
        frame_bytes: int,
        on_frame: Callable[[Frame, float, bool], None],
        guard: P.PacketGuard | None = None,
        reorder_window: int = 64,
        idle_timeout_s: float = 5.0,
        start_timeout_s: float | None = None,
    ):
        super().__init__(name="dca1000-rx", daemon=True)
        self.sock = sock
        self.frame_bytes = int(frame_bytes)
        self.on_frame = on_frame
        self.guard = guard or P.PacketGuard()
        self.reassembler = PacketReassembler(self.frame_bytes, reorder_window)
        self.idle_timeout_s = float(idle_timeout_s)
        self.start_timeout_s = start_timeout_s
        self.stats = ReceiverStats()
        self.end_reason = ""
        self.error: BaseException | None = None
        self._stop_event = threading.Event()

    def stop(self) -> None:
        self._stop_event.set()

    def _emit(self, frames, t: float) -> None:
        for fr in frames:
            self.stats.frames += 1
            if fr.lost_bytes:
                self.stats.incomplete_frames += 1
            self.on_frame(fr, t, bool(fr.lost_bytes))

    def run(self) -> None:
        try:
            self._run()
        except BaseException as e:  # reported by the owner
            self.error = e

    def _run(self) -> None:
        sock, st, guard, r = self.sock, self.stats, self.guard, self.reassembler
        sock.settimeout(0.1)
        t_open = time.perf_counter()
        while not self._stop_event.is_set():
            try:
                payload = sock.recv(65536)
            except TimeoutError:
                now = time.perf_counter()
                if st.last_packet_time is None:
                    if self.start_timeout_s is not None and now - t_open > self.start_timeout_s:
                        self.end_reason = f"no data for {self.start_timeout_s:g} s"
                        break
                elif now - st.last_packet_time > self.idle_timeout_s:
                    self.end_reason = f"the stream stopped (no data for {self.idle_timeout_s:g} s)"
                    break
                continue
            except OSError:
                if self._stop_event.is_set():
                    break
                raise
            t = time.perf_counter()
            st.packets += 1
            st.bytes += len(payload)
            if st.first_packet_time is None:
                st.first_packet_time = t
            st.last_packet_time = t
            if not guard.accept(payload):
                continue
            self._emit(r.feed(payload), t)
        if not self.end_reason:
            self.end_reason = "stopped"
        t = time.perf_counter()
        self._emit(r.flush(), t)
        if r.tail:
            st.stream_stopped_mid_frame = True
            tail = r.tail
            index = r.report.end_offset // self.frame_bytes
            fr = Frame(
                index,
                tail + bytes(self.frame_bytes - len(tail)),
                self.frame_bytes - len(tail),
                0,
            )
            st.frames += 1
            st.incomplete_frames += 1
            self.on_frame(fr, t, True)
