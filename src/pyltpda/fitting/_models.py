"""Models for curve fits: safe expressions, registered Python functions, state-space responses.

A curve model maps an x array and a parameter vector to model values.  A
history records only *what* the model is — an expression string, the name
of a registered function, or the state-space model object (a parent) —
never code.  Python functions are made available to fits by registering
them under a dotted name (``"mylab.damped_sine"``); a rebuild in another
process needs the same registration (importing the module that registers
them is the user's decision: pyltpda never imports or evaluates anything
named in a history).
"""

from __future__ import annotations

import ast
import difflib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np

from pyltpda.errors import ParameterError, ParameterTypeError
from pyltpda.objects import expression as _expr

__all__ = ["CurveModel", "ExpressionModel", "FitFunction", "FunctionModel", "SSMResponseModel",
           "fit_function", "fit_functions", "register_fit_function", "suggest"]

_FUNCTIONS: dict[str, FitFunction] = {}


def suggest(name: str, known: Sequence[str]) -> str:
    """"; closest: a, b" (or "") for an unknown name."""
    close = [k for k in known if k.lower() == name.lower()]
    close += [k for k in difflib.get_close_matches(name, list(known), n=3, cutoff=0.3) if k not in close]
    return f"; closest: {', '.join(close)}" if close else ""


@dataclass(frozen=True)
class FitFunction:
    """A registered model function ``func(x, **params) -> y``."""

    name: str
    func: Callable[..., Any]
    params: tuple[str, ...]
    units: Mapping[str, str]
    description: str = ""


def register_fit_function(name: str, func: Callable[..., Any], params: Sequence[str], *,
                          units: Mapping[str, str] | None = None, description: str = "") -> FitFunction:
    """Register ``func(x, **params)`` as a fit model under a dotted ``name``.

    The name must contain a dot (``"mylab.damped_sine"``), so that it can
    never be read as an expression.  Registering the same name twice with
    another function is an error.

    Examples
    --------
    >>> import numpy as np
    >>> from pyltpda.fitting import register_fit_function
    >>> spec = register_fit_function("doc.expdecay", lambda x, A, tau: A * np.exp(-x / tau),
    ...                              ["A", "tau"])
    >>> spec.params
    ('A', 'tau')
    """
    if not isinstance(name, str) or "." not in name or not all(
            part.isidentifier() for part in name.split(".")):
        raise ParameterError(f"fit function name {name!r} must be dotted identifiers, e.g. 'mylab.model'")
    if not callable(func):
        raise ParameterTypeError(f"fit function {name!r}: func must be callable")
    if isinstance(params, str) or not params or not all(isinstance(p, str) and p.isidentifier()
                                                           for p in params):
        raise ParameterError(f"fit function {name!r}: params={params!r} must be a list of identifiers")
    if len(set(params)) != len(params):
        raise ParameterError(f"fit function {name!r}: parameter names must be unique")
    spec = FitFunction(name, func, tuple(params), MappingProxyType(dict(units or {})), description)
    old = _FUNCTIONS.get(name)
    if old is not None and (old.func is not func or old.params != spec.params):
        raise ParameterError(f"fit function {name!r} is already registered (with another function)")
    _FUNCTIONS[name] = spec
    return spec


