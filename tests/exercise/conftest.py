"""Exercise tests: shared shortened exercises (module fixtures), a PostgreSQL server, slow gating.

The full-length runs (``@pytest.mark.slow``) run only with PYLTPDA_SLOW=1.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "repository"))


def pytest_collection_modifyitems(config, items):
    if os.environ.get("PYLTPDA_SLOW") == "1":
        return
    skip = pytest.mark.skip(reason="slow: set PYLTPDA_SLOW=1 to run")
    for item in items:
        if "slow" in item.keywords and "tests/exercise/" in str(item.fspath).replace("\\", "/"):
            item.add_marker(skip)


@pytest.fixture(scope="session")
def pg_server():
    from pgserver import PgServer

    try:
        server = PgServer().start()
    except RuntimeError as exc:  # no binaries, or the server would not start: a failure, not a skip
        pytest.fail(str(exc))
    yield server
    server.stop()
