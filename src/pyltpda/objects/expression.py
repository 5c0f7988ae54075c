"""Safe evaluation of arithmetic expressions of ``t`` (never ``eval``).

The expression is parsed with :mod:`ast` and walked node by node.  Only
numbers, the names in :data:`NAMES`, arithmetic and comparison operators,
and calls of the whitelisted numpy functions in :data:`FUNCTIONS` are
allowed; attribute access, subscripts, lambdas, comprehensions and every
other construct are refused with :class:`~pyltpda.errors.ParameterError`.

Examples
--------
>>> import numpy as np
>>> from pyltpda.objects.expression import evaluate
>>> evaluate("2*sin(2*pi*t)", {"t": np.array([0.0, 0.25])})
array([0., 2.])
"""

from __future__ import annotations

import ast
import operator
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from pyltpda._suggest import did_you_mean
from pyltpda.errors import ParameterError

__all__ = ["CONSTANTS", "FUNCTIONS", "MAX_WORK", "evaluate", "validate"]

FUNCTIONS: Mapping[str, Any] = {
    name: getattr(np, name)
    for name in (
        "sin", "cos", "tan", "arcsin", "arccos", "arctan", "arctan2", "sinh", "cosh", "tanh",
        "exp", "log", "log10", "log2", "sqrt", "abs", "sign", "floor", "ceil", "round",
        "heaviside", "hypot", "maximum", "minimum", "where", "real", "imag", "conj", "angle",
        "mod", "power", "sinc", "exp2", "expm1", "log1p", "fmod",
    )
} | {"asin": np.arcsin, "acos": np.arccos, "atan": np.arctan, "atan2": np.arctan2,
     "square": lambda t: np.sign(np.sin(t)), "step": lambda t: np.heaviside(t, 1.0)}

CONSTANTS: Mapping[str, float | complex] = {"pi": np.pi, "e": np.e, "inf": np.inf, "j": 1j, "i": 1j}

_BINOPS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
           ast.Div: operator.truediv, ast.Pow: operator.pow, ast.Mod: operator.mod,
           ast.FloorDiv: operator.floordiv}
_UNARY: dict[type[ast.unaryop], Callable[[Any], Any]] = {ast.UAdd: operator.pos, ast.USub: operator.neg}
_COMPARE = {ast.Lt: operator.lt, ast.LtE: operator.le, ast.Gt: operator.gt, ast.GtE: operator.ge,
            ast.Eq: operator.eq, ast.NotEq: operator.ne}
_BOOL = {ast.BitAnd: np.logical_and, ast.BitOr: np.logical_or}
#: Scalar numbers, Python's or numpy's (the walker's other values are arrays and booleans).
_NUMBER = (int, float, complex, np.integer, np.floating, np.complexfloating)
_MAX_LENGTH = 10_000
_MAX_DEPTH = 100


def _parse(expr: str) -> ast.Expression:
    if not isinstance(expr, str):
        raise ParameterError(f"expression={expr!r} must be a string")
    if len(expr) > _MAX_LENGTH:
        raise ParameterError(f"expression of {len(expr)} characters is longer than {_MAX_LENGTH}")
    try:
        return ast.parse(expr.replace("^", "**"), mode="eval")
    except (SyntaxError, ValueError, RecursionError, MemoryError) as exc:
        shown = expr if len(expr) <= 80 else expr[:77] + "..."
        raise ParameterError(f"expression={shown!r} is not valid: {exc}") from None


def validate(expr: str, variables: tuple[str, ...] = ("t",)) -> None:
    """Check that ``expr`` uses only allowed constructs and names."""
    with np.errstate(all="ignore"):
        _Walker(dict.fromkeys(variables, 0.0), dry=True).visit(_parse(expr).body, 0)


#: Most element operations one evaluation may ask for (operations in the expression × samples):
#: about a few seconds of numpy work.  ``sin(2*pi*t)`` on 10⁸ samples is 4·10⁸.
MAX_WORK = 2_000_000_000


def evaluate(expr: str, variables: Mapping[str, Any]) -> Any:
    """Evaluate ``expr`` with the given variables (e.g. ``{"t": array}``).

    ``^`` means power, as in LTPDA/MATLAB.  An expression whose operations
    times the variables' size exceed :data:`MAX_WORK` is refused before any
    is computed.
    """
    tree = _parse(expr)
    size = max((int(np.size(v)) for v in variables.values()), default=1)
    ops = sum(isinstance(n, ast.BinOp | ast.UnaryOp | ast.Compare | ast.Call) for n in ast.walk(tree))
    if ops * size > MAX_WORK:
        raise ParameterError(f"expression of {ops} operations on {size} samples asks for "
                             f"{ops * size:.3g} element operations, more than MAX_WORK={MAX_WORK:.3g}")
    with np.errstate(all="ignore"):
        return _Walker(dict(variables)).visit(tree.body, 0)


def _kind(value: Any) -> str:
    arr = np.asarray(value)
    return f"an array of {arr.dtype}" if arr.ndim else f"{arr.dtype} {value!r}"


