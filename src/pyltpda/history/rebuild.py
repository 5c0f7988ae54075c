"""Re-running a history through the registry (never by evaluating text)."""

from __future__ import annotations

import gc
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, overload

from pyltpda.errors import HistoryError
from pyltpda.history.encoding import decode, is_pyltpda_object
from pyltpda.history.node import Node, topological
from pyltpda.history.registry import Operation, check_node

__all__ = ["CROSS_MACHINE_RTOL", "Verification", "rebuild", "verify"]

#: Tolerance of the reproducibility guarantee across machines, relative to each array's largest
#: magnitude: compiled kernels vectorise sums and fuse multiply-adds as the CPU allows, so another
#: CPU (or compile target) may round differently (measured: LPSD ~1e-15, long simulations
#: ~1e-12).  On one machine and build the guarantee is exact.
CROSS_MACHINE_RTOL = 1e-9


def _progress(total: int, enabled: bool | None) -> Any:
    from pyltpda._progress import progress

    return progress(total=total, desc="rebuild", enabled=enabled)


def rebuild(obj: Any, changes: Mapping[Any, Mapping[str, Any]] | None = None, *,
            inputs: Mapping[Any, Any] | None = None, progress: bool | None = None) -> Any:
    """Re-run every recorded step that made ``obj`` and return the new result.

    Parameters
    ----------
    obj : pyltpda object, or a list of them
        Any object (or a history node).  A list is rebuilt in one pass: the
        steps its members' histories share run once; a list is returned.
    changes : dict, optional
        Parameters to change, ``{step: {param: value}}``, where ``step`` is an
        operation name (every step of that operation), a step index as shown
        by ``history.steps()``, or a node id (or its first 12+ characters).
        Use it to ask "what if": another window, another detrend order.
    inputs : dict, optional
        Objects to put in place of objects the history was made from,
        ``{old: new}``: ``old`` is an object of the history (or its history
        node id, or the first 12+ characters of it), ``new`` the object that
        replaces it.  The steps that made ``old`` are not run; every step
        after it runs on ``new``, so the same analysis is applied to new data
        (a later, complete delivery) without writing it again.  The result's
        history records ``new`` (with its own history) where ``old`` was: it is
        the history a direct run on ``new`` would record.
        Show a progress bar (default: only on a terminal for long histories).

    Returns
    -------
    pyltpda object (a list for a list)
        Equal to ``obj`` (data bit for bit) when ``changes`` and ``inputs`` are None.

    Raises
    ------
    HistoryError
        Before anything runs, when a step names an unknown operation or an
        undeclared parameter, or a change names an unknown step or parameter.

    Examples
    --------
    >>> import pyltpda as lt
    >>> a = lt.TimeSeries.randn(fs=10, nsecs=10, seed=3) * 2.0
    >>> lt.rebuild(a).equals(a)
    True
    >>> b = lt.rebuild(a, changes={"mul": {"b": 4.0}})
    >>> bool(abs(b.y[0] - 2 * a.y[0]) < 1e-12)
    True
    >>> x = lt.TimeSeries([1.0, 2.0], fs=1)
    >>> y = (x * 3.0).sqrt()
    >>> z = lt.rebuild(y, inputs={x: lt.TimeSeries([3.0, 12.0], fs=1)})
    >>> z.y, z.history.node.id == (lt.TimeSeries([3.0, 12.0], fs=1) * 3.0).sqrt().history.node.id
    (array([3., 6.]), True)
    """
    several = isinstance(obj, list | tuple)
    roots = [o if isinstance(o, Node) else o.history.node for o in (obj if several else [obj])]
    every = topological(roots)
    replaced = _resolve_inputs(every, inputs or {})
    nodes = _needed(roots, every, replaced) if replaced else every
    ops: dict[str, Operation] = {n.id: check_node(n) for n in nodes if n.id not in replaced}
    overrides = _resolve_changes([n for n in nodes if n.id not in replaced], ops, changes or {})

    results: dict[str, Any] = {}
    calls: dict[str, Any] = {}
    bar = _progress(len(nodes), progress if progress is not None else (None if len(nodes) > 200 else False))
    # The replay creates no reference cycles; pausing the cyclic collector keeps long
    # histories linear (its full passes otherwise scan every node made so far).
    gc_was_enabled = gc.isenabled()
    gc.disable()
    try:
        for node in nodes:
            if node.id in replaced:
                results[node.id] = replaced[node.id]
                bar.update(1)
                continue
            op = ops[node.id]
            params = dict(node.params)
            params.update(overrides.get(node.id, {}))
            key = node.call_id if node.id not in overrides else node.id
            if key not in calls:
                def parent(i: int, n: Node = node) -> Any:
                    return _parent(results, n, i)

                kwargs = {name: decode(value, parent=parent, array=_array_of)
                          for name, value in params.items()}
                calls[key] = _call(op, kwargs)
            results[node.id] = _select(calls[key], node)
            bar.update(1)
    finally:
        bar.close()
        if gc_was_enabled:
            gc.enable()
    return [results[r.id] for r in roots] if several else results[roots[0].id]


