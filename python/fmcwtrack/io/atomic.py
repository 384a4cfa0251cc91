"""Atomic output: write to a temp file beside the target, then rename over it.

The temp file is ``.<random>.tmp`` in the target's folder. It is removed on any error and on
KeyboardInterrupt (SIGINT), so an interrupted or failed write leaves either the previous file
or nothing, never a half-written one. A target that exists and is not a regular file (a
device such as ``/dev/stdout`` or ``/dev/full``, a FIFO) is written directly: renaming over a
device would replace it. Errors are OSErrors naming ``path`` (never the temp file).

While ``protect_inputs(paths)`` is active (the CLI sets it to a command's inputs), replacing
one of those files, by its own name, a symlink or a hard link, is an error naming both paths.
"""

from __future__ import annotations

import contextlib
import errno
import os
import stat
import tempfile

_PROTECTED: list[tuple[str, os.stat_result]] = []


@contextlib.contextmanager
def protect_inputs(inputs):
    """``atomic_write`` refuses to replace any of ``inputs`` ((path, os.stat_result) pairs, or
    paths) inside the block."""
    pairs = []
    for item in inputs:
        if isinstance(item, tuple):
            pairs.append(item)
        else:
            with contextlib.suppress(OSError):
                pairs.append((os.fspath(item), os.stat(item)))
    _PROTECTED.extend(pairs)
    try:
        yield
    finally:
        for pair in pairs:
            _PROTECTED.remove(pair)


def _refuse_input(path: str, st) -> None:
    if st is None:
        return
    for name, ist in _PROTECTED:
        if (st.st_dev, st.st_ino) == (ist.st_dev, ist.st_ino):
            from ..errors import FmcwtrackError

            raise FmcwtrackError(
                f"output {path} is the same file as input {name}: refusing to overwrite an input"
            )


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _named(e: OSError, path: str) -> OSError:
    """The same error, naming the output ``path`` (not the temp file, or nothing at all)."""
    if e.filename is None or os.path.basename(str(e.filename)).endswith(".tmp"):
        return type(e)(e.errno, e.strerror, path)
    return e


@contextlib.contextmanager
def atomic_write(path: str | os.PathLike, mode: str = "w", **kwargs):
    """Yields a file object; on success the file replaces ``path``, on error nothing is left."""
    path = os.fspath(path)
    try:
        st = os.stat(path)
    except OSError:
        st = None
    _refuse_input(path, st)
    if st is not None and stat.S_ISDIR(st.st_mode):
        raise IsADirectoryError(errno.EISDIR, "is a directory, expected an output file", path)
    if st is not None and not stat.S_ISREG(st.st_mode):
        try:
            with open(path, mode, **kwargs) as f:  # a device or FIFO: cannot be replaced
                yield f
        except OSError as e:
            raise _named(e, path) from None
        return
    directory = os.path.dirname(os.path.abspath(path))
    tmp = None
    try:
        fd, tmp = tempfile.mkstemp(prefix=".", suffix=".tmp", dir=directory)
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the usual permissions
        with os.fdopen(fd, mode, **kwargs) as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
        tmp = None
    except OSError as e:
        raise _named(e, path) from None
    finally:
        if tmp is not None:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
