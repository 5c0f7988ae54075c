"""Exercise tests: shared shortened exercises (module fixtures), a PostgreSQL server, slow gating.

The full-length runs (``@pytest.mark.slow``) run only with PYLTPDA_SLOW=1.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "repository"))


_HERE = Path(__file__).resolve().parent


@pytest.hookimpl(trylast=True)
def pytest_collection_modifyitems(config, items):
    """Skip the slow tests unless PYLTPDA_SLOW=1; keep ``xdist_group`` working with pytest 9.

    The module fixtures (a whole exercise) must run once, on one worker: the tests of a module are
    grouped (``xdist_group``), and the group suffix is added the pytest-9 way as in
    tests/repository/conftest.py (pytest-xdist's own suffix is no longer read).
    """
    mine = [it for it in items if _HERE in Path(str(it.path)).resolve().parents]
    if os.environ.get("PYLTPDA_SLOW") != "1":
        skip = pytest.mark.skip(reason="slow: set PYLTPDA_SLOW=1 to run")
        for item in mine:
            if "slow" in item.keywords:
                item.add_marker(skip)
    if not getattr(config.option, "loadgroup", False):
        return
    try:
        from _pytest.nodes import coerce_node_id
    except ImportError:  # pytest < 9: xdist's own suffix works
        return
    for item in mine:
        marks = list(item.iter_markers("xdist_group"))
        if marks and "@" not in item.nodeid.rsplit("]", 1)[-1]:
            name = marks[0].args[0] if marks[0].args else marks[0].kwargs.get("name", "default")
            item._id = coerce_node_id(f"{item.nodeid}@{name}")


@pytest.fixture(scope="session")
def pg_server():
    from pgserver import PgServer

    try:
        server = PgServer().start()
    except RuntimeError as exc:  # no binaries, or the server would not start: a failure, not a skip
        pytest.fail(str(exc))
    yield server
    server.stop()
