"""A real, throw-away PostgreSQL server for the repository tests.

``initdb`` refuses to run as root, so as root the server runs as the
``postgres`` user in a temporary directory it owns.  It listens only on a unix
socket in that directory (no TCP), trusts local connections as user ``test``
and is stopped at the end of the test session.  Missing PostgreSQL binaries
are an error, not a reason to skip: ``.ci/run`` installs Debian's server.
"""

from __future__ import annotations

import itertools
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import psycopg

__all__ = ["PgServer", "find_bindir"]


def find_bindir() -> Path:
    """The directory holding initdb and pg_ctl (``pg_config --bindir``, then Debian's path)."""
    candidates = []
    if shutil.which("pg_config"):
        out = subprocess.run(["pg_config", "--bindir"], capture_output=True, text=True, check=False)
        if out.returncode == 0:
            candidates.append(Path(out.stdout.strip()))
    candidates += sorted(Path("/usr/lib/postgresql").glob("*/bin"), reverse=True)
    for c in candidates:
        if (c / "initdb").exists() and (c / "pg_ctl").exists():
            return c
    raise RuntimeError("PostgreSQL server binaries (initdb, pg_ctl) not found: install Debian's "
                       "`postgresql` package (.ci/run does this)")


class PgServer:
    """Start with :meth:`start`, stop with :meth:`stop`; :meth:`new_database` gives a URL."""

    def __init__(self) -> None:
        self.bindir = find_bindir()
        # /tmp: short enough for a unix socket path, and traversable by the postgres user
        self.dir = Path(tempfile.mkdtemp(prefix="pyltpda-pg-", dir="/tmp" if os.path.isdir("/tmp") else None))
        self.data = self.dir / "data"
        self._counter = itertools.count()
        self._as_root = os.geteuid() == 0

    def _run(self, *cmd: str) -> None:
        prefix = ["runuser", "-u", "postgres", "--"] if self._as_root else []
        out = subprocess.run([*prefix, *cmd], capture_output=True, text=True, check=False,
                             cwd=self.dir)
        if out.returncode:
            raise RuntimeError(f"{' '.join(cmd)} failed ({out.returncode}):\n{out.stdout}\n{out.stderr}")

    def start(self) -> PgServer:
        if self._as_root:
            shutil.chown(self.dir, "postgres", "postgres")
        self._run(str(self.bindir / "initdb"), "-D", str(self.data), "-A", "trust", "-U", "test",
                  "--no-sync", "-E", "UTF8", "--locale=C")
        opts = f"-c listen_addresses='' -k {self.dir} -c fsync=off -c max_connections=60"
        self._run(str(self.bindir / "pg_ctl"), "-D", str(self.data), "-o", opts, "-l",
                  str(self.dir / "server.log"), "-w", "start")
        return self

    def stop(self) -> None:
        try:
            self._run(str(self.bindir / "pg_ctl"), "-D", str(self.data), "-m", "immediate", "-w", "stop")
        finally:
            shutil.rmtree(self.dir, ignore_errors=True)

    def url(self, dbname: str = "postgres", user: str = "test") -> str:
        return f"postgresql://{user}@/{dbname}?host={self.dir}"

    def execute(self, sql: str, dbname: str = "postgres") -> None:
        with psycopg.connect(host=str(self.dir), user="test", dbname=dbname, autocommit=True) as conn:
            conn.execute(sql)

    def new_database(self) -> str:
        """A fresh empty database; its URL."""
        name = f"t{os.getpid()}_{next(self._counter)}"
        self.execute(f'CREATE DATABASE "{name}"')
        return self.url(name)
