"""Fixtures of the repository tests: a real PostgreSQL server (session) and fresh repositories."""

from __future__ import annotations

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
