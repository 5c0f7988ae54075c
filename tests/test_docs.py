"""The user manual and tutorials under docs/ are executed: every ```python block, in order, per file."""

import re
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parents[1] / "docs"
FILES = sorted(p for p in DOCS.rglob("*.md") if "```python" in p.read_text())
_BLOCK = re.compile(r"^```python\n(.*?)^```", re.S | re.M)


@pytest.mark.parametrize("path", FILES, ids=[str(p.relative_to(DOCS)) for p in FILES])
def test_doc_code_blocks_run(path, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("PYLTPDA_REPOSITORY", str(tmp_path / "repository.db"))
    namespace: dict = {"__name__": "__docs__"}
    for i, block in enumerate(_BLOCK.findall(path.read_text())):
        code = compile(block, f"{path.name}[block {i}]", "exec")
        exec(code, namespace)  # the project's own documentation, not data


def test_catalogue_is_current():
    from pyltpda.catalogue import catalogue_markdown

    path = DOCS / "catalogue.md"
    assert path.exists(), "run `make catalogue`"
    assert path.read_text() == catalogue_markdown(), "docs/catalogue.md is stale: run `make catalogue`"


def test_manual_and_api_reference_build_strictly(tmp_path):
    """`make docs` builds the manual with its API reference (mkdocstrings) with --strict."""
    import subprocess
    import sys

    root = DOCS.parent
    out = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir",
                          str(tmp_path / "site"), "--config-file", str(root / "mkdocs.yml")],
                         capture_output=True, text=True, check=False, cwd=root, timeout=900)
    assert out.returncode == 0, out.stderr[-4000:]
    page = (tmp_path / "site" / "api" / "spectral" / "index.html").read_text()
    assert "lpsd" in page and "Parameters" in page
