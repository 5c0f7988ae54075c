"""Connecting to a repository: URLs, SQLite set-up, schema versions, migrations, roles.

SQLite (the embedded default) is opened in WAL mode with a busy timeout, and
every write transaction starts with ``BEGIN IMMEDIATE``; without these,
concurrent writers fail with "database is locked".  Reads use plain
(deferred) transactions, which WAL never blocks.

Migrations run only through :func:`init_repository` / :func:`upgrade_repository`
(``pyltpda repo init|upgrade URL``), never on connect.
"""

from __future__ import annotations

import errno
import os
import sqlite3
import stat
import sys
from pathlib import Path
from typing import Any
from urllib.parse import quote

from sqlalchemy import create_engine, event, inspect, text
from sqlalchemy.engine import URL, Connection, Engine, make_url
from sqlalchemy.exc import ArgumentError, SQLAlchemyError

from pyltpda.errors import ParameterError, RepositoryError, SchemaVersionError
from pyltpda.repository.schema import CONTENT_TABLES, REVISIONS, SCHEMA_REVISION, metadata

__all__ = ["ROLES", "default_url", "grant_role", "init_repository", "make_engine", "resolve_url",
           "schema_revision", "upgrade_repository"]

#: PostgreSQL roles created by ``pyltpda repo init``.
ROLES = ("pyltpda_reader", "pyltpda_writer", "pyltpda_admin")
#: The triggers by which a PostgreSQL repository's server vouches for columns and checks inserts.
PG_TRIGGERS = ("collections_server_columns", "objects_server_columns", "collection_members_own",
               "collection_keywords_own", "node_params_check", "blob_chunks_check")

_BUSY_TIMEOUT_MS = 60_000
_MAX_PATH = 4096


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
    if not isinstance(raw, str | os.PathLike):
        raise ParameterError(f"url={raw!r} must be a database URL or a file path (a string)")
    text = os.fspath(raw)
    if isinstance(text, bytes):
        text = os.fsdecode(text)
    if not text.strip():
        raise ParameterError("url='' is empty: give a database URL or an SQLite file path "
                             "(or None for the embedded default)")
    if "\0" in text:
        raise ParameterError(f"url={text!r} contains a NUL character")
    if len(text) > _MAX_PATH:
        raise ParameterError(f"url of {len(text)} characters is longer than {_MAX_PATH}")
    if isinstance(raw, os.PathLike) or "://" not in text:
        text = "sqlite:///" + str(Path(text).expanduser().resolve())
    try:
        u = make_url(text)
    except ArgumentError as exc:
        raise ParameterError(f"url={_safe(text)!r} is not a database URL: {exc}") from None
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
        raise ParameterError(f"url={_safe(text)!r}: only sqlite:/// and postgresql:// "
                             "repositories are supported")
    return u


def _safe(url: str) -> str:
    """A URL for messages, without its password."""
    try:
        return make_url(url).render_as_string(hide_password=True)
    except ArgumentError:
        return url


def _sqlite_events(engine: Engine, busy_timeout_ms: int, *, read_only: bool) -> None:
    @event.listens_for(engine, "connect")
    def _connect(dbapi_conn: Any, _record: Any) -> None:
        # pysqlite's own transaction handling is switched off; we emit BEGIN ourselves.
        dbapi_conn.isolation_level = None
        cur = dbapi_conn.cursor()
        cur.execute(f"PRAGMA busy_timeout = {int(busy_timeout_ms)}")
        cur.execute("PRAGMA foreign_keys = ON")
        if not read_only:
            mode = cur.execute("PRAGMA journal_mode").fetchone()[0]
            if str(mode).lower() != "wal":
                cur.execute("PRAGMA journal_mode = WAL")
            cur.execute("PRAGMA synchronous = FULL")
        cur.close()

    @event.listens_for(engine, "begin")
    def _begin(conn: Connection) -> None:
        mode = conn.get_execution_options().get("pyltpda_write", False)
        conn.exec_driver_sql("BEGIN IMMEDIATE" if mode else "BEGIN")


