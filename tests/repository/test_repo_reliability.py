"""Concurrent writers and kill -9 of submitting processes, on SQLite and on PostgreSQL."""

from __future__ import annotations

import multiprocessing
import os
import signal
import sqlite3
import time

import numpy as np
import pytest
import sqlalchemy as sa

from pyltpda.repository import Repository

pytestmark = pytest.mark.xdist_group("repository")

WRITERS, SUBMITS = 8, 200


def _context():
    ctx = multiprocessing.get_context("forkserver")
    ctx.set_forkserver_preload(["pyltpda", "pyltpda.repository", "_repo_workers"])
    return ctx


def test_concurrent_writers(repo_url, tmp_path):
    import _repo_workers

    ctx = _context()
    outs = [tmp_path / f"w{k}.txt" for k in range(WRITERS)]
    procs = [ctx.Process(target=_repo_workers.writer, args=(repo_url, k, SUBMITS, str(outs[k])))
             for k in range(WRITERS)]
    t = time.perf_counter()
    for p in procs:
        p.start()
    for p in procs:
        p.join(timeout=240)
        assert p.exitcode == 0
    elapsed = time.perf_counter() - t
    lines = [line for o in outs for line in o.read_text().splitlines()]
    errors = [line for line in lines if line.startswith("ERROR")]
    assert errors == []
    assert len(lines) == WRITERS * SUBMITS
    acked = dict(line.split() for line in lines)
    assert len(acked) == WRITERS * SUBMITS and len(set(acked.values())) == WRITERS * SUBMITS
    with Repository(repo_url) as repo:
        assert repo.count() == WRITERS * SUBMITS
        stored = {r.uuid: str(r.id) for r in repo.query(limit=None)}
        assert stored == acked
        for k in range(WRITERS):
            recs = repo.query(keywords=f"worker{k}", limit=None)
            assert sorted(r.name for r in recs) == sorted(f"w{k}-{i}" for i in range(SUBMITS))
        print(f"{repo.backend}: {WRITERS} writers x {SUBMITS} submits in {elapsed:.1f} s, "
              f"{len(stored)} stored, {len(errors)} errors")
        got = repo.retrieve(next(iter(acked)))
        assert got.y.size == 3
        assert repo.fsck().clean


def test_kill_minus_nine_while_submitting(repo_url, backend, tmp_path):
    import _repo_workers

    kills = 50  # at least 50 kills on each backend, as the issue asks
    ctx = _context()
    rng = np.random.default_rng(2016)
    ack = tmp_path / "acks.txt"
    killed = 0
    for k in range(kills):
        ready, first_ack = ctx.Event(), ctx.Event()
        p = ctx.Process(target=_repo_workers.doomed, args=(repo_url, str(ack), k, ready, first_ack))
        p.start()
        if k % 5:
            # most kills after the child's first acknowledged submit, at a random point of a
            # later one (the child signals; no reliance on how fast a loaded machine runs it)
            assert ready.wait(timeout=120) and first_ack.wait(timeout=300)
        # else: killed while it opens the repository or during its first submit
        time.sleep(float(rng.uniform(0.0, 0.25)))
        assert p.is_alive(), f"child {k} died on its own (exit code {p.exitcode})"
        os.kill(p.pid, signal.SIGKILL)
        p.join(timeout=30)
        assert p.exitcode == -signal.SIGKILL
        killed += 1
    assert killed >= kills
    acked = [u for u in ack.read_text().splitlines() if u] if ack.exists() else []
    assert len(acked) >= 2 * (kills - kills // 5)  # ≥ 1 acknowledged submit (≥ 2 objects) per waited child
    if backend == "sqlite":
        db = sqlite3.connect(sa.engine.make_url(repo_url).database)
        assert db.execute("PRAGMA integrity_check").fetchall() == [("ok",)]
        db.close()
    with Repository(repo_url) as repo:
        rep = repo.fsck()
        assert rep.clean, str(rep)
        stored = {r.uuid for r in repo.query(limit=None)}
        missing = set(acked) - stored
        assert not missing, f"{len(missing)} acknowledged submits lost"
        print(f"{backend}: {killed} kill -9, {len(acked)} objects of acknowledged submits all present, "
              f"{len(stored) - len(set(acked))} committed but unacknowledged, fsck clean")
        for u in acked[:: max(1, len(acked) // 20)]:
            assert repo.retrieve(u).uuid == u


def test_without_wal_and_busy_timeout_writers_fail(tmp_path):
    """Why the repository sets WAL, a busy timeout and BEGIN IMMEDIATE: without them, concurrent
    writers get "database is locked" (measured here with plain sqlite3 defaults)."""
    import _repo_workers

    path = tmp_path / "plain.db"
    db = sqlite3.connect(path)
    db.execute("CREATE TABLE t (v INTEGER)")
    db.commit()
    db.close()
    ctx = _context()
    outs = [tmp_path / f"n{k}.txt" for k in range(4)]
    procs = [ctx.Process(target=_repo_workers.naive_sqlite_writer, args=(str(path), 300, str(o)))
             for o in outs]
    for p in procs:
        p.start()
    for p in procs:
        p.join(timeout=120)
        assert p.exitcode == 0
    errors = sum(int(o.read_text()) for o in outs)
    print(f"plain sqlite3 defaults: {errors} of 1200 transactions failed with \"database is locked\"")
    assert errors > 0, "plain sqlite3 defaults did not fail under contention"
