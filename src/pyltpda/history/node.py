"""Immutable, content-addressed history nodes.

A :class:`Node` records one call of a registered operation: the operation's
registry name and version, its parameters encoded as JSON values, the nodes
of the objects it consumed (``parents``), which of the operation's outputs
the object is (``output``), and provenance (package version, UTC time).

Arrays that enter a history as parameters (the raw data given to a
constructor, a list of frequencies ...) are held by :class:`ArrayRef`, which
hashes the array with SHA-256 only when the hash is first needed.  Nodes
point to parent nodes, never to parent data, and are shared, never copied:
recording an operation costs O(1) whatever the length of the history.

The node id is the SHA-256 of the canonical JSON of
``(op, version, params, parent ids, output)``; for one output of a call with
several, it is the SHA-256 of ``(call id, output)`` where the call id hashes
``(op, version, params, parent ids)`` once for all the call's outputs.  Time and package version are
provenance, kept on the node but outside the id, so that identical
sub-histories hash identically and are stored once.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from datetime import UTC, datetime
from typing import Any

import numpy as np

__all__ = ["ArrayRef", "Node", "ParentRef", "canonical_json", "iter_nodes", "node_id", "topological"]


class ArrayRef:
    """A read-only array referenced by its SHA-256 (computed lazily, cached)."""

    __slots__ = ("_array", "_sha")

    def __init__(self, array: np.ndarray, sha: str | None = None) -> None:
        arr = np.asarray(array)
        if arr.flags.writeable:
            arr = arr.copy()
            arr.flags.writeable = False
        self._array = arr
        self._sha = sha

    @property
    def array(self) -> np.ndarray:
        return self._array

    @property
    def sha(self) -> str:
        if self._sha is None:
            self._sha = array_sha256(self._array)
        return self._sha

    def __repr__(self) -> str:
        return f"ArrayRef(shape={self._array.shape}, dtype={self._array.dtype})"


def c_order(array: np.ndarray) -> np.ndarray:
    """``array`` in C order, keeping 0-d arrays 0-d (``np.ascontiguousarray`` makes them 1-d)."""
    array = np.asarray(array)
    return array if array.flags.c_contiguous else array.copy(order="C")



def array_sha256(array: np.ndarray) -> str:
    """SHA-256 of an array's dtype, shape and C-ordered bytes."""
    arr = c_order(array)
    h = hashlib.sha256()
    h.update(f"{arr.dtype.str}|{arr.shape}|".encode())
    h.update(arr.reshape(-1).data.cast("B"))
    return h.hexdigest()


@dataclass(frozen=True, slots=True)
class ParentRef:
    """Reference, inside encoded parameters, to ``parents[index]``."""

    index: int


