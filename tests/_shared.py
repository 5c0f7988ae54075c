"""Where the tests find the published reference material (the repository's ``../shared``).

CI checks the repository out next to ``shared/``; a git worktree (``.git`` is a file naming the
main checkout's git directory) uses the main checkout's ``../shared``.  ``PYLTPDA_SHARED``
overrides both.  When the reference data is absent the tests that need it are skipped with a
reason naming the paths tried — never compared with the package's own copy instead.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _candidates() -> list[Path]:
    env = os.environ.get("PYLTPDA_SHARED")
    if env:
        return [Path(env)]
    out = [ROOT.parent / "shared"]
    git = ROOT / ".git"
    if git.is_file():  # a worktree: "gitdir: <main checkout>/.git/worktrees/<name>"
        text = git.read_text().strip()
        if text.startswith("gitdir:"):
            gitdir = Path(text.split(":", 1)[1].strip())
            out.append(gitdir.parents[2].parent / "shared")
    return out


def shared_file(relative: str) -> Path:
    """The path of ``relative`` under the shared reference directory.

    Skips the calling test (or, called at import, the whole module) when the file is absent.
    """
    for base in _candidates():
        path = base / relative
        if path.exists():
            return path
    tried = ", ".join(str(b / relative) for b in _candidates())
    pytest.skip(f"published reference {relative!r} not found (tried {tried}); check the repository "
                "out next to shared/ or set PYLTPDA_SHARED", allow_module_level=True)
