"""Metadata forged behind the payload's back, server-vouched columns, poisoned content rows.

SQLite with its triggers dropped and PostgreSQL as superuser can change any
row: fsck must notice every searchable or provenance column that no longer
matches the verified payload or its seal.  On PostgreSQL, writers (the real
server the test set-up starts, users with the pyltpda_writer role) cannot
forge server-set columns, cannot add members to other transactions'
collections, and cannot poison other people's future submits.
"""

from __future__ import annotations

import hashlib
import shutil
import sqlite3

import numpy as np
import psycopg
import pytest
import sqlalchemy as sa

import pyltpda as lt
from pyltpda.errors import IntegrityError, RepositoryError
from pyltpda.repository import Repository, grant_role

pytestmark = pytest.mark.xdist_group("repository")

INFO = {"experiment_title": "forgery tests", "experiment_description": "objects whose rows get forged",
        "analysis_description": "fsck must notice"}


def _stock(repo):
    a = lt.TimeSeries(np.arange(8.0), fs=2.0, t0="2016-03-01T00:00:00", yunits="m", name="alpha",
                      description="the first")
    b = (a * 3.0).set_name("beta")
    c = lt.TimeSeries([1.0, 2.0], fs=1.0, name="gamma")
    r1 = repo.submit([a, b], **INFO, keywords=["lpf", "noise"])
    r2 = repo.submit([c], **INFO, keywords=["other"])
    return {"a": a, "b": b, "c": c, "coll1": r1.collection_id, "coll2": r2.collection_id,
            "ida": r1.ids[0], "idb": r1.ids[1], "idc": r2.ids[0]}


# (name, SQL template, what fsck must say); {x} fields come from _stock
FORGERIES = [
    ("name", "UPDATE objects SET name = 'evil' WHERE id = {ida}", "columns differ from its payload: name"),
    ("fs", "UPDATE objects SET fs = 99 WHERE id = {ida}", "fs=99"),
    ("t_start", "UPDATE objects SET t_start = 1e9 WHERE id = {ida}", "t_start"),
    ("nsamples", "UPDATE objects SET nsamples = 7 WHERE id = {ida}", "nsamples"),
    ("yunits", "UPDATE objects SET yunits = 'kg' WHERE id = {ida}", "yunits"),
    ("search", "UPDATE objects SET search = 'x' WHERE id = {ida}", "search"),
    ("submitter", "UPDATE objects SET submitter = 'mallory' WHERE id = {ida}", "submitted/submitter"),
    ("submitted", "UPDATE objects SET submitted = '2001-01-01 00:00:00' WHERE id = {ida}",
     "submitted/submitter"),
    ("collection field", "UPDATE collections SET experiment_title = 'other title' WHERE id = {coll1}",
     "collection {coll1}: its fields"),
    ("collection submitter", "UPDATE collections SET submitter = 'mallory' WHERE id = {coll1}",
     "collection {coll1}: its fields"),
    ("collection time", "UPDATE collections SET submitted = '2001-01-01 00:00:00' WHERE id = {coll1}",
     "collection {coll1}: its fields"),
    ("keyword changed", "UPDATE collection_keywords SET keyword = 'evil' WHERE collection_id = {coll1} "
     "AND keyword = 'lpf'", "collection {coll1}: its fields, keywords"),
    ("keyword added", "INSERT INTO collection_keywords VALUES ({coll2}, 'lpf')",
     "collection {coll2}: its fields, keywords"),
    ("member added", "INSERT INTO collection_members VALUES ({coll2}, 1, {ida})",
     "collection {coll2}: its fields, keywords or members"),
    ("member re-pointed", "UPDATE collection_members SET object_id = {idc} WHERE collection_id = {coll1} "
     "AND position = 1", "collection {coll1}"),
    ("uuid renamed", "UPDATE objects SET uuid = 'renamed-uuid' WHERE id = {idc}", "collection {coll2}"),
    ("node time", "UPDATE nodes SET time = '1999-01-01T00:00:00' WHERE op = 'mul'",
     "time or package version does not match its seal"),
]

_SQLITE_TRIGGERS = [f"{t}_no_{a}" for t in ("objects", "collections", "collection_keywords",
                                            "collection_members", "nodes") for a in ("update", "delete")]


@pytest.fixture(scope="module")
def sqlite_template(tmp_path_factory):
    path = tmp_path_factory.mktemp("forge") / "template.db"
    with Repository(f"sqlite:///{path}") as repo:
        ids = _stock(repo)
    return path, ids


