"""Schema versions and migrations; the ``pyltpda repo`` command line."""

from __future__ import annotations

import json
import sqlite3
import subprocess
import sys

import pytest
import sqlalchemy as sa
from alembic import command
from alembic.autogenerate import compare_metadata
from alembic.migration import MigrationContext

import pyltpda as lt
from pyltpda.cli.main import main
from pyltpda.errors import ParameterError, RepositoryError, SchemaVersionError
from pyltpda.repository import Repository, upgrade_repository
from pyltpda.repository.engine import _alembic_config, default_url, make_engine, resolve_url
from pyltpda.repository.schema import SCHEMA_REVISION, metadata

pytestmark = pytest.mark.xdist_group("repository")


def _engine(url):
    return make_engine(resolve_url(url))


def test_migrated_schema_matches_models(repo_url):
    eng = _engine(repo_url)
    try:
        with eng.connect() as conn:
            diffs = compare_metadata(MigrationContext.configure(conn), metadata)
            assert diffs == []
            assert conn.execute(sa.text("SELECT version_num FROM alembic_version")).scalar() == SCHEMA_REVISION
    finally:
        eng.dispose()
    assert upgrade_repository(repo_url) == SCHEMA_REVISION  # idempotent
    assert upgrade_repository(repo_url) == SCHEMA_REVISION


def test_downgrade_then_upgrade(repo_url):
    eng = _engine(repo_url)
    try:
        with eng.connect().execution_options(pyltpda_write=True) as conn, conn.begin():
            command.downgrade(_alembic_config(conn), "base")
        with eng.connect() as conn:
            assert set(sa.inspect(conn).get_table_names()) <= {"alembic_version"}
    finally:
        eng.dispose()
    with pytest.raises(RepositoryError, match="pyltpda repo init"):
        Repository(repo_url)
    assert upgrade_repository(repo_url, create=True) == SCHEMA_REVISION
    with Repository(repo_url) as repo:
        repo.submit(lt.TimeSeries([1.0], fs=1.0), experiment_title="after", experiment_description="re-created",
                    analysis_description="schema round trip")
        assert repo.count() == 1


def test_uninitialised_database_clear_error(backend, tmp_path, request):
    if backend == "sqlite":  # an SQLite file that is some other program's database
        path = tmp_path / "other.db"
        db = sqlite3.connect(path)
        db.execute("CREATE TABLE accounts (x)")
        db.commit()
        db.close()
        url, match = f"sqlite:///{path}", "holds other tables \\(accounts\\)"
    else:  # PostgreSQL databases are never created by opening them
        url, match = request.getfixturevalue("pg_server").new_database(), "pyltpda repo init"
    with pytest.raises(RepositoryError, match=match):
        Repository(url)
    with pytest.raises(RepositoryError, match="pyltpda repo init|not a pyltpda repository"):
        upgrade_repository(url)


def test_new_sqlite_file_created_on_first_use(tmp_path, capsys):
    path = tmp_path / "sub" / "new.db"
    with Repository(f"sqlite:///{path}") as repo:  # a new file, in a new directory
        assert repo.count() == 0
    assert path.exists()
    empty = tmp_path / "empty.db"
    empty.touch()  # a 0-byte file (mktemp) is a new database too
    with Repository(empty) as repo:
        assert repo.count() == 0
    # the command line's read commands do not create a file for a mistyped path
    typo = tmp_path / "tpyo.db"
    for argv in (["repo", "query", str(typo)], ["repo", "fsck", "--repo", str(typo)]):
        assert main(argv) == 2
        assert "no repository at" in capsys.readouterr().err
    assert not typo.exists()


def test_newer_schema_refused(repo_url):
    eng = _engine(repo_url)
    try:
        with eng.begin() as conn:
            conn.execute(sa.text("UPDATE alembic_version SET version_num = '9999'"))
    finally:
        eng.dispose()
    with pytest.raises(SchemaVersionError, match="newer"):
        Repository(repo_url)
    with pytest.raises(SchemaVersionError, match="newer"):
        upgrade_repository(repo_url)


def test_urls_and_default(tmp_path, monkeypatch):
    for bad in ("mysql://u@h/db", "sqlite://", "postgresql+psycopg2://u@h/db", "sqlite:///:memory:"):
        with pytest.raises(ParameterError, match="url"):
            resolve_url(bad)
    assert resolve_url(tmp_path / "a.db").database == str(tmp_path / "a.db")
    assert resolve_url("postgresql://u@h/db").drivername == "postgresql+psycopg"
    assert resolve_url("postgresql://u:secret@h/db").password == "secret"
    monkeypatch.delenv("PYLTPDA_REPOSITORY", raising=False)
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "xdg"))
    assert default_url() == f"sqlite:///{tmp_path / 'xdg' / 'pyltpda' / 'repository.db'}"
    Repository().close()  # the embedded default is created on first use
    assert (tmp_path / "xdg" / "pyltpda" / "repository.db").exists()
    Repository.init().close()
    monkeypatch.setenv("PYLTPDA_REPOSITORY", str(tmp_path / "env.db"))
    with Repository.init() as repo:
        assert repo.url.endswith("env.db") and repo.backend == "sqlite"
    with pytest.raises(ParameterError):
        resolve_url("ftp://x")


