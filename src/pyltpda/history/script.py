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
        return f'_array("{ref.sha[:16]}")'

    def value(self, v: Any, parents: list[str]) -> str:
        if isinstance(v, ParentRef):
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
                if tag == "__tuple__":
                    items = [self.value(x, parents) for x in payload]
                    return "(" + ", ".join(items) + ("," if len(items) == 1 else "") + ")"
                if tag == "__complex__":
                    return f"complex({self.value(payload[0], parents)}, {self.value(payload[1], parents)})"
                if tag == "__unit__":
                    return f"lt.parse_unit({payload!r})"
                if tag == "__time__":
                    return f'Time({payload[0]!r}, {payload[1]!r}, format="jd", scale="utc")'
                if tag == "__quantity__":
                    return f"({self.value(payload[0], parents)} * lt.parse_unit({payload[1]!r}))"
            return "{" + ", ".join(f"{k!r}: {self.value(x, parents)}" for k, x in v.items()) + "}"
        raise HistoryError(f"to_script: cannot write a value of type {type(v).__name__}")


def _call_text(node: Node, writer: _Writer, parents: list[str]) -> str:
    op = get_operation(node.op)
    import inspect

    sig = op.signature.parameters
    params = dict(node.params)
    positional: list[str] = []
    var_pos = [n for n, p in sig.items() if p.kind is inspect.Parameter.VAR_POSITIONAL]
    if var_pos:
        for name, p in sig.items():
            if p.kind is inspect.Parameter.VAR_POSITIONAL:
                payload = params.pop(name, {"__tuple__": []})
                items = payload["__tuple__"] if isinstance(payload, dict) else payload
                positional.extend(writer.value(x, parents) for x in items)
                break
            if name in params:
                positional.append(writer.value(params.pop(name), parents))
    how = op.script
    if how.startswith(("operator:", "unary:")):
        names = list(sig)
        symbol = how.split(":", 1)[1]
        if how.startswith("unary:"):
            return f"{symbol}{writer.value(params[names[0]], parents)}"
        return f"{writer.value(params[names[0]], parents)} {symbol} {writer.value(params[names[1]], parents)}"
    if how == "method":
        first = next(iter(sig))
        target = writer.value(params.pop(first), parents)
        args = [f"{k}={writer.value(v, parents)}" for k, v in params.items()]
        return f"{target}.{op.method_name}({', '.join(positional + args)})"
    if how.startswith("function:"):
        func = how.split(":", 1)[1]
        args = []
        for name, value in params.items():
            # names absent from the signature were taken by **kwargs (e.g. ssm_model's parameters)
            if name in sig and sig[name].kind is inspect.Parameter.POSITIONAL_ONLY:
                positional.append(writer.value(value, parents))
            else:
                args.append(f"{name}={writer.value(value, parents)}")
        return f"{func}({', '.join(positional + args)})"
    raise HistoryError(f"operation {node.op!r} has an unknown script form {how!r}")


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
        if node.output is None:
            body.append(f"{var} = {_call_text(node, writer, parent_names)}  # {node.op}")
        else:
            key = node.call_id
            if key not in calls:
                calls[key] = f"c{len(calls)}"
                body.append(f"{calls[key]} = {_call_text(node, writer, parent_names)}  # {node.op}")
            body.append(f"{var} = {calls[key]}[{node.output!r}]")
        names[node.id] = var
    body.append(f"result = {names[root.id]}")
    arrays = "".join(f'    "{sha[:16]}": (\n{_wrap(b64)}\n    ),\n' for sha, b64 in writer.arrays.items())
    return _HEADER.format(version=__version__, arrays=arrays) + "\n".join(body) + "\n" + _FOOTER


def _wrap(b64: str) -> str:
    lines = [b64[i:i + 96] for i in range(0, len(b64), 96)] or [""]
    return "\n".join(f'        "{line}"' for line in lines)
