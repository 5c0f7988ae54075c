"""Monte-Carlo on Dask: against a separately started ``dask scheduler`` + ``dask worker`` (processes
started here), with a transient failure that is retried and a permanent one that is reported."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("dask.distributed")

from pyltpda.exercise.montecarlo import MonteCarloResult, montecarlo

DASK = Path(sys.executable).with_name("dask")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture
def dask_cluster(tmp_path):
    """A scheduler and one worker process (one thread), as a site would run them."""
    port = _free_port()
    addr = f"tcp://127.0.0.1:{port}"
    env = dict(os.environ, MPLBACKEND="Agg")
    logs = [open(tmp_path / n, "w") for n in ("scheduler.log", "worker.log")]  # noqa: SIM115
    sched = subprocess.Popen([str(DASK), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                              "--no-dashboard"], stdout=logs[0], stderr=subprocess.STDOUT, env=env)
    worker = subprocess.Popen([str(DASK), "worker", addr, "--nworkers", "1", "--nthreads", "1",
                               "--no-dashboard", "--local-directory", str(tmp_path / "w")],
                              stdout=logs[1], stderr=subprocess.STDOUT, env=env)
    try:
        from dask.distributed import Client

        deadline = time.monotonic() + 120
        while True:  # wait until the worker has registered (not a timing assertion: a readiness wait)
            try:
                with Client(addr, timeout=5) as c:
                    if c.scheduler_info()["workers"]:
                        break
            except OSError:
                pass
            if time.monotonic() > deadline:
                pytest.fail("the dask scheduler/worker did not come up: "
                            + (tmp_path / "scheduler.log").read_text()[-2000:])
            time.sleep(0.5)
        yield addr
    finally:
        for p in (worker, sched):
            p.terminate()
        for p in (worker, sched):
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()
        for f in logs:
            f.close()


def test_montecarlo_on_a_separate_scheduler(dask_cluster, tmp_path):
    """One realisation fails once (retried, then fine), one always fails (reported, not fatal)."""
    marker = tmp_path / "failed-once"
    res = montecarlo(0, seeds=[11, 12], scheduler=dask_cluster, duration=0.5, retries=2,
                     output=tmp_path / "mc", progress=False,
                     options={11: {"fail_marker": str(marker)}, 12: {"noise": "no-such-noise"}})
    assert marker.exists()                    # the first attempt of seed 11 did fail
    assert [r["seed"] for r in res.results] == [11]
    assert [f["seed"] for f in res.failures] == [12]
    assert "no-such-noise" in res.failures[0]["error"]
    r = res.results[0]
    assert r["names"] == ["FEEPS_XX", "CAPACT_TM2_XX", "IFO_X12X1", "EOM_TM1_STIFF_XX", "EOM_TM2_STIFF_XX"]
    # a linearised-fit realisation: pulls are N(0, 1); |z| < 4 for five of them fails w.p. 3e-4
    assert np.all(np.abs(r["pull"]) < 4), r["pull"]
    assert res.scheduler == dask_cluster and res.workers == 1
    s = res.summary()
    assert s["realisations"] == 1 and s["failed"][0]["seed"] == 12
    assert (tmp_path / "mc" / "montecarlo.json").exists()
    assert (tmp_path / "mc" / "montecarlo_pulls.png").exists()


def test_pull_statistics_of_given_results():
    """The summary's statistics are those of the realisations' pulls (numbers made up here)."""
    rng = np.random.default_rng(3)
    z = rng.normal(size=(40, 2))
    rows = [{"seed": k, "names": ["a", "b"], "pull": z[k].tolist(), "sigma_over_crb": [1.0, 1.1]}
            for k in range(40)]
    s = MonteCarloResult(results=rows[::-1]).summary()
    assert s["parameters"]["a"]["pull_mean"] == pytest.approx(z[:, 0].mean())
    assert s["parameters"]["b"]["pull_std"] == pytest.approx(z[:, 1].std(ddof=1))
    assert s["parameters"]["b"]["sigma_over_crb"] == pytest.approx(1.1)
    fig = MonteCarloResult(results=rows).plot()
    assert len(fig.axes) == 2
