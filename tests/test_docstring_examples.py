"""Every docstring example in the package runs and prints what it claims."""

import doctest
import importlib
import pkgutil

import numpy as np
import pytest

import pyltpda

MODULES = sorted(m.name for m in pkgutil.walk_packages(pyltpda.__path__, "pyltpda.")
                 if not m.name.split(".")[-1].startswith("__"))

# Public modules allowed to have no docstring example (packages that only re-export, the command
# line, the demos, modules of classes documented elsewhere).  Private modules (a dotted part starting
# with "_") are implementation and exempt.  Every other module must have at least one example: a
# module whose examples the finder does not see would otherwise pass with nothing run.
NO_EXAMPLES = frozenset({
    "pyltpda.catalogue", "pyltpda.cli", "pyltpda.cli.main", "pyltpda.errors", "pyltpda.filters",
    "pyltpda.fitting", "pyltpda.history", "pyltpda.history.encoding", "pyltpda.history.node",
    "pyltpda.history.script", "pyltpda.history.stored", "pyltpda.lpf.blocks", "pyltpda.models",
    "pyltpda.noise", "pyltpda.objects", "pyltpda.objects.data", "pyltpda.plot",
    "pyltpda.plot.history", "pyltpda.preprocessing", "pyltpda.repository.blobs",
    "pyltpda.repository.cli", "pyltpda.repository.engine", "pyltpda.repository.fsck",
    "pyltpda.repository.metadata", "pyltpda.repository.query", "pyltpda.repository.schema",
    "pyltpda.repository.seals", "pyltpda.spectral", "pyltpda.ssm", "pyltpda.ssm.builtin",
    "pyltpda.demos", "pyltpda.demos.core", "pyltpda.demos.filters", "pyltpda.demos.fitting",
    "pyltpda.demos.lpf", "pyltpda.demos.noise", "pyltpda.demos.preprocessing",
    "pyltpda.demos.repository", "pyltpda.demos.spectral", "pyltpda.demos.ssm",
    "pyltpda.demos.exercise", "pyltpda.exercise", "pyltpda.exercise.cli",
    "pyltpda.exercise.report", "pyltpda.exercise.run",   # need a whole exercise: tests/exercise
})


def _private(name: str) -> bool:
    return any(part.startswith("_") for part in name.split("."))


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
    if not (_private(name) or name in NO_EXAMPLES):
        assert result.attempted > 0, f"{name} has no docstring example (add one, or list it in NO_EXAMPLES)"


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


def test_api_md_contract_methods_and_parameters():
    """The methods and parameter names that ../shared/API.md promises."""
    import inspect

    import pyltpda as lt

    def params(func):
        return set(inspect.signature(func).parameters)

    ts = lt.TimeSeries.randn(fs=10, nsecs=100, seed=1)
    for attr in ["x", "t", "y", "dy", "fs", "t0", "nsecs", "xunits", "yunits", "history", "name",
                 "description", "uuid", "procinfo"]:
        assert hasattr(ts, attr), attr
    for name in ["zeros", "sine", "randn", "from_expression"]:
        assert hasattr(lt.TimeSeries, name)
    welch = {"nfft", "navs", "win", "olap", "order"}
    for name in ["psd", "cpsd", "tfe", "cohere", "asd"]:
        assert welch <= params(getattr(ts, name)), name
    assert "scale" in params(ts.psd) and "scale" in params(ts.lpsd)
    lp = {"kdes", "jdes", "kmin", "lmin", "win", "olap", "order"}
    for name in ["lpsd", "lcpsd", "ltfe", "lcohere"]:
        assert lp <= params(getattr(ts, name)), name
    for name in ["filter", "filtfilt", "fftfilt"]:
        assert "f" in params(getattr(ts, name))
    assert "state" in params(ts.filter)
    w = lt.Window("BH92", 64)
    for attr in ["values", "nenbw", "psll", "rov", "w3db", "flatness"]:
        assert hasattr(w, attr), attr
    assert callable(w.enbw) and "BH92" in lt.windows()
    assert {"gain", "poles", "zeros", "delay", "iunits", "ounits"} <= params(lt.PZModel)
    for name in ["lowpass", "highpass", "bandpass", "bandreject", "from_model"]:
        assert hasattr(lt.MIIR, name)
    assert {"filters", "mode"} <= params(lt.FilterBank)
    assert "fs" in params(lt.zdomain_fit)
    model = lt.ssm_model("HARMONIC_OSC_1D")
    assert {"inputs", "outputs"} <= params(model.select)
    assert {"dt", "method"} <= params(model.discretize)
    assert {"inputs", "noise", "constants", "outputs", "nsamples", "seed"} <= params(model.simulate)
    assert {"inputs", "outputs", "f"} <= params(model.bode)
    assert callable(model.set_parameters) and "HARMONIC_OSC_1D" in lt.ssm_models()
    for name in ["submit", "retrieve", "query", "lineage"]:
        assert hasattr(lt.Repository, name)
    assert {"experiment_title", "experiment_description", "analysis_description"} <= \
        params(lt.Repository.submit)
