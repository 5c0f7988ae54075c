"""The README, user manual and tutorials are executed: every ```python block, in order, per file."""

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
FILES = [ROOT / "README.md", *sorted(p for p in DOCS.rglob("*.md") if "```python" in p.read_text())]
_BLOCK = re.compile(r"^```python\n(.*?)^```", re.S | re.M)


def test_readme_has_a_python_block():
    assert _BLOCK.findall((ROOT / "README.md").read_text()), "README.md lost its ```python example"


def _raises(stmts) -> bool:
    return any(isinstance(s, ast.Raise | ast.Assert) for s in stmts)


@pytest.mark.parametrize("path", FILES, ids=[str(p.relative_to(ROOT)) for p in FILES])
def test_documented_errors_are_asserted(path):
    """A documented ``try: ... except SomeError`` must fail when the error is not raised:
    an ``else: raise AssertionError(...)`` (or an assert/raise there), or a handler that re-raises."""
    for i, block in enumerate(_BLOCK.findall(path.read_text())):
        for node in ast.walk(ast.parse(block)):
            if isinstance(node, ast.Try) and node.handlers:
                assert _raises(node.orelse) or all(_raises(h.body) for h in node.handlers), (
                    f"{path.name}[block {i}] line {node.lineno}: the try block passes when nothing "
                    "is raised (add `else: raise AssertionError(...)`)")


@pytest.mark.parametrize("path", FILES, ids=[str(p.relative_to(ROOT)) for p in FILES])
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
    """`make docs` builds the manual with its API reference (mkdocstrings) with --strict.

    As `make docs` does, the images of the manual are made first (they are not in git): the
    docs are copied to ``tmp_path`` and built from there, so a fresh checkout passes and the
    source tree is not written to."""
    import os
    import shutil
    import subprocess
    import sys

    root = DOCS.parent
    book = tmp_path / "book"
    shutil.copytree(DOCS, book / "docs", ignore=shutil.ignore_patterns("images"))
    config = (root / "mkdocs.yml").read_text()
    assert "docs_dir: docs\n" in config and "paths: [src]" in config
    config = config.replace("docs_dir: docs\n", f"docs_dir: {book / 'docs'}\n")
    config = config.replace("paths: [src]", f"paths: [{root / 'src'}]")
    (book / "mkdocs.yml").write_text(config)
    env = dict(os.environ, MPLBACKEND="Agg")
    images = subprocess.run([sys.executable, str(root / "scripts" / "docs_images.py"),
                             str(book / "docs" / "plotting.md")], capture_output=True, text=True,
                            check=False, cwd=tmp_path, env=env, timeout=600)
    assert images.returncode == 0, images.stderr[-4000:]
    assert (book / "docs" / "images" / "plotting" / "bode.png").read_bytes()[:4] == b"\x89PNG"
    out = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir",
                          str(tmp_path / "site"), "--config-file", str(book / "mkdocs.yml")],
                         capture_output=True, text=True, check=False, cwd=book, timeout=900, env=env)
    assert out.returncode == 0, out.stderr[-4000:]
    page = (tmp_path / "site" / "api" / "spectral" / "index.html").read_text()
    assert "lpsd" in page and "Parameters" in page
    assert (tmp_path / "site" / "images" / "plotting" / "spectrogram.png").exists()
