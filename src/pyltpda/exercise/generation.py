"""The generator's role: simulate the mission days with the secret truth and deliver telemetry.

Each day is simulated with the discrete 10 Hz LPF model (``lt.ssm_model("LPF")``, its noise
configuration) at the sealed true parameters, after a warm-up stretch that brings the loop into
its stationary noise state (dropped).  The delivered telemetry is what a ground segment would
deliver: the two interferometer readouts, the two commanded forces and, on injection days, the
injected guidance signal — as plain series with LTPDA-style metadata (title, description,
keywords, t0, duration), **without the simulation's history** (which names the true parameters:
delivering it would unblind the analysis).  The generator keeps everything it needs to redo the
simulation: the seed.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from astropy.time import Time, TimeDelta

import pyltpda as lt
from pyltpda._progress import progress as _progress
from pyltpda.errors import ParameterError
from pyltpda.exercise.schedule import (
    MISSION_START,
    REALISTIC,
    Day,
    Truth,
    default_schedule,
    draw_truth,
    seal_truth,
)

__all__ = ["FS", "KEYWORD", "NOISE_INPUTS", "Delivery", "GenerationResult", "delivery_keywords",
           "generate", "simulate_day", "simulate_exercise"]

FS = 10.0
KEYWORD = "pyltpda-exercise"
NOISE_INPUTS = dict.fromkeys(("DIST_IFO_READOUT_NOISE", "DIST_TM_NOISE", "DIST_FEEPS_NOISE",
                              "DIST_CAPACT_NOISE"), 1.0)
#: Telemetry channel -> model output port.
CHANNELS = {"x1": "DELAY_IFO.x1", "x12": "DELAY_IFO.x12", "sc_x": "DFACS.sc_x", "tm2_x": "DFACS.tm2_x"}
_FORCE_NOISE = ("DIST_TM.tm1_x", "DIST_TM.tm2_x", "DIST_CAPACT.tm2_x")
#: Seconds simulated (and dropped) before each day so the loop's noise state is stationary:
#: the slowest closed-loop modes decay in ~1400 s.
WARMUP = 6000.0


@dataclass(frozen=True)
class Delivery:
    """One day's delivered telemetry (what the repository received)."""

    day: Day
    uuids: dict[str, str]
    collection_id: int
    t0: str
    nsecs: float


@dataclass
class GenerationResult:
    """What the generator did: the exercise name, the commitment, the deliveries."""

    exercise: str
    seed: int
    commitment: str
    deliveries: list[Delivery] = field(default_factory=list)
    truth: Truth | None = None  # kept by the generator only; never delivered


def delivery_keywords(exercise: str, day: Day, what: str = "telemetry") -> list[str]:
    """The keywords that let the analysis find a day's telemetry by repository query.

    Examples
    --------
    >>> from pyltpda.exercise.schedule import Day
    >>> delivery_keywords("week1", Day(2, "x1"))
    ['pyltpda-exercise', 'exercise-week1', 'telemetry', 'day2', 'kind-x1']
    """
    return [KEYWORD, f"exercise-{exercise}", what, day.label, f"kind-{day.kind}"]


def _day_t0(day: Day) -> Time:
    return Time(MISSION_START, scale="utc") + TimeDelta((day.index - 1) * 86400.0, format="sec")


def simulate_day(model: Any, day: Day, seed: int, *, force_noise: bool = False) -> dict[str, lt.TimeSeries]:
    """Simulate one day with ``model`` (an LPF ssm); the warm-up is cut off.

    Returns the telemetry ``{"x1", "x12", "sc_x", "tm2_x"[, "guidance"]}`` as plain series
    (no simulation history) and, with ``force_noise``, ``"dg_true"``: the injected
    differential force noise per unit mass f2/m2 − f1/m1 (m s⁻²).
    """
    t0 = _day_t0(day)
    start = t0 - TimeDelta(WARMUP, format="sec")
    outputs = list(CHANNELS.values()) + (list(_FORCE_NOISE) if force_noise else [])
    inj = None
    if day.kind in ("x1", "x12"):
        inj = lt.lpf.injection(day.kind, fs=FS, gaps=day.gaps, pre=day.pre + WARMUP, post=day.post,
                               t0=start.isot)
        sim = model.simulate({f"GUIDANCE.ifo_{day.kind}": inj}, noise=NOISE_INPUTS, seed=seed,
                             outputs=outputs)
    else:
        sim = model.simulate(noise=NOISE_INPUTS, nsecs=WARMUP + day.nsecs, seed=seed, t0=start.isot,
                             outputs=outputs)
    nw = round(WARMUP * FS)
    units = {"x1": "m", "x12": "m", "sc_x": "N", "tm2_x": "N"}
    desc = {"x1": "interferometer x1 (TM1 - SC), DELAY_IFO.x1",
            "x12": "interferometer x12 (TM2 - TM1), DELAY_IFO.x12",
            "sc_x": "force commanded to the thrusters along x, DFACS.sc_x",
            "tm2_x": "force commanded to TM2 along x, DFACS.tm2_x"}
    out: dict[str, lt.TimeSeries] = {}
    for name, port in CHANNELS.items():
        y = np.ascontiguousarray(sim[port].y[nw:])
        out[name] = lt.TimeSeries(y, fs=FS, t0=t0.isot, yunits=units[name], name=name,
                                  description=f"{day.title}: {desc[name]}")
    if inj is not None:
        out["guidance"] = lt.TimeSeries(np.ascontiguousarray(inj.y[nw:]), fs=FS, t0=t0.isot,
                                        yunits="m", name=f"GUIDANCE.ifo_{day.kind}",
                                        description=f"{day.title}: injected guidance signal "
                                                    f"(reconstructed sine train) on GUIDANCE.ifo_{day.kind}")
    if force_noise:
        m1 = float(lt.lpf.parameters()["EOM_TM1_M"].value)
        m2 = float(lt.lpf.parameters()["EOM_TM2_M"].value)
        dg = ((sim["DIST_TM.tm2_x"].y[nw:] + sim["DIST_CAPACT.tm2_x"].y[nw:]) / m2
              - sim["DIST_TM.tm1_x"].y[nw:] / m1)
        out["dg_true"] = lt.TimeSeries(np.ascontiguousarray(dg), fs=FS, t0=t0.isot, yunits="m s^-2",
                                       name="dg_true")
    return out


