"""Queries: parameterised SQL only (no user text ever becomes SQL), LIKE wildcards escaped."""

from __future__ import annotations

import json
from collections.abc import Iterable
from dataclasses import dataclass, field
from datetime import UTC, datetime
from typing import Any

from sqlalchemy import Connection, and_, bindparam, exists, literal, select

from pyltpda.errors import ParameterError, RepositoryError
from pyltpda.repository.metadata import fold
from pyltpda.repository.schema import (
    collection_keywords,
    collection_members,
    collections,
    node_params,
    node_parents,
    nodes,
    objects,
)
from pyltpda.repository.seals import node_seal

__all__ = ["CollectionRecord", "Lineage", "ObjectRecord", "run_query", "supersession_ref"]


@dataclass(frozen=True)
class ObjectRecord:
    """The searchable metadata of one stored object (``repo.retrieve(rec.uuid)`` gives the object)."""

    id: int
    uuid: str
    type: str
    name: str
    description: str
    yunits: str | None
    xunits: str | None
    nsamples: int | None
    fs: float | None
    t0: str | None
    nsecs: float | None
    fmin: float | None
    fmax: float | None
    model_type: str | None
    submitted: datetime  #: set by the server on PostgreSQL, by the client on SQLite
    submitter: str  #: the login name the submitting machine claimed (a client claim)
    history: str
    db_user: str | None = None  #: the user the PostgreSQL server authenticated (None on SQLite)
    start: str | None = field(default=None, kw_only=True)  #: ISO UTC time of the first sample (time series)

    def __str__(self) -> str:
        extra = []
        if self.start is not None:
            extra.append(f"start={self.start}")
        if self.t0 is not None and self.t0 != self.start:
            extra.append(f"t0={self.t0}")
        if self.fs is not None:
            extra.append(f"fs={self.fs:g} Hz")
        if self.nsecs is not None:
            extra.append(f"nsecs={self.nsecs:g}")
        if self.fmin is not None:
            extra.append(f"f=[{self.fmin:g}, {self.fmax:g}] Hz")
        if self.model_type:
            extra.append(f"model={self.model_type}")
        by = "" if self.db_user is None or self.db_user == self.submitter else f" (db user {self.db_user})"
        return (f"{self.id:>6}  {self.uuid}  {self.type:<16} {self.name!r}  "
                f"{self.submitted.isoformat()}Z {self.submitter}{by}  " + " ".join(extra)).rstrip()


@dataclass(frozen=True)
class CollectionRecord:
    """One submission: provenance and LTPDA's descriptive fields."""

    id: int
    submitted: datetime
    submitter: str  #: login name on the submitting machine
    db_user: str | None  #: the user the PostgreSQL server authenticated (None on SQLite)
    host: str
    os: str
    package_version: str
    experiment_title: str
    experiment_description: str
    analysis_description: str
    quantity: str | None
    keywords: tuple[str, ...]
    reference_ids: tuple[str, ...]
    additional_authors: str | None
    additional_comments: str | None
    object_ids: tuple[int, ...]


@dataclass(frozen=True)
class Lineage:
    """Stored objects made from (ancestors) or into (descendants) one object."""

    uuid: str
    ancestors: tuple[ObjectRecord, ...]
    descendants: tuple[ObjectRecord, ...]
    steps: int  #: history nodes behind the object (its own included)
    supersedes: tuple[ObjectRecord, ...] = ()  #: stored objects this one replaces
    superseded_by: tuple[ObjectRecord, ...] = ()  #: stored objects that replace this one


_SUPERSEDES = " supersedes "


def supersession_ref(new: str, old: str) -> str:
    """The reference id recording that object ``new`` supersedes object ``old`` (uuids)."""
    return f"{new}{_SUPERSEDES}{old}"


def _parse_supersession(ref: str) -> tuple[str, str] | None:
    new, sep, old = ref.partition(_SUPERSEDES)
    return (new, old) if sep and new and old and " " not in new + old else None


_RECORD_COLS = [objects.c.id, objects.c.uuid, objects.c.type, objects.c.name, objects.c.description,
                objects.c.yunits, objects.c.xunits, objects.c.nsamples, objects.c.fs, objects.c.t0,
                objects.c.nsecs, objects.c.fmin, objects.c.fmax, objects.c.model_type,
                objects.c.submitted, objects.c.submitter, objects.c.history, objects.c.db_user,
                objects.c.t_start]


def _record(row: Any) -> ObjectRecord:
    *fields, t_start = row
    start = None
    if t_start is not None:
        from astropy.time import Time

        start = str(Time(float(t_start), format="unix", scale="utc").isot)
    return ObjectRecord(*fields, start=start)


def _escape_like(text: str) -> str:
    return text.replace("\\", "\\\\").replace("%", "\\%").replace("_", "\\_")


