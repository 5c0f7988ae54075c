"""Damaged repositories: every chunk-damage error of the blob store, every report of fsck, stored
text that is not UTF-8, roles and grants that fail, and the retry of transient write conflicts.

The damage is done as a user with write access to the SQLite file can do it (the immutability
triggers dropped, the row changed, the triggers put back exactly as they were), on real files;
PostgreSQL damage is done by the server's superuser.  Each case asserts the pyltpda error class
and that the message names the damaged array, node, object or collection.
"""

from __future__ import annotations

import hashlib
import re
import shutil
import sqlite3
import threading
import time

import numpy as np
import psycopg
import pytest
import sqlalchemy as sa

import pyltpda as lt
from pyltpda.errors import IntegrityError, ParameterError, RepositoryError
from pyltpda.io.native import file_sha256
from pyltpda.repository import Repository, blobs, engine, grant_role, init_repository

pytestmark = pytest.mark.xdist_group("repository")

INFO = {"experiment_title": "integrity tests", "experiment_description": "objects whose rows get damaged",
        "analysis_description": "each damage must be named"}
POS = "HARMONIC_OSC_1D.position"


def _stock(repo, monkeypatch):
    a = lt.TimeSeries(np.arange(8.0), fs=2.0, yunits="m", name="alpha")
    b = (a * 3.0).set_name("beta")
    sim = lt.ssm_model("HARMONIC_OSC_1D").discretize(0.1).simulate(
        noise={"COMMAND.Force": 1.0}, nsamples=10, seed=1)[POS].set_name("sim")
    r1 = repo.submit([a, b], **INFO, keywords=["k1"])
    r2 = repo.submit([sim], **INFO)
    with monkeypatch.context() as m:      # one array stored in 16-byte chunks: 80 bytes, 5 chunks
        m.setattr(blobs, "CHUNK_BYTES", 16)
        d = lt.TimeSeries(np.arange(10.0) + 0.5, fs=1.0, name="delta")
        r3 = repo.submit([d], **INFO)
    return {"a": a, "b": b, "sim": sim, "d": d, "ida": r1.ids[0], "idb": r1.ids[1], "idsim": r2.ids[0],
            "idd": r3.ids[0], "coll1": r1.collection_id, "coll2": r2.collection_id,
            "sha_a": file_sha256(a.y), "sha_d": file_sha256(d.y),
            "sha_state": file_sha256(np.asarray(sim.procinfo["final_state"]))}


@pytest.fixture(scope="module")
def template(tmp_path_factory):
    path = tmp_path_factory.mktemp("integrity") / "template.db"
    mp = pytest.MonkeyPatch()
    try:
        with Repository(f"sqlite:///{path}") as repo:
            ids = _stock(repo, mp)
            assert repo.fsck().clean
    finally:
        mp.undo()
    db = sqlite3.connect(path)
    nodes = dict(db.execute("SELECT op, id FROM nodes WHERE op IN ('mul', 'set_name')").fetchall())
    ids["node_mul"] = nodes["mul"]
    ids["params_mul"] = db.execute("SELECT params_sha256 FROM nodes WHERE id = ?", (nodes["mul"],)).fetchone()[0]
    ids["node_a"] = db.execute("SELECT parent_id FROM node_parents WHERE node_id = ?",
                               (nodes["mul"],)).fetchone()[0]
    ids["uuid_a"], ids["uuid_b"] = ids["a"].uuid, ids["b"].uuid
    db.close()
    return path, ids


def damage(path, *statements):
    """Run SQL on the file as its owner can: triggers dropped, then re-created as they were."""
    db = sqlite3.connect(path)
    triggers = db.execute("SELECT name, sql FROM sqlite_master WHERE type = 'trigger'").fetchall()
    with db:
        for name, _sql in triggers:
            db.execute(f'DROP TRIGGER "{name}"')
        for sql in statements:
            db.execute(sql)
        for _name, sql in triggers:
            db.execute(sql)
    db.close()


def _copy(template, tmp_path):
    src, ids = template
    path = tmp_path / "r.db"
    shutil.copy(src, path)
    return path, ids


def _text(rep):
    return "\n".join(f"{kind}: {item}" for kind in rep._KINDS for item in getattr(rep, kind))


