"""The paths of a command line: which arguments are inputs, which are outputs, checked once.

Every command declares the argument names (``args`` attributes) that are output files
(``OUTPUTS``, default ``("output",)``), output folders (``OUTPUT_DIRS``) and the file names it
writes into such a folder (``OUTPUT_NAMES``). Every other argument naming an existing file is an
input. Before the command runs:

- an output that is the same file as an input (same path, a symlink or a hard link to it) is an
  error naming both;
- an output file's folder must exist and be writable, an output folder (or its nearest existing
  parent) must be a writable folder, so that a long run does not fail at its end.

While it runs, ``fmcwtrack.io.atomic.atomic_write`` refuses to replace any of the inputs as well
(a file a command writes under a name it did not declare).
"""

from __future__ import annotations

import contextlib
import errno
import os
import stat
import tempfile

from ..errors import FmcwtrackError
from ..io.atomic import protect_inputs


def _values(value):
    if isinstance(value, (str, os.PathLike)):
        return [os.fspath(value)]
    if isinstance(value, (list, tuple)):
        return [os.fspath(v) for v in value if isinstance(v, (str, os.PathLike))]
    return []


def _stat(path):
    try:
        return os.stat(path)
    except (OSError, ValueError):
        return None


def inputs_of(args, outputs, output_dirs) -> list[tuple[str, os.stat_result]]:
    """(path, stat) of every argument that names an existing regular file and is no output."""
    out = []
    for name, value in sorted(vars(args).items()):
        if name.startswith("_") or name in outputs or name in output_dirs:
            continue
        for path in _values(value):
            st = _stat(path)
            if st is not None and stat.S_ISREG(st.st_mode):
                out.append((path, st))
    return out


def _same(st, inputs):
    for path, ist in inputs:
        if (st.st_dev, st.st_ino) == (ist.st_dev, ist.st_ino):
            return path
    return None


def _probe(directory: str, name: str) -> None:
    """Creates and removes a temp file in ``directory``; an OSError names ``name``."""
    try:
        fd, tmp = tempfile.mkstemp(prefix=".", suffix=".tmp", dir=directory)
    except OSError as e:
        raise type(e)(e.errno, e.strerror, name) from None
    os.close(fd)
    with contextlib.suppress(OSError):
        os.unlink(tmp)


def check_output_file(path: str, inputs=()) -> None:
    """``path`` can be written as an output and is none of ``inputs``."""
    st = _stat(path)
    if st is not None:
        same = _same(st, inputs)
        if same is not None:
            raise FmcwtrackError(_same_message(path, same))
        if stat.S_ISDIR(st.st_mode):
            raise IsADirectoryError(errno.EISDIR, "is a directory, expected an output file", path)
        if not stat.S_ISREG(st.st_mode):
            return  # a device or FIFO: written directly
    directory = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(directory):
        raise FileNotFoundError(errno.ENOENT, f"folder {directory} does not exist", path)
    _probe(directory, path)


def check_output_dir(path: str, inputs=(), names=()) -> None:
    """``path`` is (or can be made) a writable folder, and writing ``names`` into it replaces
    none of ``inputs``."""
    st = _stat(path)
    if st is not None and not stat.S_ISDIR(st.st_mode):
        raise FmcwtrackError(f"{path}: exists and is not a folder")
    if st is not None:
        for name in names:
            target = _stat(os.path.join(path, name))
            if target is not None and (same := _same(target, inputs)) is not None:
                raise FmcwtrackError(_same_message(os.path.join(path, name), same))
        _probe(path, path)
        return
    parent = os.path.dirname(os.path.abspath(path))
    while not os.path.exists(parent):
        parent = os.path.dirname(parent)
    if not os.path.isdir(parent):
        raise FmcwtrackError(f"{path}: {parent} exists and is not a folder")
    _probe(parent, path)


def _same_message(output: str, input_path: str) -> str:
    how = "" if os.path.abspath(output) == os.path.abspath(input_path) else " (a link to it)"
    return (
        f"output {output} is the same file as input {input_path}{how}: "
        "refusing to overwrite an input"
    )


@contextlib.contextmanager
def checked_paths(args, outputs=("output",), output_dirs=(), output_names=()):
    """Checks the outputs of ``args`` up front, then protects its inputs while the body runs."""
    inputs = inputs_of(args, outputs, output_dirs)
    for name in outputs:
        for path in _values(getattr(args, name, None)):
            check_output_file(path, inputs)
    for name in output_dirs:
        for path in _values(getattr(args, name, None)):
            check_output_dir(path, inputs, output_names)
    with protect_inputs(inputs):
        yield
