"""The documentation describes the product as it is: no development-log references in the
README, docs, sources, tests or tools; every relative link of the README and docs resolves; the
README stays a short newcomer's page; the generated tables live in docs/."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys

from conftest import REPO

# The pattern of the acceptance grep (`grep -rniE ... README.md docs cpp python tests tools`),
# assembled so that this file does not match it itself.
_LOG_REFERENCE = re.compile(
    "|".join(["session [0-9]", "issue #?[0-9]", "integ" + "rator"]), re.IGNORECASE
)
_SCANNED = ["README.md", "docs", "cpp", "python", "tests", "tools"]
_SKIP_DIRS = {"__pycache__", ".pytest_cache", ".hypothesis", ".ruff_cache"}
_LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")


def _files():
    for name in _SCANNED:
        path = REPO / name
        if path.is_file():
            yield path
            continue
        for p in sorted(path.rglob("*")):
            if p.is_file() and not _SKIP_DIRS.intersection(p.relative_to(REPO).parts):
                yield p


def test_no_development_log_references():
    hits = []
    for path in _files():
        text = path.read_bytes().decode("utf-8", errors="ignore")
        for n, line in enumerate(text.splitlines(), 1):
            if _LOG_REFERENCE.search(line):
                hits.append(f"{path.relative_to(REPO)}:{n}: {line.strip()[:100]}")
    assert not hits, "\n".join(hits)


def _slug(heading: str) -> str:
    """GitHub's anchor of a markdown heading."""
    s = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return s.replace(" ", "-")


def _anchors(doc) -> set[str]:
    return {_slug(m.group(1)) for m in re.finditer(r"^#+\s+(.*)$", doc.read_text(), re.M)}


def test_readme_and_docs_links_resolve():
    broken = []
    for doc in [REPO / "README.md", REPO / "CHANGELOG.md", *sorted((REPO / "docs").glob("*.md"))]:
        for target in _LINK.findall(doc.read_text()):
            if re.match(r"[a-z]+:", target):
                continue  # http(s), mailto: not checked offline
            file, _, anchor = target.partition("#")
            dest = (doc.parent / file).resolve() if file else doc
            if not dest.exists():
                broken.append(f"{doc.name}: {target} (no such file)")
            elif anchor and dest.suffix == ".md" and anchor not in _anchors(dest):
                broken.append(f"{doc.name}: {target} (no such heading)")
    assert not broken, "\n".join(broken)


def test_readme_is_a_short_newcomers_page():
    readme = (REPO / "README.md").read_text()
    assert len(readme.splitlines()) <= 170
    for section in ("## Quick start", "## Python", "## Shell", "## C++", "## Results"):
        assert section in readme
    # The reference tables live in docs/, generated there.
    assert "<!-- params:start -->" not in readme and "<!-- bench:start -->" not in readme
    assert "<!-- params:start -->" in (REPO / "docs" / "parameters.md").read_text()
    assert "<!-- bench:start -->" in (REPO / "docs" / "bench.md").read_text()
    # No machine-specific timings in the README: ratios only.
    assert not re.search(r"\d\s*(ms|µs)\b", readme), "timings belong in docs/bench.md"


def test_bench_update_writes_docs_bench_md(tmp_path):
    # A copy of tools/bench in a scratch tree, run with a name that selects no script: the
    # table between the markers of docs/bench.md is rewritten, the README is left alone.
    shutil.copytree(REPO / "tools" / "bench", tmp_path / "tools" / "bench")
    (tmp_path / "docs").mkdir()
    (tmp_path / "python" / "fmcwtrack").mkdir(parents=True)  # no in-tree build there
    bench_md = tmp_path / "docs" / "bench.md"
    bench_md.write_text("# B\n\n<!-- bench:start -->\nold\n<!-- bench:end -->\n\ntail\n")
    (tmp_path / "README.md").write_text("readme\n")
    r = subprocess.run(
        [sys.executable, str(tmp_path / "tools" / "bench"), "--update-readme", "no_such_bench"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0, r.stdout + r.stderr
    body = bench_md.read_text()
    assert "old" not in body and "| stage | input |" in body and body.endswith("tail\n")
    assert "Regenerate with" in body
    assert (tmp_path / "README.md").read_text() == "readme\n"