def _resolve_inputs(nodes: list[Node], inputs: Mapping[Any, Any]) -> dict[str, Any]:
    """``{node id: new object}`` of the inputs to replace (each key found in the history)."""
    if not isinstance(inputs, Mapping):
        raise HistoryError(f"inputs={inputs!r} must be a dict {{old object: new object}}")
    out: dict[str, Any] = {}
    for key, new in inputs.items():
        if is_pyltpda_object(key):
            nid = key.history.node.id
            found = [n for n in nodes if n.id == nid]
            what = f"object {getattr(key, 'name', '')!r} (history node {nid[:12]})"
        elif isinstance(key, Node):
            found = [n for n in nodes if n.id == key.id]
            what = f"node {key.id[:12]}"
        elif isinstance(key, str) and len(key) >= 12:
            found = [n for n in nodes if n.id.startswith(key)]
            what = f"node {key!r}"
        else:
            raise HistoryError(f"inputs key {key!r} must be an object of the history or a node id "
                               "(12+ characters)")
        if not found:
            raise HistoryError(f"inputs: {what} is not in this history")
        if len(found) > 1:
            raise HistoryError(f"inputs: {what} matches {len(found)} steps; give more characters")
        if not is_pyltpda_object(new):
            raise HistoryError(f"inputs[{what}] is a {type(new).__name__}, not a pyltpda object")
        out[found[0].id] = new
    return out


def _needed(roots: list[Node], nodes: list[Node], replaced: Mapping[str, Any]) -> list[Node]:
    """The steps to run: ``nodes`` without the ancestors reached only through replaced inputs."""
    keep: set[str] = set()
    stack = list(roots)
    while stack:
        node = stack.pop()
        if node.id in keep:
            continue
        keep.add(node.id)
        if node.id not in replaced:
            stack.extend(p for p in node.parents if p.id not in keep)
    return [n for n in nodes if n.id in keep]


def _array_of(ref: Any) -> Any:
    return ref.array


def _parent(results: Mapping[str, Any], node: Node, index: int) -> Any:
    if not 0 <= index < len(node.parents):  # a negative index would silently pick another parent
        raise HistoryError(f"step {node.op!r} refers to parent {index} but has "
                           f"{len(node.parents)} parents")
    return results[node.parents[index].id]


def _call(op: Operation, kwargs: dict[str, Any]) -> Any:
    positional, keywords = op.split_arguments(kwargs)
    return op.call(*positional, **keywords)


def _select(result: Any, node: Node) -> Any:
    if node.output is None:
        if not is_pyltpda_object(result):
            raise HistoryError(f"step {node.op!r} returned {type(result).__name__}, not an object")
        return result
    try:
        return result[node.output]
    except (KeyError, IndexError, TypeError):
        raise HistoryError(f"step {node.op!r} has no output {node.output!r}") from None


