"""Every docstring example in the package runs and prints what it claims."""

import doctest
import importlib
import pkgutil

import numpy as np
import pytest

import pyltpda

MODULES = sorted(m.name for m in pkgutil.walk_packages(pyltpda.__path__, "pyltpda.")
                 if not m.name.split(".")[-1].startswith("__"))


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    module = importlib.import_module(name)
    finder = doctest.DocTestFinder(exclude_empty=True)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    old = np.get_printoptions()
    try:
        for test in finder.find(module, name):
            if test.filename and not test.filename.startswith(pyltpda.__path__[0]):
                continue
            runner.run(test)
    finally:
        np.set_printoptions(**old)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, f"{result.failed} docstring example(s) failed in {name}"


def test_public_api_contract_names():
    """The names of API.md are importable from the top-level package."""
    import pyltpda as lt

    for name in ["TimeSeries", "FrequencySeries", "XYData", "CData", "rebuild", "load", "describe",
                 "operations", "errors"]:
        assert hasattr(lt, name), name
    for name in ["PyltpdaError", "InvalidObjectError", "HistoryError", "UnitsError", "ParameterError"]:
        assert hasattr(lt.errors, name), name
    assert issubclass(lt.errors.InvalidObjectError, ValueError)
    assert issubclass(lt.errors.ParameterError, ValueError)
    for name in lt.__all__:
        assert hasattr(lt, name), name
