"""The analysis role: find the telemetry by repository query, identify the system blind, Δg.

Nothing is handed over by the generator but the exercise's name: the analysis queries the
repository for the exercise's telemetry by keyword, brings every series to the model's 10 Hz
grid (:func:`prepare`: gaps filled, the quick stream resampled — both identities on the full
telemetry, so one analysis serves both deliveries), splits the injection days into their
noise-only lead-in and the injection stretch, estimates the noise cross-spectra from the
noise-only day, fits the closed-loop LTP model (linearised fit from the nominal parameters,
then MCMC started there, with the Cramér–Rao bound), pushes the fitted parameters into
``ifo2acc`` to convert the long noise run(s) into Δg, and submits every result with its history
(docs/references.md, *Operational exercises*).
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

import pyltpda as lt
from pyltpda._progress import progress as _progress
from pyltpda.errors import RepositoryError
from pyltpda.exercise.generation import KEYWORD
from pyltpda.exercise.schedule import FIT_PARAMETERS, PRIOR

__all__ = ["BAND", "Analysis", "Telemetry", "analyse", "analysis_model", "analyse_telemetry", "find_telemetry",
           "result_keywords"]

#: The fit band: the sine trains span 0.83 … 53 mHz.
BAND = (5e-4, 0.06)
#: The fitted outputs: x1 as read out, and the first difference of x12 (see :func:`analysis_model`).
OUTPUTS = ("WHITENED.x1", "WHITENED.dx12")
_COMMIT = re.compile(r"sha256:([0-9a-f]{64})")


@dataclass
class Telemetry:
    """One delivered day as the analysis found it (``series``) and as it analyses it
    (``prepared``: see :func:`prepare`; made by :func:`analyse_telemetry`)."""

    kind: str
    t0: str
    series: dict[str, lt.TimeSeries]
    delivery: str = "full"
    prepared: dict[str, lt.TimeSeries] = field(default_factory=dict)

    @property
    def label(self) -> str:
        return f"{self.kind} {self.t0[:10]}"


@dataclass
class Analysis:
    """Everything the analysis produced (all of it submitted to the results repository)."""

    exercise: str
    commitment: str | None
    days: list[Telemetry]
    experiments: list[dict[str, Any]]
    noise: dict[str, lt.TimeSeries]
    linear: lt.Pest
    crb: lt.Pest
    mcmc: lt.Pest | None
    spectra: dict[str, lt.FrequencySeries]
    dg: list[lt.TimeSeries]
    dg_asd: lt.FrequencySeries
    submitted: dict[str, str] = field(default_factory=dict)  # name -> uuid

    @property
    def final(self) -> lt.Pest:
        return self.mcmc if self.mcmc is not None else self.linear


def result_keywords(exercise: str) -> list[str]:
    """The keywords of the analysis results of ``exercise``.

    Examples
    --------
    >>> result_keywords("week1")
    ['pyltpda-exercise', 'exercise-week1', 'result']
    """
    return [KEYWORD, f"exercise-{exercise}", "result"]


def find_telemetry(repo: Any, exercise: str, *, delivery: str | None = None) -> list[Telemetry]:
    """Query the repository for the exercise's telemetry; one :class:`Telemetry` per day.

    Parameters
    ----------
    repo : Repository
        Where the generator delivered.
    exercise : str
        The exercise's name.
    delivery : {"quick", "full"}, optional
        Only that delivery; default: for each day the full delivery if present, else the quick.

    Returns
    -------
    list of Telemetry
        In time order.
    """
    days: dict[tuple[str, str], dict[str, Any]] = {}
    for kind in ("noise", "x1", "x12", "long"):
        recs = repo.query(keywords=[KEYWORD, f"exercise-{exercise}", "telemetry", f"kind-{kind}"],
                          limit=None)
        for rec in recs:
            quick = "(quick delivery" in rec.description
            which = "quick" if quick else "full"
            if delivery is not None and which != delivery:
                continue
            days.setdefault((rec.t0 or "", kind), {}).setdefault(which, []).append(rec)
    if not days:
        raise RepositoryError(f"exercise: the repository holds no telemetry of exercise={exercise!r}")
    out = []
    for (t0, kind), by in sorted(days.items()):
        which = "full" if "full" in by else "quick"
        recs = {r.name: r for r in by[which]}  # later submissions of a name win
        objs = repo.retrieve_many([r.uuid for r in recs.values()])
        series = {}
        for o in objs:
            series["guidance" if o.name.startswith("GUIDANCE.") else o.name] = o
        out.append(Telemetry(kind=kind, t0=t0, series=series, delivery=which))
    return out


def _commitment(days: Sequence[Telemetry]) -> str | None:
    for d in days:
        m = _COMMIT.search(d.series["x1"].description)
        if m:
            return m.group(1)
    return None


#: The injection stretch starts on this grid (s), at least 5 s before the first injected sample.
CUT_GRID = 100.0


def _injection_start(guidance: lt.TimeSeries) -> float:
    """Where the injection stretch starts: before the first injected sample, on a 100 s grid.

    On the grid, so that both deliveries (the quick guidance sampled at 1 Hz, the full at 10 Hz)
    give the same cut: the analysis of the first, rebuilt on the second, equals an analysis of
    the second.  The deterministic response is still zero in the few seconds of noise added.
    """
    nz = np.flatnonzero(guidance.y)
    first = float(guidance.x[nz[0]]) if nz.size else 0.0
    return max(0.0, float(np.floor((first - 5.0) / CUT_GRID) * CUT_GRID))


def prepare(ts: lt.TimeSeries, fs: float = 10.0) -> lt.TimeSeries:
    """A delivered series on the model's grid: gaps filled (``interpmissing``), resampled to ``fs``.

    The quick stream (1 Hz, samples missing) becomes a 10 Hz series; on the full telemetry both
    steps are identities (bit for bit), so the same recorded analysis runs on either delivery.

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> full = lt.TimeSeries(np.sin(np.arange(1000) / 50.0), fs=10)
    >>> prepare(full).y.tobytes() == full.y.tobytes()
    True
    >>> x = np.delete(np.arange(100.0), np.s_[40:50])
    >>> quick = lt.TimeSeries(np.sin(x / 20.0), x=x)
    >>> p = prepare(quick)
    >>> p.fs, len(p)
    (10.0, 1000)
    """
    return ts.interpmissing().resample(fs)


def analysis_model() -> Any:
    """The model the analysis fits: the nominal LTP with x12 passed through a first difference.

    The x12 noise falls as f⁻⁴ (PSD) across the fit band (test-mass force noise seen as
    displacement), so the DFT of a finite record is dominated by leakage from lower frequencies
    and its bins no longer have the variance of the noise spectrum (measured: 4–27 × too much
    at 5–60 mHz) — the Whittle likelihood then understates σ by factors of 2–5.  A first
    difference, applied to x12's data, noise record and model alike, flattens it (PSD f⁻²; the
    same measurement gives 1.0): the identity DFT(Δy) = (1 − e^{−iω}) DFT(y) holds exactly for
    records that start and end at rest, so no information is lost.  x1 (a rising spectrum) is
    fitted as read out.

    Examples
    --------
    >>> m = analysis_model()
    >>> m.input_names[:2], m.output_names[-2:]
    (('GUIDANCE.ifo_x1', 'GUIDANCE.ifo_x12'), ('WHITENED.x1', 'WHITENED.dx12'))
    """
    import pyltpda as lt

    block = lt.SSM(A=[[0.0]], B=[[0.0, 1.0]], C=[[0.0], [-1.0]], D=[[1.0, 0.0], [0.0, 1.0]],
                   timestep=0.1, inputs=[lt.Block("DELAY_IFO", [("x1", "m"), ("x12", "m")])],
                   outputs=[lt.Block("WHITENED", [("x1", "m"), ("dx12", "m")])],
                   states=[lt.Block("WHITENED_STATE", [("x12_prev", "m")])], name="first difference of x12")
    return lt.assemble(lt.ssm_model("LTP"), block, name="LTP with differenced x12")


def _difference(ts: lt.TimeSeries) -> lt.TimeSeries:
    """y[n] − y[n−1] (the first sample keeps y[0]: it lies in the noise-only lead-in)."""
    d1 = lt.MIIR(b=[1.0, -1.0], a=[1.0], fs=float(ts.fs or 10.0), iunits=ts.yunits, ounits=ts.yunits)
    return ts.filter(d1)


def prepare_days(days: Sequence[Telemetry]) -> list[Telemetry]:
    """Each day with its ``prepared`` series (see :func:`prepare`)."""
    return [d if d.prepared else Telemetry(kind=d.kind, t0=d.t0, series=d.series, delivery=d.delivery,
                                           prepared={k: prepare(v) for k, v in d.series.items()})
            for d in days]


def build_experiments(days: Sequence[Telemetry]) -> tuple[list[dict[str, Any]], dict[str, lt.TimeSeries]]:
    """Experiments (injection stretches) and the noise-only series for the likelihood."""
    experiments = []
    noise: dict[str, lt.TimeSeries] = {}
    for d in prepare_days(days):
        if d.kind in ("x1", "x12"):
            s = d.prepared
            start = _injection_start(d.series["guidance"])
            cut = [start, float(s["x1"].nsecs)]
            experiments.append({
                "inputs": {f"GUIDANCE.ifo_{d.kind}": lt.split(s["guidance"], times=cut)[0]},
                "outputs": {OUTPUTS[0]: lt.split(s["x1"], times=cut)[0],
                            OUTPUTS[1]: lt.split(_difference(s["x12"]), times=cut)[0]},
            })
        elif d.kind == "noise" and not noise:
            noise = {OUTPUTS[0]: d.prepared["x1"], OUTPUTS[1]: _difference(d.prepared["x12"])}
    if not experiments or not noise:
        raise RepositoryError("exercise: the analysis needs a noise-only day and at least one "
                              f"injection day; found {[d.kind for d in days]}")
    return experiments, noise


def analyse(repository: Any, exercise: str, *, results_repository: Any = None,
            nsamples: int = 2500, chains: int = 2, seed: int = 1, band: tuple[float, float] = BAND,
            mcmc: bool = True, delivery: str | None = None, submit: bool = True,
            workers: int | None = None, progress: bool | None = None) -> Analysis:
    """Run the analysis role on the exercise's telemetry; submit the results.

    Parameters
    ----------
    repository : Repository or str
        Where to find the telemetry (read only).
    exercise : str
        The exercise's name.
    results_repository : Repository or str, optional
        Where to submit the results (default: ``repository``).  On PostgreSQL this is the
        analyst's writer connection while ``repository`` may be a reader's.
    nsamples, chains, seed : int
        MCMC samples per chain, number of chains, seed.
    band : (float, float)
        Fit band (Hz).
    mcmc : bool
        Run the MCMC after the linearised fit (the final estimates are its mean and σ).
    delivery : {"quick", "full"}, optional
        Analyse only that delivery (default: the best available per day).
    submit : bool
        Submit the results.
    workers : int, optional
        Processes for the MCMC chains.
    progress : bool, optional
        Show progress bars.

    Returns
    -------
    Analysis
    """
    from pyltpda.repository import Repository

    repo = repository if isinstance(repository, Repository) else Repository(repository)
    try:
        days = find_telemetry(repo, exercise, delivery=delivery)
    finally:
        if repo is not repository:
            repo.close()
    out = analyse_telemetry(days, exercise, nsamples=nsamples, chains=chains, seed=seed, band=band,
                            mcmc=mcmc, workers=workers, progress=progress)
    if submit:
        submit_results(out, results_repository if results_repository is not None else repository)
    return out


def analyse_telemetry(days: Sequence[Telemetry], exercise: str, *, nsamples: int = 2500,
                      chains: int = 2, seed: int = 1, band: tuple[float, float] = BAND,
                      mcmc: bool = True, workers: int | None = None, progress: bool | None = None
                      ) -> Analysis:
    """The analysis of telemetry already in hand (see :func:`analyse`); nothing is submitted."""
    days = prepare_days(days)
    experiments, noise = build_experiments(days)
    names = list(FIT_PARAMETERS)
    x0 = [PRIOR[n][0] for n in names]
    model = analysis_model()
    steps = 4 + (1 if mcmc else 0)
    with _progress(total=steps, desc="exercise: analyse", enabled=progress) as bar:
        # seeded (sysid records a seed even when its method draws nothing): the same analysis of
        # the same data records the same history, whoever runs it
        linear = lt.sysid(model, experiments, noise, names, x0, f=band, method="linear", seed=seed)
        bar.update(1)
        # the fits start from the linearised fit as an input (not its numbers copied): rebuilt on
        # another delivery, they follow the new linearised fit
        bound = lt.crb(model, experiments, noise, names, linear, f=band)
        bar.update(1)
        chain = None
        if mcmc:
            chain = lt.mcmc(model, experiments, noise, names, linear, f=band,
                            nsamples=nsamples, chains=chains, seed=seed, workers=workers,
                            progress=progress)
            bar.update(1)
        final = chain if chain is not None else linear
        spectra = {}
        for d in days:
            if d.kind == "noise":
                for ch in ("x1", "x12"):
                    spectra[ch] = d.prepared[ch].psd(navs=10, win="BH92")
                break
        bar.update(1)
        dg = []
        power = []
        for d in days:
            if d.kind == "long":
                p = d.prepared
                _a1, a12 = lt.lpf.ifo2acc(p["x1"], p["x12"], f_sc=p["sc_x"], f_x2=p["tm2_x"], pest=final)
                dg.append(a12)
                power.append(lt.lpf.dg_asd(a12))
        if not dg:
            raise RepositoryError("exercise: no long noise run to convert to Δg")
        asd = power[0] if len(power) == 1 else _combine(power)
        bar.update(1)
    out = Analysis(exercise=exercise, commitment=_commitment(days), days=days,
                   experiments=experiments, noise=noise, linear=linear, crb=bound, mcmc=chain,
                   spectra=spectra, dg=dg, dg_asd=asd)
    return out


def _combine(asds: Sequence[lt.FrequencySeries]) -> lt.FrequencySeries:
    """The root mean square of the long runs' ASDs, by recorded operations (so it rebuilds)."""
    total = asds[0] ** 2
    for a in asds[1:]:
        total = total + a ** 2
    return ((total / float(len(asds))) ** 0.5).set_name("dg_asd(mean of long runs)")


