"""Seals of collections and node provenance; server-set columns and insert checks on PostgreSQL.

* ``collections.content_sha256``: SHA-256 of the submission's fields, keywords and members;
* ``nodes.seal``: SHA-256 of a node's id, time and package version;
* ``objects.db_user``: the server-authenticated user who stored the object (PostgreSQL).

On PostgreSQL, triggers make the server vouch for what it can: ``db_user`` is
``current_user`` and ``submitted`` the transaction's time whatever the client
sends; members and keywords are added only by the transaction that created
their collection; parameters and single-chunk arrays must match the hash
they are stored under.  Existing rows get their seals computed here.

Revision ID: 0002
Revises: 0001
Create Date: 2026-12-15
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0002"
down_revision = "0001"
branch_labels = None
depends_on = None

_PG_FUNCTIONS = {
    "pyltpda_shape_text": """
CREATE OR REPLACE FUNCTION pyltpda_shape_text(shape text) RETURNS text
LANGUAGE sql IMMUTABLE AS $$
  -- a JSON list of ints as Python prints the tuple: (), (3,), (2, 3)
  SELECT '(' || coalesce(string_agg(e, ', ' ORDER BY o), '') ||
         CASE WHEN count(*) = 1 THEN ',' ELSE '' END || ')'
  FROM json_array_elements_text(shape::json) WITH ORDINALITY AS t(e, o)
$$""",
    "pyltpda_server_columns": """
CREATE OR REPLACE FUNCTION pyltpda_server_columns() RETURNS trigger
LANGUAGE plpgsql AS $$
BEGIN
  NEW.db_user := current_user;
  NEW.submitted := (now() AT TIME ZONE 'UTC');
  RETURN NEW;
END $$""",
    "pyltpda_own_collection": """
CREATE OR REPLACE FUNCTION pyltpda_own_collection() RETURNS trigger
LANGUAGE plpgsql AS $$
DECLARE
  c record;
BEGIN
  SELECT xmin::text AS x, db_user INTO c FROM collections WHERE id = NEW.collection_id;
  IF NOT FOUND OR c.x <> (pg_current_xact_id()::text::bigint % 4294967296)::text
     OR c.db_user IS DISTINCT FROM current_user::text THEN
    RAISE EXCEPTION 'pyltpda: % of collection % can only be added by the transaction that created it',
      TG_TABLE_NAME, NEW.collection_id USING ERRCODE = 'insufficient_privilege';
  END IF;
  RETURN NEW;
END $$""",
    "pyltpda_check_params": """
CREATE OR REPLACE FUNCTION pyltpda_check_params() RETURNS trigger
LANGUAGE plpgsql AS $$
BEGIN
  IF encode(sha256(convert_to(NEW.params, 'UTF8')), 'hex') <> NEW.sha256 THEN
    RAISE EXCEPTION 'pyltpda: parameters % do not match their SHA-256', left(NEW.sha256, 12)
      USING ERRCODE = 'check_violation';
  END IF;
  RETURN NEW;
END $$""",
    "pyltpda_check_chunk": """
CREATE OR REPLACE FUNCTION pyltpda_check_chunk() RETURNS trigger
LANGUAGE plpgsql AS $$
DECLARE
  b record;
BEGIN
  SELECT dtype, shape, nbytes, nchunks INTO b FROM blobs WHERE sha256 = NEW.sha256;
  IF NOT FOUND OR NEW.seq < 0 OR NEW.seq >= b.nchunks THEN
    RAISE EXCEPTION 'pyltpda: chunk % of array % has no place in it', NEW.seq, left(NEW.sha256, 12)
      USING ERRCODE = 'check_violation';
  END IF;
  IF b.nchunks = 1 AND (length(NEW.data) <> b.nbytes OR encode(sha256(
      convert_to(b.dtype || '|' || pyltpda_shape_text(b.shape) || '|', 'UTF8') || NEW.data), 'hex')
      <> NEW.sha256) THEN
    RAISE EXCEPTION 'pyltpda: array % does not match its SHA-256', left(NEW.sha256, 12)
      USING ERRCODE = 'check_violation';
  END IF;
  RETURN NEW;
