"""Monte-Carlo studies of the exercise on Dask: independent realisations, pulls, σ/CRB.

Each task is one realisation — draw a truth, simulate the schedule, analyse it (nothing goes
through a repository: the study is about the estimators) — a plain function of its seed
(:func:`realisation`), so the same code runs on a :class:`dask.distributed.LocalCluster` on this
machine or on a site's cluster given by its scheduler address.  Results are gathered as they
finish; a failing realisation is retried (``retries``) and, if it keeps failing, reported — never
fatal to the study.  ``pip install "pyltpda[exercise]"`` installs Dask.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pyltpda._progress import progress as _progress
from pyltpda.errors import ParameterError

__all__ = ["MonteCarloResult", "montecarlo", "realisation"]


def realisation(seed: int, *, duration: float = 0.5, mcmc_samples: int = 0, noise: str = "2016",
                fail_marker: str | None = None) -> dict[str, Any]:
    """One realisation of the exercise: its truth, estimates, σ, CRB and pulls.

    Parameters
    ----------
    seed : int
        The realisation's seed (truth and noise).
    duration : float
        Schedule scale (see :func:`~pyltpda.exercise.schedule.default_schedule`).
    mcmc_samples : int
        MCMC samples (one chain) after the linearised fit; 0 reports the linearised fit.
    noise : str
        LPF noise configuration.
    fail_marker : str, optional
        Testing aid: if this file does not exist yet, create it and fail (a transient failure).

    Returns
    -------
    dict
        ``seed``, ``names``, ``true``, ``estimate``, ``sigma``, ``crb``, ``pull``,
        ``sigma_over_crb``, ``method``, ``seconds``.
    """
    from threadpoolctl import threadpool_limits

    from pyltpda.exercise.analysis import Telemetry, analyse_telemetry
    from pyltpda.exercise.generation import simulate_exercise
    from pyltpda.exercise.schedule import default_schedule

    if fail_marker is not None and not os.path.exists(fail_marker):
        Path(fail_marker).write_text("failed once")
        raise RuntimeError(f"realisation {seed}: transient failure (testing aid)")
    t = time.perf_counter()
    with threadpool_limits(1):
        plan = default_schedule(duration=duration)
        truth, sims = simulate_exercise(int(seed), plan, noise=noise, progress=False)
        days = [Telemetry(kind=d.kind, t0=str(d.index), series=s) for d, s in zip(plan, sims, strict=True)]
        a = analyse_telemetry(days, truth.exercise, mcmc=mcmc_samples > 0, nsamples=max(mcmc_samples, 1),
                              chains=1, seed=int(seed), workers=1, progress=False)
    p = a.final
    true = np.array([truth.parameters[n] for n in p.names])
    assert p.std is not None and a.crb.std is not None
    return {"seed": int(seed), "names": list(p.names), "true": true.tolist(),
            "estimate": p.values.tolist(), "sigma": p.std.tolist(), "crb": a.crb.std.tolist(),
            "pull": ((p.values - true) / p.std).tolist(),
            "sigma_over_crb": (p.std / a.crb.std).tolist(), "method": p.method,
            "seconds": time.perf_counter() - t}


@dataclass
class MonteCarloResult:
    """The realisations that finished, the ones that failed, and the pull statistics."""

    results: list[dict[str, Any]]
    failures: list[dict[str, Any]] = field(default_factory=list)
    wall_seconds: float = 0.0
    workers: int | None = None
    scheduler: str | None = None

    @property
    def names(self) -> list[str]:
        return list(self.results[0]["names"]) if self.results else []

    def pulls(self) -> np.ndarray:
        """Shape (realisations, parameters), in seed order."""
        rows = sorted(self.results, key=lambda r: r["seed"])
        return np.array([r["pull"] for r in rows])

    def summary(self) -> dict[str, Any]:
        """Per parameter: mean and standard deviation of the pulls, mean σ/CRB.

        Examples
        --------
        >>> rows = [{"seed": k, "names": ["a"], "pull": [z], "sigma_over_crb": [1.0]}
        ...         for k, z in enumerate([-1.0, 0.0, 1.0])]
        >>> s = MonteCarloResult(results=rows).summary()
        >>> s["realisations"], s["parameters"]["a"]["pull_mean"], s["parameters"]["a"]["pull_std"]
        (3, 0.0, 1.0)
        """
        out: dict[str, Any] = {"realisations": len(self.results), "failed": self.failures,
                               "wall_seconds": round(self.wall_seconds, 2), "workers": self.workers,
                               "scheduler": self.scheduler, "parameters": {}}
        if not self.results:
            return out
        z = self.pulls()
        r = np.array([x["sigma_over_crb"] for x in sorted(self.results, key=lambda r: r["seed"])])
        for i, n in enumerate(self.names):
            out["parameters"][n] = {"pull_mean": float(z[:, i].mean()),
                                    "pull_std": float(z[:, i].std(ddof=1)) if len(z) > 1 else None,
                                    "sigma_over_crb": float(r[:, i].mean())}
        return out

    def plot(self) -> Any:
        """Pull histograms against N(0, 1), one panel per parameter."""
        from matplotlib.figure import Figure

        z = self.pulls()
        fig = Figure(figsize=(3.2 * max(1, z.shape[1]), 3))
        axes = fig.subplots(1, z.shape[1], squeeze=False)[0]
        x = np.linspace(-4, 4, 200)
        for i, ax in enumerate(axes):
            ax.hist(z[:, i], bins=np.linspace(-4, 4, 17), density=True, alpha=0.6)
            ax.plot(x, np.exp(-x * x / 2) / np.sqrt(2 * np.pi), "k-", lw=1)
            ax.set_title(f"{self.names[i]}\nmean {z[:, i].mean():+.2f}, sd {z[:, i].std(ddof=1):.2f}",
                         fontsize=8)
            ax.set_xlabel("pull")
        fig.tight_layout()
        return fig


def montecarlo(realisations: int, *, seed: int = 1000, workers: int = 2, scheduler: str | None = None,
               duration: float = 0.5, mcmc_samples: int = 0, noise: str = "2016", retries: int = 2,
               output: str | os.PathLike[str] | None = None, progress: bool | None = None,
               seeds: Sequence[int] | None = None,
               options: Mapping[int, Mapping[str, Any]] | None = None) -> MonteCarloResult:
    """Repeat generate + analyse with independent seeds on a Dask cluster.

    Parameters
    ----------
    realisations : int
        Number of realisations (seeds ``seed``, ``seed + 1``, …).
    seed : int
        The first seed.
    workers : int
        Worker processes of the LocalCluster started when no ``scheduler`` is given.
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:port``): use its workers.
    duration, mcmc_samples, noise
        Passed to :func:`realisation`.
    retries : int
        How often a failing realisation is retried before it is reported as failed.
    output : path, optional
        Write ``montecarlo.json`` and ``montecarlo_pulls.png`` there.
    progress : bool, optional
        Progress bar of the finished realisations.
    seeds : sequence of int, optional
        Explicit seeds instead of ``seed + k``.
    options : mapping, optional
        Extra :func:`realisation` keywords per seed (testing aid).

    Returns
    -------
    MonteCarloResult
    """
    try:
        from dask.distributed import Client, LocalCluster, as_completed
    except ImportError as exc:  # pragma: no cover - depends on the installation
        raise ImportError('exercise montecarlo needs Dask: pip install "pyltpda[exercise]"') from exc
    if seeds is None:
        if int(realisations) != realisations or realisations < 1:
            raise ParameterError(f"montecarlo: {realisations=} must be a positive integer")
        seeds = [int(seed) + k for k in range(int(realisations))]
    cluster = None
    t = time.perf_counter()
    if scheduler:
        client = Client(scheduler)
    else:
        if int(workers) != workers or workers < 1:
            raise ParameterError(f"montecarlo: {workers=} must be a positive integer")
        cluster = LocalCluster(n_workers=int(workers), threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    results: list[dict[str, Any]] = []
    failures: list[dict[str, Any]] = []
    try:
        futures = []
        seed_of: dict[Any, int] = {}
        for s in seeds:
            kw = {"duration": duration, "mcmc_samples": mcmc_samples, "noise": noise,
                  **dict((options or {}).get(s, {}))}
            fut = client.submit(realisation, s, retries=int(retries), pure=False,
                                key=f"exercise-realisation-{s}-{time.time_ns()}", **kw)
            futures.append(fut)
            seed_of[fut.key] = s
        with _progress(total=len(futures), desc="montecarlo", enabled=progress) as bar:
            for fut in as_completed(futures):
                s = seed_of[fut.key]
                try:
                    results.append(fut.result())
                except Exception as exc:  # a failed realisation is reported, not fatal
                    failures.append({"seed": s, "error": f"{type(exc).__name__}: {exc}"})
                bar.update(1)
    finally:
        nworkers = len(client.scheduler_info().get("workers", {}))
        client.close()
        if cluster is not None:
            cluster.close()
    res = MonteCarloResult(results=results, failures=failures, wall_seconds=time.perf_counter() - t,
                           workers=nworkers, scheduler=scheduler)
    if output is not None:
        out = Path(output)
        out.mkdir(parents=True, exist_ok=True)
        (out / "montecarlo.json").write_text(json.dumps({"summary": res.summary(), "results": results},
                                                        indent=2))
        if results:
            res.plot().savefig(out / "montecarlo_pulls.png")
    return res