def _when(name: str, value: Any) -> datetime:
    if isinstance(value, datetime):
        return value.astimezone(UTC).replace(tzinfo=None) if value.tzinfo else value
    if isinstance(value, str):
        try:
            return _when(name, datetime.fromisoformat(value.replace("Z", "+00:00")))
        except ValueError:
            raise ParameterError(f"{name}={value!r} is not an ISO date/time") from None
    if hasattr(value, "datetime") and hasattr(value, "utc"):  # astropy Time
        return value.utc.datetime
    raise ParameterError(f"{name}={value!r} must be a datetime, an ISO string or an astropy Time")


def _unix(name: str, value: Any) -> float:
    from astropy.time import Time

    if isinstance(value, bool):
        raise ParameterError(f"{name}={value!r} must be a time")
    try:
        if isinstance(value, Time):
            return float(value.unix)
        if isinstance(value, datetime):
            v = value if value.tzinfo else value.replace(tzinfo=UTC)
            return v.timestamp()
        if isinstance(value, str):
            return float(Time(value, scale="utc").unix)
    except ValueError:
        raise ParameterError(f"{name}={value!r} is not a time") from None
    raise ParameterError(f"{name}={value!r} must be an astropy Time, a datetime or an ISO string")


def _check_str(name: str, value: Any) -> str:
    if not isinstance(value, str):
        raise ParameterError(f"{name}={value!r} must be a string")
    return value


_MAX_LIMIT = 2**63 - 1  # SQL's largest integer


def _check_type(tname: str) -> None:
    """ParameterError unless ``tname`` names a stored object type (with the closest as a hint)."""
    import difflib

    from pyltpda.io.native import _ABSTRACT_FROM_STATE
    from pyltpda.objects.base import object_types

    concrete = sorted(n for n, c in object_types().items()
                      if getattr(c._from_state, "__func__", None) is not _ABSTRACT_FROM_STATE)
    if tname in concrete:
        return
    close = difflib.get_close_matches(tname, concrete, n=1, cutoff=0.6)
    hint = f"did you mean {close[0]!r}? " if close else ""
    shown = tname if len(tname) <= 60 else tname[:57] + "..."
    raise ParameterError(f"type={shown!r}: no such object type; {hint}(types: {', '.join(concrete)})")


def run_query(conn: Connection, *, type: Any = None, name: Any = None,
              keywords: Any = None, text: Any = None, submitted_after: Any = None,
              submitted_before: Any = None, overlaps: Any = None, submitter: Any = None,
              superseded: Any = None, limit: Any = 1000) -> list[ObjectRecord]:
    conds = []
    impossible = False  # a criterion that no stored row can meet (text with NUL)
    if type is not None:
        tname = type.type_name if hasattr(type, "type_name") else _check_str("type", type)
        _check_type(tname)
        conds.append(objects.c.type == tname)
    if name is not None:
        _check_str("name", name)
        conds.append(objects.c.name == name)
        impossible |= "\0" in name
    if submitter is not None:
        _check_str("submitter", submitter)
        conds.append(objects.c.submitter == submitter)
        impossible |= "\0" in submitter
    if keywords is not None:
        kws = [keywords] if isinstance(keywords, str) else list(keywords)
        for kw in kws:
            k = fold(_check_str("keywords", kw).strip())
            impossible |= "\0" in k
            conds.append(exists(select(collection_keywords.c.keyword).join(
                collection_members, collection_members.c.collection_id == collection_keywords.c.collection_id
            ).where(collection_members.c.object_id == objects.c.id, collection_keywords.c.keyword == k)))
    if text is not None:
        t = fold(_check_str("text", text))
        impossible |= "\0" in t
        pattern = f"%{_escape_like(t)}%"
        in_coll = exists(select(collections.c.id).join(
            collection_members, collection_members.c.collection_id == collections.c.id
        ).where(collection_members.c.object_id == objects.c.id,
                collections.c.search.like(pattern, escape="\\")))
        conds.append(objects.c.search.like(pattern, escape="\\") | in_coll)
    if submitted_after is not None:
        conds.append(objects.c.submitted >= _when("submitted_after", submitted_after))
    if submitted_before is not None:
        conds.append(objects.c.submitted < _when("submitted_before", submitted_before))
    if overlaps is not None:
        try:
            start, end = overlaps
        except (TypeError, ValueError):
            raise ParameterError(f"overlaps={overlaps!r} must be a pair (t_start, t_end)") from None
        a, b = _unix("overlaps[0]", start), _unix("overlaps[1]", end)
        if b < a:
            raise ParameterError(f"overlaps={overlaps!r}: the end is before the start")
        conds.append(and_(objects.c.t_start.is_not(None), objects.c.t_start <= b, objects.c.t_end >= a))
    if superseded is not None:
        if not isinstance(superseded, bool):
            raise ParameterError(f"superseded={superseded!r} must be True, False or None")
        # the reference id '"<new> supersedes <uuid>"' in some submission's JSON list
        supersedes_like = literal('%"%' + _SUPERSEDES) + objects.c.uuid + literal('"%')
        replaced = exists(select(collections.c.id).where(collections.c.reference_ids.like(supersedes_like)))
        conds.append(replaced if superseded else ~replaced)
    if limit is not None and (isinstance(limit, bool) or not isinstance(limit, int) or limit < 1):
        raise ParameterError(f"limit={limit!r} must be a positive integer or None")
    if limit is not None and limit > _MAX_LIMIT:
        raise ParameterError(f"limit={limit} is larger than {_MAX_LIMIT} (use limit=None for no limit)")
    if impossible:
        return []  # nothing stored contains NUL (submit refuses it)
    stmt = select(*_RECORD_COLS).where(and_(True, *conds)).order_by(objects.c.id)
    if limit is not None:
        stmt = stmt.limit(limit)
    return [_record(r) for r in conn.execute(stmt)]