def _resolve_changes(nodes: list[Node], ops: Mapping[str, Operation],
                     changes: Mapping[Any, Mapping[str, Any]]) -> dict[str, dict[str, Any]]:
    from pyltpda.history.encoding import encode

    out: dict[str, dict[str, Any]] = {}
    for key, params in changes.items():
        if isinstance(key, bool):
            raise HistoryError(f"changes key {key!r} is not a step")
        if isinstance(key, int):
            if not 0 <= key < len(nodes):
                raise HistoryError(f"changes: step index {key} outside 0..{len(nodes) - 1}")
            targets = [nodes[key]]
        elif isinstance(key, str):
            targets = [n for n in nodes if n.op == key] or \
                      ([n for n in nodes if n.id.startswith(key)] if len(key) >= 12 else [])
            if not targets:
                names = sorted({n.op for n in nodes})
                raise HistoryError(f"changes: no step {key!r} in this history (steps: {', '.join(names)})")
        else:
            raise HistoryError(f"changes key {key!r} must be an operation name, index or node id")
        if not isinstance(params, Mapping):
            raise HistoryError(f"changes[{key!r}] must be a dict of parameter values")
        for node in targets:
            op = ops[node.id]
            # an operation taking **kwargs records them flat (set_parameters: K=..., M=...): their
            # names are changed as they were recorded, never through the **kwargs name itself
            varkw = {n for n, p in op.signature.parameters.items() if p.kind is p.VAR_KEYWORD}
            for pname in params:
                if (pname not in op.signature.parameters and not varkw) or pname in varkw:
                    raise HistoryError(f"changes: operation {node.op!r} has no parameter {pname!r} "
                                       f"(declared: {', '.join(op.signature.parameters)})")
            encoded, parents = encode(params)
            if parents:
                raise HistoryError("changes: objects cannot be substituted as parameter values")
            out.setdefault(node.id, {}).update(encoded)
    return out


@dataclass(frozen=True)
class Verification:
    """The outcome of :func:`verify`: which reproducibility guarantee held.

    Attributes
    ----------
    rebuilt : pyltpda object
        The result of re-running the history.
    identical : bool
        Bit-identical data, units and metadata (the guarantee on one machine and build).
    within_tolerance : bool
        Equal within ``rtol``/``atol`` (the guarantee across machines).
    max_abs, max_rel : float
        The largest absolute difference, and the largest relative to each array's largest
        magnitude.
    rtol, atol : float
        The tolerances used.
    differences : tuple of str
        Where the objects differ (empty when identical).
    """

    rebuilt: Any
    identical: bool
    within_tolerance: bool
    max_abs: float
    max_rel: float
    rtol: float
    atol: float
    differences: tuple[str, ...]

    def __bool__(self) -> bool:
        return self.within_tolerance

    def __str__(self) -> str:
        if self.identical:
            return "bit-identical"
        if self.within_tolerance:
            return (f"equal within rtol={self.rtol:g} of the largest value (not bit-identical: "
                    f"largest difference {self.max_abs:.3g}, relative {self.max_rel:.3g})")
        return "DIFFERS: " + "; ".join(self.differences)


@overload
def verify(obj: list[Any] | tuple[Any, ...], *, rtol: float = ..., atol: float = ...) -> list[Verification]: ...
@overload
def verify(obj: Any, *, rtol: float = ..., atol: float = ...) -> Verification: ...
def verify(obj: Any, *, rtol: float = CROSS_MACHINE_RTOL, atol: float = 0.0) -> Any:
    """Rebuild ``obj`` from its history and report which reproducibility guarantee held.

    On the machine and build that made ``obj`` the rebuild is bit-identical whatever the thread
    count, scheduling or numba cache state; on another machine it is equal within ``rtol`` of
    each array's largest magnitude (``docs/design.md``, "Reproducibility").

    Parameters
    ----------
    obj : pyltpda object, or a list of them
        The object to verify (it carries its history); a list is rebuilt in one pass (shared
        steps run once) and gives a list of Verification.
    rtol : float
        Relative tolerance of the cross-machine guarantee (default :data:`CROSS_MACHINE_RTOL`).
    atol : float
        Absolute tolerance, in each array's units.

    Returns
    -------
    Verification
        ``.identical``, ``.within_tolerance``, the largest differences and the rebuilt object;
        ``str()`` of it is a one-line summary, ``bool()`` is ``within_tolerance``.

    Examples
    --------
    >>> import pyltpda as lt
    >>> x = lt.TimeSeries.randn(fs=10, nsecs=100, seed=1).lpsd()
    >>> print(lt.verify(x))
    bit-identical
    """
    if isinstance(obj, list | tuple):
        return [_compare(o, r, rtol, atol) for o, r in zip(obj, rebuild(list(obj)), strict=True)]
    return _compare(obj, rebuild(obj), rtol, atol)


def _compare(obj: Any, rebuilt: Any, rtol: float, atol: float) -> Verification:
    diffs = tuple(rebuilt.differences(obj))
    if not diffs:
        return Verification(rebuilt, True, True, 0.0, 0.0, rtol, atol, ())
    max_abs, max_rel = rebuilt.max_difference(obj)
    return Verification(rebuilt, False, bool(rebuilt.allclose(obj, rtol=rtol, atol=atol)), max_abs,
                        max_rel, rtol, atol, diffs)
