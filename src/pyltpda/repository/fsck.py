"""``fsck``: re-hash every payload; report corrupt, orphaned and missing rows."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from sqlalchemy import Connection, select

from pyltpda.errors import HistoryError, RepositoryError
from pyltpda.history.encoding import from_jsonable
from pyltpda.history.node import ArrayRef, node_id
from pyltpda.repository.blobs import verify_blob
from pyltpda.repository.schema import (
    blob_chunks,
    blobs,
    collection_keywords,
    collection_members,
    collections,
    node_arrays,
    node_params,
    node_parents,
    nodes,
    object_arrays,
    objects,
)
from pyltpda.repository.seals import collection_seal, node_seal, timestamp

__all__ = ["FsckReport", "fsck"]


@dataclass
class FsckReport:
    """Problems found by :meth:`Repository.fsck` (all empty: the repository is sound)."""

    corrupt: list[str] = field(default_factory=list)
    missing: list[str] = field(default_factory=list)
    orphaned: list[str] = field(default_factory=list)
    #: searchable or provenance columns that disagree with the verified payload or their seal
    mismatched: list[str] = field(default_factory=list)
    #: tables, columns, indexes or triggers that differ from the schema this pyltpda creates
    schema: list[str] = field(default_factory=list)
    counts: dict[str, int] = field(default_factory=dict)

    _KINDS = ("schema", "corrupt", "missing", "orphaned", "mismatched")

    @property
    def clean(self) -> bool:
        return not any(getattr(self, kind) for kind in self._KINDS)

    def __str__(self) -> str:
        lines = [", ".join(f"{v} {k}" for k, v in self.counts.items())]
        for kind in self._KINDS:
            for item in getattr(self, kind):
                lines.append(f"{kind}: {item}")
        lines.append("clean" if self.clean else
                     ", ".join(f"{len(getattr(self, kind))} {kind}" for kind in self._KINDS))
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
    rep.schema = check_schema_objects(conn)
    if any("missing table" in p for p in rep.schema):
        return rep  # the remaining checks read every table
    if conn.dialect.name == "sqlite":
        # SQLite keeps any bytes in a TEXT column; rows the driver cannot decode would stop every
        # read below, so they are reported alone (PostgreSQL checks the encoding on input)
        rep.corrupt.extend(_undecodable_rows(conn))
        if rep.corrupt:
            return rep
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
        if row.seal != node_seal(nid, row.package_version, row.time):
            rep.mismatched.append(f"node {nid[:12]} ({row.op}): time or package version does not "
                                  "match its seal")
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
    _check_collections(conn, rep, obj_rows)
    _check_object_columns(conn, rep, obj_rows, progress)
    rep.counts = {"objects": len(obj_rows), "collections": len(coll_ids), "nodes": len(node_rows),
                  "parameter sets": len(params_rows),
                  "arrays": len(blob_rows)}
    return rep


def _undecodable_rows(conn: Connection) -> list[str]:
    """Each SQLite row with a text column that is not valid UTF-8, named by its primary key."""
    from sqlalchemy import String, text

    from pyltpda.repository.schema import metadata

    out = []
    for table in metadata.sorted_tables:
        keys = ", ".join(f'CAST("{c.name}" AS BLOB)' for c in table.primary_key.columns)
        for col in table.columns:
            if not isinstance(col.type, String):
                continue
            rows = conn.execute(text(f'SELECT {keys}, CAST("{col.name}" AS BLOB) FROM "{table.name}" '
                                     f"WHERE typeof(\"{col.name}\") = 'text'"))
            for *key, raw in rows:
                try:
                    bytes(raw).decode("utf-8")
                except UnicodeDecodeError:
                    shown = ", ".join(bytes(k).decode("utf-8", "replace")[:64] for k in key)
                    out.append(f"{table.name} row ({shown}): the text of column {col.name!r} is not "
                               "valid UTF-8")
    return out


# -- columns recomputed from the verified payload; seals of the rows that are not content-addressed

_COMPARED = ("type", "name", "description", "yunits", "xunits", "nsamples", "fs", "t0", "nsecs",
             "t_start", "t_end", "fmin", "fmax", "model_type")


def _check_collections(conn: Connection, rep: FsckReport, obj_rows: Sequence[Any]) -> None:
    """Each collection's seal against its fields, keywords and members (uuid, payload checksum)."""
    by_id = {o.id: o for o in obj_rows}
    keywords: dict[int, list[str]] = {}
    for cid, kw in conn.execute(select(collection_keywords.c.collection_id, collection_keywords.c.keyword)):
        keywords.setdefault(cid, []).append(kw)
    members: dict[int, list[tuple[int, int]]] = {}
    for r in conn.execute(select(collection_members)):
        members.setdefault(r.collection_id, []).append((r.position, r.object_id))
    for row in conn.execute(select(collections)).mappings():
        cid = row["id"]
        mem = [by_id.get(oid) for _pos, oid in sorted(members.get(cid, []))]
        pairs = [(o.uuid, o.content_sha256) if o is not None else ("?", "?") for o in mem]
        if row["content_sha256"] != collection_seal(row, keywords.get(cid, []), pairs):
            rep.mismatched.append(f"collection {cid}: its fields, keywords or members do not match "
                                  "its seal")


