"""The ``fmcwtrack`` command line. Each subcommand lives in ``fmcwtrack/commands/<name>.py`` and
defines ``NAME``, ``HELP``, ``add_arguments(parser)`` and ``run(args) -> int``.

A user error prints one line, ``fmcwtrack: error: ...``, on stderr and exits with code 2.
"""

from __future__ import annotations

import argparse
import importlib
import math
import pkgutil
import sys

from . import commands as _commands_pkg
from .commands._progress import add_quiet_option
from .errors import USER_ERRORS


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # argparse's usage errors: one line, exit 2
        sys.stderr.write(f"fmcwtrack: error: {message}\n")
        raise SystemExit(2)


#: Largest magnitude of an integer option: exact in a float64 and far from int64 overflow.
INT_LIMIT = 2**53
#: Largest magnitude of a float option: no option is meaningful beyond it (metres, seconds,
#: hertz), and squares and products of it stay finite.
FLOAT_LIMIT = 1e15


def finite_float(text: str) -> float:
    """argparse type of every float option: a finite number."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
    if abs(value) > FLOAT_LIMIT:
        raise argparse.ArgumentTypeError(f"out of range (|value| <= 1e15), got {text!r}")
    return value


def bounded_int(text: str) -> int:
    """argparse type of every integer option: an integer of magnitude <= 2**53."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text[:40]!r}") from None
    if abs(value) > INT_LIMIT:
        raise argparse.ArgumentTypeError(f"out of range (|value| <= 2**53), got {text[:40]}")
    return value


def _check_numbers(parser: argparse.ArgumentParser) -> None:
    """Every int / float option of ``parser`` and its sub-parsers gets the checked type."""
    for action in parser._actions:
        if action.type is float:
            action.type = finite_float
        elif action.type is int:
            action.type = bounded_int
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                _check_numbers(sub)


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
        _check_numbers(p)
        _finish(p)
        p.set_defaults(
            _run=mod.run,
            _validate=getattr(mod, "validate", None),
            _outputs=getattr(mod, "OUTPUTS", ("output",)),
            _output_dirs=getattr(mod, "OUTPUT_DIRS", ()),
            _output_names=getattr(mod, "OUTPUT_NAMES", ()),
        )
    return parser


def main(argv: list[str] | None = None, parser: argparse.ArgumentParser | None = None) -> int:
    """Runs one command line; ``parser`` (from ``build_parser``) may be reused across calls."""
    try:
        return _main(argv, parser)
    except KeyboardInterrupt:  # anywhere, building the parser included
        sys.stderr.write("fmcwtrack: interrupted\n")
        return 130


def _main(argv: list[str] | None, parser: argparse.ArgumentParser | None = None) -> int:
    parser = parser if parser is not None else build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "_run", None) is None:
        parser.print_help()
        return 2
    from .commands._paths import checked_paths

    try:
        if args._validate is not None:
            args._validate(args)
        with checked_paths(args, args._outputs, args._output_dirs, args._output_names):
            return int(args._run(args) or 0)
    except USER_ERRORS as e:
        msg = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        if isinstance(e, OSError) and e.filename and str(e.filename) not in msg:
            msg = f"{e.filename}: {msg}"
        sys.stderr.write(f"fmcwtrack: error: {msg}\n")
        return 2


if __name__ == "__main__":
    sys.exit(main())
