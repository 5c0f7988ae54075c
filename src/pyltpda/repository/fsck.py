"""``fsck``: re-hash every payload; report corrupt, orphaned and missing rows."""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from sqlalchemy import Connection, select

from pyltpda.errors import HistoryError
from pyltpda.history.encoding import from_jsonable
from pyltpda.history.node import ArrayRef, node_id
from pyltpda.repository.blobs import verify_blob
from pyltpda.repository.schema import (
    blob_chunks,
    blobs,
    collection_members,
    collections,
    node_arrays,
    node_params,
    node_parents,
    nodes,
    object_arrays,
    objects,
)

__all__ = ["FsckReport", "fsck"]


@dataclass
class FsckReport:
    """Problems found by :meth:`Repository.fsck` (all empty: the repository is sound)."""

    corrupt: list[str] = field(default_factory=list)
    missing: list[str] = field(default_factory=list)
    orphaned: list[str] = field(default_factory=list)
    counts: dict[str, int] = field(default_factory=dict)

    @property
    def clean(self) -> bool:
        return not (self.corrupt or self.missing or self.orphaned)

    def __str__(self) -> str:
        lines = [", ".join(f"{v} {k}" for k, v in self.counts.items())]
        for kind in ("corrupt", "missing", "orphaned"):
            for item in getattr(self, kind):
                lines.append(f"{kind}: {item}")
        lines.append("clean" if self.clean else
                     f"{len(self.corrupt)} corrupt, {len(self.missing)} missing, "
                     f"{len(self.orphaned)} orphaned")
        return "\n".join(lines)


class _AnyArray(dict):
    """Stands in for the array store: any sha tag becomes an (empty) ArrayRef with that sha."""

    def __contains__(self, key: object) -> bool:
        return isinstance(key, str)

    def __missing__(self, key: str) -> ArrayRef:
        return ArrayRef(_EMPTY, key)


_EMPTY = np.empty(0)
_EMPTY.flags.writeable = False


def _node_id(row: Any, params: Any, parents: list[str], cache: dict[str, Any]) -> str:
    """The id the core gives a node with this stored content (without loading its arrays).

    ``cache`` is shared by the outputs of one call, as the core shares it.
    """
    return node_id(row.op, row.version, params, parents, json.loads(row.output), cache=cache)


def _array_tags(value: Any) -> set[str]:
    from pyltpda.repository.store import _array_tags as tags

    return set(tags(value))