END $$""",
}

_PG_TRIGGERS = [  # (trigger, table, function)
    ("collections_server_columns", "collections", "pyltpda_server_columns"),
    ("objects_server_columns", "objects", "pyltpda_server_columns"),
    ("collection_members_own", "collection_members", "pyltpda_own_collection"),
    ("collection_keywords_own", "collection_keywords", "pyltpda_own_collection"),
    ("node_params_check", "node_params", "pyltpda_check_params"),
    ("blob_chunks_check", "blob_chunks", "pyltpda_check_chunk"),
]

_SQLITE_GUARDED = ("collections", "nodes")  # tables whose existing rows get a seal below


def _seal_existing_rows(bind: sa.Connection) -> None:
    from pyltpda.repository.seals import COLLECTION_FIELDS, collection_seal, node_seal

    for nid, pv, time in bind.execute(sa.text("SELECT id, package_version, time FROM nodes")).all():
        bind.execute(sa.text("UPDATE nodes SET seal = :s WHERE id = :i"),
                     {"s": node_seal(nid, pv, time), "i": nid})
    cols = ", ".join(COLLECTION_FIELDS)
    for row in bind.execute(sa.text(f"SELECT id, {cols} FROM collections")).mappings().all():
        kws = bind.execute(sa.text("SELECT keyword FROM collection_keywords WHERE collection_id = :c"),
                           {"c": row["id"]}).scalars().all()
        members = bind.execute(sa.text(
            "SELECT o.uuid, o.content_sha256 FROM collection_members m JOIN objects o ON o.id = m.object_id "
            "WHERE m.collection_id = :c ORDER BY m.position"), {"c": row["id"]}).all()
        bind.execute(sa.text("UPDATE collections SET content_sha256 = :s WHERE id = :c"),
                     {"s": collection_seal(row, kws, [(u, s) for u, s in members]), "c": row["id"]})


def upgrade() -> None:
    bind = op.get_bind()
    op.add_column("collections", sa.Column("content_sha256", sa.String(length=64), nullable=True))
    op.add_column("nodes", sa.Column("seal", sa.String(length=64), nullable=True))
    op.add_column("objects", sa.Column("db_user", sa.String(length=200), nullable=True))
    if bind.dialect.name == "sqlite":
        for table in _SQLITE_GUARDED:
            op.execute(f"DROP TRIGGER IF EXISTS {table}_no_update")
        _seal_existing_rows(bind)
        for table in _SQLITE_GUARDED:
            op.execute(f"CREATE TRIGGER {table}_no_update BEFORE UPDATE ON {table} "
                       f"BEGIN SELECT RAISE(ABORT, 'pyltpda repository content is immutable: "
                       f"UPDATE on {table} refused'); END")
        return
    _seal_existing_rows(bind)
    for sql in _PG_FUNCTIONS.values():
        op.execute(sql)
    for trigger, table, function in _PG_TRIGGERS:
        op.execute(f"CREATE TRIGGER {trigger} BEFORE INSERT ON {table} "
                   f"FOR EACH ROW EXECUTE FUNCTION {function}()")


def downgrade() -> None:
    bind = op.get_bind()
    if bind.dialect.name == "postgresql":
        for trigger, table, _function in _PG_TRIGGERS:
            op.execute(f"DROP TRIGGER IF EXISTS {trigger} ON {table}")
        for name in _PG_FUNCTIONS:
            op.execute(f"DROP FUNCTION IF EXISTS {name} CASCADE")
    op.drop_column("objects", "db_user")
    op.drop_column("nodes", "seal")
    op.drop_column("collections", "content_sha256")