def _default(obj: Any) -> Any:
    if isinstance(obj, ArrayRef):
        return {"__array__": obj.sha}
    if isinstance(obj, ParentRef):
        return {"__parent__": obj.index}
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def _finite_floats(value: Any) -> Any:
    """Replace non-finite floats by tagged values (JSON has no inf/nan)."""
    if isinstance(value, float) and not math.isfinite(value):
        return {"__float__": repr(value)}
    if isinstance(value, dict):
        return {k: _finite_floats(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite_floats(v) for v in value]
    return value


def canonical_json(value: Any) -> str:
    """Deterministic JSON text: sorted keys, no spaces, arrays as their hashes."""
    return json.dumps(_finite_floats(value), sort_keys=True, separators=(",", ":"),
                      default=_default, allow_nan=False)


@dataclass(frozen=True, eq=False, slots=True)
class Node:
    """One recorded operation.  Immutable; compare nodes by :attr:`id`."""

    op: str
    version: int
    params: dict[str, Any]
    parents: tuple[Node, ...] = ()
    output: int | str | None = None
    package_version: str = ""
    time: str = field(default_factory=lambda: datetime.now(UTC).isoformat(timespec="microseconds"))
    _id: list[str] = field(default_factory=list, repr=False)
    # Shared by the sibling nodes of one call (same params and parents, other outputs), so an
    # operation returning N objects serialises its parameters once, not N times.
    _cache: dict[str, Any] = field(default_factory=dict, repr=False)

    @property
    def id(self) -> str:
        """SHA-256 content hash (computed once, iteratively: deep chains are fine)."""
        if not self._id:
            # Walk only the ancestors whose id is not yet known: a node whose parents all have
            # ids costs O(1), so building or loading a chain of N steps costs O(N), not O(N²).
            stack: list[tuple[Node, bool]] = [(self, False)]
            while stack:
                node, expanded = stack.pop()
                if node._id:
                    continue
                if expanded:
                    node._id.append(node._hash())
                    continue
                stack.append((node, True))
                stack.extend((p, False) for p in reversed(node.parents) if not p._id)
        return self._id[0]

    def params_json(self) -> str:
        """Canonical JSON of the parameters (cached, shared by sibling nodes)."""
        text = self._cache.get("params")
        if text is None:
            text = self._cache["params"] = canonical_json(self.params)
        return text

    def params_jsonable(self) -> Any:
        """The parameters as pure JSON values (cached, shared by sibling nodes)."""
        value = self._cache.get("jsonable")
        if value is None:
            from pyltpda.history.encoding import to_jsonable

            value = self._cache["jsonable"] = to_jsonable(self.params)
        return value

    def _content_json(self, *, with_output: bool) -> str:
        # Equal to canonical_json({"op", "output", "params", "parents", "version"}), with the
        # parameters' JSON spliced in from the cache (keys in sorted order).
        parents = json.dumps([p._id[0] if p._id else p.id for p in self.parents], separators=(",", ":"))
        head = '{"op":' + json.dumps(self.op)
        if with_output:
            head += ',"output":' + json.dumps(self.output)
        return (head + ',"params":' + self.params_json() + ',"parents":' + parents
                + ',"version":' + json.dumps(self.version) + "}")

    def _hash(self) -> str:
        if self.output is None:
            return hashlib.sha256(self._content_json(with_output=True).encode()).hexdigest()
        # One output of a multi-output call: hash the call once, then the output selector, so N
        # outputs cost O(N) however large the call's parameters.
        selector = canonical_json({"call": self.call_id, "output": self.output})
        return hashlib.sha256(selector.encode()).hexdigest()

    @property
    def call_id(self) -> str:
        """Hash of the call without the output selector: nodes of one call share it."""
        value = self._cache.get("call_id")
        if value is None:
            value = self._cache["call_id"] = hashlib.sha256(
                self._content_json(with_output=False).encode()).hexdigest()
        return value

    def arrays(self) -> list[ArrayRef]:
        """The arrays referenced by this node's parameters (cached, shared by sibling nodes)."""
        refs = self._cache.get("arrays")
        if refs is None:
            refs = self._cache["arrays"] = list(_iter_arrays(self.params))
        return refs

    def __repr__(self) -> str:
        return f"<Node {self.op} v{self.version} parents={len(self.parents)} id={self.id[:12]}>"


def node_id(op: str, version: int, params: dict[str, Any], parent_ids: list[str] | tuple[str, ...],
            output: int | str | None, *, cache: dict[str, Any] | None = None) -> str:
    """The id a node with this content has (for checking stored histories, e.g. ``fsck``).

    ``params`` are encoded parameters (as in :attr:`Node.params`); ``cache`` may be shared by
    the sibling outputs of one call, so their parameters are serialised once.
    """
    stubs = tuple(Node("", 0, {}, _id=[pid]) for pid in parent_ids)
    return Node(op, version, params, stubs, output, _cache={} if cache is None else cache)._hash()


def _iter_arrays(value: Any) -> Iterator[ArrayRef]:
    stack = [value]
    while stack:
        v = stack.pop()
        if isinstance(v, ArrayRef):
            yield v
        elif isinstance(v, dict):
            stack.extend(v.values())
        elif isinstance(v, list | tuple):
            stack.extend(v)


def topological(roots: list[Node]) -> list[Node]:
    """Every node reachable from ``roots``, parents before children, each once.

    Iterative depth-first search, so a chain of 10⁴ or 10⁶ steps needs no
    recursion.
    """
    order: list[Node] = []
    seen: set[int] = set()
    stack: list[tuple[Node, bool]] = [(r, False) for r in reversed(roots)]
    while stack:
        node, expanded = stack.pop()
        key = id(node)
        if expanded:
            order.append(node)
            continue
        if key in seen:
            continue
        seen.add(key)
        stack.append((node, True))
        for parent in reversed(node.parents):
            if id(parent) not in seen:
                stack.append((parent, False))
    # Two distinct Node objects with the same content collapse to one.
    unique: list[Node] = []
    ids: set[str] = set()
    for node in order:
        if not node._id:
            node._id.append(node._hash())
        if node._id[0] not in ids:
            ids.add(node._id[0])
            unique.append(node)
    return unique


def iter_nodes(root: Node) -> Iterator[Node]:
    """Iterate over the history of ``root`` in topological order."""
    yield from topological([root])
