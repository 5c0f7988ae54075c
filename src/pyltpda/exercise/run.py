"""The whole exercise: generate, analyse the quick delivery, rebuild on the full one, verify the
results in a second process, unblind, report."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from pyltpda.errors import ParameterError, RepositoryError
from pyltpda.exercise.analysis import Analysis, analyse, result_keywords
from pyltpda.exercise.generation import KEYWORD
from pyltpda.exercise.report import summary, write_report
from pyltpda.exercise.schedule import Truth, read_truth

__all__ = ["ExerciseResult", "delivery_summary", "rebuild_in_subprocess", "run_exercise", "unblind",
           "verify_results"]


class ExerciseResult:
    """What :func:`run_exercise` returns: the analysis, the truth, the summary, the files."""

    def __init__(self, analysis: Analysis, truth: Truth | None, summary: dict[str, Any],
                 report: Path, repository: str, truth_store: str) -> None:
        self.analysis = analysis
        self.truth = truth
        self.summary = summary
        self.report = report
        self.repository = repository
        self.truth_store = truth_store


def verify_results(repository: Any, exercise: str, *, rtol: float = 1e-9,
                   superseded: bool = False) -> dict[str, Any]:
    """Retrieve the current results of ``exercise`` (with ``superseded``, also those the full
    data replaced) and rebuild them from their histories, in one pass.

    Returns ``{"agree": bool, "objects": [{"name", "uuid", "status"}]}`` (status: the
    reproducibility guarantee that held, or what differs).
    """
    import pyltpda as lt
    from pyltpda.repository import Repository

    repo = repository if isinstance(repository, Repository) else Repository(repository)
    try:
        recs = repo.query(keywords=result_keywords(exercise), limit=None,
                          superseded=None if superseded else False)
        objs = repo.retrieve_many([r.uuid for r in recs])
    finally:
        if repo is not repository:
            repo.close()
    if not objs:
        raise RepositoryError(f"exercise: no submitted results of exercise={exercise!r} to rebuild")
    rows = []
    agree = True
    for o, v in zip(objs, lt.verify(objs, rtol=rtol), strict=True):
        agree = agree and bool(v.within_tolerance)
        rows.append({"name": o.name, "uuid": o.uuid, "status": str(v)})
    return {"agree": agree, "objects": rows}


def rebuild_in_subprocess(repository: str, exercise: str, output: Path) -> dict[str, Any]:
    """Run :func:`verify_results` in a fresh Python process (``pyltpda exercise verify``)."""
    out = output / "rebuild.json"
    cmd = [sys.executable, "-m", "pyltpda.cli.main", "exercise", "verify", "--repository",
           repository, "--exercise", exercise, "--json", str(out)]
    env = dict(os.environ, MPLBACKEND="Agg")
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env, check=False)
    if not out.exists():
        return {"agree": False, "objects": [], "error": (proc.stderr or proc.stdout)[-2000:]}
    result: dict[str, Any] = json.loads(out.read_text())
    return result


def unblind(truth_store: str, analysis: Analysis) -> Truth:
    """Read the sealed truth (checked against the commitment published with the telemetry)."""
    return read_truth(truth_store, analysis.exercise, commitment=analysis.commitment)


def run_exercise(output: str | os.PathLike[str], *, seed: int = 1, days: int = 4,
                 duration: float = 1.0, noise: str = "2016",
                 realistic: bool | Sequence[str] | Mapping[str, float] = False,
                 repository: str | None = None, truth_store: str | None = None,
                 exercise: str | None = None, nsamples: int = 2500, chains: int = 2,
                 mcmc: bool = True, rebuild: bool = True, unblinded: bool = True,
                 deliveries: str = "both", progress: bool | None = None) -> ExerciseResult:
    """Generate and analyse one exercise, rebuild its results in a second process, report.

    With ``deliveries="both"`` (the default) every day is delivered twice, as in the mission:
    the quick stream first — analysed, results submitted — then the full telemetry, on which
    the results are rebuilt from their histories (:func:`~pyltpda.exercise.deliveries.update`)
    and submitted as superseding the quick-look ones.  ``"full"`` delivers only the full
    telemetry.

    Parameters
    ----------
    output : path
        Folder for ``report.html``, ``summary.json``, the SQLite repository (when
        ``repository`` is not given) and the sealed truth (``sealed/truth.db``).
    seed, days, duration, noise, realistic
        The generator's settings (see :func:`~pyltpda.exercise.generation`).
    repository : str, optional
        Repository URL (default ``sqlite:///<output>/repository.db``, created).
    truth_store : str, optional
        Where the truth is sealed (default ``<output>/sealed/truth.db``).
    exercise : str, optional
        The exercise's name.
    nsamples, chains, mcmc
        MCMC settings (see :func:`~pyltpda.exercise.analysis`).
    rebuild : bool
        Rebuild every current result in a second process and report whether they agree.
    unblinded : bool
        Unblind after the analysis (truth and pulls in the report).
    deliveries : {"both", "full"}
        Two deliveries a day, or the full telemetry only.
    progress : bool, optional
        Progress bars.

    Returns
    -------
    ExerciseResult
    """
    from pyltpda.exercise.deliveries import update
    from pyltpda.exercise.generation import deliver, simulate_exercise
    from pyltpda.exercise.schedule import default_schedule, seal_truth
    from pyltpda.repository import Repository

    if deliveries not in ("both", "full"):
        raise ParameterError(f"exercise: {deliveries=} must be 'both' or 'full'")
    out = Path(output)
    out.mkdir(parents=True, exist_ok=True)
    if repository is None:
        db = out / "repository.db"
        if db.exists():
            for p in (db, Path(f"{db}-wal"), Path(f"{db}-shm")):
                p.unlink(missing_ok=True)
        repository = f"sqlite:///{db.resolve()}"
        Repository.init(repository).close()
    store = truth_store or str(out / "sealed" / "truth.db")
    timing: dict[str, float] = {}
    t = time.perf_counter()
    plan = default_schedule(days=days, duration=duration)
    truth, sims = simulate_exercise(seed, plan, exercise=exercise, noise=noise, realistic=realistic,
                                    progress=progress)
    commitment = seal_truth(store, truth)
    name = truth.exercise
    repo = Repository(repository)
    try:
        first = deliver(repo, name, commitment, plan, sims, which="quick" if deliveries == "both" else "full",
                        seed=seed)
        timing["generate_s"] = time.perf_counter() - t
        t = time.perf_counter()
        a = analyse(repo, name, nsamples=nsamples, chains=chains, seed=seed, mcmc=mcmc, progress=progress)
        timing["analyse_s"] = time.perf_counter() - t
        quick = None
        up = None
        if deliveries == "both":
            t = time.perf_counter()
            deliver(repo, name, commitment, plan, sims, which="full", seed=seed)
            quick = a
            up = update(repo, name, progress=progress)
            a = up.analysis
            timing["update_s"] = time.perf_counter() - t
    finally:
        repo.close()
    del first
    rb = None
    if rebuild:
        t = time.perf_counter()
        rb = rebuild_in_subprocess(repository, name, out)
        timing["rebuild_s"] = time.perf_counter() - t
    truth_read = unblind(store, a) if unblinded else None
    note = None
    if truth_read is not None and truth_read.realistic:
        note = (f"Realistic mode: the generator's model had {truth_read.realistic} which the analysis "
                "model lacks; the pulls show the biases this causes.")
    extra: dict[str, Any] = {"keyword": KEYWORD}
    if quick is not None and up is not None:
        extra["deliveries"] = delivery_summary(quick, truth_read, up.superseded, up.replaced_inputs)
    summ = summary(a, truth_read, rebuild=rb, timing=timing, extra=extra)
    report = write_report(out, a, truth_read, summ, bias_note=note)
    return ExerciseResult(a, truth_read, summ, report, repository, store)


def delivery_summary(quick: Analysis, truth: Truth | None, superseded: Mapping[str, str],
                     replaced: Mapping[str, str]) -> dict[str, Any]:
    """The quick-look estimates (with pulls after unblinding) and what the full data superseded."""
    p = quick.final
    rows: dict[str, Any] = {}
    for i, n in enumerate(p.names):
        est, sig = float(p.values[i]), float(p.std[i]) if p.std is not None else float("nan")
        rows[n] = {"estimate": est, "sigma": sig,
                   "pull": None if truth is None else (est - float(truth.parameters[n])) / sig}
    return {"quick": {"method": p.method, "parameters": rows,
                      "days": [{"kind": d.kind, "t0": d.t0, "delivery": d.delivery} for d in quick.days]},
            "superseded": dict(superseded), "replaced_inputs": len(replaced)}