# (case, SQL statements, object retrieved (key in ids) or None, what retrieve says, fsck lines)
BLOB_DAMAGE = [
    ("dtype not allowed", ["UPDATE blobs SET dtype = '|O8' WHERE sha256 = '{sha_a}'"], "ida",
     "blob {sha_a12}: stored dtype '|O8' is not allowed", ["corrupt: blob {sha_a12}: stored dtype '|O8'"]),
    ("shape malformed", ["UPDATE blobs SET shape = '[-8]' WHERE sha256 = '{sha_a}'"], "ida",
     "blob {sha_a12}: stored shape '[-8]' is malformed", ["corrupt: blob {sha_a12}: stored shape '[-8]'"]),
    ("shape not JSON", ["UPDATE blobs SET shape = '8]' WHERE sha256 = '{sha_a}'"], "ida",
     "blob {sha_a12}: stored shape '8]' is malformed", ["corrupt: blob {sha_a12}: stored shape '8]'"]),
    ("nbytes vs shape", ["UPDATE blobs SET nbytes = 63 WHERE sha256 = '{sha_a}'"], "ida",
     "blob {sha_a12}: nbytes 63 does not match shape [8] x float64",
     ["corrupt: blob {sha_a12}: nbytes 63 does not match"]),
    ("only chunk missing", ["DELETE FROM blob_chunks WHERE sha256 = '{sha_a}'"], "ida",
     "array {sha_a12}: chunk 0 is missing", ["corrupt: blob {sha_a12}: 0 chunks stored, 1 expected"]),
    ("only chunk short", ["UPDATE blob_chunks SET data = substr(data, 1, 8) WHERE sha256 = '{sha_a}'"], "ida",
     "array {sha_a12}: stored 8 bytes, expected 64", ["corrupt: blob {sha_a12}: 8 bytes stored, 64 expected"]),
    ("only chunk altered", ["UPDATE blob_chunks SET data = zeroblob(64) WHERE sha256 = '{sha_a}'"], "ida",
     "array {sha_a12}: checksum mismatch", ["corrupt: blob {sha_a12}: checksum mismatch",
                                            "corrupt: object {uuid_a}: cannot be retrieved"]),
    ("one of five chunks missing", ["DELETE FROM blob_chunks WHERE sha256 = '{sha_d}' AND seq = 2"], "idd",
     "array {sha_d12}: chunk 2 of 5 is missing", ["corrupt: blob {sha_d12}: 4 chunks stored, 5 expected"]),
    ("chunk renumbered", ["UPDATE blob_chunks SET seq = 7 WHERE sha256 = '{sha_d}' AND seq = 2"], "idd",
     "array {sha_d12}: chunk 2 of 5 is missing", ["corrupt: array {sha_d12}: chunk 2 of 5 is missing"]),
    ("chunks too long", ["UPDATE blob_chunks SET data = zeroblob(40) WHERE sha256 = '{sha_d}' AND seq = 4"],
     "idd", "array {sha_d12}: stored chunks exceed 80 bytes",
     ["corrupt: blob {sha_d12}: 104 bytes stored, 80 expected"]),
    ("chunks too short", ["UPDATE blob_chunks SET data = substr(data, 1, 8) WHERE sha256 = '{sha_d}' "
                          "AND seq = 4"], "idd", "array {sha_d12}: stored chunks hold 72 of 80 bytes",
     ["corrupt: blob {sha_d12}: 72 bytes stored, 80 expected"]),
    ("blob missing", ["DELETE FROM blob_chunks WHERE sha256 = '{sha_a}'", "DELETE FROM blobs WHERE sha256 = '{sha_a}'"],
     "ida", "array {sha_a12} is missing from the repository",
     ["missing: array {sha_a12} ('y' of object {uuid_a})", "missing: array {sha_a12} (used by history node"]),
    ("procinfo array missing", ["DELETE FROM blob_chunks WHERE sha256 = '{sha_state}'",
                                "DELETE FROM blobs WHERE sha256 = '{sha_state}'"], "idsim",
     "array {sha_state12} is missing from the repository", ["missing: array {sha_state12} (procinfo of object"]),
    ("chunks without their blob", ["INSERT INTO blob_chunks VALUES ('{f64}', 0, x'00')"], None, None,
     ["orphaned: chunks of blob ffffffffffff without their blob row"]),
    ("blob used by nothing", ["INSERT INTO blobs VALUES ('{sha_unused}', '<f8', '[1]', 8, 1)",
                              "INSERT INTO blob_chunks VALUES ('{sha_unused}', 0, zeroblob(8))"], None, None,
     ["orphaned: blob {sha_unused12} is used by no object or history node"]),
]

