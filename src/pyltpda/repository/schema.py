"""The repository's tables (SQLAlchemy 2 Core).

Content tables are append-only: a row, once committed, is never updated or
deleted by pyltpda (PostgreSQL enforces it with roles, SQLite with triggers).

* ``blobs`` / ``blob_chunks`` — every array once, keyed by its SHA-256
  (dtype, shape and C-ordered bytes), split into chunks so that no array has
  to be held twice in memory and no size limit of a single SQL value applies.
* ``nodes`` / ``node_parents`` / ``node_arrays`` / ``node_params`` — history
  nodes, each once (content-addressed id), with their parent edges, so lineage
  is an SQL query; parameters stored once by hash (shared by a call's outputs).
* ``objects`` / ``object_arrays`` — one row per submitted object (unique uuid)
  with searchable metadata and the arrays it is made of.
* ``collections`` / ``collection_members`` / ``collection_keywords`` — one row
  per submission, with its provenance and LTPDA's descriptive fields, sealed
  by a checksum of its content (:mod:`pyltpda.repository.seals`).

On PostgreSQL, triggers (revision 0002) set the server-vouched columns
(``db_user``, ``submitted``), let members and keywords be added only by the
transaction that created their collection, and verify content-addressed
parameters and single-chunk arrays against their hash on insert.
"""

from __future__ import annotations

from pathlib import Path

from sqlalchemy import (
    BigInteger,
    Column,
    DateTime,
    Float,
    ForeignKey,
    Index,
    Integer,
    LargeBinary,
    MetaData,
    String,
    Table,
    Text,
)

__all__ = ["CONTENT_TABLES", "REVISIONS", "SCHEMA_REVISION", "metadata"]


def _revisions() -> tuple[str, ...]:
    """The migrations' revision ids, oldest first (read by Alembic from ``migrations/versions``)."""
    from alembic.script import ScriptDirectory

    script = ScriptDirectory(str(Path(__file__).resolve().parent / "migrations"))
    return tuple(reversed([rev.revision for rev in script.walk_revisions()]))


#: Every schema revision this pyltpda knows, oldest first.  Adding a migration file is all it takes.
REVISIONS = _revisions()
#: The Alembic revision this version of pyltpda reads and writes (the newest migration).
SCHEMA_REVISION = REVISIONS[-1]

metadata = MetaData()

blobs = Table(
    "blobs", metadata,
    Column("sha256", String(64), primary_key=True),
    Column("dtype", String(8), nullable=False),
    Column("shape", Text, nullable=False),          # JSON list of ints
    Column("nbytes", BigInteger, nullable=False),
    Column("nchunks", Integer, nullable=False),
)

blob_chunks = Table(
    "blob_chunks", metadata,
    Column("sha256", String(64), ForeignKey("blobs.sha256"), primary_key=True),
    Column("seq", Integer, primary_key=True, autoincrement=False),
    Column("data", LargeBinary, nullable=False),
)

node_params = Table(
    "node_params", metadata,
    Column("sha256", String(64), primary_key=True),  # SHA-256 of the JSON text
    Column("params", Text, nullable=False),          # JSON (arrays as sha tags)
)

nodes = Table(
    "nodes", metadata,
    Column("id", String(64), primary_key=True),
    Column("op", String(200), nullable=False, index=True),
    Column("version", Integer, nullable=False),
    # Parameters are stored once however many nodes share them (the outputs of one call).
    Column("params_sha256", String(64), ForeignKey("node_params.sha256"), nullable=False),
    Column("output", Text, nullable=False),         # JSON: null, int or str
    Column("package_version", String(64), nullable=False),
    Column("time", String(64), nullable=False),
    Column("seal", String(64), nullable=True),      # SHA-256 of (id, package_version, time)
)

node_parents = Table(
    "node_parents", metadata,
    Column("node_id", String(64), ForeignKey("nodes.id"), primary_key=True),
    Column("position", Integer, primary_key=True, autoincrement=False),
    Column("parent_id", String(64), ForeignKey("nodes.id"), nullable=False),
    Index("ix_node_parents_parent", "parent_id"),
)

