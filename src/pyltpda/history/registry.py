"""The operation registry: one place that knows every public operation.

An operation is a plain function decorated with :func:`operation`.  Calling
the decorated function runs the function and attaches a new history
:class:`~pyltpda.history.node.Node` to every object it returns.  Because the
registry knows each operation's name, version, signature and category, a
history can be printed as a script, replayed (:func:`pyltpda.rebuild`),
replayed with changed parameters, documented (:func:`describe`) and listed
in the method catalogue (:func:`operations`).

Operations declared with ``methods=(TimeSeries, ...)`` also become methods
of those classes (``ts.psd(...)`` is ``psd(ts, ...)``), so that one
definition serves the function-first and the method API.
"""

from __future__ import annotations

import functools
import inspect
import secrets
import textwrap
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

from pyltpda.errors import HistoryError, ParameterError
from pyltpda.history.encoding import encode, is_pyltpda_object
from pyltpda.history.node import Node
from pyltpda.validation import as_int, renames_of, translate_renamed

__all__ = ["Operation", "describe", "get_operation", "operation", "operations"]

_REGISTRY: dict[str, Operation] = {}


def _package_version() -> str:
    from pyltpda._version import __version__

    return __version__


#: Binary operators: the special methods installed on the operand classes (self, reflected).
BINARY_OPERATORS: dict[str, tuple[str, str]] = {
    "+": ("__add__", "__radd__"), "-": ("__sub__", "__rsub__"), "*": ("__mul__", "__rmul__"),
    "/": ("__truediv__", "__rtruediv__"), "**": ("__pow__", "__rpow__"),
}
#: Unary operators and their special method.
UNARY_OPERATORS: dict[str, str] = {"-": "__neg__"}

#: Parameters that only change how an operation displays its work (progress bars), never its
#: result: they are passed to the function but not recorded, so a rebuild uses their default.
DISPLAY_PARAMETERS = frozenset({"progress"})