NODE_DAMAGE = [
    ("parameters altered", ["UPDATE node_params SET params = replace(params, '3.0', '4.0') WHERE sha256 = "
                            "'{params_mul}'"], "idb", "object {uuid_b}: history node {node_mul12}",
     ["corrupt: parameters {params_mul12}: text does not match its checksum",
      "corrupt: node {node_mul12} (mul): content does not match its id"]),
    ("parameters reformatted", ["UPDATE node_params SET params = params || ' ' WHERE sha256 = '{params_mul}'"],
     None, None, ["corrupt: parameters {params_mul12}: text does not match its checksum"]),
    ("parameters used by nothing", ["INSERT INTO node_params VALUES ('{sha_empty}', '{{}}')"], None, None,
     ["orphaned: parameters {sha_empty12} are used by no history node"]),
    ("parameters missing", ["DELETE FROM node_params WHERE sha256 = '{params_mul}'"], "idb", "object {uuid_b}",
     ["missing: parameters {params_mul12} of node {node_mul12}"]),
    ("edges without their node", ["INSERT INTO node_parents VALUES ('{a64}', 0, '{node_a}')"], None, None,
     ["orphaned: parent edges of node aaaaaaaaaaaa without the node"]),
    ("parent missing", ["UPDATE node_parents SET parent_id = '{b64}' WHERE node_id = '{node_mul}'"], "idb",
     "object {uuid_b}", ["missing: node bbbbbbbbbbbb (parent of {node_mul12})"]),
    ("parent positions", ["UPDATE node_parents SET position = 5 WHERE node_id = '{node_mul}'"], None,
     None, ["corrupt: node {node_mul12}: parent positions [5] are not 0..n-1"]),
    ("operation renamed", ["UPDATE nodes SET op = 'add' WHERE id = '{node_mul}'"], "idb", "object {uuid_b}",
     ["corrupt: node {node_mul12} (add): content does not match its id"]),
    ("array references", ["DELETE FROM node_arrays WHERE node_id = '{node_a}'"], None, None,
     ["corrupt: node {node_a12}: array references do not match its parameters"]),
    ("node in no history", ["INSERT INTO nodes SELECT '{a64}', 'orphan', version, params_sha256, output, "
                            "package_version, time, seal FROM nodes WHERE id = '{node_mul}'"], None, None,
     ["orphaned: node aaaaaaaaaaaa (orphan) is in no object's history"]),
]

OBJECT_DAMAGE = [
    ("metadata altered", ["UPDATE objects SET meta = replace(meta, '\"m\"', '\"kg\"') WHERE id = {ida}"], "ida",
     "object {uuid_a}: stored metadata or array list does not match its checksum",
     ["corrupt: object {uuid_a}: metadata does not match its checksum"]),
    ("metadata not JSON", ["UPDATE objects SET meta = '{{' WHERE id = {ida}"], "ida",
     "object {uuid_a}: stored metadata is not JSON", ["corrupt: object {uuid_a}: metadata does not match"]),
    ("history missing", ["UPDATE objects SET history = '{c64}' WHERE id = {ida}"], "ida", "object {uuid_a}",
     ["missing: history node cccccccccccc of object {uuid_a}"]),
    ("array row re-pointed", ["UPDATE object_arrays SET sha256 = '{d64}' WHERE object_id = {ida}"], "ida",
     "object {uuid_a}", ["missing: array dddddddddddd ('y' of object {uuid_a})"]),
    ("in no collection", ["DELETE FROM collection_members WHERE object_id = {ida}"], None, None,
     ["orphaned: object {uuid_a} belongs to no collection"]),
    ("array rows without their object", ["INSERT INTO object_arrays VALUES (999, 'y', '{sha_a}')"], None, None,
     ["orphaned: array rows of object id 999 without the object"]),
    ("member missing", ["INSERT INTO collection_members VALUES ({coll2}, 5, 999)"], None, None,
     ["missing: object id 999 (member of collection {coll2})"]),
    ("members without their collection", ["INSERT INTO collection_members VALUES (999, 0, {ida})"], None, None,
     ["orphaned: members of collection 999 without the collection"]),
    ("collection emptied", ["DELETE FROM collection_members WHERE collection_id = {coll2}"], None, None,
     ["orphaned: collection {coll2} has no objects"]),
]