class _Walker:
    def __init__(self, variables: dict[str, Any], dry: bool = False) -> None:
        self.variables = variables
        self.dry = dry

    def visit(self, node: ast.AST, depth: int) -> Any:
        if depth > _MAX_DEPTH:
            raise ParameterError("expression is nested too deeply")
        d = depth + 1
        if isinstance(node, ast.Constant):
            if isinstance(node.value, bool) or not isinstance(node.value, int | float | complex):
                raise ParameterError(f"expression: constant {node.value!r} is not a number")
            if isinstance(node.value, int) and abs(node.value) > 2**53:
                return np.float64(node.value) if abs(node.value) < 2**1023 else \
                    (np.inf if node.value > 0 else -np.inf)  # large literals as floats, inf beyond
            return node.value
        if isinstance(node, ast.Name):
            if node.id in self.variables:
                return self.variables[node.id]
            if node.id in CONSTANTS:
                return CONSTANTS[node.id]
            names = sorted(set(self.variables) | set(CONSTANTS))
            if node.id in FUNCTIONS:
                raise ParameterError(f"expression: {node.id!r} is a function: call it, "
                                     f"e.g. {node.id}({next(iter(self.variables), 'x')})")
            hint = did_you_mean(node.id, [*names, *FUNCTIONS])
            raise ParameterError(f"expression: unknown name {node.id!r}{hint} (allowed: {', '.join(names)})")
        if isinstance(node, ast.BinOp):
            if type(node.op) in _BOOL:
                return _BOOL[type(node.op)](self.visit(node.left, d), self.visit(node.right, d))
            if type(node.op) not in _BINOPS:
                raise ParameterError(f"expression: operator {type(node.op).__name__} is not allowed")
            left, right = self.visit(node.left, d), self.visit(node.right, d)
            if isinstance(node.op, ast.Pow) and isinstance(right, _NUMBER) and np.abs(right) > 1e4 and \
                    isinstance(left, _NUMBER) and np.abs(left) > 1:
                raise ParameterError("expression: exponent too large")
            if isinstance(left, int | float | complex) and isinstance(right, int | float | complex):
                # two Python numbers: compute in numpy (inf/nan, as for arrays), never with
                # Python's unbounded integers ((9**9999)**9999 would run for hours)
                left = np.complex128(left) if isinstance(left, complex) else np.float64(left)
            try:
                return _BINOPS[type(node.op)](left, right)
            except (ValueError, TypeError, ArithmeticError) as exc:
                # e.g. integers to negative integer powers: n**-1 with an integer sample index
                raise ParameterError(f"expression: {type(node.op).__name__} of "
                                     f"{_kind(left)} and {_kind(right)}: {exc}") from None
        if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
            return _UNARY[type(node.op)](self.visit(node.operand, d))
        if isinstance(node, ast.Compare):
            left = self.visit(node.left, d)
            result: Any = True
            for op, comp in zip(node.ops, node.comparators, strict=True):
                if type(op) not in _COMPARE:
                    raise ParameterError(f"expression: comparison {type(op).__name__} is not allowed")
                right = self.visit(comp, d)
                result = np.logical_and(result, _COMPARE[type(op)](left, right))
                left = right
            return result
        if isinstance(node, ast.Call):
            if not isinstance(node.func, ast.Name) or node.func.id not in FUNCTIONS:
                raise ParameterError(_call_refused(node.func))
            if node.keywords:
                raise ParameterError("expression: keyword arguments are not allowed")
            args = [self.visit(a, d) for a in node.args]
            if self.dry:
                return 0.0
            try:
                return FUNCTIONS[node.func.id](*args)
            except (TypeError, ValueError) as exc:
                raise ParameterError(f"expression: {node.func.id}(...) with {len(args)} "
                                     f"argument(s): {exc}") from None
        raise ParameterError(f"expression: {_source(node)!r} is not allowed "
                             f"({_KINDS.get(type(node).__name__, type(node).__name__)}); use numbers, t, "
                             "arithmetic, comparisons and the allowed functions")


_KINDS = {"Attribute": "attribute access", "Subscript": "indexing", "Lambda": "a lambda",
          "List": "a list", "Tuple": "a tuple", "Set": "a set", "Dict": "a dict",
          "ListComp": "a comprehension", "SetComp": "a comprehension", "DictComp": "a comprehension",
          "GeneratorExp": "a generator", "IfExp": "a conditional expression (use where(...))",
          "BoolOp": "and/or (use & and |)", "Starred": "unpacking", "JoinedStr": "a string",
          "NamedExpr": "an assignment", "Await": "await", "Yield": "yield", "Slice": "a slice"}


def _source(node: ast.AST, limit: int = 40) -> str:
    """The expression text of ``node`` (shortened), never a dump of the syntax tree."""
    try:
        text = ast.unparse(node)
    except Exception:  # pragma: no cover - unparse handles every expression node
        text = type(node).__name__
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _call_refused(func: ast.AST) -> str:
    allowed = ", ".join(sorted(FUNCTIONS))
    if isinstance(func, ast.Attribute) and func.attr in FUNCTIONS:
        return (f"expression: {_source(func)}(...) is not allowed: call functions by their bare "
                f"name, e.g. {func.attr}(t) (allowed: {allowed})")
    if isinstance(func, ast.Name):
        return f"expression: function {func.id!r} is not allowed{did_you_mean(func.id, FUNCTIONS)} (allowed: {allowed})"
    return f"expression: calling {_source(func)!r} is not allowed (allowed functions: {allowed})"
