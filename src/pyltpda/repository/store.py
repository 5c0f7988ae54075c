"""The :class:`Repository`: submit, retrieve, query, lineage, copy, fsck."""

from __future__ import annotations

import getpass
import hashlib
import json
import os
import platform
import random
import re
import socket
import time
from collections.abc import Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from datetime import UTC, datetime
from typing import Any

import numpy as np
from sqlalchemy import Connection, bindparam, select
from sqlalchemy.dialects import postgresql as pg_dialect
from sqlalchemy.dialects import sqlite as sqlite_dialect
from sqlalchemy.exc import DBAPIError, OperationalError
from sqlalchemy.exc import IntegrityError as SAIntegrityError

from pyltpda._version import __version__
from pyltpda.errors import IntegrityError, InvalidObjectError, ParameterError, RepositoryError
from pyltpda.history.node import canonical_json
from pyltpda.objects.base import LTPDAObject
from pyltpda.repository import query as _query
from pyltpda.repository.blobs import insert_blobs, read_blobs
from pyltpda.repository.engine import (
    check_schema,
    init_repository,
    make_engine,
    resolve_url,
    sqlite_state,
)
from pyltpda.repository.metadata import fold, searchable
from pyltpda.repository.schema import (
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
from pyltpda.repository.seals import collection_seal, node_seal

__all__ = ["Repository", "SubmitResult"]

_RETRIES = 8

# Statements built once (their compiled forms are cached by SQLAlchemy).
_SEL_EXISTING = select(objects.c.id, objects.c.uuid, objects.c.content_sha256).where(
    objects.c.uuid.in_(bindparam("uuids", expanding=True)))
_SEL_NODES = select(nodes.c.id).where(nodes.c.id.in_(bindparam("ids", expanding=True)))
_SEL_OBJ_BY_ID = select(objects).where(objects.c.id == bindparam("id"))
_SEL_OBJ_BY_UUID = select(objects).where(objects.c.uuid == bindparam("uuid"))
_SEL_OBJECT_ARRAYS = select(object_arrays).where(object_arrays.c.object_id.in_(bindparam("ids", expanding=True)))
_INS_COLLECTION = collections.insert().returning(collections.c.id)
_INS_OBJECT = objects.insert().returning(objects.c.id)
_INS_OBJECT_ARRAYS = object_arrays.insert()
_INS_MEMBERS = collection_members.insert()
_INS_KEYWORDS = collection_keywords.insert()


@dataclass(frozen=True)
class SubmitResult:
    """What :meth:`Repository.submit` returns."""

    ids: tuple[int, ...]
    uuids: tuple[str, ...]
    collection_id: int
    new: tuple[bool, ...]  #: per object: stored by this submit (False: already present, idempotent)


def _content_sha(entry: dict[str, Any]) -> str:
    content = {k: entry[k] for k in ("type", "meta", "arrays", "procinfo", "history")}
    return hashlib.sha256(canonical_json(content).encode()).hexdigest()


def _text(name: str, value: Any, *, minimum: int = 0, optional: bool = False) -> str | None:
    if value is None and optional:
        return None
    if not isinstance(value, str):
        raise ParameterError(f"{name}={value!r} must be a string")
    if "\0" in value:
        raise ParameterError(f"{name}={value!r} contains a NUL character")
    if len(value.strip()) < minimum:
        raise ParameterError(f"{name}={value!r} must have at least {minimum} characters")
    return value


def _strings(name: str, value: Any) -> list[str]:
    if value is None:
        return []
    if isinstance(value, str):
        value = list(value.split(","))
    out = []
    for v in value:
        if isinstance(v, bool) or not isinstance(v, str | int):
            raise ParameterError(f"{name}: {v!r} must be a string (or an integer id)")
        s = str(v).strip()
        if "\0" in s:
            raise ParameterError(f"{name}: {v!r} contains a NUL character")
        if s:
            out.append(s)
    return out


def _is_transient(exc: DBAPIError) -> bool:
    msg = str(getattr(exc, "orig", exc)).lower()
    return ("locked" in msg or "deadlock" in msg or "could not serialize" in msg or "busy" in msg
            or (isinstance(exc, SAIntegrityError) and ("unique" in msg or "duplicate" in msg)))


def undecodable_text(exc: BaseException) -> str | None:
    """The column named by SQLite's "Could not decode to UTF-8" error, or None for other errors.

    SQLite stores whatever bytes it is given in a TEXT column (a writer with access to the file
    can put any there); reading them back fails in the driver, before pyltpda sees the row.
    """
    msg = str(getattr(exc, "orig", exc))
    if "could not decode to utf-8" not in msg.lower():
        return None
    found = re.search(r"column '([^']{1,64})'", msg)
    return found.group(1) if found else "?"


@contextmanager
def _stored_text(what: str) -> Iterator[None]:
    """Turn the driver's failure to decode stored text into an IntegrityError naming ``what``."""
    try:
        yield
    except OperationalError as exc:
        column = undecodable_text(exc)
        if column is None:
            raise
        raise IntegrityError(f"{what}: the stored text of column {column!r} is not valid UTF-8 "
                             "(the repository content was altered or damaged; `pyltpda repo fsck` "
                             "lists the rows)") from None


class Repository:
    """A shared store of pyltpda objects with their histories.

    Parameters
    ----------
    url
        ``None``: the embedded default (``$PYLTPDA_REPOSITORY`` or an SQLite
        file in the user's data directory); ``"sqlite:///path/file.db"`` or a
        plain path; ``"postgresql://user@host/dbname"`` (psycopg 3; the
        password comes from the server's authentication, a pg service file or
        ``PGPASSWORD`` — pyltpda stores none).

    Notes
    -----
    An SQLite repository that does not exist yet (the embedded default, or a
    new ``sqlite:///`` file) is created on first use.  A PostgreSQL database
    must have been initialised with ``pyltpda repo init URL`` (which also
    creates the roles); an older schema is upgraded only by ``pyltpda repo
    upgrade URL``, never on connect.

    Examples
    --------
    >>> import pyltpda as lt, tempfile, os
    >>> url = "sqlite:///" + os.path.join(tempfile.mkdtemp(), "r.db")
    >>> repo = lt.Repository.init(url)
    >>> ts = lt.TimeSeries.sine(fs=10, nsecs=10, f=1.0, yunits="m", name="x")
    >>> rec = repo.submit(ts, experiment_title="a test", experiment_description="a sine wave",
    ...                   analysis_description="none at all")
    >>> repo.retrieve(ts.uuid).equals(ts)
    True
    >>> repo.close()
    """

    def __init__(self, url: str | os.PathLike[str] | None = None) -> None:
        self._connect(url, create=True)

    @classmethod
    def _open_existing(cls, url: str | os.PathLike[str] | None, *, damaged: bool = False) -> Repository:
        """Open without creating (the command line's read commands: a typo must not make a file).

        ``damaged=True`` (``pyltpda repo fsck``) opens a repository that lacks tables, to report it.
        """
        repo = cls.__new__(cls)
        repo._connect(url, create=False, damaged=damaged)
        return repo

    def _connect(self, url: str | os.PathLike[str] | None, *, create: bool, damaged: bool = False) -> None:
        self._url = resolve_url(url)
        if create and self._url.get_backend_name() == "sqlite" and \
                sqlite_state(self._url) in ("missing", "empty"):
            init_repository(self._url.render_as_string(hide_password=False))
        self._engine = make_engine(self._url)
        try:
            check_schema(self._engine, self._url, tables=not damaged)
        except BaseException:
            self._engine.dispose()
            raise
        self._ignores: dict[str, Any] = {}
        # Hashes of arrays and nodes this session found stored with the right content (rows are
        # immutable for writers, so they need no second look).
        self._verified: set[str] = set()
        self._insert = (pg_dialect.insert if self._url.get_backend_name() == "postgresql"
                        else sqlite_dialect.insert)

    # -- life cycle ----------------------------------------------------------------------
    @classmethod
    def init(cls, url: str | os.PathLike[str] | None = None) -> Repository:
        """Create the repository at ``url`` if needed (as ``pyltpda repo init``) and open it."""
        init_repository(url)
        return cls(url)

    @property
    def url(self) -> str:
        """The database URL (without password)."""
        return self._url.render_as_string(hide_password=True)

    @property
    def backend(self) -> str:
        """``"sqlite"`` or ``"postgresql"``."""
        return self._url.get_backend_name()

    def close(self) -> None:
        """Release the database connections."""
        self._engine.dispose()

    def __enter__(self) -> Repository:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"Repository({self.url!r})"

    def _read(self) -> Any:
        return self._engine.connect()

    def _ignore(self, table: Any) -> Any:
        stmt = self._ignores.get(table.name)
        if stmt is None:
            stmt = self._ignores[table.name] = self._insert(table).on_conflict_do_nothing()
        return stmt

    def _write(self, func: Any) -> Any:
        """Run ``func(conn)`` in one write transaction, retrying transient conflicts."""
        for attempt in range(_RETRIES):
            try:
                with self._engine.connect().execution_options(pyltpda_write=True) as conn, \
                        conn.begin():
                    return func(conn)
            except (OperationalError, SAIntegrityError) as exc:
                column = undecodable_text(exc)
                if column is not None:  # a stored row compared with the submitted one
                    raise IntegrityError(f"{self.url}: the stored text of column {column!r} is not "
                                         "valid UTF-8 (the repository content was altered or "
                                         "damaged; `pyltpda repo fsck` lists the rows)") from None
                if attempt + 1 < _RETRIES and _is_transient(exc):
                    time.sleep(random.uniform(0.005, 0.05) * (attempt + 1))
                    continue
                raise RepositoryError(f"{self.url}: {getattr(exc, 'orig', exc)}") from None
            except DBAPIError as exc:
                raise RepositoryError(f"{self.url}: {getattr(exc, 'orig', exc)}") from None
        raise AssertionError("unreachable")  # pragma: no cover

    # -- submit --------------------------------------------------------------------------
    def submit(self, objs: LTPDAObject | Iterable[LTPDAObject], *, experiment_title: str,
               experiment_description: str, analysis_description: str, quantity: str | None = None,
               keywords: Iterable[str] | str = (), reference_ids: Iterable[str | int] = (),
               additional_authors: str | None = None,
               additional_comments: str | None = None,
               supersedes: Mapping[Any, str | int] | None = None) -> SubmitResult:
        """Store ``objs`` (with their full histories) in one transaction.

        LTPDA's rules apply: ``experiment_title`` has at least 5 characters,
        the two descriptions at least 10.  Resubmitting an object already
        stored is idempotent; a different object under a stored uuid is refused.
        Returns the objects' ids and uuids and the collection id.

        ``supersedes={new: old}`` records that a submitted object (``new``: the
        object or its uuid) replaces a stored one (``old``: its id or uuid), e.g. a
        result recomputed on a later, complete delivery of the data.  The links
        are reference ids of the submission (``"<new uuid> supersedes <old
        uuid>"``, sealed with it); :meth:`lineage` lists them both ways and
        ``query(superseded=False)`` leaves the replaced objects out.
        """
        from pyltpda.io.native import encode_objects

        items = [objs] if isinstance(objs, LTPDAObject) else list(objs)
        if not items:
            raise ParameterError("objs=[] : nothing to submit")
        for o in items:
            if not isinstance(o, LTPDAObject):
                raise ParameterError(f"objs: {type(o).__name__} is not a pyltpda object")
        info = {
            "experiment_title": _text("experiment_title", experiment_title, minimum=5),
            "experiment_description": _text("experiment_description", experiment_description, minimum=10),
            "analysis_description": _text("analysis_description", analysis_description, minimum=10),
            "quantity": _text("quantity", quantity, optional=True),
            "additional_authors": _text("additional_authors", additional_authors, optional=True),
            "additional_comments": _text("additional_comments", additional_comments, optional=True),
        }
        kws = sorted({fold(k) for k in _strings("keywords", keywords)})
        for k in kws:
            if len(k) > _MAX_KEYWORD:
                raise ParameterError(f"keywords: {k[:40]!r}... has {len(k)} characters, more than "
                                     f"{_MAX_KEYWORD} (a keyword is a word or a short phrase)")
        refs = _strings("reference_ids", reference_ids)
        refs += self._supersession_refs(items, supersedes)
        for o in items:
            _check_arrays(o)
        header, arrays = encode_objects(items)
        for sha, arr in arrays.items():
            if np.asarray(arr).dtype.kind not in _PLAIN_KINDS:
                raise InvalidObjectError(f"array {sha[:12]} in a history has dtype {arr.dtype}: "
                                         "only plain numeric arrays can be stored")
        entries = header["objects"]
        rows = []
        seen: dict[str, str] = {}
        for obj, entry in zip(items, entries, strict=True):
            _meta, arrs = obj._state()
            cols = searchable(obj, entry["meta"], dict(arrs))
            for key in ("name", "description"):
                _text(f"{key} of object {obj.uuid}", cols[key])
            sha = _content_sha(entry)
            if seen.setdefault(entry["uuid"], sha) != sha:
                raise RepositoryError(f"uuid {entry['uuid']} appears twice with different content")
            rows.append((entry, cols, sha))
        submitter = _submitter()
        coll = {**info, "submitter": submitter, "host": socket.gethostname()[:255],
                "os": f"{platform.system()} {platform.release()} {platform.machine()}"[:255],
                "package_version": __version__, "reference_ids": json.dumps(refs),
                "search": "\x1f".join(fold(v) for v in (*[v for v in info.values() if v], *kws, *refs))}
        node_rows = _full_params(header["nodes"])

        checked: set[str] = set()

        def work(conn: Connection) -> SubmitResult:
            checked.clear()
            return self._submit_tx(conn, rows, node_rows, arrays, coll, kws, submitter, checked)

        result = self._write(work)
        if len(self._verified) > 1_000_000:  # bounded memory for very long sessions
            self._verified.clear()
        self._verified |= checked  # only what a committed transaction stored or compared
        return result

    def _supersession_refs(self, items: list[LTPDAObject], supersedes: Any) -> list[str]:
        """The reference ids recording ``supersedes={new: old}`` (old checked to be stored)."""
        if supersedes is None:
            return []
        if not isinstance(supersedes, Mapping):
            raise ParameterError(f"supersedes={supersedes!r} must be a dict {{new object or uuid: "
                                 "old id or uuid}")
        mine = {o.uuid for o in items}
        out = []
        for new, old in supersedes.items():
            new_uuid = new.uuid if isinstance(new, LTPDAObject) else new
            if not isinstance(new_uuid, str) or new_uuid not in mine:
                raise ParameterError(f"supersedes: {new!r} is not one of the objects submitted")
            if isinstance(old, bool) or not isinstance(old, int | str):
                raise ParameterError(f"supersedes[{new_uuid!r}]={old!r} must be a stored object's id or uuid")
            old_uuid = self.record(old).uuid  # RepositoryError when it is not stored
            if old_uuid == new_uuid:
                raise ParameterError(f"supersedes: {new_uuid} cannot supersede itself")
            out.append(_query.supersession_ref(new_uuid, old_uuid))
        return out

    def _submit_tx(self, conn: Connection, rows: list[Any], node_rows: list[dict[str, Any]],
                   arrays: dict[str, np.ndarray], coll: dict[str, Any], kws: list[str],
                   submitter: str, checked: set[str]) -> SubmitResult:
        uuids = [e["uuid"] for e, _c, _s in rows]
        unique_uuids = list(dict.fromkeys(uuids))
        existing = {r.uuid: r for i in range(0, len(unique_uuids), 500)
                    for r in conn.execute(_SEL_EXISTING, {"uuids": unique_uuids[i:i + 500]})}
        for entry, _cols, sha in rows:
            old = existing.get(entry["uuid"])
            if old is not None and old.content_sha256 != sha:
                raise RepositoryError(f"uuid {entry['uuid']} is already stored with different content: "
                                      "objects are immutable (operations give results new uuids)")
        if all(u in existing for u in unique_uuids):
            stored_ids = [existing[u].id for u in uuids]
            found = _find_collection(conn, stored_ids)
            if found is not None:
                return SubmitResult(tuple(stored_ids), tuple(uuids), found, tuple(False for _ in stored_ids))
        insert_blobs(conn, arrays, self._ignore, self._verified, checked)
        self._insert_nodes(conn, node_rows, checked)
        if conn.dialect.name == "postgresql":
            # The server sets these (triggers overwrite whatever a client sends); reading them
            # first lets the collection's seal cover them.  now() is the transaction's start.
            db_user, now = conn.exec_driver_sql("SELECT current_user, now() AT TIME ZONE 'UTC'").one()
            db_user = str(db_user)
        else:
            db_user, now = None, datetime.now(UTC).replace(tzinfo=None)
        coll = {**coll, "submitted": now, "db_user": db_user}
        coll["content_sha256"] = collection_seal(coll, kws, [(e["uuid"], sha) for e, _c, sha in rows])
        coll_id = conn.execute(_INS_COLLECTION, coll).scalar_one()
        ids: dict[str, int] = {u: r.id for u, r in existing.items()}
        new_flags = []
        for entry, cols, sha in rows:
            uid = entry["uuid"]
            if uid in ids:
                new_flags.append(False)
                continue
            oid = conn.execute(_INS_OBJECT, {
                "uuid": uid, "content_sha256": sha, "meta": json.dumps(entry["meta"], allow_nan=False),
                "procinfo": json.dumps(entry["procinfo"], allow_nan=False), "history": entry["history"],
                "submitted": now, "submitter": submitter, "db_user": db_user,
                "search": object_search(cols), **cols,
            }).scalar_one()
            ids[uid] = oid
            new_flags.append(True)
            if entry["arrays"]:
                conn.execute(_INS_OBJECT_ARRAYS, [
                    {"object_id": oid, "name": k, "sha256": v} for k, v in entry["arrays"].items()])
        conn.execute(_INS_MEMBERS, [
            {"collection_id": coll_id, "position": i, "object_id": ids[u]} for i, u in enumerate(uuids)])
        if kws:
            conn.execute(_INS_KEYWORDS, [{"collection_id": coll_id, "keyword": k} for k in kws])
        return SubmitResult(tuple(ids[u] for u in uuids), tuple(uuids), int(coll_id), tuple(new_flags))

    def _insert_nodes(self, conn: Connection, node_rows: list[dict[str, Any]], checked: set[str]) -> None:
        all_ids = [n["id"] for n in node_rows]
        present: set[str] = set()
        for i in range(0, len(all_ids), 500):
            present.update(conn.execute(_SEL_NODES, {"ids": all_ids[i:i + 500]}).scalars())
        # The outputs of one call share one parameters object: serialise and store it once.
        texts: dict[int, tuple[str, str, list[str]]] = {}
        for n in node_rows:
            if id(n["params"]) not in texts:
                text = json.dumps(n["params"], allow_nan=False)
                texts[id(n["params"])] = (hashlib.sha256(text.encode()).hexdigest(), text,
                                          sorted(set(_array_tags(n["params"]))))
        # Rows already stored under these hashes must hold this content (see verify_nodes).
        verify_nodes(conn, [n for n in node_rows if n["id"] in present and n["id"] not in self._verified])
        todo = sorted((n for n in node_rows if n["id"] not in present), key=lambda n: n["id"])
        if not todo:
            checked.update(all_ids)
            return
        wanted = {texts[id(n["params"])][0]: texts[id(n["params"])][1] for n in todo}
        verify_params(conn, wanted)
        params_rows = sorted(wanted.items())
        for i in range(0, len(params_rows), 200):
            conn.execute(self._ignore(node_params), [{"sha256": k, "params": v} for k, v in params_rows[i:i + 200]])
        new_rows = []
        for n in todo:
            pv, when = str(n.get("package_version", ""))[:64], str(n.get("time", ""))[:64]
            new_rows.append({"id": n["id"], "op": n["op"], "version": n["version"],
                             "params_sha256": texts[id(n["params"])][0], "output": json.dumps(n["output"]),
                             "package_version": pv, "time": when, "seal": node_seal(n["id"], pv, when)})
        inserted = set(conn.execute(self._ignore(nodes).returning(nodes.c.id), new_rows).scalars())
        edges = [{"node_id": n["id"], "position": i, "parent_id": p}
                 for n in todo for i, p in enumerate(n["parents"])]
        if edges:
            conn.execute(self._ignore(node_parents), edges)
        refs = [{"node_id": n["id"], "sha256": s} for n in todo for s in texts[id(n["params"])][2]]
        if refs:
            conn.execute(self._ignore(node_arrays), refs)
        if len(inserted) != len(new_rows):  # a concurrent transaction stored some: check those too
            verify_nodes(conn, [n for n in todo if n["id"] not in inserted])
        checked.update(all_ids)

    # -- retrieve ------------------------------------------------------------------------
    def retrieve(self, key: int | str | None = None, *, id: int | None = None,
                 uuid: str | None = None, collection: int | None = None) -> Any:
        """The object stored under an id (int) or uuid (str), equal to the one submitted.

        ``collection=`` returns the list of the objects of that submission, in order.
        A stored array or history that does not match its checksum raises
        :class:`~pyltpda.errors.IntegrityError` naming the object's uuid.
        """
        given = [k for k in (key, id, uuid, collection) if k is not None]
        if len(given) != 1:
            raise ParameterError("retrieve: give exactly one of an id, a uuid or collection=")
        what = f"collection {collection!r}" if collection is not None else f"object {given[0]!r}"
        with _stored_text(what):
            return self._retrieve(key, id, uuid, collection)

    def _retrieve(self, key: int | str | None, id: int | None, uuid: str | None,
                  collection: int | None) -> Any:
        if collection is not None:
            if isinstance(collection, bool) or not isinstance(collection, int):
                raise ParameterError(f"collection={collection!r} must be an integer id")
            with self._read() as conn:
                ids = conn.execute(select(collection_members.c.object_id).where(
                    collection_members.c.collection_id == collection).order_by(
                    collection_members.c.position)).scalars().all()
                if not ids:
                    raise RepositoryError(f"collection={collection} is not in {self.url}")
                return self._load(conn, objects.c.id.in_(ids), ids=list(ids))
        if key is not None:
            if isinstance(key, bool) or not isinstance(key, int | str):
                raise ParameterError(f"retrieve({key!r}): give an integer id or a uuid string")
            id, uuid = (key, None) if isinstance(key, int) else (None, key)
        with self._read() as conn:
            if id is not None:
                if isinstance(id, bool) or not isinstance(id, int):
                    raise ParameterError(f"id={id!r} must be an integer")
                return self._load(conn, _SEL_OBJ_BY_ID, {"id": id}, ids=[id])[0]
            if not isinstance(uuid, str):
                raise ParameterError(f"uuid={uuid!r} must be a string")
            return self._load(conn, _SEL_OBJ_BY_UUID, {"uuid": uuid}, uuid=uuid)[0]

    def retrieve_many(self, keys: Sequence[int | str]) -> list[Any]:
        """Several objects by id or uuid, in one read (histories shared)."""
        keys = list(keys)
        ints = [k for k in keys if isinstance(k, int) and not isinstance(k, bool)]
        strs = [k for k in keys if isinstance(k, str)]
        if len(ints) + len(strs) != len(keys):
            raise ParameterError("retrieve_many: keys must be integer ids or uuid strings")
        shown = ", ".join(map(repr, keys[:3])) + (" ..." if len(keys) > 3 else "")
        with _stored_text(f"objects {shown}"), self._read() as conn:
            objs = self._load(conn, objects.c.id.in_(ints) | objects.c.uuid.in_(strs), allow_partial=True)
        by = {}
        for o, oid in objs:
            by[o.uuid] = o
            by[oid] = o
        missing = [k for k in keys if k not in by]
        if missing:
            raise RepositoryError(f"{missing[0]!r} is not in {self.url}")
        return [by[k] for k in keys]

    def _load(self, conn: Connection, where: Any, params: dict[str, Any] | None = None, *,
              ids: list[int] | None = None, uuid: str | None = None, allow_partial: bool = False) -> Any:
        if params is None:
            orows = conn.execute(select(objects).where(where)).all()
        else:  # a prebuilt statement
            orows = conn.execute(where, params).all()
        if not orows:
            what = f"uuid {uuid!r}" if uuid is not None else f"id {ids[0] if ids else '?'}"
            if allow_partial:
                return []
            raise RepositoryError(f"{what} is not in {self.url}")
        if ids is not None:
            order = {oid: i for i, oid in enumerate(ids)}
            orows = sorted(orows, key=lambda r: order.get(r.id, 0))
            byid = {r.id: r for r in orows}
            orows = [byid[i] for i in ids if i in byid]
        out = decode_rows(conn, orows)
        if allow_partial:
            return list(zip(out, [o.id for o in orows], strict=True))
        return out

    # -- query, lineage, copy, fsck ------------------------------------------------------
    def query(self, *, type: Any = None, name: str | None = None,
              keywords: Iterable[str] | str | None = None, text: str | None = None,
              submitted_after: Any = None, submitted_before: Any = None, overlaps: Any = None,
              submitter: str | None = None, superseded: bool | None = None,
              limit: int | None = 1000) -> list[_query.ObjectRecord]:
        """Records of the stored objects matching every given criterion (newest id last).

        ``type`` a type name or class; ``name`` exact; ``keywords`` all present
        (case-insensitive); ``text`` a case-insensitive substring of the names,
        descriptions and submission texts (``%`` and ``_`` are literal);
        ``submitted_after/before`` datetimes or ISO strings (UTC);
        ``overlaps=(t_start, t_end)`` time series whose span overlaps the interval;
        ``superseded`` False: only objects no later submission supersedes, True:
        only superseded ones (see ``submit(supersedes=...)``).
        Only parameterised SQL is run: no user text ever becomes SQL.
        """
        try:
            with _stored_text("query"), self._read() as conn:
                return _query.run_query(conn, type=type, name=name, keywords=keywords, text=text,
                                        submitted_after=submitted_after, submitted_before=submitted_before,
                                        overlaps=overlaps, submitter=submitter,
                                        superseded=superseded, limit=limit)
        except DBAPIError as exc:  # the server's message, never the SQL
            raise RepositoryError(f"{self.url}: query failed: {getattr(exc, 'orig', exc)}") from None

    def record(self, key: int | str) -> _query.ObjectRecord:
        """The searchable record of one stored object (by id or uuid)."""
        with _stored_text(f"object {key!r}"), self._read() as conn:
            return _query.record(conn, key, self.url)

    def collection(self, collection_id: int) -> _query.CollectionRecord:
        """The provenance and descriptive fields of one submission."""
        with _stored_text(f"collection {collection_id!r}"), self._read() as conn:
            return _query.collection_record(conn, collection_id, self.url)

    def lineage(self, key: int | str) -> _query.Lineage:
        """Stored ancestors and descendants of an object (through their history nodes), and the
        objects it supersedes or is superseded by (``submit(supersedes=...)``)."""
        with _stored_text(f"lineage of {key!r}"), self._read() as conn:
            return _query.lineage(conn, key, self.url)

    def copy_to(self, target: Repository, keys: Iterable[int | str]) -> list[SubmitResult]:
        """Copy objects (with their histories, uuids preserved) into ``target``.

        Objects are grouped by the submission they first came with here, and
        each group is submitted to ``target`` with that submission's texts.
        """
        keys = list(keys)
        objs = self.retrieve_many(keys)
        with _stored_text("the collections of the objects copied"), self._read() as conn:
            groups = _query.first_collections(conn, [o.uuid for o in objs])
        out = []
        for coll_id, uuids in groups:
            info = self.collection(coll_id)
            members = [o for o in objs if o.uuid in set(uuids)]
            out.append(target.submit(
                members, experiment_title=info.experiment_title,
                experiment_description=info.experiment_description,
                analysis_description=info.analysis_description, quantity=info.quantity,
                keywords=info.keywords, reference_ids=info.reference_ids,
                additional_authors=info.additional_authors,
                additional_comments=info.additional_comments))
        return out

    def fsck(self, *, progress: bool = False) -> Any:
        """Re-hash every payload; report corrupt, orphaned or missing rows (see :class:`FsckReport`)."""
        from pyltpda.repository.fsck import fsck

        with self._read() as conn:
            return fsck(conn, progress=progress)

    def count(self) -> int:
        """How many objects are stored."""
        from sqlalchemy import func

        with self._read() as conn:
            return int(conn.execute(select(func.count()).select_from(objects)).scalar_one())


def decode_rows(conn: Connection, orows: Sequence[Any]) -> list[Any]:
    """The objects of these ``objects`` rows, every payload checked (IntegrityError if altered)."""
    from pyltpda.io.native import decode_objects

    oarr: dict[int, dict[str, str]] = {}
    oids = [o.id for o in orows]
    for i in range(0, len(oids), 500):
        for r in conn.execute(_SEL_OBJECT_ARRAYS, {"ids": oids[i:i + 500]}):
            oarr.setdefault(r.object_id, {})[r.name] = r.sha256
    entries = []
    for o in orows:
        try:
            entry = {"type": o.type, "uuid": o.uuid, "meta": json.loads(o.meta),
                     "arrays": oarr.get(o.id, {}), "procinfo": json.loads(o.procinfo),
                     "history": o.history}
        except ValueError as exc:
            raise IntegrityError(f"object {o.uuid}: stored metadata is not JSON ({exc})") from None
        if _content_sha(entry) != o.content_sha256:
            raise IntegrityError(f"object {o.uuid}: stored metadata or array list does not match "
                                 "its checksum (the repository content was altered)")
        entries.append(entry)
    names = ", ".join(o.uuid for o in orows[:3]) + (" ..." if len(orows) > 3 else "")
    try:
        node_rows = _query.history_nodes(conn, [o.history for o in orows])
    except IntegrityError as exc:
        raise IntegrityError(f"object {names}: {exc}") from None
    shas = {s for e in entries for s in e["arrays"].values()}
    for e in entries:  # arrays among the side outputs (procinfo)
        shas.update(_array_tags(e["procinfo"]))
    seen_params: set[int] = set()
    for n in node_rows:
        if "params" in n and id(n["params"]) not in seen_params:  # shared by a call's outputs
            seen_params.add(id(n["params"]))
            shas.update(_array_tags(n["params"]))
    try:
        arrays = read_blobs(conn, shas)
        header = {"format": "pyltpda", "format_version": 1, "objects": entries, "nodes": node_rows}
        out = decode_objects(header, arrays)
    except IntegrityError as exc:
        raise IntegrityError(f"object {names}: {exc}") from None
    except InvalidObjectError as exc:
        raise IntegrityError(f"object {names}: {exc}") from None
    return out


_PLAIN_KINDS = frozenset("biufc")
_MAX_KEYWORD = 200


def object_search(cols: dict[str, Any]) -> str:
    """The ``objects.search`` text of an object's searchable columns."""
    return fold(cols["name"]) + "\x1f" + fold(cols["description"])


def verify_params(conn: Connection, wanted: dict[str, str]) -> None:
    """Raise IntegrityError if a parameters row already stored under one of these hashes differs."""
    shas = sorted(wanted)
    for i in range(0, len(shas), 200):
        for sha, text in conn.execute(select(node_params.c.sha256, node_params.c.params).where(
                node_params.c.sha256.in_(shas[i:i + 200]))):
            if text != wanted[sha]:
                raise IntegrityError(f"parameters {sha[:12]} are already stored under their hash with "
                                     "other text (a damaged or planted row): this submit is refused; "
                                     "see `pyltpda repo fsck`")


def _json_or(text: str) -> Any:
    try:
        return json.loads(text)
    except ValueError:
        return _NOT_JSON


_NOT_JSON = object()


def verify_nodes(conn: Connection, node_rows: list[dict[str, Any]]) -> None:
    """Raise IntegrityError unless the stored rows of these nodes hold exactly their content.

    A node row is stored once under its id; a row planted under the id of a
    node someone will submit later (other parameters, other parents) would
    make that submit's history unrecoverable, so it is refused, not acknowledged.
    """
    by_id = {n["id"]: n for n in node_rows}
    ids = sorted(by_id)
    for i in range(0, len(ids), 500):
        part = ids[i:i + 500]
        stored = {r.id: r for r in conn.execute(
            select(nodes, node_params.c.params).join(
                node_params, node_params.c.sha256 == nodes.c.params_sha256, isouter=True).where(
                nodes.c.id.in_(part)))}
        parents: dict[str, list[tuple[int, str]]] = {}
        for r in conn.execute(select(node_parents).where(node_parents.c.node_id.in_(part))):
            parents.setdefault(r.node_id, []).append((r.position, r.parent_id))
        for nid in part:
            n, row = by_id[nid], stored.get(nid)
            plist = [p for _pos, p in sorted(parents.get(nid, []))]
            # compared as values: an honest earlier submit of the same node may have written its
            # parameters' JSON with the keys in another order (the id hashes the canonical form)
            if row is None or row.params is None or row.seal != node_seal(
                    nid, row.package_version, row.time) or (
                    row.op, row.version, _json_or(row.params), _json_or(row.output), plist) != (
                    n["op"], n["version"], n["params"], n["output"], list(n["parents"])):
                raise IntegrityError(f"history node {nid[:12]} ({n['op']}) is already stored under its "
                                     "id with other content (a damaged or planted row): this submit is "
                                     "refused rather than acknowledged; see `pyltpda repo fsck`")


def _check_arrays(obj: LTPDAObject) -> None:
    _meta, arrays = obj._state()
    for key, arr in arrays.items():
        a = np.asarray(arr)
        if a.dtype.kind not in _PLAIN_KINDS or a.dtype.hasobject:
            raise InvalidObjectError(f"object {obj.uuid}: array {key!r} has dtype {a.dtype}; only plain "
                                     "numeric arrays can be stored (no object arrays, no pickles)")


def _full_params(node_rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Nodes with their own ``params`` (a node may share an earlier sibling's: ``params_of``)."""
    by_id: dict[str, Any] = {}
    out = []
    for n in node_rows:
        if "params" not in n and "params_of" in n:
            n = {**{k: v for k, v in n.items() if k != "params_of"}, "params": by_id[n["params_of"]]}
        by_id[n["id"]] = n["params"]
        out.append(n)
    return out


def _find_collection(conn: Connection, ids: list[int]) -> int | None:
    cands = conn.execute(select(collection_members.c.collection_id).where(
        collection_members.c.object_id == ids[0], collection_members.c.position == 0)).scalars().all()
    for cid in cands:
        members = conn.execute(select(collection_members.c.object_id).where(
            collection_members.c.collection_id == cid).order_by(collection_members.c.position)).scalars().all()
        if list(members) == ids:
            return int(cid)
    return None


def _array_tags(value: Any) -> list[str]:
    out = []
    stack = [value]
    while stack:
        v = stack.pop()
        if isinstance(v, dict):
            if len(v) == 1 and "__array__" in v and isinstance(v["__array__"], str):
                out.append(v["__array__"])
            else:
                stack.extend(v.values())
        elif isinstance(v, list):
            stack.extend(v)
    return out


def _submitter() -> str:
    try:
        return getpass.getuser()[:200]
    except (KeyError, OSError):  # pragma: no cover - no login name
        return "unknown"