TEXT_DAMAGE = [
    ("metadata not UTF-8", ["UPDATE objects SET meta = CAST(x'7b22ff22' AS TEXT) WHERE id = {ida}"], "ida",
     "object {ida}: the stored text of column 'meta' is not valid UTF-8",
     ["corrupt: objects row ({ida}): the text of column 'meta' is not valid UTF-8"]),
    ("name not UTF-8", ["UPDATE objects SET name = CAST(x'ff' AS TEXT) WHERE id = {ida}"], "ida",
     "object {ida}: the stored text of column 'name' is not valid UTF-8",
     ["corrupt: objects row ({ida}): the text of column 'name'"]),
    ("parameters not UTF-8", ["UPDATE node_params SET params = CAST(x'7b22ff22' AS TEXT) WHERE sha256 = "
                              "'{params_mul}'"], "idb",
     "object {idb}: the stored text of column 'params' is not valid UTF-8",
     ["corrupt: node_params row ({params_mul}): the text of column 'params'"]),
    ("shape not UTF-8", ["UPDATE blobs SET shape = CAST(x'ff' AS TEXT) WHERE sha256 = '{sha_a}'"], "ida",
     "object {ida}: the stored text of column 'shape' is not valid UTF-8",
     ["corrupt: blobs row ({sha_a}): the text of column 'shape'"]),
]

CASES = BLOB_DAMAGE + NODE_DAMAGE + OBJECT_DAMAGE + TEXT_DAMAGE


def _fields(ids):
    f = {k: v for k, v in ids.items() if isinstance(v, str | int)}
    f.update({f"{k}12": v[:12] for k, v in ids.items() if isinstance(v, str)})
    f.update({"a64": "a" * 64, "b64": "b" * 64, "c64": "c" * 64, "d64": "d" * 64, "f64": "f" * 64})
    f["sha_empty"] = hashlib.sha256(b"{}").hexdigest()
    f["sha_unused"] = file_sha256(np.zeros(1) + 0.25)
    f.update({f"{k}12": f[k][:12] for k in ("sha_empty", "sha_unused")})
    return f


@pytest.mark.parametrize(("what", "sql", "key", "retrieve_says", "fsck_says"), CASES, ids=[c[0] for c in CASES])
def test_damage_is_named_by_retrieve_and_fsck(template, tmp_path, what, sql, key, retrieve_says, fsck_says):
    path, ids = _copy(template, tmp_path)
    f = _fields(ids)
    damage(path, *(s.format(**f) for s in sql))
    with Repository(f"sqlite:///{path}") as repo:
        if key is not None:
            with pytest.raises(IntegrityError) as err:
                repo.retrieve(ids[key])
            assert retrieve_says.format(**f) in str(err.value)
            assert not str(err.value).startswith("(sqlite3")       # never the driver's raw text
        rep = repo.fsck()
        assert not rep.clean and not rep.schema               # the triggers are back as they were
        text = _text(rep)
        for line in fsck_says:
            assert line.format(**f) in text, text
        # the undamaged objects of other collections are still retrieved intact
        if key != "idd" and what != "collection emptied":
            assert repo.retrieve(ids["idd"]).equals(ids["d"])