node_arrays = Table(
    "node_arrays", metadata,
    Column("node_id", String(64), ForeignKey("nodes.id"), primary_key=True),
    Column("sha256", String(64), ForeignKey("blobs.sha256"), primary_key=True),
)

collections = Table(
    "collections", metadata,
    Column("id", Integer, primary_key=True, autoincrement=True),
    Column("submitted", DateTime, nullable=False, index=True),   # naive UTC, µs
    Column("submitter", String(200), nullable=False, index=True),
    Column("db_user", String(200), nullable=True),  # the server-authenticated user (PostgreSQL)
    Column("host", String(255), nullable=False),
    Column("os", String(255), nullable=False),
    Column("package_version", String(64), nullable=False),
    Column("experiment_title", Text, nullable=False),
    Column("experiment_description", Text, nullable=False),
    Column("analysis_description", Text, nullable=False),
    Column("quantity", Text, nullable=True),
    Column("reference_ids", Text, nullable=False),  # JSON list of str
    Column("additional_authors", Text, nullable=True),
    Column("additional_comments", Text, nullable=True),
    Column("search", Text, nullable=False),         # case-folded text of the fields above
    # SHA-256 of every field above, the keywords and the members (uuid, content checksum)
    Column("content_sha256", String(64), nullable=True),
)

objects = Table(
    "objects", metadata,
    Column("id", Integer, primary_key=True, autoincrement=True),
    Column("uuid", String(64), nullable=False, unique=True),
    Column("content_sha256", String(64), nullable=False),
    Column("type", String(100), nullable=False, index=True),
    Column("name", Text, nullable=False, index=True),
    Column("description", Text, nullable=False),
    Column("yunits", String(200), nullable=True),
    Column("xunits", String(200), nullable=True),
    Column("nsamples", BigInteger, nullable=True),
    Column("fs", Float, nullable=True),
    Column("t0", String(40), nullable=True),                   # ISO UTC
    Column("nsecs", Float, nullable=True),
    Column("t_start", Float, nullable=True, index=True),       # unix seconds (UTC)
    Column("t_end", Float, nullable=True, index=True),
    Column("fmin", Float, nullable=True),
    Column("fmax", Float, nullable=True),
    Column("model_type", String(200), nullable=True),
    Column("meta", Text, nullable=False),                      # JSON
    Column("procinfo", Text, nullable=False),                  # JSON
    Column("history", String(64), ForeignKey("nodes.id"), nullable=False, index=True),
    Column("submitted", DateTime, nullable=False, index=True),
    Column("submitter", String(200), nullable=False, index=True),
    Column("search", Text, nullable=False),
    Column("db_user", String(200), nullable=True),  # the server-authenticated user (PostgreSQL)
)

object_arrays = Table(
    "object_arrays", metadata,
    Column("object_id", Integer, ForeignKey("objects.id"), primary_key=True),
    Column("name", String(100), primary_key=True),
    Column("sha256", String(64), ForeignKey("blobs.sha256"), nullable=False, index=True),
)

collection_members = Table(
    "collection_members", metadata,
    Column("collection_id", Integer, ForeignKey("collections.id"), primary_key=True),
    Column("position", Integer, primary_key=True, autoincrement=False),
    Column("object_id", Integer, ForeignKey("objects.id"), nullable=False, index=True),
)

collection_keywords = Table(
    "collection_keywords", metadata,
    Column("collection_id", Integer, ForeignKey("collections.id"), primary_key=True),
    Column("keyword", String(200), primary_key=True),
    Index("ix_collection_keywords_keyword", "keyword"),
)

#: Tables whose rows are immutable once committed.
CONTENT_TABLES = ("blobs", "blob_chunks", "node_params", "nodes", "node_parents", "node_arrays", "collections",
                  "objects", "object_arrays", "collection_members", "collection_keywords")
