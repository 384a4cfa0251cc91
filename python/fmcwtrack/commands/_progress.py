"""Progress of long commands on a terminal: tqdm bars and short status lines on stderr.

Shown only when stderr is a terminal and ``--quiet`` is not given (every command has it): a
pipe, a log file or CI sees nothing extra. Results and errors are printed as before.
"""

from __future__ import annotations

import contextlib
import os
import sys
import time


def add_quiet_option(p) -> None:
    p.add_argument(
        "-q",
        "--quiet",
        action="store_true",
        help="no progress bars or status lines on stderr (results, warnings and errors still print)",
    )


def enabled(args=None) -> bool:
    """Whether progress is shown: stderr is a terminal and not --quiet."""
    if args is not None and getattr(args, "quiet", False):
        return False
    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):  # replaced or closed stream
        return False


def bar(args, iterable=None, total=None, desc=None, unit="frame", leave=False):
    """A tqdm bar on stderr, disabled unless :func:`enabled`."""
    from tqdm import tqdm

    return tqdm(
        iterable,
        total=total,
        desc=desc,
        unit=unit,
        file=sys.stderr,
        leave=leave,
        dynamic_ncols=True,
        disable=not enabled(args),
    )


def size_text(path) -> str:
    """'52.3 MB' (the file's size), or '' when it cannot be read."""
    try:
        n = os.path.getsize(path)
    except OSError:
        return ""
    for unit in ("B", "kB", "MB", "GB"):
        if n < 1000 or unit == "GB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1000.0
    return ""


#: Files at least this big get a "reading ..." status line (below: well under a second).
BIG_FILE_BYTES = 5_000_000


def is_big(path) -> bool:
    try:
        return os.path.getsize(path) >= BIG_FILE_BYTES
    except OSError:
        return False


@contextlib.contextmanager
def status(args, message: str, when: bool = True):
    """``message ...`` on stderr while the block runs, completed by its duration: for steps
    without a natural count (reading or writing a large file). Nothing unless ``when`` and
    :func:`enabled`."""
    if not (when and enabled(args)):
        yield
        return
    sys.stderr.write(f"{message} ...")
    sys.stderr.flush()
    t0 = time.perf_counter()
    ok = False
    try:
        yield
        ok = True
    finally:
        sys.stderr.write(f" {time.perf_counter() - t0:.1f} s\n" if ok else "\n")
        sys.stderr.flush()
