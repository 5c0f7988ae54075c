"""Shared test set-up: headless plotting, hypothesis profile, the multi-seed statistical check.

Statistical tests (``@pytest.mark.statistical(seed=...)``, taking the ``stat_seed`` fixture) draw
their random data from ``stat_seed``.  By default each runs once, with its fixed seed; with
``pytest --stat-seeds N`` each runs over ``N`` seeds (the fixed one and the ``N - 1`` following)
and the run ends with the failure rate of every statistical test (see tests/README.md).
"""

import os
import re
import sys
from collections import defaultdict
from pathlib import Path

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")
# helpers shared by test modules in every directory (tests/_shared.py ...)
sys.path.insert(0, str(Path(__file__).resolve().parent))

from hypothesis import settings

settings.register_profile("ci", max_examples=60, deadline=None)
settings.load_profile("ci")


def pytest_addoption(parser):
    parser.addoption("--stat-seeds", type=int, default=0, metavar="N",
                     help="run every statistical test (marker 'statistical') over N seeds and "
                          "report the failure rate per test (default: the one fixed seed)")


def _default_seed(definition) -> int:
    marker = definition.get_closest_marker("statistical")
    if marker is None:
        raise pytest.UsageError(f"{definition.nodeid} uses stat_seed without @pytest.mark.statistical(seed=...)")
    seed = marker.kwargs.get("seed", marker.args[0] if marker.args else None)
    if not isinstance(seed, int):
        raise pytest.UsageError(f"{definition.nodeid}: @pytest.mark.statistical needs seed=<int>")
    return seed


def pytest_generate_tests(metafunc):
    if "stat_seed" not in metafunc.fixturenames:
        return
    base = _default_seed(metafunc.definition)
    n = metafunc.config.getoption("stat_seeds")
    if n > 0:
        seeds = [base + i for i in range(n)]
        metafunc.parametrize("stat_seed", seeds, ids=[f"seed{s}" for s in seeds])


@pytest.fixture
def stat_seed(request):
    """The seed of a statistical test: its fixed seed, or one of ``--stat-seeds N``."""
    return request.param if hasattr(request, "param") else _default_seed(request.node)


def pytest_collection_modifyitems(config, items):
    for item in items:
        if item.get_closest_marker("statistical") and "stat_seed" not in item.fixturenames:
            raise pytest.UsageError(f"{item.nodeid} is marked statistical but does not take stat_seed")


def _without_seed(nodeid: str) -> str:
    """``test_x[68.0-seed99]`` -> ``test_x[68.0]``; ``test_y[seed7]`` -> ``test_y``."""
    out = re.sub(r"(?<=[\[-])seed\d+(?=[\]-])", "", nodeid)
    return out.replace("[-", "[").replace("-]", "]").replace("--", "-").replace("[]", "")


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    callspec = getattr(item, "callspec", None)
    if callspec is not None and "stat_seed" in callspec.params:
        # carried to the controlling process under xdist too
        outcome.get_result().user_properties.append(("stat_seed", callspec.params["stat_seed"]))


def pytest_runtest_logreport(report):
    if not any(name == "stat_seed" for name, _ in report.user_properties):
        return
    if report.when == "call" or (report.when == "setup" and not report.passed):
        _OUTCOMES[_without_seed(report.nodeid)].append(report.failed)


_OUTCOMES: defaultdict[str, list[bool]] = defaultdict(list)


def pytest_terminal_summary(terminalreporter, config):
    outcomes = _OUTCOMES
    if not outcomes:
        return
    n = config.getoption("stat_seeds")
    terminalreporter.section(f"statistical tests over {n} seeds: failures per test")
    for test in sorted(outcomes):
        runs = outcomes[test]
        terminalreporter.write_line(f"{sum(runs):3d}/{len(runs):<3d} failed  {test}")
    failed = sum(sum(r) for r in outcomes.values())
    total = sum(len(r) for r in outcomes.values())
    terminalreporter.write_line(f"{len(outcomes)} statistical tests, {total} runs, {failed} failed "
                                f"({100 * failed / max(total, 1):.1f} %)")