def _object_row(conn: Connection, key: Any, url: str) -> Any:
    if isinstance(key, bool) or not isinstance(key, int | str):
        raise ParameterError(f"{key!r}: give an integer id or a uuid string")
    col = objects.c.id if isinstance(key, int) else objects.c.uuid
    row = conn.execute(select(*_RECORD_COLS).where(col == key)).first()
    if row is None:
        raise RepositoryError(f"{key!r} is not in {url}")
    return row


def record(conn: Connection, key: Any, url: str) -> ObjectRecord:
    return _record(_object_row(conn, key, url))


def collection_record(conn: Connection, cid: Any, url: str) -> CollectionRecord:
    if isinstance(cid, bool) or not isinstance(cid, int):
        raise ParameterError(f"collection id {cid!r} must be an integer")
    row = conn.execute(select(collections).where(collections.c.id == cid)).first()
    if row is None:
        raise RepositoryError(f"collection {cid} is not in {url}")
    kws = conn.execute(select(collection_keywords.c.keyword).where(
        collection_keywords.c.collection_id == cid).order_by(collection_keywords.c.keyword)).scalars().all()
    ids = conn.execute(select(collection_members.c.object_id).where(
        collection_members.c.collection_id == cid).order_by(collection_members.c.position)).scalars().all()
    return CollectionRecord(
        id=row.id, submitted=row.submitted, submitter=row.submitter, db_user=row.db_user, host=row.host,
        os=row.os,
        package_version=row.package_version, experiment_title=row.experiment_title,
        experiment_description=row.experiment_description,
        analysis_description=row.analysis_description, quantity=row.quantity, keywords=tuple(kws),
        reference_ids=tuple(json.loads(row.reference_ids)), additional_authors=row.additional_authors,
        additional_comments=row.additional_comments, object_ids=tuple(ids))


def first_collections(conn: Connection, uuids: list[str]) -> list[tuple[int, list[str]]]:
    """Group ``uuids`` by the first collection each was submitted with."""
    rows = conn.execute(select(objects.c.uuid, collection_members.c.collection_id).join(
        collection_members, collection_members.c.object_id == objects.c.id).where(
        objects.c.uuid.in_(uuids)).order_by(collection_members.c.collection_id)).all()
    first: dict[str, int] = {}
    for u, c in rows:
        first.setdefault(u, c)
    groups: dict[int, list[str]] = {}
    for u in uuids:
        groups.setdefault(first[u], []).append(u)
    return sorted(groups.items())


def _ancestor_cte(roots: list[str]) -> Any:
    base = select(nodes.c.id.label("id")).where(nodes.c.id.in_(roots)).cte("anc", recursive=True)
    return base.union(select(node_parents.c.parent_id).join(base, node_parents.c.node_id == base.c.id))


def _descendant_cte(root: str) -> Any:
    base = select(nodes.c.id.label("id")).where(nodes.c.id == root).cte("desc", recursive=True)
    return base.union(select(node_parents.c.node_id).join(base, node_parents.c.parent_id == base.c.id))


def _history_statements() -> tuple[Any, Any]:
    base = select(nodes.c.id.label("id")).where(
        nodes.c.id.in_(bindparam("roots", expanding=True))).cte("anc", recursive=True)
    anc = base.union(select(node_parents.c.parent_id).join(base, node_parents.c.node_id == base.c.id))
    ids = select(anc.c.id)
    return (select(nodes, node_params.c.params).join(node_params, node_params.c.sha256 == nodes.c.params_sha256)
            .where(nodes.c.id.in_(ids)),
            select(node_parents).where(node_parents.c.node_id.in_(ids)))


