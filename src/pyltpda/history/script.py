"""Writing a history as a standalone Python script using the public API."""

from __future__ import annotations

import base64
import io
from typing import Any

import numpy as np

from pyltpda.errors import HistoryError
from pyltpda.history.node import ArrayRef, Node, ParentRef, topological
from pyltpda.history.node import c_order as _c_order
from pyltpda.history.registry import get_operation
from pyltpda.history.stored import is_parameter_name, printable

__all__ = ["to_script"]

_HEADER = '''\
"""Rebuild script written by pyltpda {version}.

Run with `python {{this file}} [OUTPUT]`: the rebuilt object is `result`;
with OUTPUT it is also saved there (pyltpda's native format).
"""

import base64
import io
import sys

import numpy as np
from astropy.time import Time

import pyltpda as lt


def _array(key):
    return np.load(io.BytesIO(base64.b64decode(_ARRAYS[key])), allow_pickle=False)


_ARRAYS = {{
{arrays}}}

'''

_FOOTER = '''
if __name__ == "__main__" and len(sys.argv) > 1:
    result.save(sys.argv[1])
'''


def _npy_b64(array: np.ndarray) -> str:
    buf = io.BytesIO()
    np.save(buf, _c_order(array), allow_pickle=False)
    return base64.b64encode(buf.getvalue()).decode("ascii")


class _Writer:
    def __init__(self, embed_limit: int | None) -> None:
        self.arrays: dict[str, str] = {}
        self.embed_limit = embed_limit
        self.embedded = 0

    def array(self, ref: ArrayRef) -> str:
        if ref.sha not in self.arrays:
            self.embedded += ref.array.nbytes
            if self.embed_limit is not None and self.embedded > self.embed_limit:
                raise HistoryError(f"to_script: raw data of {self.embedded} bytes exceeds "
                                   f"embed_limit={self.embed_limit}; save the object instead")
            self.arrays[ref.sha] = _npy_b64(ref.array)
        return f"_array({ref.sha!r})"

    def value(self, v: Any, parents: list[str]) -> str:
        """Python source for an encoded value: only literals, calls of fixed names, parent variables."""
        if isinstance(v, ParentRef):
            if not 0 <= v.index < len(parents):
                raise HistoryError(f"to_script: reference to parent {v.index} of {len(parents)}")
            return parents[v.index]
        if isinstance(v, ArrayRef):
            return self.array(v)
        if isinstance(v, float):
            if v != v or v in (float("inf"), float("-inf")):
                return f'float("{v!r}")'
            return repr(v)
        if v is None or isinstance(v, bool | int | str):
            return repr(v)
        if isinstance(v, list):
            return "[" + ", ".join(self.value(x, parents) for x in v) + "]"
        if isinstance(v, dict):
            if len(v) == 1:
                (tag, payload), = v.items()
                if tag == "__tuple__" and isinstance(payload, list):
                    items = [self.value(x, parents) for x in payload]
                    return "(" + ", ".join(items) + ("," if len(items) == 1 else "") + ")"
                if tag == "__complex__" and _pair(payload):
                    return f"complex({self.value(payload[0], parents)}, {self.value(payload[1], parents)})"
                if tag == "__unit__" and isinstance(payload, str):
                    return f"lt.parse_unit({payload!r})"
                if tag == "__time__" and _pair(payload):
                    jd1, jd2 = (self.value(x, parents) for x in payload)
                    return f'Time({jd1}, {jd2}, format="jd", scale="utc")'
                if tag == "__quantity__" and isinstance(payload, list) and len(payload) == 2 \
                        and isinstance(payload[1], str):
                    return f"({self.value(payload[0], parents)} * lt.parse_unit({payload[1]!r}))"
                if tag.startswith("__"):
                    raise HistoryError(f"to_script: malformed recorded value with tag {tag!r}")
            return "{" + ", ".join(f"{_key(k)}: {self.value(x, parents)}" for k, x in v.items()) + "}"
        raise HistoryError(f"to_script: cannot write a value of type {type(v).__name__}")


def _pair(payload: Any) -> bool:
    return isinstance(payload, list) and len(payload) == 2 and all(
        isinstance(x, int | float) and not isinstance(x, bool) for x in payload)


def _key(k: Any) -> str:
    if not isinstance(k, str):
        raise HistoryError(f"to_script: dict key {k!r} is not a string")
    return repr(k)


