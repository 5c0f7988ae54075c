"""Every noise operation × each parameter × wrong-typed and out-of-range values.

Each call must raise a pyltpda error whose message names the parameter (the project's validation
matrix, for this area; values as in the shared matrix's ``BY_NAME``).  One valid call per
operation checks the baseline works.
"""

import math

import numpy as np
import pytest

import pyltpda as lt
from pyltpda.errors import PyltpdaError
from pyltpda.history.registry import registry

F = np.linspace(0, 5, 101)
PSD = lt.FrequencySeries(np.full(F.size, 0.2), f=F, yunits="V^2 Hz^-1", name="flat")
CSD = lt.FrequencySeries(np.full(F.size, 0.1 + 0j), f=F, yunits="V^2 Hz^-1", name="cross")
PZ = lt.PZModel(gain=1e-3, poles=[0.2], ounits="V", name="pz")
TS = lt.TimeSeries.randn(fs=10, nsecs=100, seed=1, yunits="V", name="x")
TS2 = lt.TimeSeries.randn(fs=10, nsecs=100, seed=2, yunits="V", name="y")

WRONG_INT = [2.5, "3", True, math.inf]
WRONG_BOOL = ["no", None]
ORDER = {"min_order": [*WRONG_INT, -1], "max_order": [*WRONG_INT, 0, 10**6], "fittol": ["x", -1.0, math.nan]}
GEN = {"fs": ["x", 0.0, -1.0, math.nan, math.inf], "nsecs": ["x", 0.0, -5.0, 0.05, 1e15],
       "seed": [2.5, "x", -1], "t0": ["yesterday", [1.0, 2.0]], "extrapolate": WRONG_BOOL}

#: operation: (valid args, valid kwargs, {parameter: bad values})
MATRIX = {
    "from_pzmodel": ((PZ,), {"fs": 10, "nsecs": 10, "seed": 1},
                     {"model": [3, PSD, lt.PZModel(poles=[1.0], zeros=[2.0])],
                      **{k: v for k, v in GEN.items() if k != "extrapolate"},
                      "state": ["x", 3, {"y": [1, 2], "sample": 0}], "name": [3]}),
    "noisegen1d": ((PSD,), {"fs": 10, "nsecs": 10, "seed": 1},
                   {"model": [3, "psd"], **GEN, **ORDER, "name": [3]}),
    "noisegen1d_filter": ((PSD,), {"fs": 10}, {"model": [3], "fs": GEN["fs"], "extrapolate": WRONG_BOOL,
                                               **ORDER, "name": [3]}),
    "noisegen1d_white": ((TS, PSD), {"seed": 1}, {"white": [3, TS.psd()], "model": [3], "seed": GEN["seed"],
                                                  "extrapolate": WRONG_BOOL, **ORDER}),
    "noisegen": (([[PSD, CSD], [None, PSD]],), {"fs": 10, "nsecs": 10, "seed": 1},
                 {"csd": [3, [[PSD, CSD]], [[PSD, 3], [None, PSD]]], **GEN, **ORDER, "names": [3, ["a"], [1, 2]]}),
    "noisegen2d": ((PSD, CSD, PSD), {"fs": 10, "nsecs": 10, "seed": 1},
                   {"psd11": [3], "csd12": [3, TS], "psd22": [3], **GEN, **ORDER}),
    "build_whitener1d": ((PSD,), {"fs": 10}, {"model": [3], "fs": GEN["fs"], "extrapolate": WRONG_BOOL,
                                              **ORDER, "name": [3]}),
    "whiten1d": ((TS, PSD), {}, {"ts": [3, PSD], "model": [3], "estimator": ["nosuch", 3],
                                 "navs": [*WRONG_INT, 0], "model_order": [*WRONG_INT, 0, 10**6],
                                 "extrapolate": WRONG_BOOL, "initial": ["nosuch", 3], **ORDER}),
    "whiten2d": ((TS, TS2, PSD, CSD, PSD), {}, {"a": [3], "b": [3, TS2.split(samples=[0, 99])[0]],
                                                "psd11": [3], "csd12": [3], "psd22": [3],
                                                "extrapolate": WRONG_BOOL, "initial": ["nosuch", 3], **ORDER}),
    "firwhiten": ((TS,), {"ntaps": 101}, {"ts": [3], "ntaps": [*WRONG_INT, 0, 100, 10**6],
                                          "nfft": [*WRONG_INT, 0, 10**9], "bw": [*WRONG_INT, 0, 10**6],
                                          "navs": [*WRONG_INT, 0]}),
    "shaping_ssm": ((PZ,), {"fs": 10.0}, {"model": [3], "fs": ["x", 0.0, -1.0, math.nan],
                                          "block": [3, ""], "extrapolate": WRONG_BOOL, **ORDER}),
}


def test_every_noise_operation_is_in_the_matrix():
    ops = {n for n, op in registry().items() if op.category == "noise"}
    assert ops == set(MATRIX)
    for name, (_, _, bad) in MATRIX.items():
        assert set(bad) == set(registry()[name].signature.parameters), name


def _cases():
    for name, (_, _, bad) in MATRIX.items():
        for pname, values in bad.items():
            for i, v in enumerate(values):
                yield pytest.param(name, pname, v, id=f"{name}-{pname}-{i}")


@pytest.mark.parametrize("name", sorted(MATRIX))
def test_the_valid_call_works(name):
    args, kwargs, _ = MATRIX[name]
    registry()[name].call(*args, **kwargs)


@pytest.mark.parametrize(("name", "pname", "value"), list(_cases()))
def test_a_bad_value_raises_a_pyltpda_error_naming_the_parameter(name, pname, value):
    op = registry()[name]
    args, kwargs, _ = MATRIX[name]
    names = list(op.signature.parameters)
    args = list(args)
    i = names.index(pname)
    if i < len(args):
        args[i] = value
    else:
        kwargs = {**kwargs, pname: value}
    with pytest.raises(PyltpdaError) as exc:
        op.call(*args, **kwargs)
    assert pname in str(exc.value), f"{name}({pname}={value!r}): {exc.value}"