def _read_only_mount(path: Path) -> bool:
    try:
        return bool(os.statvfs(path).f_flag & os.ST_RDONLY)
    except (OSError, AttributeError):  # pragma: no cover - no statvfs (Windows)
        return False


def sqlite_state(url: URL) -> str:
    """``"missing"``, ``"empty"`` (a 0-byte file), ``"file"``; RepositoryError if not a regular file."""
    path = Path(url.database or "")
    try:
        st = path.stat()
    except FileNotFoundError:
        return "missing"
    except OSError as exc:
        if exc.errno == errno.ENAMETOOLONG:
            raise ParameterError(f"url: the path {str(path)[:60]!r}... is too long "
                                 f"({exc.strerror})") from None
        raise RepositoryError(f"cannot open the repository {str(path)!r}: {exc.strerror}") from None
    if not stat.S_ISREG(st.st_mode):
        raise RepositoryError(f"{str(path)!r} is not a regular file: an SQLite repository is a file "
                              "(or give a postgresql:// URL)")
    return "empty" if st.st_size == 0 else "file"


def make_engine(url: URL, *, must_exist: bool = True) -> Engine:
    """An engine for ``url``; for SQLite, refuse a missing file unless ``must_exist=False``.

    An SQLite file that cannot be written (a read-only mount, a directory or file
    without write permission) is opened read-only, and *immutable* when no lock
    or WAL index can be created next to it: reading works, writing is refused.
    """
    if url.get_backend_name() == "sqlite":
        path = Path(url.database or "")
        state = sqlite_state(url)
        if must_exist and state == "missing":
            raise RepositoryError(f"no repository at {str(path)!r}: create it with "
                                  f"`pyltpda repo init {url.render_as_string()}` "
                                  "(or open it with lt.Repository(url), which creates it)")
        if state == "missing":
            try:
                path.parent.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise RepositoryError(f"cannot create the repository {str(path)!r}: {exc.strerror}") from None
        read_only = state != "missing" and (
            _read_only_mount(path) or not os.access(path, os.W_OK) or not os.access(path.parent, os.W_OK))
        connect_args: dict[str, Any] = {"timeout": _BUSY_TIMEOUT_MS / 1000, "check_same_thread": False}
        if read_only:
            immutable = _read_only_mount(path) or not os.access(path.parent, os.W_OK)
            target = f"file:{quote(str(path))}?mode=ro" + ("&immutable=1" if immutable else "")
            engine = create_engine("sqlite://", creator=lambda: sqlite3.connect(
                target, uri=True, **connect_args))
        else:
            engine = create_engine(url, connect_args=connect_args)
        _sqlite_events(engine, _BUSY_TIMEOUT_MS, read_only=read_only)
        return engine
    try:
        import psycopg  # noqa: F401
    except ImportError:
        raise RepositoryError("PostgreSQL repositories need psycopg 3, which is not installed: "
                              "pip install 'pyltpda[postgres]'") from None
    return create_engine(url, pool_pre_ping=True)


def schema_revision(conn: Connection) -> str | None:
    """The Alembic revision stored in the database (None when un-initialised).

    Raises :class:`SchemaVersionError` when ``alembic_version`` holds several rows.
    """
    from alembic.migration import MigrationContext

    if not inspect(conn).has_table("alembic_version"):
        return None
    heads = MigrationContext.configure(conn).get_current_heads()
    if len(heads) > 1:
        raise SchemaVersionError(f"the repository records several schema revisions {list(heads)}: "
                                 "its alembic_version table is damaged")
    return heads[0] if heads else None


def _unknown_revision(rev: str, shown: str) -> SchemaVersionError:
    newest = SCHEMA_REVISION
    if rev.isdigit() and len(rev) == len(newest) and rev > newest:
        return SchemaVersionError(f"the repository {shown} has schema {rev!r}, newer than {newest!r} "
                                  "understood by this pyltpda: upgrade pyltpda to use it")
    return SchemaVersionError(f"the repository {shown} records schema revision {rev[:40]!r}, which is "
                              f"none of pyltpda's ({', '.join(REVISIONS)}): its alembic_version "
                              "table is damaged")


