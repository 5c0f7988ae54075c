"""Repository edge cases: bad URLs and files, schema damage, read-only files, the command line."""

from __future__ import annotations

import os
import shutil
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest
import sqlalchemy as sa
from alembic import command

import pyltpda as lt
from pyltpda.cli.main import main
from pyltpda.errors import ParameterError, RepositoryError, SchemaVersionError
from pyltpda.repository import Repository, init_repository, upgrade_repository
from pyltpda.repository.engine import _alembic_config, make_engine, resolve_url
from pyltpda.repository.schema import REVISIONS, SCHEMA_REVISION

pytestmark = pytest.mark.xdist_group("repository")

INFO = {"experiment_title": "edge cases", "experiment_description": "repositories at their limits",
        "analysis_description": "clear errors, no surprises"}


def _sql(url, *statements):
    eng = make_engine(resolve_url(url))
    try:
        with eng.begin() as conn:
            for s in statements:
                conn.execute(sa.text(s))
    finally:
        eng.dispose()


@pytest.mark.parametrize(("url", "error", "match"), [
    (12345, ParameterError, "must be a database URL or a file path"),
    ("", ParameterError, "empty"),
    ("   ", ParameterError, "empty"),
    ("/dev/null", RepositoryError, "not a regular file"),
    ("x" * 5000, ParameterError, "longer than"),
])
def test_bad_urls_are_clear_errors(url, error, match):
    with pytest.raises(error, match=match) as info:
        Repository(url)
    assert "repo init" not in str(info.value)


def test_long_path_component(tmp_path):
    with pytest.raises((ParameterError, RepositoryError), match="too long|File name"):
        Repository(tmp_path / ("y" * 300 + ".db"))


def test_schema_revisions_come_from_the_migrations():
    versions = Path(lt.repository.__file__).parent / "migrations" / "versions"
    files = sorted(p.name.split("_")[0] for p in versions.glob("[0-9]*.py"))
    assert list(REVISIONS) == files and files[-1] == SCHEMA_REVISION


@pytest.mark.parametrize(("rev", "match"), [("0000", "damaged"), ("garbage!", "damaged"),
                                            ("9999", "newer")])
def test_alembic_version_reported_as_it_is(tmp_path, rev, match):
    url = f"sqlite:///{tmp_path / 'r.db'}"
    Repository(url).close()
    _sql(url, f"UPDATE alembic_version SET version_num = '{rev}'")
    with pytest.raises(SchemaVersionError, match=match):
        Repository(url)
    with pytest.raises(SchemaVersionError, match=match):
        upgrade_repository(url)
    _sql(url, f"INSERT INTO alembic_version VALUES ('{SCHEMA_REVISION}')")
    with pytest.raises(SchemaVersionError, match="several schema revisions"):
        Repository(url)


def test_init_refuses_a_foreign_sqlite_database(tmp_path, capsys):
    path = tmp_path / "app.db"
    db = sqlite3.connect(path)
    db.execute("CREATE TABLE customers (id INTEGER PRIMARY KEY, name TEXT)")
    db.commit()
    db.close()
    with pytest.raises(RepositoryError, match="customers.*--adopt"):
        init_repository(f"sqlite:///{path}")
    assert main(["repo", "init", str(path)]) == 2 and "--adopt" in capsys.readouterr().err
    assert sqlite3.connect(path).execute("SELECT count(*) FROM sqlite_master WHERE type='table'").fetchone() == (1,)
    assert main(["repo", "init", "--adopt", str(path)]) == 0
    with Repository(path) as repo:
        repo.submit(lt.TimeSeries([1.0], fs=1.0), **INFO)
        assert repo.fsck().clean


def test_damaged_schema_refused_and_reported(tmp_path, capsys):
    path = tmp_path / "r.db"
    with Repository(path) as repo:
        repo.submit(lt.TimeSeries([1.0, 2.0], fs=1.0), **INFO, keywords=["k"])
    good = tmp_path / "good.db"
    shutil.copy(path, good)
    _sql(str(path), "DROP TABLE collection_keywords")
    with pytest.raises(RepositoryError, match="lacks the tables collection_keywords"):
        Repository(path)
    assert main(["repo", "fsck", str(path)]) == 1  # fsck opens it anyway, to say what is wrong
    assert "schema: missing table collection_keywords" in capsys.readouterr().out
    db = sqlite3.connect(good)
    db.execute("DROP TRIGGER objects_no_update")
    db.execute("DROP INDEX ix_objects_name")
    db.commit()
    db.close()
    with Repository(good) as repo:
        rep = repo.fsck()
    text = "\n".join(rep.schema)
    assert "missing (or disabled) trigger objects_no_update" in text and "ix_objects_name" in text


