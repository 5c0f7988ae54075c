"""Shared repositories of pyltpda objects: SQLite by default, PostgreSQL for sites.

>>> import pyltpda as lt
>>> lt.Repository  # doctest: +ELLIPSIS
<class 'pyltpda.repository.store.Repository'>
"""

from pyltpda.repository.engine import grant_role, init_repository, upgrade_repository
from pyltpda.repository.fsck import FsckReport
from pyltpda.repository.query import CollectionRecord, Lineage, ObjectRecord
from pyltpda.repository.store import Repository, SubmitResult

__all__ = ["CollectionRecord", "FsckReport", "Lineage", "ObjectRecord", "Repository", "SubmitResult",
           "grant_role", "init_repository", "upgrade_repository"]


def _register() -> None:
    from pyltpda.cli.main import register_command
    from pyltpda.repository.cli import add_command

    register_command(add_command)


_register()
