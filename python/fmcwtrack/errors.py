"""The exception for user errors (bad files, bad parameters): the CLI prints it as one line."""

from __future__ import annotations

from ._core import StatusError


class FmcwtrackError(ValueError):
    """Bad input from the user: the message names the file, line, row, column or field."""


#: Every exception type the CLI reports as a one-line user error.
USER_ERRORS: tuple[type[BaseException], ...] = (FmcwtrackError, StatusError, OSError)
