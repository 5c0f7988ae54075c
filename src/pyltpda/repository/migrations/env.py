"""Alembic environment of the pyltpda repository (online migrations only).

``pyltpda repo init/upgrade`` passes an open SQLAlchemy connection in
``config.attributes["connection"]``; nothing here reads a URL or a password.
"""

from __future__ import annotations

from alembic import context

from pyltpda.repository.schema import metadata


def run_migrations_online() -> None:
    connection = context.config.attributes.get("connection")
    if connection is None:
        raise RuntimeError("run the pyltpda repository migrations with `pyltpda repo upgrade URL`")
    context.configure(connection=connection, target_metadata=metadata,
                      render_as_batch=connection.dialect.name == "sqlite")
    with context.begin_transaction():
        context.run_migrations()


if context.is_offline_mode():
    raise RuntimeError("offline (SQL script) migrations are not supported; use `pyltpda repo upgrade URL`")
run_migrations_online()
