"""Set-up on a stock Debian 12: tools/setup makes and uses the project's .venv and never installs
into the interpreter it was given; Debian's python3-venv is installed when that interpreter has no
venv; clang-format is the lint step's, not set-up's; the README's two commands are the ones CI
runs. tools/setup runs here against stub commands (dpkg, apt-get, python3) that log their calls."""

from __future__ import annotations

import os
import re
import shutil
import stat
import subprocess

from conftest import REPO

_STUB_PY = r"""#!/usr/bin/env bash
echo "$0 $*" >> "$LOG"
case "$*" in
  *"import ensurepip"*) [ -n "${NO_ENSUREPIP:-}" ] && exit 1; exit 0 ;;
  "-m venv .venv")
    mkdir -p .venv/bin
    cp "$0" .venv/bin/python
    exit 0 ;;
  *"print(sys.executable"*) echo "/stub/python3 3.11.2" ;;
  *"import fmcwtrack"*) echo "0.0 fftw" ;;
esac
exit 0
"""


def _stub(path, body):
    path.write_text(body)
    path.chmod(path.stat().st_mode | stat.S_IEXEC)


def _run_setup(tmp_path, missing_debs=(), no_ensurepip=False):
    (tmp_path / "tools").mkdir()
    shutil.copy(REPO / "tools" / "setup", tmp_path / "tools" / "setup")
    bin_dir = tmp_path / "stubbin"
    bin_dir.mkdir()
    log = tmp_path / "calls.log"
    _stub(bin_dir / "python3", _STUB_PY)
    missing = " ".join(missing_debs)
    _stub(
        bin_dir / "dpkg",
        f'#!/usr/bin/env bash\necho "dpkg $*" >> "$LOG"\nfor m in {missing}; do '
        '[ "$2" = "$m" ] && exit 1; done\nexit 0\n',
    )
    _stub(bin_dir / "apt-get", '#!/usr/bin/env bash\necho "apt-get $*" >> "$LOG"\n')
    _stub(bin_dir / "sudo", '#!/usr/bin/env bash\n"$@"\n')
    env = {
        "PATH": f"{bin_dir}:/usr/bin:/bin",
        "HOME": str(tmp_path),
        "LOG": str(log),
    }
    if no_ensurepip:
        env["NO_ENSUREPIP"] = "1"
    r = subprocess.run(
        ["bash", str(tmp_path / "tools" / "setup")],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
    )
    calls = log.read_text().splitlines() if log.exists() else []
    return r, calls


def test_setup_installs_into_the_project_venv_only(tmp_path):
    r, calls = _run_setup(tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    base = [c for c in calls if c.startswith(str(tmp_path / "stubbin" / "python3"))]
    venv = [c for c in calls if c.startswith(".venv/bin/python")]
    # The given interpreter only makes the venv (and is asked whether it can).
    assert any(c.endswith("-m venv .venv") for c in base)
    assert not any("-m pip" in c for c in base), base
    # pip runs in the venv: the build requirements, then the package with its extras.
    pips = [c for c in venv if "-m pip install" in c]
    assert len(pips) == 2 and "scikit-build-core" in pips[0] and ".[test,plot]" in pips[1]
    assert "--no-build-isolation" in pips[1]
    assert "clang-format" not in " ".join(calls)
    # It says what it is doing.
    assert "creating the virtual environment .venv" in r.stdout
    assert "building the C++ core" in r.stdout
    # A second run reuses the venv.
    r2, calls2 = _run_setup_again(tmp_path)
    assert r2.returncode == 0 and not any(c.endswith("-m venv .venv") for c in calls2)


def _run_setup_again(tmp_path):
    log = tmp_path / "calls.log"
    log.unlink()
    env = {"PATH": f"{tmp_path / 'stubbin'}:/usr/bin:/bin", "HOME": str(tmp_path), "LOG": str(log)}
    r = subprocess.run(
        ["bash", "tools/setup"], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=60
    )
    return r, log.read_text().splitlines()


def test_setup_installs_python3_venv_when_the_interpreter_has_no_venv(tmp_path):
    r, calls = _run_setup(tmp_path, missing_debs=("python3-venv",), no_ensurepip=True)
    assert r.returncode == 0, r.stdout + r.stderr
    installs = [c for c in calls if c.startswith("apt-get") and " install " in c]
    assert len(installs) == 1 and "python3-venv" in installs[0].split()
    assert "clang-format" not in installs[0]


def test_setup_rejects_an_unknown_option(tmp_path):
    (tmp_path / "tools").mkdir()
    shutil.copy(REPO / "tools" / "setup", tmp_path / "tools" / "setup")
    r = subprocess.run(
        ["bash", "tools/setup", "--frobnicate"], cwd=tmp_path, capture_output=True, text=True
    )
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "--frobnicate" in r.stderr


def test_readme_quick_start_is_two_commands_and_ci_runs_the_second():
    readme = (REPO / "README.md").read_text()
    block = readme.split("## Quick start", 1)[1].split("```sh\n", 1)[1].split("```", 1)[0]
    commands = [line for line in block.splitlines() if line.strip()]
    assert commands == ["./tools/setup && .venv/bin/fmcwtrack demo", "./tools/test"]
    ci = (REPO / ".ci" / "run").read_text()
    assert re.search(r"^step tests \./tools/test$", ci, re.M)


def test_scripts_run_python_from_the_venv():
    # Every Python call of the test, CI and build scripts goes through the project's venv.
    for name in ("tools/test", ".ci/run", "tools/cross"):
        for n, line in enumerate((REPO / name).read_text().splitlines(), 1):
            code = line.split("#", 1)[0]
            assert not re.search(r"(^|[\s;(])python3(\s|$)", code), f"{name}:{n}: {line}"
    assert ".venv/" in (REPO / ".gitignore").read_text().splitlines()
    # clang-format is installed by the lint step only.
    assert "clang-format" not in (REPO / "tools" / "setup").read_text()
    assert "apt-get install" in (REPO / ".ci" / "run").read_text().replace("\\\n", "")
    assert os.access(REPO / "tools" / "setup", os.X_OK)
