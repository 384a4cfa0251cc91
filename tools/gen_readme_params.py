"""Regenerates the parameter table of docs/parameters.md from the parameter dataclasses (whose
defaults come from the C++ structs) and the meanings in docs/<area>.md. `--check` exits 1 when
docs/parameters.md is out of date (a test runs it).

    python3 tools/gen_readme_params.py [--check]
"""

from __future__ import annotations

import dataclasses
import pathlib
import re
import sys

REPO = pathlib.Path(__file__).resolve().parents[1]
START, END = "<!-- params:start -->", "<!-- params:end -->"


def _cells(line: str) -> list[str]:
    """The cells of a markdown table row: split on the pipes outside `code` and not escaped."""
    cells, cur, code, prev = [], [], False, ""
    for ch in line.strip().strip("|"):
        if ch == "`":
            code = not code
        if ch == "|" and not code and prev != "\\":
            cells.append("".join(cur))
            cur = []
        else:
            cur.append(ch)
        prev = ch
    cells.append("".join(cur))
    return cells


def _meanings(doc: pathlib.Path) -> dict[str, str]:
    """{key: meaning} from markdown table rows whose first cell names `key`."""
    out = {}
    for line in doc.read_text().splitlines():
        if not line.startswith("| `"):
            continue
        cells = [c.strip() for c in _cells(line)]
        if len(cells) < 2:
            continue
        for key in re.findall(r"`([a-z_0-9]+)`", cells[0]):
            out.setdefault(key, cells[-1])
    return out


def _fmt(v) -> str:
    if v is None:  # an optional parameter left to the stage's own default
        return "unset"
    if isinstance(v, float):
        return f"{v:g}"
    if isinstance(v, str):
        return f'"{v}"'
    return str(v).lower() if isinstance(v, bool) else str(v)


def table() -> str:
    dev = REPO / "python" / "fmcwtrack"
    if any(p.name.startswith("_core") for p in dev.iterdir()):  # a development build in-tree
        sys.path.insert(0, str(REPO / "python"))
    from fmcwtrack import ClusterParams, DetectParams, TrackParams
    from fmcwtrack.ego import EgoParams

    lines = ["| table | key | default | meaning |", "|---|---|---|---|"]
    for section, cls, doc in (
        ("detect", DetectParams, "detect.md"),
        ("cluster", ClusterParams, "cluster.md"),
        ("track", TrackParams, "track.md"),
        ("ego", EgoParams, "ego.md"),
    ):
        meanings = _meanings(REPO / "docs" / doc)
        inst = cls()
        for f in dataclasses.fields(cls):
            meaning = meanings.get(f.name, f"see docs/{doc}").replace("\n", " ")
            lines.append(
                f"| `[{section}]` | `{f.name}` | {_fmt(getattr(inst, f.name))} | {meaning} |"
            )
    return "\n".join(lines)


def main() -> int:
    target = REPO / "docs" / "parameters.md"
    body = target.read_text()
    if START not in body or END not in body:
        print("docs/parameters.md has no parameter markers", file=sys.stderr)
        return 1
    new = (
        body[: body.index(START)]
        + f"{START}\n{table()}\n{END}"
        + body[body.index(END) + len(END) :]
    )
    if "--check" in sys.argv:
        if new != body:
            print(
                "docs/parameters.md is out of date: run python3 tools/gen_readme_params.py",
                file=sys.stderr,
            )
            return 1
        return 0
    target.write_text(new)
    return 0


if __name__ == "__main__":
    sys.exit(main())
