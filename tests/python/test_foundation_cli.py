"""The command line: --help everywhere, one-line user errors with exit code 2."""

from __future__ import annotations

import subprocess
import sys

import pytest

from fmcwtrack.cli import build_parser, main


def run_cli(*args):
    return subprocess.run(
        [sys.executable, "-m", "fmcwtrack", *args], capture_output=True, text=True, timeout=120
    )


def test_help_lists_subcommands():
    r = run_cli("--help")
    assert r.returncode == 0 and "demo" in r.stdout and "info" in r.stdout


def test_every_subcommand_has_help():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    for name in sub.choices:
        with pytest.raises(SystemExit) as e:
            main([name, "--help"])
        assert e.value.code == 0


def test_user_error_is_one_line_exit_2(tmp_path):
    r = run_cli("info", "--cfg", str(tmp_path / "missing.cfg"))
    assert r.returncode == 2
    assert r.stderr.startswith("fmcwtrack: error: ") and r.stderr.count("\n") == 1
    assert "Traceback" not in r.stderr


def test_bad_cfg_error_names_line_and_field(tmp_path):
    p = tmp_path / "bad.cfg"
    p.write_text("channelCfg 15 3 0\nadcCfg 2 9\n")
    r = run_cli("info", "--cfg", str(p))
    assert r.returncode == 2 and f"{p}:2: adcCfg.adcOutputFmt" in r.stderr


def test_unknown_option_exit_2():
    r = run_cli("info", "--bogus")
    assert r.returncode == 2 and r.stderr.startswith("fmcwtrack: error: ")
