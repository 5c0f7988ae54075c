"""Loading and retrieving a long history costs work linear in its length.

Work is counted, not timed: the number of function calls (Python and C) made
while loading, via ``sys.setprofile``.  A quadratic loader (each node's id
re-walking its ancestors) makes 4× the steps cost ~16× the calls.
"""

from __future__ import annotations

import sys

import pyltpda as lt
from pyltpda.io.native import read_bytes, write_bytes


def _chain(n: int):
    x = lt.TimeSeries([1.0, -2.0], fs=1.0)
    for _ in range(n):
        x = x.abs()
    return x


def _calls(func) -> int:
    count = 0

    def prof(_frame, event, _arg):
        nonlocal count
        if event in ("call", "c_call"):
            count += 1

    sys.setprofile(prof)
    try:
        func()
    finally:
        sys.setprofile(None)
    return count


def test_file_load_is_linear():
    small, large = write_bytes(_chain(300)), write_bytes(_chain(1200))
    ratio = _calls(lambda: read_bytes(large)) / _calls(lambda: read_bytes(small))
    assert ratio < 5.0, ratio  # linear: ~4; the quadratic loader gave ~14


def test_repository_retrieve_is_linear(tmp_path):
    from pyltpda.repository import Repository

    info = {"experiment_title": "linear", "experiment_description": "a long chain of steps",
            "analysis_description": "abs, again and again"}
    with Repository.init(f"sqlite:///{tmp_path / 'r.db'}") as repo:
        small, large = _chain(300), _chain(1200)
        repo.submit([small, large], **info)
        ratio = _calls(lambda: repo.retrieve(large.uuid)) / _calls(lambda: repo.retrieve(small.uuid))
    assert ratio < 5.0, ratio