def fit_function(name: str, params: Sequence[str], *, units: Mapping[str, str] | None = None,
                 description: str = "") -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Decorator form of :func:`register_fit_function`; returns the function unchanged.

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> @lt.fitting.fit_function("doc.line", ["a", "b"])
    ... def line(x, a, b):
    ...     return a + b * x
    >>> d = lt.XYData([1.0, 3.0, 5.0], x=[0.0, 1.0, 2.0])
    >>> lt.xfit(d, "doc.line", p0={"a": 0.0, "b": 1.0}).values.round(8)
    array([1., 2.])
    """
    def decorate(func: Callable[..., Any]) -> Callable[..., Any]:
        register_fit_function(name, func, params, units=units, description=description)
        return func

    return decorate


def fit_functions() -> Mapping[str, FitFunction]:
    """The registered fit functions, by name (read-only)."""
    return MappingProxyType(_FUNCTIONS)


def get_fit_function(name: str) -> FitFunction:
    spec = _FUNCTIONS.get(name)
    if spec is None:
        raise ParameterError(f"fit function {name!r} is not registered{suggest(name, list(_FUNCTIONS))}; "
                             "register it (pyltpda.fitting.register_fit_function) — e.g. import the "
                             "module that does — before fitting or rebuilding")
    return spec


class CurveModel:
    """A model ``y = f(x; θ)`` with named parameters (picklable)."""

    names: tuple[str, ...] = ()

    def __call__(self, x: np.ndarray, theta: np.ndarray) -> np.ndarray:  # pragma: no cover
        raise NotImplementedError

    def describe(self) -> dict[str, Any]:  # pragma: no cover
        raise NotImplementedError

    def units(self) -> dict[str, str]:
        return {}


def expression_names(expr: str) -> list[str]:
    """Free names of an expression in order of first appearance (functions and constants excluded)."""
    tree = _expr._parse(expr)
    calls = {id(n.func) for n in ast.walk(tree) if isinstance(n, ast.Call)}
    out: list[str] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Name) and id(node) not in calls and node.id not in _expr.CONSTANTS \
                and node.id not in out:
            out.append(node.id)
    # ast.walk is breadth-first; order by position in the text instead
    pos: dict[str, tuple[int, int]] = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.Name) and node.id in out:
            key = (node.lineno, node.col_offset)
            pos[node.id] = min(pos.get(node.id, key), key)
    return sorted(out, key=lambda n: pos[n])


def compile_expression(expr: str) -> Callable[[Mapping[str, Any]], Any]:
    """The expression as a tree of closures ``env -> value`` (no ``eval``, no code objects).

    The expression is first validated by the core's safe evaluator
    (:mod:`pyltpda.objects.expression`: only numbers, names, arithmetic,
    comparisons and whitelisted functions); the closures apply the same
    operator and function tables, so the values are those of
    :func:`~pyltpda.objects.expression.evaluate`, several times faster when
    the same expression is evaluated again and again.
    """
    tree = _expr._parse(expr).body
    _expr.validate(expr, tuple(expression_names(expr)))
    return _compile(tree)


def _scalar_above(x: Any, limit: float) -> bool:
    return bool(np.isscalar(x)) and bool(np.abs(x) > limit)


def _compile(node: ast.AST) -> Callable[[Mapping[str, Any]], Any]:
    if isinstance(node, ast.Constant):
        value: Any = node.value
        if isinstance(value, int) and abs(value) > 2**53:
            value = np.float64(value) if abs(value) < 2**1023 else (np.inf if value > 0 else -np.inf)
        return lambda env: value
    if isinstance(node, ast.Name):
        name = node.id

        def lookup(env: Mapping[str, Any]) -> Any:
            if name in env:
                return env[name]
            if name in _expr.CONSTANTS:
                return _expr.CONSTANTS[name]
            raise ParameterError(f"expression: unknown name {name!r}")

        return lookup
    if isinstance(node, ast.BinOp):
        left, right = _compile(node.left), _compile(node.right)
        if type(node.op) in _expr._BOOL:
            bop = _expr._BOOL[type(node.op)]
            return lambda env: bop(left(env), right(env))
        op: Callable[[Any, Any], Any] = _expr._BINOPS[type(node.op)]
        is_pow = isinstance(node.op, ast.Pow)

        def binop(env: Mapping[str, Any]) -> Any:
            a: Any = left(env)
            b: Any = right(env)
            if is_pow and _scalar_above(b, 1e4) and _scalar_above(a, 1.0):
                raise ParameterError("expression: exponent too large")
            if isinstance(a, int | float | complex) and isinstance(b, int | float | complex):
                a = np.complex128(a) if isinstance(a, complex) else np.float64(a)
            return op(a, b)

        return binop
    if isinstance(node, ast.UnaryOp):
        operand = _compile(node.operand)
        uop: Any = _expr._UNARY[type(node.op)]
        return lambda env: uop(operand(env))
    if isinstance(node, ast.Compare):
        first = _compile(node.left)
        rest = [(_expr._COMPARE[type(op)], _compile(c)) for op, c in zip(node.ops, node.comparators,
                                                                          strict=True)]

        def compare(env: Mapping[str, Any]) -> Any:
            left_v = first(env)
            result: Any = True
            for cop, comp in rest:
                right_v = comp(env)
                result = np.logical_and(result, cop(left_v, right_v))
                left_v = right_v
            return result

        return compare
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name):
        func = _expr.FUNCTIONS[node.func.id]
        fname = node.func.id
        args = [_compile(a) for a in node.args]

        def call(env: Mapping[str, Any]) -> Any:
            values = [a(env) for a in args]
            try:
                return func(*values)
            except (TypeError, ValueError) as exc:
                raise ParameterError(f"expression: {fname}(...) with {len(values)} argument(s): "
                                     f"{exc}") from None

        return call
    raise ParameterError(f"expression: {type(node).__name__} is not allowed")  # pragma: no cover


class ExpressionModel(CurveModel):
    """A safe arithmetic expression in the x variable (``t``, ``f`` with ``s = 2πif``, or ``x``)."""

    def __init__(self, expr: str, xvar: str, names: Sequence[str] | None) -> None:
        _expr.validate(expr, tuple(expression_names(expr)))
        free = expression_names(expr)
        axis = {xvar, "x"} | ({"s"} if xvar == "f" else set())
        found = [n for n in free if n not in axis]
        if names is None:
            names = found
        else:
            names = list(names)
            for n in names:
                if n not in found:
                    raise ParameterError(f"parameter {n!r} does not appear in the model {expr!r}"
                                         f"{suggest(n, found)} (its parameters: {', '.join(found) or 'none'})")
            missing = [n for n in found if n not in names]
            if missing:
                raise ParameterError(f"the model {expr!r} also uses {', '.join(missing)}: give "
                                     "start values for every parameter (p0)")
        if not names:
            raise ParameterError(f"the model {expr!r} has no parameters (x is {xvar!r})")
        self.expr = expr
        self.xvar = xvar
        self.names = tuple(names)
        self._tree: Any = None

    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        state["_tree"] = None  # re-parsed on first use
        return state

    def __call__(self, x: np.ndarray, theta: np.ndarray) -> np.ndarray:
        env: dict[str, Any] = {self.xvar: x, "x": x}
        if self.xvar == "f":
            env["s"] = 2j * np.pi * x
        env.update({n: float(v) for n, v in zip(self.names, theta, strict=True)})
        if self._tree is None:  # parse and compile once (fits evaluate the model many times)
            self._tree = compile_expression(self.expr)
        with np.errstate(all="ignore"):
            y = self._tree(env)
        return np.broadcast_to(np.asarray(y), x.shape)

    def describe(self) -> dict[str, Any]:
        return {"kind": "expression", "expression": self.expr, "x": self.xvar}


class FunctionModel(CurveModel):
    """A registered Python function (the history records its name only)."""

    def __init__(self, name: str, names: Sequence[str] | None) -> None:
        spec = get_fit_function(name)
        if names is not None:
            for n in names:
                if n not in spec.params:
                    raise ParameterError(f"fit function {name!r} has no parameter {n!r}"
                                         f"{suggest(n, spec.params)} (parameters: {', '.join(spec.params)})")
            missing = [n for n in spec.params if n not in names]
            if missing:
                raise ParameterError(f"give start values for {', '.join(missing)} (p0) of {name!r}")
        self.name = name
        self.names = spec.params

    def __call__(self, x: np.ndarray, theta: np.ndarray) -> np.ndarray:
        spec = get_fit_function(self.name)
        y = spec.func(x, **{n: float(v) for n, v in zip(self.names, theta, strict=True)})
        return np.broadcast_to(np.asarray(y), x.shape)

    def describe(self) -> dict[str, Any]:
        return {"kind": "function", "name": self.name}

    def units(self) -> dict[str, str]:
        return dict(get_fit_function(self.name).units)


class SSMResponseModel(CurveModel):
    """The frequency response of one input → one output of a state-space model (x = f in Hz)."""

    def __init__(self, model: Any, names: Sequence[str], input: str, output: str) -> None:
        from pyltpda.ssm.blocks import resolve

        known = model.settable_parameters
        for n in names:
            if n not in known:
                raise ParameterError(f"the model {model.name!r} has no settable parameter {n!r}"
                                     f"{suggest(n, known)} (settable: {', '.join(known) or 'none'})")
        ii = resolve(input, model.inputs, "input")
        oo = resolve(output, model.outputs, "output")
        if len(ii) != 1 or len(oo) != 1:
            raise ParameterError(f"input={input!r} and output={output!r} must each name one port")
        self.recipe = model._recipe
        self.fixed = model._fixed
        self.timestep = model.timestep
        self.i, self.o = ii[0], oo[0]
        self.names = tuple(names)
        self.input, self.output = input, output
        self.param_units = {n: str(model.parameters[n].units) if n in model.parameters else ""
                            for n in names}

    def __call__(self, x: np.ndarray, theta: np.ndarray) -> np.ndarray:
        from pyltpda.ssm import _freqresp
        from pyltpda.ssm.model import replay

        core = replay(self.recipe, self.fixed, dict(zip(self.names, map(float, theta), strict=True)))
        H = _freqresp.freqresp(core.A, core.B[:, [self.i]], core.C[[self.o], :],
                               core.D[np.ix_([self.o], [self.i])], x, self.timestep)
        return H[:, 0, 0]

    def describe(self) -> dict[str, Any]:
        return {"kind": "ssm response", "input": self.input, "output": self.output}

    def units(self) -> dict[str, str]:
        return dict(self.param_units)
