"""Hostile input, tampering and corruption, roles on the real PostgreSQL server."""

from __future__ import annotations

import json
import os
import pickle
import sqlite3
import uuid as _uuid
from pathlib import Path

import numpy as np
import pytest
import sqlalchemy as sa
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import pyltpda as lt
from pyltpda.errors import (
    HistoryError,
    IntegrityError,
    InvalidObjectError,
    ParameterError,
    RepositoryError,
)
from pyltpda.history.node import Node, ParentRef
from pyltpda.repository import Repository, grant_role
from pyltpda.repository.metadata import fold

pytestmark = pytest.mark.xdist_group("repository")

INFO = {"experiment_title": "hostile input", "experiment_description": "security test data",
        "analysis_description": "nothing, just stored"}

HOSTILE = ["' OR 1=1 --", "'; DROP TABLE objects; --", "; DROP TABLE blobs", "%", "_", "\\", "\\%",
           "a_c", "a%c", "100%", "\0", "a\0b", "Ünïcødé", "名前", "ß", "SS", "\U0001f600", "'", '"', "",
           "x1", "X1", "--", "/*", "*/", "\x1f"]
NAMES = ["abc", "a_c", "a%c", "100%", "100 percent", "it's", "'; DROP TABLE objects; --",
         "Ünïcødé", "ünïcødé", "名前", "straße", "x1", "X1", "back\\slash", "emoji \U0001f600", ""]


def _schema(url):
    eng = sa.create_engine(url.replace("postgresql://", "postgresql+psycopg://"))
    try:
        with eng.connect() as conn:
            insp = sa.inspect(conn)
            return {t: sorted(c["name"] for c in insp.get_columns(t)) for t in insp.get_table_names()}
    finally:
        eng.dispose()


@pytest.fixture
def stocked(repo, repo_url):
    objs = [lt.TimeSeries([float(i), 2.0], fs=1.0, name=n, description=f"desc of {n}")
            for i, n in enumerate(NAMES)]
    res = repo.submit(objs, **INFO, keywords=["it's", "100%", "a_c"])
    return repo, repo_url, dict(zip(res.ids, NAMES, strict=True))


def _expected_text(names: dict[int, str], q: str) -> list[int]:
    if "\0" in q:
        return []
    t = fold(q)
    coll = "\x1f".join(fold(v) for v in (*INFO.values(), "100%", "a_c", "it's"))
    return sorted(i for i, n in names.items()
                  if t in fold(n) + "\x1f" + fold(f"desc of {n}") or t in coll)


def test_hostile_queries_exact_and_schema_unchanged(stocked):
    repo, url, names = stocked
    before = _schema(url)
    for q in HOSTILE:
        got = [r.id for r in repo.query(name=q)]
        assert got == sorted(i for i, n in names.items() if n == q), q
        assert [r.id for r in repo.query(text=q)] == _expected_text(names, q), repr(q)
        for field in ("submitter", "keywords"):
            assert repo.query(**{field: q}) == [] or q in ("a_c", "100%"), (field, q)
        with pytest.raises(ParameterError, match="no such object type"):
            repo.query(type=q)
    assert [r.id for r in repo.query(keywords="A_C")] == sorted(names)
    assert repo.query(keywords="a%c") == repo.query(keywords="a_") == []
    assert _schema(url) == before
    assert repo.count() == len(NAMES)
    assert repo.fsck().clean


@settings(suppress_health_check=[HealthCheck.function_scoped_fixture], max_examples=40)
@given(q=st.text(alphabet=st.sampled_from(list("ab_%\\'\";-c1xX ßÜü名\0")), max_size=6))
def test_text_query_matches_python_substring(stocked, q):
    repo, _url, names = stocked
    assert [r.id for r in repo.query(text=q)] == _expected_text(names, q)
    assert [r.id for r in repo.query(name=q)] == sorted(i for i, n in names.items() if n == q)


def test_nul_in_submitted_text_refused(repo):
    with pytest.raises(ParameterError, match="NUL"):
        repo.submit(lt.TimeSeries([1.0], fs=1.0, name="a\0b"), **INFO)
    with pytest.raises(ParameterError, match="NUL"):
        repo.submit(lt.TimeSeries([1.0], fs=1.0), **{**INFO, "experiment_title": "bad\0title"})
    assert repo.count() == 0


