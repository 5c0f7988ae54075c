"""Repository benchmarks (issue 7), ratios against baselines measured in the same run.

- submit + retrieve of 1e3 objects of 1e4 samples on SQLite, one submit and one retrieve per object,
  vs save + load of the same objects, one native file each (goal <= 3)
- retrieve of a 1e8-sample object: peak memory increase / data size, in a child process (goal < 2.5)
"""

from __future__ import annotations

import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _util import report

import pyltpda as lt
from pyltpda.repository import Repository

INFO = {"experiment_title": "benchmark", "experiment_description": "repository benchmark",
        "analysis_description": "submit and retrieve timing"}


def _objects(n: int, size: int) -> list[lt.TimeSeries]:
    rng = np.random.default_rng(7)
    return [lt.TimeSeries(rng.standard_normal(size), fs=10.0, yunits="m", name=f"o{i}",
                          t0="2016-03-01T00:00:00") for i in range(n)]


def _files(objs: list[lt.TimeSeries], work: Path) -> None:
    d = work / f"files{time.perf_counter_ns()}"
    d.mkdir()
    paths = [d / f"{i}.lt" for i in range(len(objs))]
    for o, p in zip(objs, paths, strict=True):
        o.save(p)
    for o, p in zip(objs, paths, strict=True):
        if lt.load(p).uuid != o.uuid:
            raise AssertionError("file round trip")
    shutil.rmtree(d)


def _repo(objs: list[lt.TimeSeries], work: Path) -> None:
    url = f"sqlite:///{work / f'r{time.perf_counter_ns()}.db'}"
    with Repository.init(url) as repo:
        for o in objs:
            repo.submit(o, **INFO)
        for o in objs:
            if repo.retrieve(o.uuid).uuid != o.uuid:
                raise AssertionError("repository round trip")


def throughput() -> None:
    objs = _objects(1000, 10_000)
    times: dict[str, list[float]] = {"files": [], "repo": []}
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        for _ in range(3):
            for name, func in (("files", _files), ("repo", _repo)):
                t = time.perf_counter()
                func(objs, work)
                times[name].append(time.perf_counter() - t)
    med = {k: statistics.median(v) for k, v in times.items()}
    report("submit+retrieve 1e3 x 1e4 samples, SQLite (repository/save+load)", med["repo"] / med["files"],
           "<= 3", f"save+load {med['files']:.2f} s, repository {med['repo']:.2f} s, 3 repeats")


_CHILD = r"""
import sys, resource, numpy as np

def reset_peak():
    # Linux: writing 5 to clear_refs resets the peak RSS, so transients before the measured step
    # (generating the data) do not count; elsewhere the measurement is conservative.
    try:
        with open("/proc/self/clear_refs", "w") as fh:
            fh.write("5")
    except OSError:
        pass

def peak_rss():
    try:
        for line in open("/proc/self/status"):
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) * 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
mode, url, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
import pyltpda as lt
from pyltpda.repository import Repository
if mode == "submit":
    ts = lt.TimeSeries.randn(fs=10.0, nsecs=n / 10.0, seed=3, yunits="m", name="big")
    import psutil
    with Repository.init(url) as repo:
        reset_peak()
        before = psutil.Process().memory_info().rss
        repo.submit(ts, experiment_title="benchmark", experiment_description="one large object",
                    analysis_description="peak memory of retrieve")
        peak = peak_rss()
    print(peak - before, ts.y.nbytes)
else:
    with Repository(url) as repo:
        rec = repo.query(name="big")[0]
        import psutil
        reset_peak()
        before = psutil.Process().memory_info().rss
        obj = repo.retrieve(rec.uuid)
        peak = peak_rss()
        assert obj.y.size == n and obj.y.dtype == np.float64
        print(peak - before, obj.y.nbytes)
"""


def peak_memory() -> None:
    n = 10**8
    with tempfile.TemporaryDirectory() as tmp:
        url = f"sqlite:///{Path(tmp) / 'big.db'}"
        sub = subprocess.run([sys.executable, "-c", _CHILD, "submit", url, str(n)], check=True,
                             capture_output=True, text=True)
        t = time.perf_counter()
        out = subprocess.run([sys.executable, "-c", _CHILD, "retrieve", url, str(n)], check=True,
                             capture_output=True, text=True)
        elapsed = time.perf_counter() - t
    sub_grown = int(sub.stdout.split()[-2])
    print(f"(info) submit of the same object: peak memory increase {sub_grown / 2**20:.0f} MiB "
          "beyond the object itself", flush=True)
    grown, size = (int(v) for v in out.stdout.split()[-2:])
    report("retrieve 1e8 samples: peak memory increase / data size", grown / size, "< 2.5",
           f"{size / 2**20:.0f} MiB object, {grown / 2**20:.0f} MiB peak increase, {elapsed:.1f} s")


if __name__ == "__main__":
    throughput()
    peak_memory()
