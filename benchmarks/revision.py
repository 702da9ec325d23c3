"""An FMU package as it was at a git revision, importable beside today's (for --baseline REV)."""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def package_at(rev: str, folder: str, name: str, suffixes: tuple[str, ...] = (".py",)) -> str:
    """The files of `folder` (e.g. fmus/aircraft) ending in `suffixes` at git revision `rev`,
    written into a temporary package `name` put on sys.path; returns `name`."""
    tmp = Path(tempfile.mkdtemp(prefix="steepland-baseline-")) / name
    tmp.mkdir()
    names = subprocess.run(["git", "ls-tree", "--name-only", rev, f"{folder}/"], cwd=REPO,
                           check=True, capture_output=True, text=True).stdout.split()
    for path in names:
        if path.endswith(suffixes):
            src = subprocess.run(["git", "show", f"{rev}:{path}"], cwd=REPO, check=True,
                                 capture_output=True, text=True).stdout
            (tmp / Path(path).name).write_text(src)
    sys.path.insert(0, str(tmp.parent))
    return name
