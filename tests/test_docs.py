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