def test_undecodable_text_in_every_read(template, tmp_path):
    """Query, record, lineage, retrieve_many and submit all name the undecodable column."""
    path, ids = _copy(template, tmp_path)
    damage(path, f"UPDATE objects SET name = CAST(x'ff' AS TEXT) WHERE id = {ids['ida']}")
    with Repository(f"sqlite:///{path}") as repo:
        for call, what in ((lambda: repo.query(type="TimeSeries"), "query"),
                           (lambda: repo.record(ids["ida"]), f"object {ids['ida']}"),
                           (lambda: repo.lineage(ids["uuid_b"]), f"lineage of {ids['uuid_b']!r}"),
                           (lambda: repo.retrieve_many([ids["ida"]]), f"objects {ids['ida']}"),
                           (lambda: repo.retrieve(collection=ids["coll1"]), f"collection {ids['coll1']}")):
            with pytest.raises(IntegrityError, match=f"{what}: the stored text of column 'name' is not valid"):
                call()
        # a submit that compares its arrays with stored ones reads the damaged blob description
        damage(path, f"UPDATE blobs SET shape = CAST(x'ff' AS TEXT) WHERE sha256 = '{ids['sha_a']}'")
        before = repo.count()
        with pytest.raises(IntegrityError, match="the stored text of column 'shape' is not valid UTF-8"):
            repo.submit(lt.TimeSeries(np.arange(8.0), fs=2.0, yunits="m"), **INFO)
        assert repo.count() == before


# -- submits over poisoned rows: refused, nothing written -----------------------------------------

POISON = [
    ("description", "UPDATE blobs SET nbytes = 72, shape = '[9]' WHERE sha256 = '{sha_a}'",
     "its description (dtype, shape, size) differs"),
    ("content", "UPDATE blob_chunks SET data = zeroblob(64) WHERE sha256 = '{sha_a}'", "chunk 0 differs"),
    ("chunk count", "DELETE FROM blob_chunks WHERE sha256 = '{sha_a}'", "0 of 1 chunks are stored"),
    ("chunk out of range", "UPDATE blob_chunks SET seq = 3 WHERE sha256 = '{sha_a}'", "chunk 3 differs"),
]


@pytest.mark.parametrize(("what", "sql", "says"), POISON, ids=[p[0] for p in POISON])
def test_submit_over_a_poisoned_array_is_refused_sqlite(template, tmp_path, what, sql, says):
    path, ids = _copy(template, tmp_path)
    damage(path, sql.format(**_fields(ids)))
    with Repository(f"sqlite:///{path}") as repo:
        before = repo.count()
        twin = lt.TimeSeries(np.arange(8.0), fs=2.0, yunits="m", name="twin")   # the same y array
        with pytest.raises(IntegrityError, match=re.escape(f"array {ids['sha_a'][:12]} is already stored "
                                                           f"under its hash with other content ({says})")):
            repo.submit(twin, **INFO)
        assert repo.count() == before
        with pytest.raises(RepositoryError, match="is not in"):
            repo.retrieve(twin.uuid)


def _pg_damage(server, url, *statements):
    dbname = sa.engine.make_url(url).database
    with psycopg.connect(host=str(server.dir), user="test", dbname=dbname, autocommit=True) as conn:
        conn.execute("SET session_replication_role = replica")   # a superuser: triggers off
        for sql in statements:
            conn.execute(sql)


PG_POISON = [
    ("description", "UPDATE blobs SET nbytes = 72, shape = '[9]' WHERE sha256 = '{sha_a}'",
     "its description (dtype, shape, size) differs"),
    ("content", "UPDATE blob_chunks SET data = decode(repeat('00', 64), 'hex') WHERE sha256 = '{sha_a}'",
     "chunk 0 differs"),
    ("extra chunk", "INSERT INTO blob_chunks VALUES ('{sha_a}', 1, '\\x00'::bytea)", "it has extra chunks"),
]


@pytest.mark.parametrize(("what", "sql", "says"), PG_POISON, ids=[p[0] for p in PG_POISON])
def test_submit_over_a_poisoned_array_is_refused_postgresql(pg_server, monkeypatch, what, sql, says):
    url = pg_server.new_database()
    Repository.init(url).close()
    with Repository(url) as repo:
        ids = _stock(repo, monkeypatch)
    _pg_damage(pg_server, url, sql.format(**_fields(ids)))
    with Repository(url) as repo:
        before = repo.count()
        twin = lt.TimeSeries(np.arange(8.0), fs=2.0, yunits="m", name="twin")
        with pytest.raises(IntegrityError, match=re.escape(f"array {ids['sha_a'][:12]} is already stored "
                                                           f"under its hash with other content ({says})")):
            repo.submit(twin, **INFO)
        assert repo.count() == before
        assert any(ids["sha_a"][:12] in line for line in repo.fsck().corrupt)