@dataclass(frozen=True)
class Operation:
    """A registered operation.

    ``attachments`` lists where the operation appears on classes, as
    ``(class name, attribute, kind)`` with kind ``"method"`` (``obj.attr(...)``),
    ``"constructor"`` (``Class.attr(...)``, a static method), ``"operator"``
    (a special method such as ``__add__``) or ``"reflected"`` (``__radd__``: the operands
    swapped).
    """

    name: str
    func: Callable[..., Any]
    category: str
    version: int
    signature: inspect.Signature
    script: str
    summary: str
    doc: str
    random: bool = False
    methods: tuple[str, ...] = field(default=())
    method_name: str | None = None
    attachments: tuple[tuple[str, str, str], ...] = field(default=())
    display: frozenset[str] = field(default=frozenset())

    @property
    def parameters(self) -> list[str]:
        return list(self.signature.parameters)

    def _keyword_hint(self, kwargs: dict[str, Any]) -> str:
        """``"; did you mean 'navs'?"`` for a mistyped keyword argument."""
        from pyltpda._suggest import did_you_mean

        if any(p.kind is inspect.Parameter.VAR_KEYWORD for p in self.signature.parameters.values()):
            return ""
        unknown = [k for k in kwargs if k not in self.signature.parameters]
        return did_you_mean(unknown[0], self.parameters) if unknown else ""

    def call(self, *args: Any, **kwargs: Any) -> Any:
        """Run the operation and record its history on the result(s)."""
        renamed = renames_of(self.func)
        if renamed is not None:  # deprecated parameter names: warn, record the new name
            kwargs = translate_renamed(kwargs, renamed[0], self.name, renamed[1])
        try:
            bound = self.signature.bind(*args, **kwargs)
        except TypeError as exc:
            raise ParameterError(f"{self.name}: {exc}{self._keyword_hint(kwargs)}") from None
        bound.apply_defaults()
        arguments = dict(bound.arguments)
        # Flatten **kwargs-style parameters into the recorded dict.
        for pname, p in self.signature.parameters.items():
            if p.kind is inspect.Parameter.VAR_KEYWORD:
                arguments.update(arguments.pop(pname))
        if self.random and arguments.get("seed") is None:
            arguments["seed"] = secrets.randbits(63)
        elif self.random:
            arguments["seed"] = as_int(arguments["seed"], "seed", minimum=0, opname=self.name)
        # Value objects (a Window, ...) are replaced by their recorded form before the call, so
        # that the function sees exactly what a rebuild will give it.
        arguments = {k: recorded_value(v) for k, v in arguments.items()}
        display = {k: arguments.pop(k) for k in self.display if k in arguments}
        encoded, parents = encode(arguments)
        result = self._run({**arguments, **display})
        nodes_parents = tuple(p.history.node for p in parents)
        version = _package_version()
        shared: dict[str, Any] = {}  # sibling outputs share the serialised parameters

        def attach(obj: Any, output: int | str | None) -> Any:
            if not is_pyltpda_object(obj):
                raise HistoryError(f"operation {self.name!r} returned {type(obj).__name__}, "
                                   "not a pyltpda object")
            node = Node(self.name, self.version, encoded, nodes_parents, output, version,
                        _cache=shared)
            return obj._with_history(node)

        if is_pyltpda_object(result):
            return attach(result, None)
        if isinstance(result, tuple | list):
            return type(result)(attach(obj, i) for i, obj in enumerate(result))
        if isinstance(result, dict):
            return {k: attach(obj, k) for k, obj in result.items()}
        raise HistoryError(f"operation {self.name!r} returned {type(result).__name__}")

    def split_arguments(self, arguments: Mapping[str, Any]) -> tuple[list[Any], dict[str, Any]]:
        """(positional, keyword) arguments for the function from a name → value mapping.

        Positional-only parameters, and when the function takes ``*args`` every
        parameter up to them, go positionally, in signature order.
        """
        keywords = dict(arguments)
        positional: list[Any] = []
        params = self.signature.parameters.values()
        has_var = any(p.kind is inspect.Parameter.VAR_POSITIONAL for p in params)
        for p in params:
            if p.kind is inspect.Parameter.VAR_POSITIONAL:
                positional.extend(keywords.pop(p.name, ()))
                break
            if p.kind is inspect.Parameter.POSITIONAL_ONLY or \
                    (has_var and p.kind is inspect.Parameter.POSITIONAL_OR_KEYWORD):
                positional.append(keywords.pop(p.name))
        return positional, keywords

    def _run(self, arguments: dict[str, Any]) -> Any:
        positional, keywords = self.split_arguments(arguments)
        return self.func(*positional, **keywords)


def recorded_value(value: Any) -> Any:
    """``value`` as an operation records it: value objects give their recorded form.

    A value object (for example :class:`~pyltpda.spectral.windows.Window`) is a parameter, not
    data: it defines ``_recorded_value()`` returning plain values (a name, a dict of numbers),
    and the operation receives and records that instead of the object.  Lists, tuples and dicts
    are searched; arrays and pyltpda objects are left alone.
    """
    hook = getattr(type(value), "_recorded_value", None)
    if hook is not None and not is_pyltpda_object(value):
        return hook(value)
    if isinstance(value, list | tuple) and not hasattr(value, "_fields"):
        converted = [recorded_value(v) for v in value]
        if any(a is not b for a, b in zip(converted, value, strict=True)):
            return type(value)(converted)
        return value
    if type(value) is dict:
        converted_d = {k: recorded_value(v) for k, v in value.items()}
        if any(converted_d[k] is not v for k, v in value.items()):
            return converted_d
    return value