def test_upgrade_from_0001_seals_existing_rows(backend, repo_url):
    with Repository(repo_url) as repo:
        a = lt.TimeSeries([1.0, 2.0, 3.0], fs=1.0, name="old")
        res = repo.submit([a, a * 2.0], **INFO, keywords=["before"])
    eng = make_engine(resolve_url(repo_url))
    try:
        with eng.connect().execution_options(pyltpda_write=True) as conn, conn.begin():
            command.downgrade(_alembic_config(conn), "0001")
    finally:
        eng.dispose()
    with pytest.raises(SchemaVersionError, match="older schema '0001'.*repo upgrade"):
        Repository(repo_url)
    assert main(["repo", "upgrade", repo_url]) == 0
    with Repository(repo_url) as repo:
        assert repo.fsck().clean
        assert repo.retrieve(a.uuid).equals(a)
        assert repo.collection(res.collection_id).keywords == ("before",)


def test_missing_psycopg_says_which_extra():
    code = ("import sys; sys.modules['psycopg'] = None\n"
            "from pyltpda.repository import Repository\n"
            "try:\n    Repository('postgresql://u@localhost/db')\n"
            "except Exception as e:\n    print(type(e).__name__, e)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert "RepositoryError" in out.stdout and "pyltpda[postgres]" in out.stdout, out.stdout + out.stderr


def test_import_does_not_load_sqlalchemy():
    code = "import sys, pyltpda; print('sqlalchemy' in sys.modules, 'alembic' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert out.stdout.split() == ["False", "False"], out.stderr
    code = "import sys, pyltpda as lt; lt.Repository; print('sqlalchemy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert out.stdout.split() == ["True"], out.stderr


def test_cli_fsck_and_query_take_the_url_positionally(tmp_path, capsys):
    url = f"sqlite:///{tmp_path / 'r.db'}"
    with Repository(url) as repo:
        repo.submit(lt.TimeSeries([1.0], fs=1.0, name="pos"), **INFO)
    assert main(["repo", "fsck", url]) == 0 and "clean" in capsys.readouterr().out
    assert main(["repo", "query", url, "--name", "pos"]) == 0 and "pos" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        main(["repo", "query", url, "--repo", str(tmp_path / "other.db")])


def test_query_json_into_a_closed_pipe_exits_quietly(tmp_path):
    url = f"sqlite:///{tmp_path / 'r.db'}"
    with Repository(url) as repo:
        repo.submit([lt.TimeSeries([float(i)], fs=1.0, name=f"o{i}" * 50) for i in range(300)], **INFO)
    exe = [sys.executable, "-c", "import sys; from pyltpda.cli.main import main; sys.exit(main())"]
    proc = subprocess.Popen([*exe, "repo", "query", url, "--json"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    assert proc.stdout is not None
    proc.stdout.read(100)  # like `| head -c 100`
    proc.stdout.close()
    err = proc.stderr.read().decode() if proc.stderr else ""
    assert proc.wait(timeout=300) == 141
    assert "Broken pipe" not in err and "Traceback" not in err, err


def _read_only_run(directory: Path, code: str) -> subprocess.CompletedProcess:
    """Run ``code`` in a fresh Python that sees ``directory`` read-only.

    As root: a real read-only bind mount, in a private mount namespace of the child
    (``unshare -m``), so nothing outside the child changes.  Otherwise the directory
    and its files are made read-only by their permissions, which bind a normal user.
    """
    if os.geteuid() == 0:
        if shutil.which("unshare") is None:
            pytest.fail("running as root without unshare(1): cannot make a read-only mount")
        d = str(directory)
        script = f"mount --bind {d} {d} && mount -o remount,bind,ro {d} && exec \"$0\" -c \"$1\""
        return subprocess.run(["unshare", "-m", "sh", "-c", script, sys.executable, code],
                              capture_output=True, text=True, timeout=300)
    for p in directory.iterdir():
        os.chmod(p, 0o444)
    os.chmod(directory, 0o555)
    try:
        return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    finally:
        os.chmod(directory, 0o755)


def test_read_only_sqlite_is_opened_read_only(tmp_path):
    """A cleanly closed repository on a read-only mount opens for reading (it could not before:
    "unable to open database file"); writing is refused with a clear error."""
    path = tmp_path / "ro" / "r.db"
    ts = lt.TimeSeries([1.0, 2.0], fs=1.0, name="read me")
    with Repository(path) as repo:
        repo.submit(ts, **INFO)
    assert not Path(f"{path}-wal").exists() or Path(f"{path}-wal").stat().st_size == 0  # cleanly closed
    code = ("import pyltpda as lt\n"
            f"r = lt.Repository({str(path)!r})\n"
            f"print(r.retrieve({ts.uuid!r}).name, r.count(), r.fsck().clean)\n"
            "try:\n"
            "    r.submit(lt.TimeSeries([1.0], fs=1.0), experiment_title='abcde', "
            "experiment_description='0123456789', analysis_description='0123456789')\n"
            "except Exception as e:\n    print(type(e).__name__, e)\n")
    out = _read_only_run(path.parent, code)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert lines[0] == "read me 1 True", out.stdout + out.stderr
    assert lines[1].startswith("RepositoryError") and "readonly" in lines[1].replace("-", ""), lines