def test_object_arrays_refused(repo):
    ts = lt.TimeSeries([1.0, 2.0], fs=1.0, name="ok")
    evil = ts._replace(y=np.array([1.0, "x"], dtype=object))
    with pytest.raises(InvalidObjectError, match="object"):
        repo.submit(evil, **INFO)
    assert repo.count() == 0


class _Boom:
    def __reduce__(self):
        return (Path.touch, (Path(os.environ["PYLTPDA_TEST_PICKLE_TARGET"]),))


def test_stored_pickle_is_never_unpickled(tmp_path, monkeypatch):
    """A payload row forged to hold a pickle (dtype 'O') is refused on retrieve and flagged by fsck."""
    from pyltpda.repository.store import _content_sha

    url = f"sqlite:///{tmp_path / 'r.db'}"
    target = tmp_path / "pwned"
    monkeypatch.setenv("PYLTPDA_TEST_PICKLE_TARGET", str(target))
    with Repository.init(url) as repo:
        ts = lt.TimeSeries([1.0, 2.0], fs=1.0, name="victim")
        repo.submit(ts, **INFO)
    payload = pickle.dumps(np.array([_Boom()], dtype=object))
    sha = "f" * 64
    forged_uuid = str(_uuid.uuid4())
    db = sqlite3.connect(tmp_path / "r.db")
    with db:
        row = db.execute("SELECT meta, procinfo, history, type FROM objects").fetchone()
        meta, procinfo, history, typ = json.loads(row[0]), json.loads(row[1]), row[2], row[3]
        db.execute("INSERT INTO blobs VALUES (?, '|O', '[1]', ?, 1)", (sha, len(payload)))
        db.execute("INSERT INTO blob_chunks VALUES (?, 0, ?)", (sha, payload))
        entry = {"type": typ, "meta": meta, "arrays": {"y": sha}, "procinfo": procinfo, "history": history}
        db.execute("INSERT INTO objects (uuid, content_sha256, type, name, description, meta, procinfo, "
                   "history, submitted, submitter, search) VALUES (?, ?, ?, 'forged', '', ?, ?, ?, "
                   "'2026-01-01 00:00:00.000000', 'mallory', 'forged')",
                   (forged_uuid, _content_sha(entry), typ, row[0], row[1], history))
        oid = db.execute("SELECT id FROM objects WHERE uuid = ?", (forged_uuid,)).fetchone()[0]
        db.execute("INSERT INTO object_arrays VALUES (?, 'y', ?)", (oid, sha))
    db.close()
    with Repository(url) as repo:
        with pytest.raises(IntegrityError, match=forged_uuid):
            repo.retrieve(forged_uuid)
        rep = repo.fsck()
        assert not rep.clean
        assert any("not allowed" in c for c in rep.corrupt)
        assert any(forged_uuid in o for o in rep.orphaned)  # belongs to no collection
        assert repo.retrieve(ts.uuid).equals(ts)
    assert not target.exists()


def test_unregistered_operation_stored_but_not_rebuilt(repo):
    ts = lt.TimeSeries([1.0, 2.0, 3.0], fs=1.0, name="raw")
    node = Node("definitely_not_registered", 1, {"obj": ParentRef(0), "k": 3}, (ts.history.node,),
                None, lt.__version__)
    odd = ts._with_history(node)
    repo.submit(odd, **INFO)
    got = repo.retrieve(odd.uuid)
    assert got.equals(odd) and got.history.node.op == "definitely_not_registered"
    with pytest.raises(HistoryError, match="definitely_not_registered"):
        lt.rebuild(got)


def _checkpoint(path: Path) -> None:
    db = sqlite3.connect(path)
    db.execute("PRAGMA wal_checkpoint(TRUNCATE)")
    db.close()


