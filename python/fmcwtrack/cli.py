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
from .commands._progress import add_quiet_option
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


def _plain(text):
    """Help text without the reST/Markdown code marks of the docstrings it comes from."""
    return text.replace("``", "").replace("`", "") if isinstance(text, str) else text


def _finish(parser: argparse.ArgumentParser) -> None:
    """Plain help texts everywhere, and --quiet on every leaf command (``plot rd``, ``track``)."""
    parser.description = _plain(parser.description)
    subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    for action in parser._actions:
        action.help = _plain(action.help)
    for sub in subs:
        for choice in sub._choices_actions:
            choice.help = _plain(choice.help)
        for child in sub.choices.values():
            _finish(child)
    if not subs and "--quiet" not in parser._option_string_actions:
        add_quiet_option(parser)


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
        _finish(p)
        p.set_defaults(_run=mod.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    try:  # Ctrl-C while the commands load (a slow start) is an interruption, not a traceback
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
