"""astropy Quantities are accepted wherever a number with units is: every registered operation's
frequency and time parameters, swept from the validation matrix's valid calls.

Each such parameter is given as a Quantity in a scaled unit (kHz, ms), as a list of Quantities
and as a Quantity array; the result must equal the plain-number call (a Quantity array through
``np.asarray`` silently loses its unit: 0.001 kHz would become 0.001 Hz), it must rebuild from
its history, and a Quantity of the wrong dimension must be refused with a pyltpda error that
names the parameter (not astropy's bare TypeError).
"""

from __future__ import annotations

import importlib.util
import inspect
import sys
import warnings
from pathlib import Path
from typing import Any

import astropy.units as u
import numpy as np
import pytest

import pyltpda as lt
from pyltpda.errors import PyltpdaError
from pyltpda.history.registry import registry
from pyltpda.testing import assert_rebuilds


def _matrix() -> Any:
    name = "_validation_matrix_calls"
    if name not in sys.modules:
        path = Path(__file__).resolve().parents[1] / "validation" / "test_validation_matrix.py"
        spec = importlib.util.spec_from_file_location(name, path)
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    return sys.modules[name]


CALLS = _matrix().CALLS

FREQUENCY = {"fs", "f", "fc", "f0", "f1", "f2", "fmin", "fmax", "bandwidth", "frequencies", "fsearch"}
TIME = {"nsecs", "duration", "period", "start", "delay", "dt", "times", "gaps", "t1", "toffset",
        "pre", "post"}
#: Same names, other meanings: the y offset is in the data's units.
NOT_PHYSICAL = {("offset", "offset")}
#: Time parameters whose names do not say so.
EXTRA_TIME = {("timeshift", "offset")}


def _unit(opname: str, pname: str) -> tuple[Any, Any, float] | None:
    if (opname, pname) in NOT_PHYSICAL:
        return None
    if pname in FREQUENCY:
        return u.Hz, u.kHz, 1e3
    if pname in TIME or (opname, pname) in EXTRA_TIME:
        return u.s, u.ms, 1e-3
    return None


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float | np.integer | np.floating) and not isinstance(v, bool)


def _as_quantities(v: Any, scaled: Any, factor: float) -> list[tuple[str, Any]]:
    """The forms a user types: a scalar Quantity, a list (of pairs) of Quantities, an array."""
    if _is_number(v):
        return [("scalar", (float(v) / factor) * scaled)]
    if isinstance(v, list | tuple) and v and all(_is_number(x) for x in v):
        return [("list", [(float(x) / factor) * scaled for x in v]),
                ("array", (np.asarray(v, dtype=float) / factor) * scaled)]
    if isinstance(v, list | tuple) and v and all(isinstance(p, list | tuple) and all(map(_is_number, p))
                                                 for p in v):
        return [("pairs", [tuple((float(x) / factor) * scaled for x in p) for p in v])]
    return []


def _cases() -> list[Any]:
    cases = []
    for opname in sorted(CALLS):
        op = registry()[opname]
        names = list(op.signature.parameters)
        args, kwargs = CALLS[opname]()
        for i, pname in enumerate(names):
            unit = _unit(opname, pname)
            if unit is None:
                continue
            positional = i < len(args) and op.signature.parameters[pname].kind is not inspect.Parameter.KEYWORD_ONLY
            if not positional and pname not in kwargs:
                continue
            value = args[i] if positional else kwargs[pname]
            for form, _q in _as_quantities(value, unit[1], unit[2]):
                cases.append(pytest.param(opname, pname, form, id=f"{opname}-{pname}-{form}"))
    return cases


def _call_with(opname: str, pname: str, make: Any) -> tuple[Any, Any]:
    op = registry()[opname]
    args, kwargs = CALLS[opname]()
    names = list(op.signature.parameters)
    i = names.index(pname)
    positional = i < len(args) and op.signature.parameters[pname].kind is not inspect.Parameter.KEYWORD_ONLY
    value = args[i] if positional else kwargs[pname]
    new = make(value)
    args = list(args)
    if positional:
        args[i] = new
    else:
        kwargs = {**kwargs, pname: new}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return op.call(*CALLS[opname]()[0], **CALLS[opname]()[1]), op.call(*args, **kwargs)


def _arrays(result: Any) -> list[Any]:
    if isinstance(result, dict):
        return [a for v in result.values() for a in _arrays(v)]
    if isinstance(result, list | tuple):
        return [a for v in result for a in _arrays(v)]
    out = []
    for attr in ("y", "x", "f"):
        if hasattr(result, attr):
            out.append(np.asarray(getattr(result, attr)))
    return out or [repr(result)]


def _objects(result: Any) -> list[Any]:
    if isinstance(result, dict):
        return [o for v in result.values() for o in _objects(v)]
    if isinstance(result, list | tuple):
        return [o for v in result for o in _objects(v)]
    return [result] if isinstance(result, lt.LTPDAObject) else []


CASES = _cases()


def test_the_sweep_covers_the_operations_people_type_units_into():
    ids = {p.id for p in CASES}
    for expected in ("sine-fs-scalar", "randn-nsecs-scalar", "split-times-list", "split-times-array",
                     "miir_lowpass-fc-scalar", "miir_bandpass-fc-list", "MIIR-fs-scalar",
                     "ssm_bode-f-array", "ssm_discretize-dt-scalar", "FrequencySeries-f-array",
                     "Timespan-duration-scalar", "lpf_requirement-f-array", "timeshift-offset-scalar"):
        assert expected in ids, expected
    assert len(CASES) > 60


@pytest.mark.parametrize(("opname", "pname", "form"), CASES)
def test_a_quantity_in_another_unit_gives_the_plain_result(opname, pname, form):
    _, scaled, factor = _unit(opname, pname)  # type: ignore[misc]
    forms = {}

    def make(value: Any) -> Any:
        forms.update(_as_quantities(value, scaled, factor))
        return forms[form]

    ref, got = _call_with(opname, pname, make)
    a, b = _arrays(ref), _arrays(got)
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        if isinstance(x, np.ndarray):
            np.testing.assert_allclose(y, x, rtol=1e-12, atol=0, err_msg=f"{opname}({pname}={forms[form]!r})")
        else:
            assert x == y
    for obj in _objects(got):
        assert_rebuilds(obj)


@pytest.mark.parametrize(("opname", "pname", "form"), [c for c in CASES if c.values[2] in ("scalar", "array")])
def test_a_quantity_of_the_wrong_dimension_is_refused_naming_the_parameter(opname, pname, form):
    def make(value: Any) -> Any:
        return value * u.kg if form == "scalar" else np.asarray(value, dtype=float) * u.kg

    with pytest.raises(PyltpdaError, match=rf"\b{pname}\b"):
        _call_with(opname, pname, make)