def test_flipped_byte_detected_sqlite(tmp_path):
    path = tmp_path / "r.db"
    url = f"sqlite:///{path}"
    y = np.arange(2000.0) * 1.2345 + 7.0
    ts = lt.TimeSeries(y, fs=2.0, name="victim")
    other = lt.TimeSeries([5.0, 6.0], fs=1.0, name="bystander")
    with Repository.init(url) as repo:
        repo.submit([ts, other], **INFO)
    _checkpoint(path)
    raw = bytearray(path.read_bytes())
    pos = raw.find(y[100:110].tobytes())
    assert pos > 0
    raw[pos + 3] ^= 0x10
    path.write_bytes(bytes(raw))
    db = sqlite3.connect(path)
    assert db.execute("PRAGMA integrity_check").fetchone()[0] == "ok"  # SQLite itself cannot tell
    db.close()
    with Repository(url) as repo:
        with pytest.raises(IntegrityError, match=ts.uuid):
            repo.retrieve(ts.uuid)
        assert repo.retrieve(other.uuid).equals(other)
        rep = repo.fsck()
        # the array, and the one object it breaks (which fsck tried to retrieve)
        assert len(rep.corrupt) == 2 and "checksum mismatch" in rep.corrupt[0]
        assert f"object {ts.uuid}: cannot be retrieved" in rep.corrupt[1]
        assert not rep.missing and not rep.orphaned


def test_sqlite_refuses_update_and_delete(tmp_path):
    path = tmp_path / "r.db"
    with Repository.init(f"sqlite:///{path}") as repo:
        repo.submit(lt.TimeSeries([1.0], fs=1.0, name="a"), **INFO)
    db = sqlite3.connect(path)
    for sql in ("UPDATE objects SET name = 'b'", "DELETE FROM blob_chunks", "UPDATE nodes SET op = 'x'",
                "DELETE FROM collections"):
        with pytest.raises(sqlite3.DatabaseError, match="immutable"):
            db.execute(sql)
    db.close()


@pytest.fixture
def pg_repo(pg_server):
    url = pg_server.new_database()
    Repository.init(url).close()
    return pg_server, url


def test_tampering_detected_postgresql(pg_repo):
    server, url = pg_repo
    dbname = sa.engine.make_url(url).database
    y = np.arange(3000.0) + 0.5
    a = lt.TimeSeries(y, fs=1.0, name="victim")
    b = (a * 2.0).set_name("child")
    c = lt.TimeSeries([1.0, 2.0], fs=1.0, name="meta victim")
    with Repository(url) as repo:
        repo.submit([a, b, c], **INFO)
        assert repo.fsck().clean
    server.execute("UPDATE blob_chunks SET data = set_byte(data, 100, get_byte(data, 100) # 1) "
                   "WHERE sha256 IN (SELECT sha256 FROM object_arrays JOIN objects ON objects.id = "
                   f"object_arrays.object_id WHERE objects.uuid = '{a.uuid}')", dbname)
    server.execute(f"UPDATE objects SET meta = replace(meta, 'meta victim', 'meta victor') "
                   f"WHERE uuid = '{c.uuid}'", dbname)
    server.execute("UPDATE node_params SET params = replace(params, '2.0', '3.0') WHERE sha256 IN "
                   "(SELECT params_sha256 FROM nodes WHERE op = 'mul')", dbname)
    with Repository(url) as repo:
        for obj in (a, b, c):
            with pytest.raises(IntegrityError, match=obj.uuid):
                repo.retrieve(obj.uuid)
        rep = repo.fsck()
        text = "\n".join(rep.corrupt)
        assert "checksum mismatch" in text and c.uuid in text and "(mul): content does not match" in text
        assert "text does not match its checksum" in text


