"""Fixtures of the repository tests: a real PostgreSQL server (session) and fresh repositories."""

from __future__ import annotations

from pathlib import Path

import pytest
from pgserver import PgServer

from pyltpda.repository import Repository


@pytest.fixture(scope="session")
def pg_server():
    try:
        server = PgServer().start()
    except RuntimeError as exc:  # no binaries, or the server would not start: a failure, not a skip
        pytest.fail(str(exc))
    yield server
    server.stop()


@pytest.fixture(params=["sqlite", "postgresql"])
def backend(request):
    return request.param


@pytest.fixture
def repo_url(backend, tmp_path, request):
    """URL of a fresh, initialised repository on each backend."""
    if backend == "sqlite":
        url = f"sqlite:///{tmp_path / 'repo.db'}"
    else:
        url = request.getfixturevalue("pg_server").new_database()
    Repository.init(url).close()
    return url


@pytest.fixture
def repo(repo_url):
    r = Repository(repo_url)
    yield r
    r.close()


_HERE = Path(__file__).resolve().parent


@pytest.hookimpl(trylast=True)
def pytest_collection_modifyitems(config, items):
    """Keep ``xdist_group("repository")`` working under ``--dist loadgroup`` with pytest 9.

    pytest-xdist 3.8 groups tests by appending ``@group`` to ``item._nodeid``, which pytest 9 no
    longer reads (node ids live in ``item._id``), so the marks are silently ignored and the
    repository tests spread over every worker (one PostgreSQL server each).  Here the suffix is
    added the pytest-9 way, for this directory's tests only.
    """
    if not getattr(config.option, "loadgroup", False):
        return
    try:
        from _pytest.nodes import coerce_node_id
    except ImportError:  # pytest < 9: xdist's own suffix works
        return
    for item in items:
        if _HERE not in Path(str(item.path)).resolve().parents:
            continue
        marks = list(item.iter_markers("xdist_group"))
        if marks and "@" not in item.nodeid.rsplit("]", 1)[-1]:
            name = marks[0].args[0] if marks[0].args else marks[0].kwargs.get("name", "default")
            item._id = coerce_node_id(f"{item.nodeid}@{name}")
