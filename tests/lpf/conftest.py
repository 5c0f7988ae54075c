"""LPF tests: the full-length runs (``@pytest.mark.slow``) only with PYLTPDA_SLOW=1."""

import os

import pytest


def pytest_collection_modifyitems(config, items):
    if os.environ.get("PYLTPDA_SLOW") == "1":
        return
    skip = pytest.mark.skip(reason="slow: set PYLTPDA_SLOW=1 (or run -m slow with it) to run")
    for item in items:
        if "slow" in item.keywords and "tests/lpf/" in str(item.fspath).replace("\\", "/"):
            item.add_marker(skip)
