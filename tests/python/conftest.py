"""Shared fixtures. Tests that need ../shared skip cleanly when it is absent."""

from __future__ import annotations

import os
import pathlib

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
# ../shared beside the checkout; FMCWTRACK_SHARED points elsewhere (e.g. from a git worktree).
SHARED = pathlib.Path(os.environ.get("FMCWTRACK_SHARED", REPO.parent / "shared"))
REAL_DATA = SHARED / "data" / "real"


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