def test_password_not_shown(pg_server):
    url = pg_server.url("nosuchdb").replace("test@", "test:hunter2@")
    with pytest.raises(RepositoryError) as info:
        Repository(url)
    assert "hunter2" not in str(info.value)


def _run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_cli_workflow(repo_url, tmp_path, capsys):
    a = lt.TimeSeries.sine(fs=10.0, nsecs=5.0, f=1.0, name="cli-a", t0="2016-03-01T00:00:00")
    b = (a * 2.0).set_name("cli-b")
    a.save(tmp_path / "a.lt")
    lt.save([b], tmp_path / "b.lt")
    code, out, err = _run(capsys, "repo", "upgrade", repo_url)
    assert code == 0 and SCHEMA_REVISION in out
    code, out, err = _run(capsys, "repo", "submit", str(tmp_path / "a.lt"), str(tmp_path / "b.lt"),
                          "--repo", repo_url, "--title", "cli test", "--experiment", "from the command line",
                          "--analysis", "two objects, one derived", "-k", "cli", "-k", "LPF")
    assert code == 0, err
    assert "collection 1" in out and a.uuid in out and b.uuid in out and "stored" in out
    code, out, err = _run(capsys, "repo", "query", "--repo", repo_url, "--keyword", "lpf", "--name", "cli-b")
    assert code == 0 and b.uuid in out and a.uuid not in out and "1 object(s)" in err
    code, out, err = _run(capsys, "repo", "query", "--repo", repo_url, "--overlaps",
                          "2016-03-01T00:00:01", "2016-03-01T00:00:02", "--type", "TimeSeries")
    assert code == 0 and a.uuid in out and b.uuid in out
    code, out, err = _run(capsys, "repo", "query", "--repo", repo_url, "--json", "--text", "CLI-")
    recs = json.loads(out)
    assert code == 0 and [r["uuid"] for r in recs] == [a.uuid, b.uuid] and recs[0]["fs"] == 10.0
    code, out, err = _run(capsys, "repo", "get", b.uuid, "-o", str(tmp_path / "got.lt"), "--repo", repo_url)
    assert code == 0
    got = lt.load(tmp_path / "got.lt")
    assert got.equals(b) and got.uuid == b.uuid and lt.rebuild(got).equals(b)
    code, out, err = _run(capsys, "repo", "get", "1", "--collection", "-o", str(tmp_path / "c.lt"),
                          "--repo", repo_url)
    assert code == 0 and [o.uuid for o in lt.load_all(tmp_path / "c.lt")] == [a.uuid, b.uuid]
    code, out, err = _run(capsys, "repo", "lineage", a.uuid, "--repo", repo_url)
    assert code == 0 and "descendants (1)" in out and b.uuid in out
    code, out, err = _run(capsys, "repo", "fsck", "--repo", repo_url)
    assert code == 0 and out.strip().endswith("clean")
    code, out, err = _run(capsys, "repo", "submit", str(tmp_path / "a.lt"), "--repo", repo_url,
                          "--title", "abc", "--experiment", "from the command line", "--analysis", "x" * 10)
    assert code == 2 and "experiment_title" in err
    code, out, err = _run(capsys, "repo", "get", "no-such-uuid", "-o", str(tmp_path / "x.lt"), "--repo", repo_url)
    assert code == 2 and "no-such-uuid" in err


def test_cli_errors_and_grant(pg_server, tmp_path, capsys):
    url = f"sqlite:///{tmp_path / 'none.db'}"
    code, out, err = _run(capsys, "repo", "query", "--repo", url)
    assert code == 2 and "pyltpda repo init" in err
    code, out, err = _run(capsys, "repo", "grant", "alice", "reader", "--repo", url)
    assert code == 2
    pg = pg_server.new_database()
    code, out, err = _run(capsys, "repo", "init", pg)
    assert code == 0
    user = "cli_" + sa.engine.make_url(pg).database
    pg_server.execute(f'CREATE ROLE "{user}" LOGIN')
    code, out, err = _run(capsys, "repo", "grant", user, "writer", "--repo", pg)
    assert code == 0 and "pyltpda_writer" in out
    with Repository(pg_server.url(sa.engine.make_url(pg).database, user)) as repo:
        repo.submit(lt.TimeSeries([1.0], fs=1.0), experiment_title="granted", experiment_description="writer role works",
                    analysis_description="inserted by a writer")


def test_cli_entry_point(tmp_path):
    url = f"sqlite:///{tmp_path / 'ep.db'}"
    exe = [sys.executable, "-c", "import sys; from pyltpda.cli.main import main; sys.exit(main())"]
    out = subprocess.run([*exe, "repo", "init", url], capture_output=True, text=True, check=False)
    assert out.returncode == 0, out.stderr
    out = subprocess.run([*exe, "repo", "fsck", "--repo", url],
                         capture_output=True, text=True, check=False)
    assert out.returncode == 0 and "clean" in out.stdout
