"""The user-facing view of an object's history."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from pyltpda.history.node import Node, topological

__all__ = ["History", "Step", "register_step_expander"]

# op name -> function(params) returning (foreign steps, root id): steps made outside pyltpda and
# recorded as inert metadata by that operation (an LTPDA import), listed before it by steps().
_EXPANDERS: dict[str, Callable[[Mapping[str, Any]], tuple[list[dict[str, Any]], str]]] = {}


def register_step_expander(op: str, expand: Callable[[Mapping[str, Any]], tuple[list[dict[str, Any]], str]]
                           ) -> None:
    """Let ``steps()`` list the foreign history an operation records (never run, only shown)."""
    _EXPANDERS[op] = expand


@dataclass(frozen=True)
class Step:
    """One step of a history, as listed by :meth:`History.steps`."""

    index: int
    op: str
    version: int
    params: dict[str, Any]
    parents: tuple[int, ...]
    output: int | str | None
    time: str
    node_id: str

    def __str__(self) -> str:
        args = ", ".join(f"{k}={_short(v)}" for k, v in self.params.items())
        src = ", ".join(f"#{p}" for p in self.parents)
        out = f"[{self.output!r}]" if self.output is not None else ""
        return f"#{self.index} {self.op}{out}({src}{'; ' if src and args else ''}{args})"


def _short(value: Any) -> str:
    if isinstance(value, dict) and len(value) == 1:
        (tag, payload), = value.items()
        if tag == "__array__":
            return f"<array {payload[:8]}>"
        if tag == "__parent__":
            return f"#parent{payload}"
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


class History:
    """The history (a DAG of :class:`Node`) behind one object."""

    __slots__ = ("_node",)

    def __init__(self, node: Node) -> None:
        self._node = node

    @property
    def node(self) -> Node:
        """The node of the operation that made the object."""
        return self._node

    def nodes(self) -> list[Node]:
        """All nodes, parents before children, each once."""
        return topological([self._node])

    def __len__(self) -> int:
        return len(self.nodes())

    def steps(self) -> list[Step]:
        """The steps in execution order, with parameters as JSON values.

        Examples
        --------
        >>> import pyltpda as lt
        >>> ts = lt.TimeSeries.sine(fs=10, nsecs=1, f=1.0) * 2.0
        >>> [s.op for s in ts.history.steps()]
        ['sine', 'mul']
        """
        nodes = self.nodes()
        if not any(n.op in _EXPANDERS for n in nodes):
            index = {n.id: i for i, n in enumerate(nodes)}
            return [Step(i, n.op, n.version, n.params_jsonable(), tuple(index[p.id] for p in n.parents),
                         n.output, n.time, n.id) for i, n in enumerate(nodes)]
        steps: list[Step] = []
        where: dict[str, int] = {}
        for n in nodes:
            params = n.params_jsonable()
            extra: tuple[int, ...] = ()
            if n.op in _EXPANDERS:
                foreign, root = _EXPANDERS[n.op](params)
                local: dict[str, int] = {}
                for f in foreign:
                    i = len(steps)
                    local[f["uuid"]] = i
                    steps.append(Step(i, f["op"], 0, f["params"],
                                      tuple(local[p] for p in f["inputs"] if p in local), None,
                                      f["time"], f["uuid"]))
                extra = (local[root],) if root in local else ()
            i = len(steps)
            where[n.id] = i
            steps.append(Step(i, n.op, n.version, params, tuple(where[p.id] for p in n.parents) + extra,
                              n.output, n.time, n.id))
        return steps

    def to_script(self, *, embed_limit: int | None = None) -> str:
        """A standalone Python script that rebuilds the object.

        Raw input arrays are embedded (base64 ``.npy``).  Run it with
        ``python``; the result is the variable ``result``.
        """
        from pyltpda.history.script import to_script

        return to_script(self._node, embed_limit=embed_limit)

    def to_dot(self) -> str:
        """The history as Graphviz ``dot`` text."""
        lines = ["digraph history {", '  rankdir="TB";', '  node [shape=box, fontname="Helvetica"];']
        for step in self.steps():
            label = f"#{step.index} {step.op}"
            if step.output is not None:
                label += f"[{step.output}]"
            params = [f"{k}={_short(v)}" for k, v in step.params.items()][:6]
            full = "\\n".join([label, *params]).replace('"', '\\"')
            lines.append(f'  n{step.index} [label="{full}"];')
            for p in step.parents:
                lines.append(f"  n{p} -> n{step.index};")
        lines.append("}")
        return "\n".join(lines)

    def plot(self, axes: Any = None, **kwargs: Any) -> Any:
        """Draw the history graph (see :func:`pyltpda.plot.plot_history`); returns the Figure."""
        from pyltpda.plot.history import plot_history

        return plot_history(self, axes, **kwargs)

    def __repr__(self) -> str:
        return f"<History of {len(self)} steps, last {self._node.op!r}>"

    def __str__(self) -> str:
        return "\n".join(str(s) for s in self.steps())
