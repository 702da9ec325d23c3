"""Issue 14: the docs are true. docs/api.md's examples run as written (in a folder whose
build/ holds the system), the docs index lists every page, and no page points outside the
repository or at a machine path."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
PAGES = sorted(DOCS.glob("*.md"))


def python_blocks(text: str) -> list[str]:
    return re.findall(r"```python\n(.*?)```", text, re.S)


def test_api_examples_run(system_ssp, tmp_path, monkeypatch, capsys):
    (tmp_path / "build").mkdir()
    (tmp_path / "build" / "steepland.ssp").symlink_to(system_ssp)
    monkeypatch.chdir(tmp_path)
    blocks = python_blocks((DOCS / "api.md").read_text())
    assert len(blocks) == 4
    for block in blocks:
        exec(compile(block, "docs/api.md", "exec"), {})
    printed = capsys.readouterr().out
    assert "['aircraft', 'autopilot', 'sensors', 'wind']" in printed
    assert (tmp_path / "out.csv-metadata.json").exists() and (tmp_path / "results" / "api" / "report").is_dir()


def test_docs_index_lists_every_page():
    index = (DOCS / "README.md").read_text()
    linked = set(re.findall(r"\]\(([^)#]+)\)", index))
    for page in PAGES:
        if page.name != "README.md":
            assert page.name in linked, f"docs/README.md does not list {page.name}"
    for target in linked:
        assert (DOCS / target).exists(), target


@pytest.mark.parametrize("page", [ROOT / "README.md", *PAGES], ids=lambda p: p.name)
def test_no_reference_outside_the_repository(page):
    text = page.read_text()
    for bad in ("/work/", "/tmp/", "/root/", "/home/", "../shared", "TOOLCHAIN.md", "ARCHITECTURE.md"):
        assert bad not in text, f"{page.name} mentions {bad}"


def test_develop_layout_counts_the_modules():
    """docs/develop.md's layout table: every folder of steepland/ and fmus/ that holds .py
    files has a row, and its "now" count is the number of .py files in it."""
    rows = re.findall(r"^\| `([\w/]+)/` \| [-\d]+ \| (\d+) \|", (DOCS / "develop.md").read_text(), re.M)
    table = {folder: int(n) for folder, n in rows}
    counts: dict[str, int] = {}
    for top in ("steepland", "fmus"):
        for path in (ROOT / top).rglob("*.py"):
            folder = path.parent.relative_to(ROOT).as_posix()
            counts[folder] = counts.get(folder, 0) + 1
    assert table == counts