def test_postgresql_chunk_damage_is_named(pg_server, monkeypatch):
    url = pg_server.new_database()
    Repository.init(url).close()
    with Repository(url) as repo:
        ids = _stock(repo, monkeypatch)
    _pg_damage(pg_server, url, f"DELETE FROM blob_chunks WHERE sha256 = '{ids['sha_d']}' AND seq = 3")
    with Repository(url) as repo:
        with pytest.raises(IntegrityError, match=f"object {ids['d'].uuid}: array {ids['sha_d'][:12]}: "
                                                 "chunk 3 of 5 is missing"):
            repo.retrieve(ids["idd"])
        assert f"blob {ids['sha_d'][:12]}: 4 chunks stored, 5 expected" in _text(repo.fsck())
        assert repo.retrieve(ids["ida"]).equals(ids["a"])


# -- the schema as fsck reports it ---------------------------------------------------------------

def test_fsck_reports_schema_differences_and_stops_at_a_missing_table(template, tmp_path):
    path, _ids = _copy(template, tmp_path)
    db = sqlite3.connect(path)
    db.execute("DROP TRIGGER nodes_no_delete")
    db.execute("ALTER TABLE objects ADD COLUMN extra TEXT")
    db.commit()
    db.close()
    with Repository(f"sqlite:///{path}") as repo:
        rep = repo.fsck()
    assert "missing (or disabled) trigger nodes_no_delete" in "\n".join(rep.schema)
    assert any("differs from pyltpda's schema" in p and "extra" in p for p in rep.schema), rep.schema
    assert not rep.clean and "schema" in str(rep).splitlines()[-1]
    db = sqlite3.connect(path)
    db.execute("DROP TABLE collection_keywords")
    db.commit()
    db.close()
    rep = Repository._open_existing(f"sqlite:///{path}", damaged=True)
    try:
        report = rep.fsck()
    finally:
        rep.close()
    assert "missing table collection_keywords" in report.schema and report.counts == {}


# -- roles and grants on a real PostgreSQL server -------------------------------------------------

def test_grant_failures_name_the_user_and_role(pg_server, tmp_path):
    url = pg_server.new_database()
    Repository.init(url).close()
    dbname = sa.engine.make_url(url).database
    with pytest.raises(ParameterError, match="role='owner' must be one of reader, writer, admin"):
        grant_role(url, "someone", "owner")
    for bad in ("", "x" * 64, "a\0b"):
        with pytest.raises(ParameterError, match="is not a valid database user name"):
            grant_role(url, bad, "reader")
    with pytest.raises(ParameterError, match="roles exist only on PostgreSQL"):
        grant_role(f"sqlite:///{tmp_path / 'r.db'}", "someone", "reader")
    with pytest.raises(ParameterError, match=f"user='nobody_{dbname}' does not exist on the server"):
        grant_role(url, f"nobody_{dbname}", "reader")
    # a reader cannot grant roles: the server refuses, pyltpda names the role and the user
    reader, other = f"r_{dbname}", f"o_{dbname}"
    for name in (reader, other):
        pg_server.execute(f'CREATE ROLE "{name}" LOGIN')
    grant_role(url, reader, "reader")
    as_reader = pg_server.url(dbname, reader)
    with pytest.raises(RepositoryError, match=f"cannot grant pyltpda_writer to '{other}': .*(permission denied|admin option)"):
        grant_role(as_reader, other, "writer")
    # nor set up the roles of a repository it does not own: the schema is current, the roles are not
    with pytest.raises(RepositoryError, match="the schema of .* is ready, but the roles pyltpda_reader, "
                                              ".* could not be set up .*CREATEROLE"):
        init_repository(as_reader)
    # and a user without any role cannot even read the schema version
    with pytest.raises(RepositoryError, match="cannot (open|migrate) the repository .*permission denied"):
        Repository(pg_server.url(dbname, other))


