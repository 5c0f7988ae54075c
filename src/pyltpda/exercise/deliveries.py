"""Two deliveries a day: the quick-look analysis rebuilt on the full telemetry, and what it superseded.

The analysis first runs on the quick stream (decimated, with gaps) and submits its results.  When
the full telemetry arrives, :func:`update` does not run a new analysis: it retrieves the current
results, and rebuilds them from their own histories with every quick-stream input replaced by the
same day's full-delivery object (``lt.rebuild(results, inputs={quick: full})``).  Each rebuilt
result is submitted with ``supersedes=`` the result it replaces, so the repository's lineage
says which results the full data superseded (:func:`superseded`), and
``query(superseded=False)`` finds the current ones.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import pyltpda as lt
from pyltpda._progress import progress as _progress
from pyltpda.errors import RepositoryError
from pyltpda.exercise.analysis import (
    Analysis,
    Telemetry,
    build_experiments,
    find_telemetry,
    result_keywords,
)

__all__ = ["Update", "analysis_of", "superseded", "update"]

#: The names of the submitted results (see :func:`~pyltpda.exercise.analysis.submit_results`).
_PEST_NAMES = {"linear": "sysid linear", "crb": "crb", "mcmc": "sysid mcmc"}


@dataclass
class Update:
    """What :func:`update` did: the new analysis and ``{old uuid: new uuid}`` of the results."""

    analysis: Analysis
    superseded: dict[str, str] = field(default_factory=dict)
    replaced_inputs: dict[str, str] = field(default_factory=dict)  # quick uuid -> full uuid


def _input_map(repo: Any, quick: Sequence[Telemetry], full: Sequence[Telemetry]) -> dict[Any, Any]:
    """{quick-delivery object: the same day's full-delivery object of the same name}."""
    by_day = {(d.kind, d.t0): d for d in full}
    out = {}
    for q in quick:
        f = by_day.get((q.kind, q.t0))
        if f is None:
            raise RepositoryError(f"exercise: the {q.kind} day of {q.t0} has no full delivery yet")
        for name, obj in q.series.items():
            out[obj] = f.series[name]
    return out


def update(repository: Any, exercise: str, *, results_repository: Any = None,
           progress: bool | None = None) -> Update:
    """Rebuild the exercise's current results on the full telemetry; submit them as superseding.

    Parameters
    ----------
    repository : Repository or str
        Where the telemetry (both deliveries) and the results are.
    exercise : str
        The exercise's name.
    results_repository : Repository or str, optional
        Where to submit the rebuilt results (default ``repository``).
    progress : bool, optional
        Progress bar of the rebuild.

    Returns
    -------
    Update
        The analysis of the full data (made by the rebuild) and which results it superseded.

    Raises
    ------
    RepositoryError
        When there are no current results of quick-stream data, or a day's full delivery is
        missing.
    """
    from pyltpda.repository import Repository

    repo = repository if isinstance(repository, Repository) else Repository(repository)
    try:
        recs = repo.query(keywords=result_keywords(exercise), superseded=False, limit=None)
        olds = repo.retrieve_many([r.uuid for r in recs])
        quick = find_telemetry(repo, exercise, delivery="quick")
        full = find_telemetry(repo, exercise, delivery="full")
    finally:
        if repo is not repository:
            repo.close()
    inputs = _input_map(repo, quick, full)
    used = {n.id for o in olds for n in o.history.nodes()}
    inputs = {q: f for q, f in inputs.items() if q.history.node.id in used}
    olds = [o for o in olds if any(q.history.node.id in {n.id for n in o.history.nodes()} for q in inputs)]
    if not olds:
        raise RepositoryError(f"exercise: no current results of exercise={exercise!r} were made from "
                              "its quick delivery")
    with _progress(total=1, desc="exercise: rebuild on the full telemetry", enabled=progress) as bar:
        news = lt.rebuild(olds, inputs=inputs, progress=progress)
        bar.update(1)
    target = results_repository if results_repository is not None else repository
    out_repo = target if isinstance(target, Repository) else Repository(target)
    try:
        out_repo.submit(news, experiment_title=f"LPF operational exercise {exercise}: analysis, full data",
                        experiment_description=(f"The blind analysis of the operational exercise "
                                                f"{exercise!r} on the full telemetry"),
                        analysis_description=("the quick-look results rebuilt from their histories "
                                              "with the full delivery of every day in place of the "
                                              "quick stream (lt.rebuild with new inputs)"),
                        quantity="results", keywords=[*result_keywords(exercise), "full-delivery"],
                        supersedes={n: o.uuid for n, o in zip(news, olds, strict=True)})
    finally:
        if out_repo is not target:
            out_repo.close()
    analysis = analysis_of(exercise, news, full)
    analysis.submitted = {o.name: o.uuid for o in news}
    return Update(analysis=analysis, superseded={o.uuid: n.uuid for o, n in zip(olds, news, strict=True)},
                  replaced_inputs={q.uuid: f.uuid for q, f in inputs.items()})


def analysis_of(exercise: str, results: Sequence[Any], days: Sequence[Telemetry]) -> Analysis:
    """An :class:`Analysis` (for the report) from submitted results, by their names."""
    from pyltpda.exercise.analysis import _commitment, prepare_days

    by = {o.name: o for o in results}
    days = prepare_days(days)
    experiments, noise = build_experiments(days)
    spectra = {k: by[f"psd({k}) noise day"] for k in ("x1", "x12") if f"psd({k}) noise day" in by}
    dg = [by[n] for n in sorted(by) if n.startswith("delta_g ") and n != "delta_g ASD"]
    return Analysis(exercise=exercise, commitment=_commitment(days), days=days, experiments=experiments,
                    noise=noise, linear=by[_PEST_NAMES["linear"]], crb=by[_PEST_NAMES["crb"]],
                    mcmc=by.get(_PEST_NAMES["mcmc"]), spectra=spectra, dg=dg, dg_asd=by["delta_g ASD"])


def superseded(repository: Any, exercise: str) -> dict[str, str]:
    """``{superseded result uuid: the uuid of the result that replaced it}`` of ``exercise``, read
    from the repository's lineage.

    Examples
    --------
    >>> import os, tempfile, pyltpda as lt
    >>> url = "sqlite:///" + os.path.join(tempfile.mkdtemp(), "repository.db")
    >>> lt.Repository.init(url).close()
    >>> superseded(url, "week1")          # nothing analysed yet
    {}
    """
    from pyltpda.repository import Repository

    repo = repository if isinstance(repository, Repository) else Repository(repository)
    try:
        out = {}
        for rec in repo.query(keywords=result_keywords(exercise), superseded=True, limit=None):
            for new in repo.lineage(rec.uuid).superseded_by:
                out[rec.uuid] = new.uuid
        return out
    finally:
        if repo is not repository:
            repo.close()
