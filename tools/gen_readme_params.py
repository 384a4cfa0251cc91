"""Regenerates the parameter table of docs/parameters.md from the parameter dataclasses (whose
names and defaults are the C++ structs', fmcwtrack.params.mirror) and the one-line comment of
each field in its C++ header (cpp/include/fmcwtrack/<area>/); a field whose header has no
comment for it falls back to the meaning in docs/<area>.md. `--check` exits 1 when
docs/parameters.md is out of date (a test runs it); `--missing` lists the fields without a
header comment.

    python3 tools/gen_readme_params.py [--check | --missing]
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


# A member declaration with a default: `float eps_m = 1.0f;  // doc` or `Type name{};  // doc`.
_MEMBER = re.compile(
    r"^\s*(?:const\s+)?[A-Za-z_][\w:<>]*\s+([a-z_][a-z_0-9]*)\s*(?:=[^;]*|\{[^;]*\})?;\s*(?://\s*(.*))?$"
)
_COMMENT = re.compile(r"^\s*//\s?(.*)$")
_FLAT = re.compile(r"^([a-z][a-z0-9]*(?:_[a-z0-9]+)+)(?::\s*(.*)|\s+(?=\()(.*)|\s*)$")


def header_docs(area: str) -> dict[str, str]:
    """{member name: its documentation} from the headers of cpp/include/fmcwtrack/<area>/: the
    member's trailing comment (with the comment lines aligned under it), else the comment lines
    right above it (its first sentence). The first of several members of one name wins."""
    out: dict[str, str] = {}
    for header in sorted((REPO / "cpp" / "include" / "fmcwtrack" / area).glob("*.hpp")):
        lines = header.read_text().splitlines()
        above: list[str] = []
        for i, line in enumerate(lines):
            c = _COMMENT.match(line)
            if c:
                above.append(c.group(1).strip())
                continue
            m = _MEMBER.match(line)
            if m and "(" not in line.split("=")[0]:
                doc = (m.group(2) or "").strip()
                if doc:
                    col = line.index("//")
                    for nxt in lines[i + 1 :]:
                        if not (nxt.strip().startswith("//") and nxt.index("//") == col):
                            break
                        doc += " " + nxt.strip()[2:].strip()
                else:  # a block above, often about a group: its first sentence
                    block = " ".join(a for a in above if a).lstrip(". ")
                    doc = re.split(r"(?<=\.)\s+(?=[A-Z])", block)[0] if block else ""
                name = m.group(1)
                # A nested struct's member names its flat (TOML/Python) name first:
                # `float weight = 1.0f;  // box_centre_weight: w in [0, 1]`.
                flat = _FLAT.match(doc)
                if flat:
                    name, doc = flat.group(1), (flat.group(2) or flat.group(3) or "").strip()
                    if not doc:  # only the name: the comment block above documents it
                        block = " ".join(a for a in above if a).lstrip(". ")
                        doc = re.split(r"(?<=\.)\s+(?=[A-Z])", block)[0] if block else ""
                if doc and name not in out:
                    out[name] = doc.replace("|", "\\|")
            above = []
    return out


def _fmt(v) -> str:
    if v is None:  # an optional parameter left to the stage's own default
        return "unset"
    if isinstance(v, float):
        return f"{v:g}"
    if isinstance(v, str):
        return f'"{v}"'
    return str(v).lower() if isinstance(v, bool) else str(v)


def _sections():
    dev = REPO / "python" / "fmcwtrack"
    # A development build in-tree (the extension itself, not its committed .pyi stub).
    if any(p.name.startswith("_core.") and p.suffix in (".so", ".pyd") for p in dev.iterdir()):
        sys.path.insert(0, str(REPO / "python"))
    from fmcwtrack import ClusterParams, DetectParams, TrackParams
    from fmcwtrack.ego import EgoParams

    return (
        ("detect", DetectParams, "detect.md"),
        ("cluster", ClusterParams, "cluster.md"),
        ("track", TrackParams, "track.md"),
        ("ego", EgoParams, "ego.md"),
    )


def missing() -> list[str]:
    """`[table] key` of every field without a comment in its C++ header."""
    out = []
    for section, cls, _ in _sections():
        headers = header_docs(section)
        out += [f"[{section}] {f.name}" for f in dataclasses.fields(cls) if f.name not in headers]
    return out


def table() -> str:

    lines = ["| table | key | default | meaning |", "|---|---|---|---|"]
    for section, cls, doc in _sections():
        headers = header_docs(section)
        meanings = _meanings(REPO / "docs" / doc)
        inst = cls()
        for f in dataclasses.fields(cls):
            meaning = headers.get(f.name) or meanings.get(f.name, f"see docs/{doc}")
            meaning = meaning.replace("\n", " ")
            lines.append(
                f"| `[{section}]` | `{f.name}` | {_fmt(getattr(inst, f.name))} | {meaning} |"
            )
    return "\n".join(lines)


def main() -> int:
    if "--missing" in sys.argv:
        gaps = missing()
        print("\n".join(gaps))
        return 1 if gaps else 0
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
