"""Stand-ins for the hardware, for tests and demos: a fake DCA1000 (UDP) and a fake mmWave demo
(pseudo-terminals).

``FakeDca1000`` answers the command protocol on its command port (status 0, or the status set in
``fail`` for a command code) and, on RECORD_START, streams data packets to the requesting host's
data port at the recording's rate divided by ``speed``; RECORD_STOP stops the stream.

``FakeRadarCli`` answers like the mmWave demo CLI: echo, ``Done`` (or ``Error -1`` for the
command on ``fail_line``), prompt. ``FakeMmwaveDemo`` adds the data UART: on ``sensorStart`` it
writes a recorded TLV stream frame by frame at the frame rate.
"""

from __future__ import annotations

import os
import socket
import threading
import time
from collections.abc import Callable, Iterable, Iterator

from ..errors import FmcwtrackError
from ..io.pcap import DATA_PORT, iter_pcap_udp_timed, make_payload
from . import protocol as P

ADC_BYTES_PER_PACKET = 1456  # what the DCA1000 puts in a 1472-byte packet configuration


def pcap_packets(path, data_port: int = DATA_PORT) -> list[tuple[float, bytes]]:
    """(seconds since the first data packet, payload) of every data packet of a pcap."""
    out = []
    t0 = None
    for ts, _, dport, payload in iter_pcap_udp_timed(path):
        if dport != data_port:
            continue
        if t0 is None:
            t0 = ts
        out.append((ts - t0, bytes(payload)))
    if not out:
        raise FmcwtrackError(f"{os.fspath(path)}: no DCA1000 data packets (UDP port {data_port})")
    return out


def bin_packets(
    path, frame_bytes: int, frame_period_s: float, active_fraction: float = 0.5
) -> Iterator[tuple[float, bytes]]:
    """Packets of a DCA1000 ``.bin``: 1456 ADC bytes each, sequence numbers from 1, byte counts
    from 0; frame k's packets spread evenly over the first ``active_fraction`` of its period
    (the chirps), read lazily from the file."""
    path = os.fspath(path)
    try:
        f = open(path, "rb")
    except OSError as e:
        raise FmcwtrackError(f"{path}: cannot open capture: {e.strerror or e}") from None
    with f:
        size = os.fstat(f.fileno()).st_size
        if size == 0:
            raise FmcwtrackError(f"{path}: empty capture")
        seq = 1
        offset = 0
        while offset < size:
            chunk = f.read(ADC_BYTES_PER_PACKET)
            if not chunk:
                break
            k, within = divmod(offset, frame_bytes)
            t = (k + active_fraction * within / frame_bytes) * frame_period_s
            yield t, make_payload(seq, offset, chunk)
            seq += 1
            offset += len(chunk)


class FakeDca1000:
    """A DCA1000 stand-in on ``command_addr`` (UDP). ``packets`` is a re-iterable of
    (seconds, payload) (a list, or a callable returning an iterator)."""

    def __init__(
        self,
        packets: Iterable[tuple[float, bytes]] | Callable[[], Iterable[tuple[float, bytes]]],
        command_addr: tuple[str, int] = ("127.0.0.1", P.COMMAND_PORT),
        data_port: int = P.DATA_PORT,
        data_host: str | None = None,
        speed: float = 1.0,
        fail: dict[int, int] | None = None,
        silent: bool = False,
        log: Callable[[str], None] | None = None,
    ):
        if not speed > 0:
            raise FmcwtrackError(f"--speed must be positive, got {speed}")
        self._packets = packets
        self.data_port = int(data_port)
        self.data_host = data_host
        self.speed = float(speed)
        self.fail = dict(fail or {})
        self.silent = silent  # never answer (a board that is off)
        self.log = log or (lambda s: None)
        self.commands: list[int] = []
        self.sent_packets = 0
        self.stream_done = threading.Event()
        self.stopped = threading.Event()  # RECORD_STOP received
        self._quit = threading.Event()
        self._stream: threading.Thread | None = None
        self._stream_stop = threading.Event()
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            self.sock.bind(command_addr)
        except OSError as e:
            self.sock.close()
            raise FmcwtrackError(
                f"cannot bind the fake DCA1000 to {command_addr[0]}:{command_addr[1]}: "
                f"{e.strerror or e}"
            ) from None
        self.address = self.sock.getsockname()
        self.data_sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.data_sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 4 << 20)
        self._thread = threading.Thread(target=self._serve, name="fake-dca1000", daemon=True)

    def start(self) -> FakeDca1000:
        self._thread.start()
        return self

    def close(self) -> None:
        self._quit.set()
        self._stream_stop.set()
        if self._stream is not None:
            self._stream.join(5)
        self._thread.join(5)
        self.sock.close()
        self.data_sock.close()

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.close()

    def _iter_packets(self):
        p = self._packets
        return iter(p() if callable(p) else p)

    def _serve(self) -> None:
        self.sock.settimeout(0.1)
        while not self._quit.is_set():
            try:
                packet, src = self.sock.recvfrom(2048)
            except TimeoutError:
                continue
            except OSError:
                return
            try:
                code, data = P.decode_request(packet)
            except P.ProtocolError as e:
                self.log(f"fake DCA1000: ignored a packet from {src[0]}:{src[1]}: {e}")
                continue
            self.commands.append(code)
            self.log(f"fake DCA1000: {P.command_name(code)} from {src[0]}:{src[1]}")
            if self.silent:
                continue
            status = self.fail.get(code, 0)
            if code == P.CONFIG_FPGA_GEN and status == 0:
                try:
                    P.FpgaConfig.decode(data)
                except P.ProtocolError:
                    status = 1
            if code == P.CONFIG_PACKET_DATA and status == 0:
                try:
                    P.PacketConfig.decode(data)
                except P.ProtocolError:
                    status = 1
            if code == P.READ_FPGA_VERSION:
                status = 2 | (8 << 7)  # "2.8", as the real board in the pcap
            if code == P.RECORD_START and status == 0:
                self._start_stream(self.data_host or src[0])
            if code == P.RECORD_STOP:
                self._stream_stop.set()
                if self._stream is not None:
                    self._stream.join(5)
                self.stopped.set()
            try:
                self.sock.sendto(P.encode_response(code, status), src)
            except OSError:
                pass

    def _start_stream(self, host: str) -> None:
        if self._stream is not None and self._stream.is_alive():
            return
        self._stream_stop.clear()
        self.stream_done.clear()
        self._stream = threading.Thread(
            target=self._send_all, args=((host, self.data_port),), name="fake-dca1000-data"
        )
        self._stream.daemon = True
        self._stream.start()

    def _send_all(self, dest) -> None:
        t0 = time.perf_counter()
        try:
            for t, payload in self._iter_packets():
                if self._stream_stop.is_set():
                    break
                due = t0 + t / self.speed
                wait = due - time.perf_counter()
                if wait > 0.001:
                    time.sleep(wait)
                try:
                    self.data_sock.sendto(payload, dest)
                except OSError as e:
                    self.log(f"fake DCA1000: data send failed: {e}")
                    break
                self.sent_packets += 1
        finally:
            self.stream_done.set()


