"""The whole exercise: generate, analyse, rebuild in a second process, unblind, report."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from pyltpda.errors import RepositoryError
from pyltpda.exercise.analysis import Analysis, analyse, result_keywords
from pyltpda.exercise.generation import KEYWORD, generate
from pyltpda.exercise.report import summary, write_report
from pyltpda.exercise.schedule import Truth, read_truth

__all__ = ["ExerciseResult", "rebuild_in_subprocess", "run_exercise", "unblind", "verify_results"]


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


def verify_results(repository: Any, exercise: str, *, rtol: float = 1e-9) -> dict[str, Any]:
    """Retrieve every submitted result of ``exercise`` and rebuild it from its history.

    Returns ``{"agree": bool, "objects": [{"name", "uuid", "status"}]}`` (status: the
    reproducibility guarantee that held, or what differs).
    """
    import pyltpda as lt
    from pyltpda.repository import Repository

    repo = repository if isinstance(repository, Repository) else Repository(repository)
    try:
        recs = repo.query(keywords=result_keywords(exercise), limit=None)
        objs = repo.retrieve_many([r.uuid for r in recs])
    finally:
        if repo is not repository:
            repo.close()
    if not objs:
        raise RepositoryError(f"exercise: no submitted results of exercise={exercise!r} to rebuild")
    rows = []
    agree = True
    for o in objs:
        v = lt.verify(o, rtol=rtol)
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
                 duration: float = 1.0, noise: str = "2016", realistic: bool = False,
                 repository: str | None = None, truth_store: str | None = None,
                 exercise: str | None = None, nsamples: int = 2500, chains: int = 2,
                 mcmc: bool = True, rebuild: bool = True, unblinded: bool = True,
                 progress: bool | None = None) -> ExerciseResult:
    """Generate and analyse one exercise, rebuild its results in a second process, report.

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
        Rebuild every result in a second process and report whether they agree.
    unblinded : bool
        Unblind after the analysis (truth and pulls in the report).
    progress : bool, optional
        Progress bars.

    Returns
    -------
    ExerciseResult
    """
    from pyltpda.repository import Repository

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
    gen = generate(repository, store, seed=seed, exercise=exercise, days=days, duration=duration,
                   noise=noise, realistic=realistic, progress=progress)
    timing["generate_s"] = time.perf_counter() - t
    t = time.perf_counter()
    a = analyse(repository, gen.exercise, nsamples=nsamples, chains=chains, seed=seed, mcmc=mcmc,
                progress=progress)
    timing["analyse_s"] = time.perf_counter() - t
    rb = None
    if rebuild:
        t = time.perf_counter()
        rb = rebuild_in_subprocess(repository, gen.exercise, out)
        timing["rebuild_s"] = time.perf_counter() - t
    truth = unblind(store, a) if unblinded else None
    note = None
    if truth is not None and truth.realistic:
        note = (f"Realistic mode: the generator's model had {truth.realistic} which the analysis "
                "model lacks; the pulls show the biases this causes.")
    summ = summary(a, truth, rebuild=rb, timing=timing, extra={"keyword": KEYWORD})
    report = write_report(out, a, truth, summ, bias_note=note)
    return ExerciseResult(a, truth, summ, report, repository, store)
