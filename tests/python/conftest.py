"""Shared fixtures. Tests that need ../shared skip cleanly when it is absent."""

from __future__ import annotations

import os
import pathlib
import signal

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
# ../shared beside the checkout; FMCWTRACK_SHARED points elsewhere (e.g. from a git worktree).
SHARED = pathlib.Path(os.environ.get("FMCWTRACK_SHARED", REPO.parent / "shared"))
REAL_DATA = SHARED / "data" / "real"

# Several tests stop their child processes with SIGINT (Ctrl-C). A test run started as a
# background job of a non-interactive shell inherits SIGINT ignored, and so would every child
# (a Python child then never sees KeyboardInterrupt): catch it here, so that exec gives the
# children the default action again.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture
def radar():
    import fmcwtrack

    return fmcwtrack.RadarConfig.default()


@pytest.fixture
def real_data():
    """The folder of real TI recordings, or a skip when ../shared is not there."""
    if not REAL_DATA.is_dir():
        pytest.skip("../shared/data/real is absent")
    return REAL_DATA


@pytest.fixture
def rng():
    import numpy as np

    return np.random.default_rng(12345)