def submit_results(a: Analysis, repository: Any) -> dict[str, str]:
    """Submit the analysis results (Pests, spectra, Δg) with their histories."""
    from pyltpda.repository import Repository

    objs: list[Any] = [a.linear.set_name("sysid linear"), a.crb.set_name("crb"),
                       *([a.mcmc.set_name("sysid mcmc")] if a.mcmc is not None else []),
                       *(s.set_name(f"psd({k}) noise day") for k, s in a.spectra.items()),
                       *(g.set_name(f"delta_g {i + 1}") for i, g in enumerate(a.dg)),
                       a.dg_asd.set_name("delta_g ASD")]
    repo = repository if isinstance(repository, Repository) else Repository(repository)
    try:
        repo.submit(objs, experiment_title=f"LPF operational exercise {a.exercise}: analysis",
                    experiment_description=(f"Blind analysis of the operational exercise "
                                            f"{a.exercise!r}: system identification and Δg"),
                    analysis_description=("linearised fit of the LTP closed loop from the nominal "
                                          "parameters, Cramér–Rao bound, MCMC; noise cross-spectra "
                                          "of the noise-only day; Δg of the long noise run(s) with "
                                          "the fitted parameters"),
                    quantity="results", keywords=result_keywords(a.exercise))
    finally:
        if repo is not repository:
            repo.close()
    a.submitted = {o.name: o.uuid for o in objs}
    a.linear, a.crb = objs[0], objs[1]
    k = 2
    if a.mcmc is not None:
        a.mcmc = objs[2]
        k = 3
    a.spectra = {key: objs[k + i] for i, key in enumerate(a.spectra)}
    k += len(a.spectra)
    a.dg = objs[k:k + len(a.dg)]
    a.dg_asd = objs[-1]
    return a.submitted
