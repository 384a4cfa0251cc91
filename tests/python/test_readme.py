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


def test_every_parameter_is_documented_in_its_cpp_header():
    # Every key of [detect], [cluster], [track] and [ego] is a C++ member of the same name with
    # its one-line comment in cpp/include/fmcwtrack/<area>/ (the table's meaning column).
    r = subprocess.run(
        [sys.executable, str(REPO / "tools" / "gen_readme_params.py"), "--missing"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0, "no header comment for:\n" + r.stdout + r.stderr