def test_reader_cannot_submit(pg_server):
    url = pg_server.new_database()
    Repository.init(url).close()
    dbname = sa.engine.make_url(url).database
    reader = f"ro_{dbname}"
    pg_server.execute(f'CREATE ROLE "{reader}" LOGIN')
    grant_role(url, reader, "reader")
    with Repository(pg_server.url(dbname, reader)) as repo:
        with pytest.raises(RepositoryError, match="permission denied"):
            repo.submit(lt.TimeSeries([1.0], fs=1.0), **INFO)
        assert repo.count() == 0


# -- transient errors: retried; what is not transient fails whole ---------------------------------------

def _hold_lock(path, seconds, started):
    db = sqlite3.connect(path, isolation_level=None)
    db.execute("BEGIN IMMEDIATE")                        # the write lock, as another writer holds it
    started.set()
    time.sleep(seconds)
    db.execute("ROLLBACK")
    db.close()


def test_locked_sqlite_database_is_retried(tmp_path, monkeypatch):
    monkeypatch.setattr(engine, "_BUSY_TIMEOUT_MS", 20)    # give up waiting quickly: a real "locked"
    path = tmp_path / "r.db"
    url = f"sqlite:///{path}"
    Repository.init(url).close()
    with Repository(url) as repo:
        errors = []
        sa.event.listen(repo._engine, "handle_error", lambda ctx: errors.append(str(ctx.original_exception)))
        started = threading.Event()
        holder = threading.Thread(target=_hold_lock, args=(path, 0.3, started))
        holder.start()
        started.wait()
        a = lt.TimeSeries(np.arange(4.0), fs=1.0, name="retried")
        res = repo.submit(a, **INFO)
        holder.join()
        assert errors and all("locked" in e for e in errors), errors    # it failed, then was retried
        assert res.new == (True,) and repo.count() == 1 and repo.retrieve(a.uuid).equals(a)
        assert repo.fsck().clean


def test_lock_held_past_every_retry_fails_whole(tmp_path, monkeypatch):
    monkeypatch.setattr(engine, "_BUSY_TIMEOUT_MS", 5)
    path = tmp_path / "r.db"
    url = f"sqlite:///{path}"
    Repository.init(url).close()
    with Repository(url) as repo:
        started = threading.Event()
        holder = threading.Thread(target=_hold_lock, args=(path, 4.0, started))
        holder.start()
        started.wait()
        try:
            with pytest.raises(RepositoryError, match=re.escape(repo.url) + ": database is locked"):
                repo.submit(lt.TimeSeries([1.0, 2.0], fs=1.0), **INFO)
        finally:
            holder.join()
        assert repo.count() == 0 and repo.fsck().clean


def test_terminated_postgresql_backend(pg_server):
    """A connection killed between transactions is replaced; one killed inside a submit fails it
    whole (nothing of it stored), and the next submit works."""
    url = pg_server.new_database()
    Repository.init(url).close()
    with Repository(url) as repo:
        repo.submit(lt.TimeSeries([0.0], fs=1.0, name="first"), **INFO)
        with repo._engine.connect() as conn:
            pid = conn.exec_driver_sql("SELECT pg_backend_pid()").scalar()
        pg_server.execute(f"SELECT pg_terminate_backend({pid})")
        a = lt.TimeSeries([1.0, 2.0], fs=1.0, name="after the kill")
        assert repo.submit(a, **INFO).new == (True,) and repo.retrieve(a.uuid).equals(a)

        killed = []

        def kill_own_backend(conn, cursor, statement, parameters, context, executemany):
            if "INSERT INTO objects" in statement and not killed:
                killed.append(conn.exec_driver_sql("SELECT pg_backend_pid()").scalar())
                pg_server.execute(f"SELECT pg_terminate_backend({killed[0]})")

        sa.event.listen(repo._engine, "before_cursor_execute", kill_own_backend)
        b = lt.TimeSeries([3.0, 4.0], fs=1.0, name="killed mid-submit")
        with pytest.raises(RepositoryError, match=re.escape(repo.url) + ": terminating connection"):
            repo.submit(b, **INFO)
        sa.event.remove(repo._engine, "before_cursor_execute", kill_own_backend)
        assert killed and repo.count() == 2
        with pytest.raises(RepositoryError, match="is not in"):
            repo.retrieve(b.uuid)
        assert repo.submit(b, **INFO).new == (True,) and repo.retrieve(b.uuid).equals(b)
        assert repo.fsck().clean