def operation(
    name: str | None = None,
    *,
    category: str,
    version: int = 1,
    script: str | None = None,
    methods: Iterable[type] = (),
    method_name: str | None = None,
    aliases: Iterable[str] = (),
    constructor_of: type | None = None,
    random: bool = False,
) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Register ``func`` as a recorded operation, and declare where it appears on classes.

    This decorator is the only way pyltpda attaches operations to its classes; the typed
    method surface (``pyltpda/_methods.pyi``) is generated from what it declares.

    Parameters
    ----------
    name : str, optional
        Registry name (default: the function's name).  Names are unique.
    category : str
        Catalogue section, e.g. ``"arithmetic"``, ``"spectral"``.
    version : int
        Bump when the operation's results change, so old histories are
        recognisable.
    script : str, optional
        How :meth:`History.to_script` writes a call: ``"method"`` (first
        argument is the object: ``a.name(...)``), ``"function:lt.qualname"``
        (``lt.qualname(...)``), ``"operator:+"`` (binary operator) or
        ``"unary:-"``.  Default: ``"method"`` if ``methods`` is given,
        ``"function:lt.<Class>.<name>"`` for a constructor, else
        ``"function:lt.<name>"``.
    methods : classes
        Classes that get the operation as a method ``obj.<method_name>(...)``.  For an operator
        (``script="operator:+"`` or ``"unary:-"``) they get the operator's special methods
        instead (``__add__`` and the reflected ``__radd__``, ``__neg__``).
    method_name : str, optional
        Name of the method or constructor (default ``name``).
    aliases : str
        Further attribute names for the same method (``phase`` for ``angle``, ``__abs__``).
    constructor_of : class, optional
        The class that gets the operation as a class-level constructor,
        ``Class.<method_name>(...)`` (a static method: ``MIIR.lowpass``, ``TimeSeries.sine``).
    random : bool
        The operation draws random numbers from a ``seed`` parameter; when
        called with ``seed=None`` a seed is drawn and recorded.

    Notes
    -----
    A parameter named ``progress`` is a display option: it is passed to the function but not
    recorded (a rebuild uses its default), so that showing a progress bar never changes a
    history.
    """

    def decorate(func: Callable[..., Any]) -> Callable[..., Any]:
        opname = name or func.__name__
        if opname in _REGISTRY:
            raise ValueError(f"operation {opname!r} is already registered")
        sig = inspect.signature(func)
        if random and "seed" not in sig.parameters:
            raise ValueError(f"random operation {opname!r} must take a 'seed' parameter")
        methods_t = tuple(methods)
        if methods_t and constructor_of is not None:
            raise ValueError(f"operation {opname!r}: give methods= or constructor_of=, not both")
        attr = method_name or opname
        if script is not None:
            how = script
        elif constructor_of is not None:
            how = f"function:lt.{constructor_of.__name__}.{attr}"
        else:
            how = "method" if methods_t else f"function:lt.{opname}"
        attachments = _attachments(opname, how, methods_t, attr, tuple(aliases), constructor_of)
        doc = inspect.getdoc(func) or ""
        op = Operation(
            name=opname, func=func, category=category, version=version, signature=sig,
            script=how, summary=doc.split("\n\n")[0].replace("\n", " "), doc=doc,
            random=random, methods=tuple(c.__name__ for c in methods_t),
            method_name=attr if methods_t and how == "method" else None,
            attachments=tuple((cls.__name__, a, kind) for cls, a, kind in attachments),
            display=DISPLAY_PARAMETERS & frozenset(sig.parameters),
        )
        _REGISTRY[opname] = op

        @functools.wraps(func)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            return op.call(*args, **kwargs)

        wrapper.operation = op  # type: ignore[attr-defined]
        for cls, attribute, kind in attachments:
            _attach(cls, attribute, kind, wrapper, op)
        return wrapper

    return decorate


def _attachments(opname: str, how: str, methods: tuple[type, ...], attr: str,
                 aliases: tuple[str, ...], constructor_of: type | None
                 ) -> list[tuple[type, str, str]]:
    """Where an operation appears: (class, attribute, kind) triples."""
    if constructor_of is not None:
        return [(constructor_of, a, "constructor") for a in (attr, *aliases)]
    kind_, _, symbol = how.partition(":")
    if kind_ in ("operator", "unary") and methods:
        table = BINARY_OPERATORS if kind_ == "operator" else UNARY_OPERATORS
        if symbol not in table:
            raise ValueError(f"operation {opname!r}: unknown operator {symbol!r}")
        if kind_ == "operator":
            forward, reflected = BINARY_OPERATORS[symbol]
            named = [(forward, "operator"), (reflected, "reflected")]
        else:
            named = [(UNARY_OPERATORS[symbol], "operator")]
        named += [(a, "operator") for a in aliases]
        return [(cls, a, kind) for cls in methods for a, kind in named]
    return [(cls, a, "method") for cls in methods for a in (attr, *aliases)]


def _attach(cls: type, attribute: str, kind: str, wrapper: Callable[..., Any], op: Operation) -> None:
    if attribute in cls.__dict__:
        raise ValueError(f"operation {op.name!r}: {cls.__name__}.{attribute} is already defined")
    if kind == "constructor":
        setattr(cls, attribute, staticmethod(wrapper))
    elif kind == "reflected":
        # the reflected operator: ``other + obj`` calls ``obj.__radd__(other)`` = add(other, obj)
        def reflected(self: Any, other: Any) -> Any:
            return op.call(other, self)

        reflected.__name__ = reflected.__qualname__ = attribute
        reflected.__doc__ = f"``other {op.script.partition(':')[2]} self`` (see :func:`{op.name}`)."
        setattr(cls, attribute, reflected)
    else:
        setattr(cls, attribute, wrapper)


def get_operation(name: str) -> Operation:
    """Return the registered operation ``name``; :class:`HistoryError` if unknown."""
    try:
        return _REGISTRY[name]
    except (KeyError, TypeError):
        raise HistoryError(f"unknown operation {name!r}: it is not in pyltpda's registry") from None


def operations(category: str | None = None) -> dict[str, list[str]]:
    """All registered operations by category (sorted), optionally one category only.

    Examples
    --------
    >>> import pyltpda as lt
    >>> "add" in lt.operations()["arithmetic"]
    True
    """
    _ensure_loaded()
    cats: dict[str, list[str]] = {}
    for op in _REGISTRY.values():
        if category is None or op.category == category:
            cats.setdefault(op.category, []).append(op.name)
    return {k: sorted(v) for k, v in sorted(cats.items())}


def registry() -> Mapping[str, Operation]:
    """Read-only view of the registry."""
    _ensure_loaded()
    return dict(_REGISTRY)


class Description(str):
    """The text of :func:`describe`; the REPL shows it as text (not as a quoted string)."""

    __slots__ = ()

    def __repr__(self) -> str:
        return str(self)

    def _repr_pretty_(self, printer: Any, cycle: bool) -> None:
        printer.text(str(self))


def describe(name: str, *, file: Any = None) -> str:
    """Describe an operation's parameters, defaults and documentation.

    Returns the text (a ``str`` that the REPL and Jupyter show as text); prints it
    only when ``file`` is given (e.g. ``file=sys.stdout``).

    Examples
    --------
    >>> import pyltpda as lt
    >>> text = lt.describe("sine")
    >>> text.split()[:3]
    ['sine', '(category:', 'constructors,']
    """
    op = get_operation(name)
    lines = [f"{op.name}  (category: {op.category}, version {op.version})", ""]
    lines.append("Parameters (defaults):")
    for pname, p in op.signature.parameters.items():
        default = "" if p.default is inspect.Parameter.empty else f" = {p.default!r}"
        kind = ""
        if p.kind is inspect.Parameter.VAR_POSITIONAL:
            kind = "*"
        elif p.kind is inspect.Parameter.VAR_KEYWORD:
            kind = "**"
        lines.append(f"  {kind}{pname}{default}")
    if op.methods:
        lines.append("")
        lines.append("Method of: " + ", ".join(op.methods))
    lines += ["", textwrap.indent(op.doc, "  ")]
    text = Description("\n".join(lines))
    if file is not None:
        print(text, file=file)
    return text


def _ensure_loaded() -> None:
    # Importing the package registers every operation; make sure it happened.
    import pyltpda  # noqa: F401


def check_node(node: Node) -> Operation:
    """Validate that ``node`` names a registered operation with declared parameters."""
    op = get_operation(node.op)
    declared = op.signature.parameters
    takes_kwargs = any(p.kind is inspect.Parameter.VAR_KEYWORD for p in declared.values())
    renamed = renames_of(op.func)
    old_names = renamed[0] if renamed is not None else {}
    for pname in node.params:
        if pname not in declared and pname not in old_names and not takes_kwargs:
            raise HistoryError(f"operation {node.op!r} has no parameter {pname!r} "
                               f"(declared: {', '.join(declared)})")
    if node.version > op.version:
        raise HistoryError(f"operation {node.op!r} version {node.version} is newer than this "
                           f"pyltpda's version {op.version}")
    return op