def fsck(conn: Connection, *, progress: bool = False) -> FsckReport:
    from pyltpda._progress import progress as bar
    from pyltpda.repository.store import _content_sha

    rep = FsckReport()
    # blobs: re-hash every stored array, chunk by chunk
    blob_rows = conn.execute(select(blobs)).all()
    blob_ids = {r.sha256 for r in blob_rows}
    with bar(total=len(blob_rows), desc="fsck arrays", enabled=None if progress else False) as pbar:
        for row in blob_rows:
            problem = verify_blob(conn, row)
            if problem:
                rep.corrupt.append(problem)
            pbar.update(1)
    for sha in conn.execute(select(blob_chunks.c.sha256).distinct()).scalars():
        if sha not in blob_ids:
            rep.orphaned.append(f"chunks of blob {sha[:12]} without their blob row")
    # nodes: content hashes and edges
    params_rows = {r.sha256: r.params for r in conn.execute(select(node_params))}
    for sha, text in params_rows.items():
        if hashlib.sha256(text.encode()).hexdigest() != sha:
            rep.corrupt.append(f"parameters {sha[:12]}: text does not match its checksum")
    node_rows = {r.id: r for r in conn.execute(select(nodes))}
    used_params = {r.params_sha256 for r in node_rows.values()}
    for sha in sorted(set(params_rows) - used_params):
        rep.orphaned.append(f"parameters {sha[:12]} are used by no history node")
    parents: dict[str, list[tuple[int, str]]] = {}
    for r in conn.execute(select(node_parents)):
        parents.setdefault(r.node_id, []).append((r.position, r.parent_id))
    refs: dict[str, set[str]] = {}
    for r in conn.execute(select(node_arrays)):
        refs.setdefault(r.node_id, set()).add(r.sha256)
    for nid, edges in parents.items():
        if nid not in node_rows:
            rep.orphaned.append(f"parent edges of node {nid[:12]} without the node")
        for _pos, p in edges:
            if p not in node_rows:
                rep.missing.append(f"node {p[:12]} (parent of {nid[:12]})")
    parsed: dict[str, Any] = {}
    caches: dict[tuple[Any, ...], dict[str, Any]] = {}
    for nid, row in node_rows.items():
        plist = sorted(parents.get(nid, []))
        text = params_rows.get(row.params_sha256)
        if text is None:
            rep.missing.append(f"parameters {row.params_sha256[:12]} of node {nid[:12]}")
            continue
        if [pos for pos, _ in plist] != list(range(len(plist))):
            rep.corrupt.append(f"node {nid[:12]}: parent positions {[p for p, _ in plist]} are not 0..n-1")
        try:
            if row.params_sha256 not in parsed:
                jsonable = json.loads(text)
                parsed[row.params_sha256] = (from_jsonable(jsonable, _AnyArray()), _array_tags(jsonable))
            params, tags = parsed[row.params_sha256]
            pids = [p for _, p in plist]
            cache = caches.setdefault((row.params_sha256, row.op, row.version, tuple(pids)), {})
            ok = _node_id(row, params, pids, cache) == nid
        except (ValueError, TypeError, HistoryError):
            ok, tags = False, set()
        if not ok:
            rep.corrupt.append(f"node {nid[:12]} ({row.op}): content does not match its id")
        if tags != refs.get(nid, set()):
            rep.corrupt.append(f"node {nid[:12]}: array references do not match its parameters")
        for sha in tags:
            if sha not in blob_ids:
                rep.missing.append(f"array {sha[:12]} (used by history node {nid[:12]})")
    # objects
    oarr: dict[int, dict[str, str]] = {}
    for r in conn.execute(select(object_arrays)):
        oarr.setdefault(r.object_id, {})[r.name] = r.sha256
    obj_rows = conn.execute(select(objects)).all()
    obj_ids = {o.id for o in obj_rows}
    members = {r.object_id for r in conn.execute(select(collection_members.c.object_id))}
    procinfo_blobs: set[str] = set()
    for o in obj_rows:
        try:
            entry = {"type": o.type, "meta": json.loads(o.meta), "arrays": oarr.get(o.id, {}),
                     "procinfo": json.loads(o.procinfo), "history": o.history}
            ok = _content_sha(entry) == o.content_sha256
        except ValueError:
            ok = False
        if not ok:
            rep.corrupt.append(f"object {o.uuid}: metadata does not match its checksum")
        if o.history not in node_rows:
            rep.missing.append(f"history node {o.history[:12]} of object {o.uuid}")
        for name, sha in oarr.get(o.id, {}).items():
            if sha not in blob_ids:
                rep.missing.append(f"array {sha[:12]} ({name!r} of object {o.uuid})")
        try:
            side = _array_tags(json.loads(o.procinfo))
        except ValueError:
            side = set()
        procinfo_blobs |= side
        for sha in sorted(side - blob_ids):
            rep.missing.append(f"array {sha[:12]} (procinfo of object {o.uuid})")
        if o.id not in members:
            rep.orphaned.append(f"object {o.uuid} belongs to no collection")
    for oid in oarr:
        if oid not in obj_ids:
            rep.orphaned.append(f"array rows of object id {oid} without the object")
    coll_ids = set(conn.execute(select(collections.c.id)).scalars())
    used_colls = set()
    for r in conn.execute(select(collection_members)):
        used_colls.add(r.collection_id)
        if r.object_id not in obj_ids:
            rep.missing.append(f"object id {r.object_id} (member of collection {r.collection_id})")
        if r.collection_id not in coll_ids:
            rep.orphaned.append(f"members of collection {r.collection_id} without the collection")
    for cid in sorted(coll_ids - used_colls):
        rep.orphaned.append(f"collection {cid} has no objects")
    # reachability: nodes not behind any object, blobs used by nothing
    reachable: set[str] = set()
    stack = [o.history for o in obj_rows if o.history in node_rows]
    while stack:
        nid = stack.pop()
        if nid in reachable:
            continue
        reachable.add(nid)
        stack.extend(p for _, p in parents.get(nid, []) if p in node_rows)
    for nid in sorted(set(node_rows) - reachable):
        rep.orphaned.append(f"node {nid[:12]} ({node_rows[nid].op}) is in no object's history")
    used_blobs = {s for m in oarr.values() for s in m.values()} | procinfo_blobs
    for nid in reachable:
        used_blobs |= refs.get(nid, set())
    for sha in sorted(blob_ids - used_blobs):
        rep.orphaned.append(f"blob {sha[:12]} is used by no object or history node")
    rep.counts = {"objects": len(obj_rows), "collections": len(coll_ids), "nodes": len(node_rows),
                  "parameter sets": len(params_rows),
                  "arrays": len(blob_rows)}
    return rep
