"""The generated parameter table of docs/parameters.md matches the defaults of the code."""

from __future__ import annotations

import subprocess
import sys

from conftest import REPO


def test_parameter_table_is_current():
    r = subprocess.run(
        [sys.executable, str(REPO / "tools" / "gen_readme_params.py"), "--check"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0, r.stdout + r.stderr
