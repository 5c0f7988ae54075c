"""Connecting to a repository: URLs, SQLite set-up, schema versions, migrations, roles.

SQLite (the embedded default) is opened in WAL mode with a busy timeout, and
every write transaction starts with ``BEGIN IMMEDIATE``; without these,
concurrent writers fail with "database is locked".  Reads use plain
(deferred) transactions, which WAL never blocks.

Migrations run only through :func:`init_repository` / :func:`upgrade_repository`
(``pyltpda repo init|upgrade URL``), never on connect.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Any

from sqlalchemy import create_engine, event, inspect, text
from sqlalchemy.engine import URL, Connection, Engine, make_url
from sqlalchemy.exc import ArgumentError, SQLAlchemyError

from pyltpda.errors import ParameterError, RepositoryError, SchemaVersionError
from pyltpda.repository.schema import CONTENT_TABLES, SCHEMA_REVISION

__all__ = ["ROLES", "default_url", "grant_role", "init_repository", "make_engine", "resolve_url",
           "schema_revision", "upgrade_repository"]

#: PostgreSQL roles created by ``pyltpda repo init``.
ROLES = ("pyltpda_reader", "pyltpda_writer", "pyltpda_admin")

_KNOWN_REVISIONS = ("0001",)
_BUSY_TIMEOUT_MS = 60_000


def _data_dir() -> Path:
    if sys.platform == "win32":  # pragma: no cover
        base = os.environ.get("LOCALAPPDATA") or str(Path.home() / "AppData" / "Local")
    elif sys.platform == "darwin":  # pragma: no cover
        base = str(Path.home() / "Library" / "Application Support")
    else:
        base = os.environ.get("XDG_DATA_HOME") or str(Path.home() / ".local" / "share")
    return Path(base) / "pyltpda"


def default_url() -> str:
    """``$PYLTPDA_REPOSITORY`` (a URL or a file path), else the SQLite file in the user's data dir."""
    env = os.environ.get("PYLTPDA_REPOSITORY")
    if env:
        return env
    return "sqlite:///" + str(_data_dir() / "repository.db")


def resolve_url(url: str | os.PathLike[str] | None) -> URL:
    """The SQLAlchemy URL for ``url`` (``None`` → :func:`default_url`; a bare path → SQLite)."""
    raw = default_url() if url is None else url
    if isinstance(raw, os.PathLike) or "://" not in str(raw):
        raw = "sqlite:///" + str(Path(raw).expanduser().resolve())
    try:
        u = make_url(str(raw))
    except ArgumentError as exc:
        raise ParameterError(f"url={_safe(str(raw))!r} is not a database URL: {exc}") from None
    backend = u.get_backend_name()
    if backend == "postgresql":
        if u.drivername in ("postgresql", "postgres", "postgresql+psycopg"):
            u = u.set(drivername="postgresql+psycopg")
        else:
            raise ParameterError(f"url driver {u.drivername!r}: pyltpda uses psycopg 3 "
                                 "(write postgresql://...)")
    elif backend == "sqlite":
        if u.drivername not in ("sqlite", "sqlite+pysqlite"):
            raise ParameterError(f"url driver {u.drivername!r} is not supported for SQLite")
        if not u.database or u.database == ":memory:":
            raise ParameterError("url: an in-memory SQLite database cannot be shared; give a file")
    else:
        raise ParameterError(f"url={_safe(str(raw))!r}: only sqlite:/// and postgresql:// "
                             "repositories are supported")
    return u


def _safe(url: str) -> str:
    """A URL for messages, without its password."""
    try:
        return make_url(url).render_as_string(hide_password=True)
    except ArgumentError:
        return url


def _sqlite_events(engine: Engine, busy_timeout_ms: int) -> None:
    @event.listens_for(engine, "connect")
    def _connect(dbapi_conn: Any, _record: Any) -> None:
        # pysqlite's own transaction handling is switched off; we emit BEGIN ourselves.
        dbapi_conn.isolation_level = None
        cur = dbapi_conn.cursor()
        cur.execute(f"PRAGMA busy_timeout = {int(busy_timeout_ms)}")
        cur.execute("PRAGMA foreign_keys = ON")
        mode = cur.execute("PRAGMA journal_mode").fetchone()[0]
        if str(mode).lower() != "wal":
            cur.execute("PRAGMA journal_mode = WAL")
        cur.execute("PRAGMA synchronous = FULL")
        cur.close()

    @event.listens_for(engine, "begin")
    def _begin(conn: Connection) -> None:
        mode = conn.get_execution_options().get("pyltpda_write", False)
        conn.exec_driver_sql("BEGIN IMMEDIATE" if mode else "BEGIN")


