"""Checks applied to every history read from a file or a repository.

A stored history is data written by someone else.  Before a loaded node is
handed to the user it must look like something pyltpda itself could have
recorded:

* every parameter name is a Python identifier that is not a keyword, and,
  when the operation is registered, one of its declared parameters (or, for
  an operation taking ``**kwargs``, any such identifier);
* every ``{"__parent__": i}`` reference points to one of the node's parents
  (``0 <= i < len(parents)``; a negative index would silently pick another);
* the output selector is ``None``, an integer or a string.

Unregistered operations load (their history can be read and inspected) but
never rebuild.  The script writer relies on none of this — it places stored
text only inside literals — but a history that fails these checks is
refused at load with :class:`~pyltpda.errors.InvalidObjectError`.
"""

from __future__ import annotations

import inspect
import keyword
import unicodedata
from typing import Any

from pyltpda.errors import HistoryError
from pyltpda.history.node import ParentRef

__all__ = ["check_stored_node", "is_parameter_name", "printable"]

_MAX_NAME = 200


def is_parameter_name(name: Any) -> bool:
    """``name`` could be the name of a Python parameter (identifier, not a keyword)."""
    return (isinstance(name, str) and 0 < len(name) <= _MAX_NAME and name.isidentifier()
            and not keyword.iskeyword(name))


_DECLARED: dict[str, tuple[frozenset[str], bool]] = {}


def _declared(op_name: str) -> tuple[frozenset[str] | None, bool]:
    """(declared parameter names, takes **kwargs) of a registered operation; (None, True) if unknown."""
    known = _DECLARED.get(op_name)
    if known is not None:
        return known
    from pyltpda.history.registry import _REGISTRY

    op = _REGISTRY.get(op_name)
    if op is None:
        return None, True
    params = op.signature.parameters
    takes_kwargs = any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values())
    names = {n for n, p in params.items() if p.kind is not inspect.Parameter.VAR_KEYWORD}
    renamed = getattr(op.func, "__renamed_parameters__", None)  # old names stored histories may use
    if renamed is not None:
        names |= set(renamed[0])
    _DECLARED[op_name] = (frozenset(names), takes_kwargs)  # a registered operation never changes
    return _DECLARED[op_name]


def _max_parent(value: Any) -> tuple[int, int]:
    """(smallest, largest) parent index referenced in encoded ``value`` ((0, -1) if none)."""
    lo, hi = 0, -1
    stack = [value]
    while stack:
        v = stack.pop()
        if isinstance(v, ParentRef):
            lo, hi = min(lo, v.index), max(hi, v.index)
        elif isinstance(v, dict):
            stack.extend(v.values())
        elif isinstance(v, list | tuple):
            stack.extend(v)
    return lo, hi


def check_stored_node(op: str, params: Any, nparents: int, output: Any) -> None:
    """Raise :class:`HistoryError` unless a stored node's content is well formed (see module doc)."""
    if not isinstance(op, str) or not op or len(op) > _MAX_NAME:
        raise HistoryError(f"stored operation name {printable(str(op))[:60]!r} is malformed")
    if not isinstance(params, dict):
        raise HistoryError(f"step {printable(op)!r}: parameters are not a dict")
    if output is not None and (isinstance(output, bool) or not isinstance(output, int | str)):
        raise HistoryError(f"step {printable(op)!r}: bad output selector {output!r}")
    declared, takes_kwargs = _declared(op)
    for name in params:
        if not is_parameter_name(name):
            raise HistoryError(f"step {printable(op)!r}: parameter name {printable(str(name))[:80]!r} "
                               "is not a Python identifier")
        if declared is not None and name not in declared and not takes_kwargs:
            raise HistoryError(f"step {op!r}: operation {op!r} has no parameter {name!r} "
                               f"(declared: {', '.join(sorted(declared))})")
    lo, hi = _max_parent(params)
    if lo < 0 or hi >= nparents:
        bad = lo if lo < 0 else hi
        raise HistoryError(f"step {printable(op)!r} refers to parent {bad} but has {nparents} parents")


def printable(text: str) -> str:
    """``text`` with control, format and line/paragraph-separator characters escaped.

    Terminal escape sequences, carriage returns, newlines and bidirectional
    overrides in stored names cannot then rewrite what a terminal shows.
    """
    if text.isprintable():
        return text
    out = []
    for ch in text:
        if ch.isprintable() or unicodedata.category(ch) == "Zs":
            out.append(ch)
        else:
            code = ord(ch)
            out.append(f"\\x{code:02x}" if code < 0x100 else
                       f"\\u{code:04x}" if code < 0x10000 else f"\\U{code:08x}")
    return "".join(out)