def test_roles_on_real_server(pg_repo):
    server, url = pg_repo
    dbname = sa.engine.make_url(url).database
    tag = dbname
    users = {r: f"{r}_{tag}" for r in ("reader", "writer", "admin")}
    for user in users.values():
        server.execute(f'CREATE ROLE "{user}" LOGIN')
    for role, user in users.items():
        grant_role(url, user, role)
    as_user = {r: server.url(dbname, u) for r, u in users.items()}
    ts = lt.TimeSeries([1.0, 2.0, 3.0], fs=1.0, name="shared")
    with Repository(as_user["writer"]) as w:
        res = w.submit(ts, **INFO)
        assert w.collection(res.collection_id).db_user == users["writer"]
        assert w.retrieve(ts.uuid).equals(ts)
    with Repository(as_user["reader"]) as r:
        assert r.retrieve(ts.uuid).equals(ts)
        assert [x.uuid for x in r.query(name="shared")] == [ts.uuid]
        with pytest.raises(RepositoryError, match="permission denied"):
            r.submit(lt.TimeSeries([1.0], fs=1.0), **INFO)
    for role in ("reader", "writer"):
        eng = sa.create_engine(as_user[role].replace("postgresql://", "postgresql+psycopg://"))
        try:
            for sql in (f"UPDATE objects SET name = 'x' WHERE id = {res.ids[0]}", "DELETE FROM blob_chunks",
                        "DELETE FROM nodes", "UPDATE collections SET submitter = 'mallory'",
                        "DROP TABLE objects"):
                with eng.begin() as conn, pytest.raises(sa.exc.ProgrammingError, match="permission|owner"):
                    conn.execute(sa.text(sql))
            if role == "reader":
                with eng.begin() as conn, pytest.raises(sa.exc.ProgrammingError, match="permission"):
                    conn.execute(sa.text("INSERT INTO nodes VALUES ('x', 'op', 1, '{}', 'null', '', '')"))
        finally:
            eng.dispose()
    eng = sa.create_engine(as_user["admin"].replace("postgresql://", "postgresql+psycopg://"))
    try:
        with eng.begin() as conn:
            conn.execute(sa.text("UPDATE collections SET host = host"))  # admins may
    finally:
        eng.dispose()
    with pytest.raises(ParameterError, match="does not exist"):
        grant_role(url, 'x"; DROP TABLE objects; --', "reader")
    with pytest.raises(ParameterError, match="role"):
        grant_role(url, users["reader"], "superuser")
    with Repository(url) as repo:
        assert repo.retrieve(ts.uuid).equals(ts) and repo.fsck().clean


def test_grant_refused_on_sqlite(tmp_path):
    url = f"sqlite:///{tmp_path / 'r.db'}"
    Repository.init(url).close()
    with pytest.raises(ParameterError, match="PostgreSQL"):
        grant_role(url, "alice", "reader")


def test_fsck_reports_missing_and_orphaned_rows(tmp_path):
    path = tmp_path / "r.db"
    url = f"sqlite:///{path}"
    a = lt.TimeSeries([1.0, 2.0, 3.0], fs=1.0, name="a")
    b = (a * 2.0).set_name("b")
    with Repository.init(url) as repo:
        res = repo.submit([a, b], **INFO)
        assert repo.fsck().clean
    db = sqlite3.connect(path)  # foreign keys are not enforced on this raw connection
    with db:
        db.execute("INSERT INTO blobs VALUES (?, '<f8', '[0]', 0, 1)", ("a" * 64,))
        db.execute("INSERT INTO blob_chunks VALUES (?, 0, x'')", ("a" * 64,))
        db.execute("INSERT INTO object_arrays VALUES (?, 'dy', ?)", (res.ids[1], "b" * 64))
        db.execute("INSERT INTO node_parents VALUES (?, 7, ?)", (b.history.node.id, "c" * 64))
        db.execute("INSERT INTO blob_chunks VALUES (?, 0, x'00')", ("d" * 64,))
    db.close()
    with Repository(url) as repo:
        rep = repo.fsck()
        missing, orphaned, corrupt = "\n".join(rep.missing), "\n".join(rep.orphaned), "\n".join(rep.corrupt)
        assert "bbbbbbbbbbbb ('dy' of object " + b.uuid in missing
        assert "node cccccccccccc (parent of " in missing
        assert "blob aaaaaaaaaaaa is used by no object" in orphaned
        assert "chunks of blob dddddddddddd without their blob row" in orphaned
        assert "parent positions" in corrupt
        with pytest.raises(IntegrityError, match=b.uuid):  # the stored metadata no longer matches
            repo.retrieve(b.uuid)
        assert repo.retrieve(a.uuid).equals(a)