@pytest.mark.parametrize(("what", "sql", "says"), FORGERIES, ids=[f[0] for f in FORGERIES])
def test_forged_row_found_by_fsck_sqlite(sqlite_template, tmp_path, what, sql, says):
    template, ids = sqlite_template
    path = tmp_path / "r.db"
    shutil.copy(template, path)
    url = f"sqlite:///{path}"
    with Repository(url) as repo:
        assert repo.fsck().clean
    db = sqlite3.connect(path)
    with db:
        for trig in _SQLITE_TRIGGERS:  # what a user with write access to the file can do
            db.execute(f"DROP TRIGGER IF EXISTS {trig}")
        db.execute(sql.format(**ids))
        for trig in _SQLITE_TRIGGERS:  # put them back, so only the forged row differs
            table, action = trig.rsplit("_no_", 1)
            db.execute(f"CREATE TRIGGER {trig} BEFORE {action.upper()} ON {table} BEGIN "
                       f"SELECT RAISE(ABORT, 'pyltpda repository content is immutable: "
                       f"{action.upper()} on {table} refused'); END")
    db.close()
    with Repository(url) as repo:
        rep = repo.fsck()
    assert not rep.clean
    text = "\n".join(rep.mismatched + rep.corrupt + rep.missing)
    assert says.format(**ids) in text, str(rep)
    if what == "node time":  # retrieve checks node seals too
        with Repository(url) as repo, pytest.raises(IntegrityError, match="seal"):
            repo.retrieve(ids["b"].uuid)


# -- PostgreSQL: the same forgeries by a superuser; writers cannot forge ----------------------------------

@pytest.fixture
def pg_users(pg_server):
    url = pg_server.new_database()
    Repository.init(url).close()
    dbname = sa.engine.make_url(url).database
    users = {}
    for role in ("w1", "w2", "reader"):
        name = f"{role}_{dbname}"
        pg_server.execute(f'CREATE ROLE "{name}" LOGIN')
        grant_role(url, name, "reader" if role == "reader" else "writer")
        users[role] = name
    return pg_server, url, dbname, users


def _raw(server, dbname, user):
    return psycopg.connect(host=str(server.dir), user=user, dbname=dbname)


PG_FORGERIES = [f for f in FORGERIES if f[0] in ("name", "t_start", "submitter", "collection field",
                                                  "keyword added", "member added", "uuid renamed",
                                                  "node time")]


@pytest.mark.parametrize(("what", "sql", "says"), PG_FORGERIES, ids=[f[0] for f in PG_FORGERIES])
def test_forged_row_found_by_fsck_postgresql(pg_server, what, sql, says):
    url = pg_server.new_database()
    with Repository.init(url) as repo:
        ids = _stock(repo)
        assert repo.fsck().clean
    # a superuser, with the triggers switched off for the session (replication role)
    pg_server.execute("SET session_replication_role = replica; " + sql.format(**ids),
                      sa.engine.make_url(url).database)
    with Repository(url) as repo:
        rep = repo.fsck()
    assert says.format(**ids) in "\n".join(rep.mismatched + rep.corrupt + rep.missing), str(rep)


def test_writer_cannot_forge_server_columns(pg_users, monkeypatch):
    server, url, dbname, users = pg_users
    w1 = server.url(dbname, users["w1"])
    monkeypatch.setenv("LOGNAME", "alice")  # the submitter is what the client claims
    monkeypatch.setenv("USER", "alice")
    alice_obj = lt.TimeSeries([1.0, 2.0, 3.0], fs=1.0, name="alice's")
    with Repository(server.url(dbname, users["w2"])) as w2:
        res2 = w2.submit(alice_obj, **INFO)
        rec = w2.record(alice_obj.uuid)
        assert rec.submitter == "alice" and rec.db_user == users["w2"]  # claim and server's word
        assert f"alice (db user {users['w2']})" in str(rec)
        assert w2.collection(res2.collection_id).db_user == users["w2"]
    with _raw(server, dbname, users["w1"]) as conn:
        cid = conn.execute(
            "INSERT INTO collections (submitted, submitter, db_user, host, os, package_version, "
            "experiment_title, experiment_description, analysis_description, reference_ids, search, "
            "content_sha256) VALUES ('2000-01-01', 'alice', 'a1', 'trusted-host', 'x', '0', 'forged title', "
            "'forged description', 'forged analysis', '[]', '', NULL) RETURNING id, db_user, submitted, "
            "now() AT TIME ZONE 'UTC'").fetchone()
        assert cid[1] == users["w1"]  # the server, not the client, says who inserted the row
        assert cid[2] == cid[3]       # ... and when
        conn.commit()
    for sql in (f"INSERT INTO collection_members VALUES ({cid[0]}, 0, {res2.ids[0]})",
                f"INSERT INTO collection_members VALUES ({res2.collection_id}, 1, {res2.ids[0]})",
                f"INSERT INTO collection_keywords VALUES ({res2.collection_id}, 'forged')"):
        with _raw(server, dbname, users["w1"]) as conn, \
                pytest.raises(psycopg.errors.InsufficientPrivilege, match="transaction that created it"):
            conn.execute(sql)
    with Repository(w1) as repo:
        assert repo.collection(cid[0]).db_user == users["w1"]
    with Repository(url) as repo:
        rep = repo.fsck()
        assert f"collection {cid[0]}: its fields" in "\n".join(rep.mismatched)
        assert f"collection {cid[0]} has no objects" in "\n".join(rep.orphaned)
        assert repo.retrieve(alice_obj.uuid).equals(alice_obj)