def _call_text(node: Node, writer: _Writer, parents: list[str]) -> str:
    """The call of ``node`` as source text.

    Stored text appears only inside literals: parameter names the operation
    declares are written ``name=value`` (the names come from the registry's
    signature, not from the file), anything a ``**kwargs`` parameter takes is
    written ``**{"name": value}``.
    """
    import inspect

    op = get_operation(node.op)
    sig = op.signature.parameters
    params = dict(node.params)
    for name in params:
        if not is_parameter_name(name):
            raise HistoryError(f"to_script: step {op.name!r} has a parameter name that is not an "
                               f"identifier: {printable(str(name))[:80]!r}")

    def take(name: str) -> Any:
        try:
            return params.pop(name)
        except KeyError:
            raise HistoryError(f"to_script: step {op.name!r} lacks its parameter {name!r}") from None

    positional: list[str] = []
    var_pos = [n for n, p in sig.items() if p.kind is inspect.Parameter.VAR_POSITIONAL]
    if var_pos:
        for name, p in sig.items():
            if p.kind is inspect.Parameter.VAR_POSITIONAL:
                payload = params.pop(name, {"__tuple__": []})
                items = payload.get("__tuple__") if isinstance(payload, dict) else payload
                if not isinstance(items, list):
                    raise HistoryError(f"to_script: step {op.name!r}: *{name} is not a sequence")
                positional.extend(writer.value(x, parents) for x in items)
                break
            if name in params:
                positional.append(writer.value(params.pop(name), parents))
    how = op.script
    if how.startswith(("operator:", "unary:")):
        names = list(sig)
        symbol = how.split(":", 1)[1]
        if how.startswith("unary:"):
            return f"{symbol}{writer.value(take(names[0]), parents)}"
        left, right = take(names[0]), take(names[1])
        return f"{writer.value(left, parents)} {symbol} {writer.value(right, parents)}"
    if how == "method":
        target = writer.value(take(next(iter(sig))), parents)
        return f"{target}.{op.method_name}({', '.join(positional + _keywords(params, sig, writer, parents))})"
    if how.startswith("function:"):
        func = how.split(":", 1)[1]
        for name in [n for n in params if n in sig and sig[n].kind is inspect.Parameter.POSITIONAL_ONLY]:
            positional.append(writer.value(params.pop(name), parents))
        return f"{func}({', '.join(positional + _keywords(params, sig, writer, parents))})"
    raise HistoryError(f"operation {op.name!r} has an unknown script form {how!r}")


def _keywords(params: dict[str, Any], sig: Any, writer: _Writer, parents: list[str]) -> list[str]:
    import inspect

    named = [(k, v) for k, v in params.items() if k in sig and sig[k].kind in (
        inspect.Parameter.POSITIONAL_OR_KEYWORD, inspect.Parameter.KEYWORD_ONLY)]
    extra = [(k, v) for k, v in params.items() if not any(k == n for n, _ in named)]
    # the names written bare are the signature's own strings, never the stored ones
    out = [f"{next(n for n in sig if n == k)}={writer.value(v, parents)}" for k, v in named]
    if extra:
        out.append("**{" + ", ".join(f"{k!r}: {writer.value(v, parents)}" for k, v in extra) + "}")
    return out


def to_script(root: Node, *, embed_limit: int | None = None) -> str:
    """Write the history ending in ``root`` as a Python script (see :meth:`History.to_script`)."""
    from pyltpda._version import __version__

    nodes = topological([root])
    writer = _Writer(embed_limit)
    names: dict[str, str] = {}
    calls: dict[str, str] = {}
    body: list[str] = []
    for i, node in enumerate(nodes):
        parent_names = [names[p.id] for p in node.parents]
        var = f"v{i}"
        opname = get_operation(node.op).name  # the registry's string, not the stored one
        if node.output is None:
            body.append(f"{var} = {_call_text(node, writer, parent_names)}  # {opname}")
        else:
            if isinstance(node.output, bool) or not isinstance(node.output, int | str):
                raise HistoryError(f"to_script: bad output selector {node.output!r}")
            key = node.call_id
            if key not in calls:
                calls[key] = f"c{len(calls)}"
                body.append(f"{calls[key]} = {_call_text(node, writer, parent_names)}  # {opname}")
            body.append(f"{var} = {calls[key]}[{node.output!r}]")
        names[node.id] = var
    body.append(f"result = {names[root.id]}")
    arrays = "".join(f'    {sha!r}: (\n{_wrap(b64)}\n    ),\n' for sha, b64 in writer.arrays.items())
    return _HEADER.format(version=__version__, arrays=arrays) + "\n".join(body) + "\n" + _FOOTER


def _wrap(b64: str) -> str:
    lines = [b64[i:i + 96] for i in range(0, len(b64), 96)] or [""]
    return "\n".join(f'        "{line}"' for line in lines)