# -- mmWave demo over UART ----------------------------------------------------------------------
def close_fds(*fds: int) -> None:
    """Closes each file descriptor, ignoring one already closed."""
    for fd in fds:
        try:
            os.close(fd)
        except OSError:
            pass


def open_pty() -> tuple[int, str, int]:
    """A raw pseudo-terminal: (master fd, slave path, slave fd)."""
    import pty
    import tty

    master, slave = pty.openpty()
    tty.setraw(slave)
    path = os.ttyname(slave)
    # The slave stays open here so the master never sees EIO while the client reconnects.
    return master, path, slave


class FakeRadarCli:
    """Answers mmWave demo CLI commands on a pty master fd, in a thread."""

    PROMPT = b"mmwDemo:/>"

    def __init__(self, fail_line: int | None = None, on_command=None):
        self.master, self.path, self._slave = open_pty()
        self.fail_line = fail_line  # 1-based index of the command that gets an Error
        self.on_command = on_command
        self.commands: list[str] = []
        self._quit = threading.Event()
        self._thread = threading.Thread(target=self._serve, name="fake-cli", daemon=True)

    def start(self):
        self._thread.start()
        return self

    def close(self):
        self._quit.set()
        self._thread.join(2)
        close_fds(self.master, self._slave)

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.close()

    def _serve(self) -> None:
        import select

        buf = b""
        while not self._quit.is_set():
            r, _, _ = select.select([self.master], [], [], 0.05)
            if not r:
                continue
            try:
                chunk = os.read(self.master, 1024)
            except OSError:
                return
            buf += chunk
            while b"\n" in buf:
                line, _, buf = buf.partition(b"\n")
                cmd = line.decode("ascii", errors="replace").strip()
                if not cmd:
                    continue
                self.commands.append(cmd)
                reply = cmd.encode() + b"\r\n"
                if self.fail_line is not None and len(self.commands) == self.fail_line:
                    reply += b"Error -1\r\n"
                else:
                    reply += b"Done\r\n"
                    if self.on_command is not None:
                        self.on_command(cmd)
                reply += self.PROMPT
                os.write(self.master, reply)


def split_tlv_frames(data: bytes) -> list[bytes]:
    """A TLV log cut at every magic word (the bytes before the first one kept in front)."""
    from ..io.ti_tlv import MAGIC

    cuts = []
    i = data.find(MAGIC)
    while i >= 0:
        cuts.append(i)
        i = data.find(MAGIC, i + 1)
    if not cuts:
        return [data] if data else []
    cuts[0] = 0
    cuts.append(len(data))
    return [data[a:b] for a, b in zip(cuts, cuts[1:], strict=False) if b > a]


class FakeMmwaveDemo:
    """CLI pty + data pty: streams ``tlv_log`` on the data pty after ``sensorStart``, one
    magic-word-delimited chunk every ``frame_period_s / speed``."""

    def __init__(self, tlv_log: bytes, frame_period_s: float, speed: float = 1.0, fail_line=None):
        self.chunks = split_tlv_frames(tlv_log)
        self.period = float(frame_period_s) / float(speed)
        self.data_master, self.data_path, self._data_slave = open_pty()
        self.cli = FakeRadarCli(fail_line=fail_line, on_command=self._on_command)
        self.cli_path = self.cli.path
        self.stream_done = threading.Event()
        self._stop = threading.Event()
        self._stream: threading.Thread | None = None

    def _on_command(self, cmd: str) -> None:
        word = cmd.split()[0]
        if word == "sensorStart" and self._stream is None:
            self._stop.clear()
            self._stream = threading.Thread(target=self._send, name="fake-uart", daemon=True)
            self._stream.start()
        elif word == "sensorStop" and self._stream is not None:  # a .cfg starts with one
            self._stop.set()

    def _send(self) -> None:
        t0 = time.perf_counter()
        try:
            for k, chunk in enumerate(self.chunks):
                if self._stop.is_set():
                    break
                wait = t0 + k * self.period - time.perf_counter()
                if wait > 0:
                    time.sleep(wait)
                os.write(self.data_master, chunk)
        except OSError:
            pass
        finally:
            self.stream_done.set()

    def start(self):
        self.cli.start()
        return self

    def close(self):
        self._stop.set()
        if self._stream is not None:
            self._stream.join(2)
        self.cli.close()
        close_fds(self.data_master, self._data_slave)

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.close()