def test_writer_cannot_poison_future_submits(pg_users, monkeypatch):
    server, url, dbname, users = pg_users
    import pyltpda.repository.blobs as blobs

    monkeypatch.setattr(blobs, "CHUNK_BYTES", 1024)  # arrays of several chunks, without megabytes
    victim_small = lt.TimeSeries(np.arange(50.0) + 0.5, fs=1.0, name="small")     # one chunk
    victim_large = lt.TimeSeries(np.arange(400.0) + 0.25, fs=1.0, name="large")   # 4 chunks of y
    victim_node = (lt.TimeSeries([7.0, 8.0], fs=1.0, name="n") * 5.0).set_name("node victim")
    from pyltpda.io.native import encode_objects

    _h, arrays = encode_objects([victim_small, victim_large])
    sha_small = next(s for s, a in arrays.items() if a.size == 50)
    sha_large = next(s for s, a in arrays.items() if a.size == 400)
    empty_params = hashlib.sha256(b"{}").hexdigest()
    with _raw(server, dbname, users["w2"]) as conn:
        # a single-chunk array with zeroed bytes: the server refuses it (it hashes the content)
        conn.execute("INSERT INTO blobs VALUES (%s, '<f8', '[50]', 400, 1)", (sha_small,))
        with pytest.raises(psycopg.errors.CheckViolation, match="does not match its SHA-256"):
            conn.execute("INSERT INTO blob_chunks VALUES (%s, 0, %s)", (sha_small, b"\0" * 400))
    with _raw(server, dbname, users["w2"]) as conn, \
            pytest.raises(psycopg.errors.CheckViolation, match="parameters"):
        conn.execute("INSERT INTO node_params VALUES (%s, '{}')", ("0" * 64,))
    with _raw(server, dbname, users["w2"]) as conn:
        # what the server cannot check alone: an array of several chunks, a history node
        conn.execute("INSERT INTO blobs VALUES (%s, '<f8', '[400]', 3200, 4)", (sha_large,))
        for seq in range(4):
            conn.execute("INSERT INTO blob_chunks VALUES (%s, %s, %s)", (sha_large, seq, b"\0" * 800))
        conn.execute("INSERT INTO node_params VALUES (%s, '{}') ON CONFLICT DO NOTHING", (empty_params,))
        conn.execute("INSERT INTO nodes (id, op, version, params_sha256, output, package_version, time) "
                     "VALUES (%s, 'abs', 1, %s, 'null', '', '')", (victim_node.history.node.id, empty_params))
        # and a blob row without its chunk: the victim's chunks would be skipped
        conn.execute("INSERT INTO blobs VALUES (%s, '<f8', '[50]', 400, 1)", (sha_small,))
    with Repository(server.url(dbname, users["w1"])) as w1:
        for victim in (victim_large, victim_node, victim_small):
            with pytest.raises(IntegrityError, match="already stored under its (hash|id) with other"):
                w1.submit(victim, **INFO)
            with pytest.raises(RepositoryError, match="is not in"):  # nothing was acknowledged
                w1.retrieve(victim.uuid)
        ok = lt.TimeSeries([3.0, 1.0], fs=1.0, name="unaffected")
        w1.submit(ok, **INFO)
        assert w1.retrieve(ok.uuid).equals(ok)
    with Repository(url) as repo:  # the planted rows are what fsck reports
        rep = repo.fsck()
        text = "\n".join(rep.corrupt + rep.missing + rep.orphaned)
        assert sha_large[:12] in text and victim_node.history.node.id[:12] in text


def test_resubmitting_after_verification_is_cheap_and_idempotent(pg_users):
    server, url, dbname, users = pg_users
    base = lt.TimeSeries(np.arange(100.0), fs=1.0, name="base")
    with Repository(server.url(dbname, users["w1"])) as w1:
        w1.submit(base, **INFO)
    with Repository(server.url(dbname, users["w2"])) as w2:  # another writer builds on it
        derived = [(base * float(k)).set_name(f"d{k}") for k in range(3)]
        for d in derived:
            assert w2.submit(d, **INFO).new == (True,)
        assert all(w2.retrieve(d.uuid).equals(d) for d in derived)
    with Repository(url) as repo:
        assert repo.fsck().clean
