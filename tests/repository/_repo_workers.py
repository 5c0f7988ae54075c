"""Child-process bodies of the reliability tests (run through multiprocessing's forkserver)."""

from __future__ import annotations

import os
import traceback
from typing import Any

INFO = {"experiment_title": "stress test", "experiment_description": "concurrent writers",
        "analysis_description": "small objects, many submits"}


def writer(url: str, worker: int, count: int, out_path: str) -> None:
    """Submit ``count`` small objects; write one line ``uuid id`` per submit, or ``ERROR ...``."""
    import pyltpda as lt
    from pyltpda.repository import Repository

    lines = []
    try:
        with Repository(url) as repo:
            for i in range(count):
                if i % 2:  # history shared by every writer: the same node and array rows
                    base = lt.TimeSeries([1.0, 2.0, 3.0], fs=1.0, name="shared base")
                    ts = (base * float(worker * 1000 + i)).set_name(f"w{worker}-{i}")
                else:
                    ts = lt.TimeSeries([float(worker), float(i), 1.0], fs=1.0, name=f"w{worker}-{i}")
                res = repo.submit(ts, **INFO, keywords=[f"worker{worker}"])
                lines.append(f"{res.uuids[0]} {res.ids[0]}")
    except Exception:
        lines.append("ERROR " + traceback.format_exc().replace("\n", " | "))
    with open(out_path, "w") as fh:
        fh.write("\n".join(lines) + "\n")


def doomed(url: str, ack_path: str, seed: int, ready: Any, acked: Any = None) -> None:
    """Submit forever, appending each acknowledged uuid to ``ack_path`` (until killed).

    ``ready`` is set once the repository is open, ``acked`` once the first submit is acknowledged
    (so that the test can kill mid-submit *after* an acknowledgement, whatever the machine's load).
    """
    import numpy as np

    import pyltpda as lt
    from pyltpda.repository import Repository

    rng = np.random.default_rng(seed)
    fd = os.open(ack_path, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
    repo = Repository(url)
    ready.set()
    i = 0
    while True:
        n = int(rng.integers(1, 4))
        objs = [lt.TimeSeries(rng.standard_normal(int(rng.integers(2, 2000))), fs=1.0,
                              name=f"s{seed}-{i}-{k}") for k in range(n)]
        objs.append((objs[0] * 2.0).set_name(f"s{seed}-{i}-derived"))
        res = repo.submit(objs, **INFO)
        os.write(fd, ("".join(f"{u}\n" for u in res.uuids)).encode())
        if i == 0 and acked is not None:
            acked.set()
        i += 1


def naive_sqlite_writer(path: str, count: int, out_path: str) -> None:
    """The control experiment: plain sqlite3 defaults (rollback journal, no busy timeout, deferred
    transactions that read before they write).  Writes the number of "database is locked" errors."""
    import sqlite3

    errors = 0
    db = sqlite3.connect(path, timeout=0, isolation_level=None)
    for i in range(count):
        try:
            db.execute("BEGIN")
            n = db.execute("SELECT count(*) FROM t").fetchone()[0]
            db.execute("INSERT INTO t VALUES (?)", (n + i,))
            db.execute("COMMIT")
        except sqlite3.OperationalError as exc:
            if "locked" not in str(exc) and "busy" not in str(exc):
                raise
            errors += 1
            if db.in_transaction:
                db.execute("ROLLBACK")
    db.close()
    with open(out_path, "w") as fh:
        fh.write(str(errors))
