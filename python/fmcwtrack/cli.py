"""The ``fmcwtrack`` command line. Each subcommand lives in ``fmcwtrack/commands/<name>.py`` and
defines ``NAME``, ``HELP``, ``add_arguments(parser)`` and ``run(args) -> int``.

A user error prints one line, ``fmcwtrack: error: ...``, on stderr and exits with code 2.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys

from . import commands as _commands_pkg
from .errors import USER_ERRORS


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # argparse's usage errors: one line, exit 2
        sys.stderr.write(f"fmcwtrack: error: {message}\n")
        raise SystemExit(2)


def _load_commands():
    mods = []
    for info in pkgutil.iter_modules(_commands_pkg.__path__):
        if info.name.startswith("_"):
            continue
        mods.append(importlib.import_module(f"{_commands_pkg.__name__}.{info.name}"))
    mods.sort(key=lambda m: getattr(m, "ORDER", 100))
    return mods


def build_parser() -> argparse.ArgumentParser:
    from . import __version__

    parser = _Parser(
        prog="fmcwtrack",
        description="FMCW radar perception: raw ADC captures to tracked moving targets.",
    )
    parser.add_argument("--version", action="version", version=f"fmcwtrack {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for mod in _load_commands():
        p = sub.add_parser(
            mod.NAME, help=mod.HELP, description=getattr(mod, "DESCRIPTION", mod.HELP)
        )
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    try:  # Ctrl-C while the commands are imported is an interruption too
        parser = build_parser()
        args = parser.parse_args(argv)
    except KeyboardInterrupt:
        sys.stderr.write("fmcwtrack: interrupted\n")
        return 130
    if getattr(args, "_run", None) is None:
        parser.print_help()
        return 2
    try:
        return int(args._run(args) or 0)
    except USER_ERRORS as e:
        msg = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        if isinstance(e, OSError) and e.filename and str(e.filename) not in msg:
            msg = f"{e.filename}: {msg}"
        sys.stderr.write(f"fmcwtrack: error: {msg}\n")
        return 2
    except KeyboardInterrupt:
        sys.stderr.write("fmcwtrack: interrupted\n")
        return 130


if __name__ == "__main__":
    sys.exit(main())
