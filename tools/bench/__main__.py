"""tools/bench: runs every tools/bench/bench_*.py, prints one table, writes JSON, and can
regenerate the benchmark table of docs/bench.md.

    python3 tools/bench [--quick] [--json OUT] [--update-readme] [NAME ...]

It re-runs itself with the project's .venv/bin/python when tools/setup has made one. Each
script runs in its own process, single-threaded. Timings are never asserted: a row that misses
its goal says so in the table.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import subprocess
import sys
import tempfile

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parents[1]
VENV = REPO / ".venv"
# Run in the project's virtual environment (tools/setup) when there is one, whichever python3
# started us; the scripts inherit it through sys.executable.
if (VENV / "bin" / "python").exists() and pathlib.Path(sys.prefix).resolve() != VENV.resolve():
    os.execv(str(VENV / "bin" / "python"), [str(VENV / "bin" / "python"), str(HERE), *sys.argv[1:]])
sys.path.insert(0, str(HERE))

from _common import environment, table  # noqa: E402

START, END = "<!-- bench:start -->", "<!-- bench:end -->"


def main() -> int:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument(
        "--quick", action="store_true", help="small inputs, few repeats (CI smoke, <= 2 min)"
    )
    p.add_argument("--json", metavar="OUT", help="write all rows and the environment as JSON")
    p.add_argument(
        "--update-readme", action="store_true", help="rewrite the benchmark table in docs/bench.md"
    )
    p.add_argument("names", nargs="*", help="only these scripts (e.g. detect cluster)")
    args = p.parse_args()

    scripts = sorted(HERE.glob("bench_*.py"))
    if args.names:
        scripts = [s for s in scripts if s.stem.removeprefix("bench_") in args.names]
    rows, failures = [], []
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
    with tempfile.TemporaryDirectory() as tmp:
        for script in scripts:
            out = os.path.join(tmp, script.stem + ".json")
            cmd = [sys.executable, str(script), "--json", out] + (["--quick"] if args.quick else [])
            print(f"== {script.name}", flush=True)
            r = subprocess.run(cmd, env=env)
            if r.returncode != 0 or not os.path.exists(out):
                failures.append(script.name)
                continue
            with open(out) as f:
                rows.extend(json.load(f)["rows"])
    environment_info = environment()
    text = table(rows)
    print("\n" + text)
    if failures:
        print(f"tools/bench: failed scripts: {', '.join(failures)}", file=sys.stderr)
    if args.json:
        with open(args.json + ".tmp", "w") as f:
            json.dump(
                {"environment": environment_info, "rows": rows, "failed": failures}, f, indent=2
            )
        os.replace(args.json + ".tmp", args.json)
    if args.update_readme:
        target = REPO / "docs" / "bench.md"
        body = target.read_text()
        if START not in body or END not in body:
            print("tools/bench: docs/bench.md has no benchmark markers", file=sys.stderr)
            return 1
        env_line = (
            f"Measured {environment_info['date']} on {environment_info['machine']}; "
            f"Python {environment_info['python']}, numpy {environment_info['numpy']}; "
            f"threads: {environment_info['threads']}. Regenerate with `python3 tools/bench --update-readme`."
        )
        new = f"{START}\n{env_line}\n\n{text}\n{END}"
        body = body[: body.index(START)] + new + body[body.index(END) + len(END) :]
        target.write_text(body)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