def _day_seeds(seed: int, n: int) -> list[int]:
    ss = np.random.SeedSequence([int(seed), 0x5EED])
    return [int(c.generate_state(1)[0]) for c in ss.spawn(n)]


def simulate_exercise(seed: int, plan: Sequence[Day], *, exercise: str | None = None,
                      noise: str = "2016", realistic: bool = False, progress: bool | None = None
                      ) -> tuple[Truth, list[dict[str, lt.TimeSeries]]]:
    """Draw the truth and simulate every day of ``plan`` (nothing stored): (truth, telemetry)."""
    if noise not in lt.lpf.NOISE_CONFIGURATIONS:
        raise ParameterError(f"exercise: {noise=} must be one of {sorted(lt.lpf.NOISE_CONFIGURATIONS)}")
    name = exercise or f"seed{int(seed)}"
    params = draw_truth(seed)
    extra = dict(REALISTIC) if realistic else {}
    model = lt.ssm_model("LPF", version=noise, **params, **extra)
    seeds = _day_seeds(seed, len(plan))
    sims: list[dict[str, lt.TimeSeries]] = []
    dg_f: np.ndarray | None = None
    dg_p: list[np.ndarray] = []
    with _progress(total=len(plan), desc="exercise: simulate", enabled=progress) as bar:
        for day, s in zip(plan, seeds, strict=True):
            sim = simulate_day(model, day, s, force_noise=day.kind == "long")
            if day.kind == "long":
                asd = lt.lpf.dg_asd(sim.pop("dg_true"))
                dg_f = asd.f
                dg_p.append(np.asarray(asd.y) ** 2)
            sims.append(sim)
            bar.update(1)
    truth = Truth(exercise=name, seed=int(seed), parameters=params, realistic=extra, noise=noise,
                  dg_f=[float(v) for v in (dg_f if dg_f is not None else [])],
                  dg_asd=[float(v) for v in np.sqrt(np.mean(dg_p, axis=0))] if dg_p else [])
    return truth, sims


def generate(repository: Any, truth_store: str | os.PathLike[str], *, seed: int = 1,
             exercise: str | None = None, days: int = 4, duration: float = 1.0,
             schedule: Sequence[Day] | None = None, noise: str = "2016", realistic: bool = False,
             progress: bool | None = None) -> GenerationResult:
    """Run the generator: draw and seal the truth, simulate every day, deliver the telemetry.

    Parameters
    ----------
    repository : Repository or str
        Where the telemetry is delivered (an open :class:`~pyltpda.Repository` or its URL).
    truth_store : str or path
        Where the truth is sealed: a separate SQLite file, or a PostgreSQL URL (see
        :func:`~pyltpda.exercise.schedule.seal_truth`).
    seed : int
        Seeds the truth and every day's noise.
    exercise : str, optional
        The exercise's name (default ``"seed<seed>"``); the analysis finds its data by it.
    days, duration : int, float
        Length of the schedule (see :func:`~pyltpda.exercise.schedule.default_schedule`).
    schedule : sequence of Day, optional
        An explicit schedule instead.
    noise : {"2016", "2018"}
        The LPF noise configuration.
    realistic : bool
        Add the model mismatch of :data:`~pyltpda.exercise.schedule.REALISTIC`.
    progress : bool, optional
        Show a progress bar (default: when on a terminal).

    Returns
    -------
    GenerationResult
    """
    from pyltpda.repository import Repository

    plan = list(schedule) if schedule is not None else default_schedule(days=days, duration=duration)
    truth, sims = simulate_exercise(seed, plan, exercise=exercise, noise=noise, realistic=realistic,
                                    progress=progress)
    name = truth.exercise
    repo = repository if isinstance(repository, Repository) else Repository(repository)
    commitment = seal_truth(truth_store, truth)
    result = GenerationResult(exercise=name, seed=int(seed), commitment=commitment, truth=truth)
    try:
        for day, sim in zip(plan, sims, strict=True):
            # the published commitment rides in every delivered object's description
            objs = [lt.TimeSeries(o.y, fs=o.fs, t0=o.t0, yunits=o.yunits, name=o.name,
                                  description=f"{o.description} [sealed truth sha256:{commitment}]")
                    for o in sim.values()]
            first = objs[0]
            res = repo.submit(
                objs,
                experiment_title=f"LPF operational exercise {name}: {day.title}",
                experiment_description=(
                    f"Simulated LISA Pathfinder telemetry of the operational exercise {name!r}, "
                    f"{day.title.lower()} (schedule kind {day.kind!r}); 10 Hz; the parameters are "
                    f"sealed (truth commitment sha256:{commitment})."),
                analysis_description=("delivered by the data-generation team: interferometer "
                                      "readouts, commanded forces" +
                                      (", injected guidance" if "guidance" in sim else "")),
                quantity="telemetry",
                keywords=delivery_keywords(name, day),
            )
            result.deliveries.append(Delivery(day=day, uuids={k: o.uuid for k, o in zip(sim, objs, strict=True)},
                                              collection_id=res.collection_id, t0=first.t0.isot,
                                              nsecs=float(first.nsecs)))
    finally:
        if repo is not repository:
            repo.close()
    return result