def make_engine(url: URL, *, must_exist: bool = True) -> Engine:
    """An engine for ``url``; for SQLite, refuse a missing file unless ``must_exist=False``."""
    if url.get_backend_name() == "sqlite":
        path = Path(url.database or "")
        if must_exist and not path.exists():
            raise RepositoryError(f"no repository at {str(path)!r}: create it with "
                                  f"`pyltpda repo init {url.render_as_string()}`")
        if not must_exist:
            path.parent.mkdir(parents=True, exist_ok=True)
        engine = create_engine(url, connect_args={"timeout": _BUSY_TIMEOUT_MS / 1000,
                                                  "check_same_thread": False})
        _sqlite_events(engine, _BUSY_TIMEOUT_MS)
        return engine
    return create_engine(url, pool_pre_ping=True)


def schema_revision(conn: Connection) -> str | None:
    """The Alembic revision stored in the database (None when un-initialised)."""
    if not inspect(conn).has_table("alembic_version"):
        return None
    rows = conn.execute(text("SELECT version_num FROM alembic_version")).scalars().all()
    return rows[0] if len(rows) == 1 else None


def check_schema(engine: Engine, url: URL) -> None:
    """Raise unless the database holds exactly the schema this pyltpda understands."""
    shown = url.render_as_string(hide_password=True)
    try:
        with engine.connect() as conn:
            rev = schema_revision(conn)
    except SQLAlchemyError as exc:
        raise RepositoryError(f"cannot open the repository {shown}: {exc.__class__.__name__}: "
                              f"{getattr(exc, 'orig', exc)}") from None
    if rev is None:
        raise RepositoryError(f"the database {shown} is not a pyltpda repository (no schema "
                              f"version): initialise it with `pyltpda repo init {shown}`")
    if rev == SCHEMA_REVISION:
        return
    if rev in _KNOWN_REVISIONS:
        raise SchemaVersionError(f"the repository {shown} has the older schema {rev!r}; this "
                                 f"pyltpda needs {SCHEMA_REVISION!r}: run `pyltpda repo upgrade {shown}`")
    raise SchemaVersionError(f"the repository {shown} has schema {rev!r}, newer than {SCHEMA_REVISION!r} "
                             "understood by this pyltpda: upgrade pyltpda to use it")


def _alembic_config(conn: Connection) -> Any:
    from alembic.config import Config

    here = Path(__file__).resolve().parent
    cfg = Config(str(here / "alembic.ini"))
    cfg.set_main_option("script_location", str(here / "migrations"))
    cfg.attributes["connection"] = conn
    return cfg


def upgrade_repository(url: str | os.PathLike[str] | None, *, create: bool = False) -> str:
    """Run the migrations up to this pyltpda's schema; return the resulting revision.

    ``create=True`` (``pyltpda repo init``) also creates a missing SQLite file
    and, on PostgreSQL, the roles :data:`ROLES`.
    """
    from alembic import command

    u = resolve_url(url)
    shown = u.render_as_string(hide_password=True)
    engine = make_engine(u, must_exist=not create)
    try:
        with engine.connect() as conn:
            rev = schema_revision(conn)
            conn.commit()
        if rev is None and not create:
            raise RepositoryError(f"the database {shown} is not a pyltpda repository: initialise it "
                                  f"with `pyltpda repo init {shown}`")
        if rev is not None and rev not in _KNOWN_REVISIONS:
            raise SchemaVersionError(f"the repository {shown} has schema {rev!r}, newer than "
                                     f"{SCHEMA_REVISION!r} understood by this pyltpda")
        if rev != SCHEMA_REVISION:
            with engine.connect().execution_options(pyltpda_write=True) as conn, conn.begin():
                command.upgrade(_alembic_config(conn), "head")
        if u.get_backend_name() == "postgresql":
            try:
                with engine.begin() as conn:
                    _setup_roles(conn, create_roles=create)
            except SQLAlchemyError as exc:
                raise RepositoryError(
                    f"the schema of {shown} is ready, but the roles {', '.join(ROLES)} could not be set "
                    f"up ({getattr(exc, 'orig', exc)}): a user with CREATEROLE (or the database owner) "
                    f"must run `pyltpda repo init {shown}`") from None
        with engine.connect() as conn:
            return str(schema_revision(conn))
    except SQLAlchemyError as exc:
        raise RepositoryError(f"cannot migrate the repository {shown}: {getattr(exc, 'orig', exc)}") from None
    finally:
        engine.dispose()


