"""Shared repositories of pyltpda objects: SQLite by default, PostgreSQL for sites.

>>> import pyltpda as lt
>>> lt.Repository  # doctest: +ELLIPSIS
<class 'pyltpda.repository.store.Repository'>
"""

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from pyltpda.repository.engine import grant_role, init_repository, upgrade_repository
    from pyltpda.repository.fsck import FsckReport
    from pyltpda.repository.query import CollectionRecord, Lineage, ObjectRecord
    from pyltpda.repository.store import Repository, SubmitResult

__all__ = ["CollectionRecord", "FsckReport", "Lineage", "ObjectRecord", "Repository", "SubmitResult",
           "grant_role", "init_repository", "upgrade_repository"]

# SQLAlchemy and Alembic are imported only when one of these names is first used.
_LAZY = {"CollectionRecord": "query", "Lineage": "query", "ObjectRecord": "query", "FsckReport": "fsck",
         "Repository": "store", "SubmitResult": "store", "grant_role": "engine",
         "init_repository": "engine", "upgrade_repository": "engine"}


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'pyltpda.repository' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(f"pyltpda.repository.{module}"), name)
    globals()[name] = value
    return value


def _register() -> None:
    from pyltpda.cli.main import register_command
    from pyltpda.repository.cli import add_command

    register_command(add_command)


_register()
