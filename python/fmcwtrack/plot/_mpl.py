"""Lazy matplotlib import with the non-interactive Agg backend, and atomic figure saving."""

from __future__ import annotations

import os

from ..errors import FmcwtrackError
from ..io.atomic import atomic_write


def pyplot():
    try:
        import matplotlib
    except ImportError:
        raise FmcwtrackError("plotting needs matplotlib: pip install 'fmcwtrack[plot]'") from None
    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def save(fig, path: str | os.PathLike, dpi: int = 110) -> str:
    plt = pyplot()
    path = os.fspath(path)
    try:
        with atomic_write(path, "wb") as f:
            fig.savefig(f, format="png", dpi=dpi, bbox_inches="tight")
    finally:
        plt.close(fig)
    return path