def init_repository(url: str | os.PathLike[str] | None) -> str:
    """Create (or bring up to date) the repository at ``url``; idempotent."""
    return upgrade_repository(url, create=True)


# -- PostgreSQL roles -----------------------------------------------------------------------

def _setup_roles(conn: Connection, *, create_roles: bool) -> None:
    def existing() -> set[str]:
        return set(conn.execute(text("SELECT rolname FROM pg_roles WHERE rolname = ANY(:r)"),
                                {"r": list(ROLES)}).scalars())

    if create_roles:
        for role in sorted(set(ROLES) - existing()):
            conn.execute(text(f"CREATE ROLE {role} NOLOGIN"))
    have = existing()
    tables = ", ".join((*CONTENT_TABLES, "alembic_version"))
    content = ", ".join(CONTENT_TABLES)
    conn.execute(text(f"REVOKE ALL ON {tables} FROM PUBLIC"))
    readers = [r for r in ("pyltpda_reader", "pyltpda_writer") if r in have]
    if readers:
        conn.execute(text(f"GRANT SELECT ON {tables} TO {', '.join(readers)}"))
    if "pyltpda_writer" in have:
        # Writers insert only: no UPDATE or DELETE, so the server enforces immutability.
        conn.execute(text(f"GRANT INSERT ON {content} TO pyltpda_writer"))
        conn.execute(text("GRANT USAGE ON ALL SEQUENCES IN SCHEMA public TO pyltpda_writer"))
    if "pyltpda_admin" in have:
        conn.execute(text(f"GRANT ALL PRIVILEGES ON {tables} TO pyltpda_admin"))
        conn.execute(text("GRANT ALL PRIVILEGES ON ALL SEQUENCES IN SCHEMA public TO pyltpda_admin"))
    if have:
        conn.execute(text(f"GRANT USAGE ON SCHEMA public TO {', '.join(sorted(have))}"))


def grant_role(url: str | os.PathLike[str] | None, user: str, role: str) -> None:
    """Grant ``role`` (reader, writer, admin or the full pyltpda_* name) to the database ``user``."""
    full = role if role.startswith("pyltpda_") else f"pyltpda_{role}"
    if full not in ROLES:
        raise ParameterError(f"role={role!r} must be one of reader, writer, admin")
    if not isinstance(user, str) or not user or "\0" in user or len(user) > 63:
        raise ParameterError(f"user={user!r} is not a valid database user name")
    u = resolve_url(url)
    if u.get_backend_name() != "postgresql":
        raise ParameterError(f"url={u.render_as_string()!r}: roles exist only on PostgreSQL "
                             "repositories (an SQLite file is protected by file permissions)")
    engine = make_engine(u)
    try:
        check_schema(engine, u)
        with engine.begin() as conn:
            quoted = conn.dialect.identifier_preparer.quote_identifier(user)
            found = conn.execute(text("SELECT 1 FROM pg_roles WHERE rolname = :u"), {"u": user}).first()
            if found is None:
                raise ParameterError(f"user={user!r} does not exist on the server (create it with "
                                     "the server's tools; pyltpda stores no passwords)")
            conn.execute(text(f"GRANT {full} TO {quoted}"))
    except SQLAlchemyError as exc:
        raise RepositoryError(f"cannot grant {full} to {user!r}: {getattr(exc, 'orig', exc)}") from None
    finally:
        engine.dispose()
