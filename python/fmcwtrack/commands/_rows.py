"""The ``--skip-bad-rows`` option shared by the commands that read CSVs."""

from __future__ import annotations

import sys


def add_skip_option(p) -> None:
    p.add_argument(
        "--skip-bad-rows",
        action="store_true",
        help="skip CSV rows with a bad value (reported on stderr) instead of stopping",
    )


def read(reader, path, args):
    """``reader(path)``; with --skip-bad-rows, skips bad rows and reports how many on stderr.
    A large file gets a "reading ..." status line on a terminal (see _progress)."""
    from . import _progress as progress

    message = f"reading {path} ({progress.size_text(path)})"
    with progress.status(args, message, when=progress.is_big(path)):
        if not getattr(args, "skip_bad_rows", False):
            return reader(path)
        arr, skipped = reader(path, skip_bad_rows=True)
    if skipped.count:
        sys.stderr.write(
            f"fmcwtrack: warning: {path}: skipped {skipped.count} bad row"
            f"{'s' if skipped.count != 1 else ''} (first: {skipped.first.removeprefix(f'{path}: ')})\n"
        )
    return arr
