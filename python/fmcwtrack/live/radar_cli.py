"""The mmWave SDK demo's CLI over its UART: send a ``.cfg`` line by line, check each ``Done``.

The demo echoes each command, then answers ``Done`` or a line starting with ``Error`` (or
``... is not recognized as a CLI command``), then prints its prompt (``mmwDemo:/>``). A line
that gets an error, or no answer within ``timeout_s``, stops the start-up with a one-line
``FmcwtrackError`` naming the file and line number. Comment lines (``%``) and blank lines are not
sent. Serial ports are opened with pyserial (TI's defaults: CLI 115200 baud, data 921600 baud).
"""

from __future__ import annotations

import os
import time

from ..errors import FmcwtrackError

CLI_BAUD = 115200
DATA_BAUD = 921600
START_COMMANDS = ("sensorStart",)
STOP_COMMAND = "sensorStop"


def open_serial(port: str, baud: int, timeout_s: float = 0.05):
    try:
        import serial
    except ImportError:
        raise FmcwtrackError(
            "pyserial is not installed: python3 -m pip install 'fmcwtrack[live]' (or pyserial)"
        ) from None
    try:
        return serial.Serial(port, baudrate=baud, timeout=timeout_s)
    except (serial.SerialException, OSError, ValueError) as e:
        msg = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise FmcwtrackError(f"{port}: cannot open serial port: {msg}") from None


def cfg_commands(text: str) -> list[tuple[int, str]]:
    """(line number, command) of every line to send."""
    out = []
    for n, line in enumerate(text.splitlines(), 1):
        s = line.strip()
        if not s or s.startswith("%"):
            continue
        out.append((n, s))
    return out


class RadarCli:
    """Sends commands to an opened serial port (anything with ``write``/``read``)."""

    def __init__(self, port, name: str = "radar CLI", timeout_s: float = 2.0):
        self.port = port
        self.name = name
        self.timeout_s = float(timeout_s)
        self.log: list[str] = []
        self._buf = b""

    def _readline(self, deadline: float) -> str | None:
        while b"\n" not in self._buf:
            if time.monotonic() > deadline:
                return None
            chunk = self.port.read(256)
            if chunk:
                self._buf += chunk
        line, _, self._buf = self._buf.partition(b"\n")
        return line.decode("ascii", errors="replace").strip()

    def send(self, command: str, where: str) -> None:
        """Sends one command and waits for ``Done``; ``where`` names the source line."""
        self.port.write((command + "\n").encode("ascii"))
        if hasattr(self.port, "flush"):
            self.port.flush()
        deadline = time.monotonic() + self.timeout_s
        while True:
            line = self._readline(deadline)
            if line is None:
                raise FmcwtrackError(
                    f"{where}: {self.name} did not answer '{command}' within {self.timeout_s:g} s "
                    "(is the radar powered, flashed with the mmWave demo, and is this its CLI "
                    "port?)"
                )
            self.log.append(line)
            text = line.replace("mmwDemo:/>", "").strip()
            if text == "Done":
                return
            if text.startswith("Error") or "not recognized" in text:
                raise FmcwtrackError(f"{where}: {self.name} answered '{text}' to '{command}'")

    def send_cfg(self, text: str, source: str, skip_start: bool = False) -> list[str]:
        """Sends every command of a ``.cfg``; with ``skip_start`` the ``sensorStart`` lines are
        held back and returned, to be sent with ``start()`` once the data path is ready."""
        held = []
        for n, cmd in cfg_commands(text):
            if skip_start and cmd.split()[0] in START_COMMANDS:
                held.append(cmd)
                continue
            self.send(cmd, f"{source}: line {n}")
        return held

    def start(self, commands=("sensorStart",), source: str = "<cfg>") -> None:
        for cmd in commands:
            self.send(cmd, source)

    def stop(self) -> None:
        self.send(STOP_COMMAND, self.name)


def read_cfg_text(path: str | os.PathLike) -> str:
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            return f.read()
    except OSError as e:
        raise FmcwtrackError(f"{path}: cannot read config: {e.strerror or e}") from None