def missing_tables(conn: Connection) -> list[str]:
    """The pyltpda tables absent from the database."""
    have = set(inspect(conn).get_table_names())
    return sorted(set(metadata.tables) - have)


def check_schema(engine: Engine, url: URL, *, tables: bool = True) -> None:
    """Raise unless the database holds the schema revision this pyltpda understands.

    With ``tables`` (the default) every pyltpda table must also be present.
    """
    shown = url.render_as_string(hide_password=True)
    try:
        with engine.connect() as conn:
            rev = schema_revision(conn)
            missing = missing_tables(conn) if rev == SCHEMA_REVISION and tables else []
            others = sorted(set(inspect(conn).get_table_names()) - {"alembic_version"}) if rev is None else []
    except SQLAlchemyError as exc:
        raise RepositoryError(f"cannot open the repository {shown}: {exc.__class__.__name__}: "
                              f"{getattr(exc, 'orig', exc)}") from None
    if rev is None and others:
        raise RepositoryError(f"the database {shown} is not a pyltpda repository: it holds other tables "
                              f"({', '.join(others[:8])}{' ...' if len(others) > 8 else ''}) and no "
                              "pyltpda schema")
    if rev is None:
        raise RepositoryError(f"the database {shown} is not a pyltpda repository (no schema "
                              f"version): initialise it with `pyltpda repo init {shown}`")
    if rev == SCHEMA_REVISION:
        if missing:
            raise RepositoryError(f"the repository {shown} lacks the tables {', '.join(missing)}: it is "
                                  "damaged (see `pyltpda repo fsck`)")
        return
    if rev in REVISIONS:
        raise SchemaVersionError(f"the repository {shown} has the older schema {rev!r}; this "
                                 f"pyltpda needs {SCHEMA_REVISION!r}: run `pyltpda repo upgrade {shown}`")
    raise _unknown_revision(rev, shown)


def _alembic_config(conn: Connection) -> Any:
    from alembic.config import Config

    here = Path(__file__).resolve().parent
    cfg = Config(str(here / "alembic.ini"))
    cfg.set_main_option("script_location", str(here / "migrations"))
    cfg.attributes["connection"] = conn
    return cfg


def upgrade_repository(url: str | os.PathLike[str] | None, *, create: bool = False,
                       adopt: bool = False) -> str:
    """Run the migrations up to this pyltpda's schema; return the resulting revision.

    ``create=True`` (``pyltpda repo init``) also creates a missing SQLite file
    and, on PostgreSQL, the roles :data:`ROLES`.  A database that already holds
    other tables (and no pyltpda schema) is refused unless ``adopt=True``
    (``pyltpda repo init --adopt``).
    """
    from alembic import command

    u = resolve_url(url)
    shown = u.render_as_string(hide_password=True)
    engine = make_engine(u, must_exist=not create)
    try:
        with engine.connect() as conn:
            rev = schema_revision(conn)
            foreign = sorted(set(inspect(conn).get_table_names()) - {"alembic_version"}) if rev is None else []
            conn.commit()
        if rev is None and not create:
            raise RepositoryError(f"the database {shown} is not a pyltpda repository: initialise it "
                                  f"with `pyltpda repo init {shown}`")
        if foreign and not adopt:
            raise RepositoryError(
                f"the database {shown} already holds tables that are not a pyltpda repository's "
                f"({', '.join(foreign[:8])}{' ...' if len(foreign) > 8 else ''}); refusing to add "
                "pyltpda's tables to it (use another database, or `pyltpda repo init --adopt` if you "
                "mean to)")
        if rev is not None and rev not in REVISIONS:
            raise _unknown_revision(rev, shown)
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


def init_repository(url: str | os.PathLike[str] | None, *, adopt: bool = False) -> str:
    """Create (or bring up to date) the repository at ``url``; idempotent."""
    return upgrade_repository(url, create=True, adopt=adopt)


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