_SEL_HISTORY_NODES, _SEL_HISTORY_EDGES = _history_statements()


def history_nodes(conn: Connection, roots: list[str]) -> list[dict[str, Any]]:
    """Every stored node behind ``roots`` in the file format's JSON form, parents first."""
    from pyltpda.errors import IntegrityError

    bind = {"roots": sorted(set(roots))}
    rows = {r.id: r for r in conn.execute(_SEL_HISTORY_NODES, bind)}
    parents: dict[str, list[tuple[int, str]]] = {}
    for r in conn.execute(_SEL_HISTORY_EDGES, bind):
        parents.setdefault(r.node_id, []).append((r.position, r.parent_id))
    for root in roots:
        if root not in rows:
            raise IntegrityError(f"history node {root[:12]} is missing from the repository")
    out: list[dict[str, Any]] = []
    done: set[str] = set()
    decoded: dict[str, Any] = {}
    siblings: dict[tuple[Any, ...], str] = {}
    for root in roots:
        stack: list[tuple[str, bool]] = [(root, False)]
        while stack:
            nid, expanded = stack.pop()
            if expanded:
                if nid not in done:
                    done.add(nid)
                    r = rows[nid]
                    plist = [p for _pos, p in sorted(parents.get(nid, []))]
                    if r.seal != node_seal(nid, r.package_version, r.time):
                        raise IntegrityError(f"history node {nid[:12]}: its time or package version "
                                             "does not match its seal (the repository content was "
                                             "altered)")
                    try:
                        params = decoded.get(r.params_sha256)
                        if params is None:  # parse each stored parameter set once
                            params = decoded[r.params_sha256] = json.loads(r.params)
                        output = json.loads(r.output)
                        item = {"id": nid, "op": r.op, "version": r.version, "params": params,
                                "parents": plist, "output": output, "package_version": r.package_version,
                                "time": r.time}
                        if output is not None:
                            # Outputs of one call: the decoder shares the first sibling's parameters.
                            key = (r.params_sha256, r.op, r.version, tuple(plist))
                            first = siblings.setdefault(key, nid)
                            if first != nid:
                                del item["params"]
                                item["params_of"] = first
                        out.append(item)
                    except ValueError:
                        raise IntegrityError(f"history node {nid[:12]}: stored parameters are not JSON") from None
                continue
            if nid in done:
                continue
            if nid not in rows:
                raise IntegrityError(f"history node {nid[:12]} is missing from the repository")
            stack.append((nid, True))
            for _pos, p in sorted(parents.get(nid, []), reverse=True):
                if p not in done:
                    stack.append((p, False))
    return out


def lineage(conn: Connection, key: Any, url: str) -> Lineage:
    row = _object_row(conn, key, url)
    anc = _ancestor_cte([row.history])
    desc = _descendant_cte(row.history)
    steps = len(conn.execute(select(anc.c.id)).all())
    ancestors = conn.execute(select(*_RECORD_COLS).where(
        objects.c.history.in_(select(anc.c.id)), objects.c.history != row.history).order_by(objects.c.id)).all()
    descendants = conn.execute(select(*_RECORD_COLS).where(
        objects.c.history.in_(select(desc.c.id)), objects.c.history != row.history).order_by(objects.c.id)).all()
    older, newer = _supersessions(conn, row.uuid)
    return Lineage(uuid=row.uuid, ancestors=tuple(_record(r) for r in ancestors),
                   descendants=tuple(_record(r) for r in descendants), steps=steps,
                   supersedes=older, superseded_by=newer)


def _supersessions(conn: Connection, uuid: str) -> tuple[tuple[ObjectRecord, ...], tuple[ObjectRecord, ...]]:
    """(records ``uuid`` supersedes, records superseding ``uuid``), in id order."""
    pattern = f"%{_escape_like(uuid)}%"
    older: set[str] = set()
    newer: set[str] = set()
    for (text,) in conn.execute(select(collections.c.reference_ids).where(
            collections.c.reference_ids.like(pattern, escape="\\"))):
        for ref in json.loads(text):
            pair = _parse_supersession(str(ref))
            if pair is None:
                continue
            if pair[0] == uuid:
                older.add(pair[1])
            elif pair[1] == uuid:
                newer.add(pair[0])

    def records(uuids: set[str]) -> tuple[ObjectRecord, ...]:
        if not uuids:
            return ()
        rows = conn.execute(select(*_RECORD_COLS).where(objects.c.uuid.in_(sorted(uuids)))
                            .order_by(objects.c.id)).all()
        return tuple(_record(r) for r in rows)

    return records(older), records(newer)


def iter_records(rows: Iterable[Any]) -> list[ObjectRecord]:
    return [_record(r) for r in rows]