def _check_object_columns(conn: Connection, rep: FsckReport, obj_rows: Sequence[Any], progress: bool) -> None:
    """Every searchable column of each object recomputed from its payload (decoded and verified).

    The submission time, submitter and database user must be those of a
    collection the object is a member of (the one whose transaction stored it).
    """
    from pyltpda._progress import progress as bar
    from pyltpda.errors import IntegrityError
    from pyltpda.repository.metadata import searchable
    from pyltpda.repository.store import decode_rows, object_search

    provenance: dict[int, set[tuple[Any, ...]]] = {}
    for oid, submitted, submitter, db_user in conn.execute(
            select(collection_members.c.object_id, collections.c.submitted, collections.c.submitter,
                   collections.c.db_user).join(collections,
                                               collections.c.id == collection_members.c.collection_id)):
        provenance.setdefault(oid, set()).add((timestamp(submitted), submitter, db_user))
    with bar(total=len(obj_rows), desc="fsck objects", enabled=None if progress else False) as pbar:
        for o in obj_rows:
            pbar.update(1)
            claims = provenance.get(o.id)
            mine = (timestamp(o.submitted), o.submitter)
            # objects stored before the server recorded db_user on them have none of their own
            if claims and not any(c[:2] == mine and o.db_user in (None, c[2]) for c in claims):
                rep.mismatched.append(f"object {o.uuid}: submitted/submitter/db_user differ from every "
                                      "collection it belongs to")
            try:
                obj = decode_rows(conn, [o])[0]
            except (IntegrityError, RepositoryError) as exc:
                rep.corrupt.append(f"object {o.uuid}: cannot be retrieved: {exc}")
                continue
            meta, arrays = obj._state()
            cols = searchable(obj, meta, dict(arrays))
            wrong = [k for k in _COMPARED if getattr(o, k) != cols[k]]
            if o.search != object_search(cols):
                wrong.append("search")
            if wrong:
                shown = ", ".join(f"{k}={getattr(o, k)!r} (payload: {cols.get(k, '...')!r})"
                                  for k in wrong[:4])
                rep.mismatched.append(f"object {o.uuid}: columns differ from its payload: {shown}")


def check_schema_objects(conn: Connection) -> list[str]:
    """Differences between the database and the schema this pyltpda creates (empty: none).

    Tables, columns, indexes and foreign keys (as Alembic compares them) and the
    triggers that guard the content (immutability on SQLite; server-set
    columns and insert checks on PostgreSQL).
    """
    from alembic.autogenerate import compare_metadata
    from alembic.migration import MigrationContext
    from sqlalchemy import inspect, text

    from pyltpda.repository.schema import CONTENT_TABLES, metadata

    problems: list[str] = []
    have = set(inspect(conn).get_table_names())
    for table in sorted(set(metadata.tables) - have):
        problems.append(f"missing table {table}")
    if problems:
        return problems
    def ours(obj: Any, name: Any, type_: str, reflected: bool, compare_to: Any) -> bool:
        # other tables in the same database (an adopted one) are not pyltpda's concern
        return not (type_ == "table" and reflected and compare_to is None)

    context = MigrationContext.configure(conn, opts={"include_object": ours})
    for diff in compare_metadata(context, metadata):
        problems.append(f"differs from pyltpda's schema: {_describe_diff(diff)}")
    if conn.dialect.name == "sqlite":
        triggers = set(conn.execute(text("SELECT name FROM sqlite_master WHERE type = 'trigger'")).scalars())
        expected = {f"{t}_no_{a}" for t in CONTENT_TABLES for a in ("update", "delete")}
    else:
        triggers = set(conn.execute(text(
            "SELECT tgname FROM pg_trigger WHERE NOT tgisinternal AND tgenabled <> 'D'")).scalars())
        from pyltpda.repository.engine import PG_TRIGGERS

        expected = set(PG_TRIGGERS)
    for name in sorted(expected - triggers):
        problems.append(f"missing (or disabled) trigger {name}")
    return problems


def _describe_diff(diff: Any) -> str:
    if isinstance(diff, tuple) and diff:
        kind = diff[0]
        names = [getattr(x, "name", None) or str(x) for x in diff[1:] if x is not None][:3]
        return f"{kind} {' '.join(map(str, names))}"[:200]
    return str(diff)[:200]
