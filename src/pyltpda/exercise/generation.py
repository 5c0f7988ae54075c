"""The generator's role: simulate the mission days with the secret truth and deliver telemetry.

Each day is simulated with the discrete 10 Hz LPF model (``lt.ssm_model("LPF")``, its noise
configuration) at the sealed true parameters, after a warm-up stretch that brings the loop into
its stationary noise state (dropped).  The delivered telemetry is what a ground segment would
deliver: the two interferometer readouts, the two commanded forces and, on injection days, the
injected guidance signal — as plain series with LTPDA-style metadata (title, description,
keywords, t0, duration), **without the simulation's history** (which names the true parameters:
delivering it would unblind the analysis).  The generator keeps everything it needs to redo the
simulation: the seed.

Each day is delivered twice, as in the LPF mission: first a high-priority, low-quality stream
(:func:`quick_look`: decimated to 1 Hz through an anti-alias filter, with telemetry gaps —
missing samples), later the full 10 Hz telemetry.  The analysis runs on the first and is rebuilt
on the second (:mod:`pyltpda.exercise.deliveries`).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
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

__all__ = ["DELIVERIES", "FS", "KEYWORD", "NOISE_INPUTS", "QUICK_FS", "Delivery", "GenerationResult",
           "deliver", "delivery_keywords", "generate", "quick_look", "realistic_effects", "simulate_day",
           "simulate_exercise"]

FS = 10.0
#: The sampling rate of the quick (high-priority, low-quality) delivery.
QUICK_FS = 1.0
#: The two deliveries of a day, in the order they arrive.
DELIVERIES = ("quick", "full")
#: The marker of a quick delivery in the delivered objects' descriptions.
QUICK_MARK = "(quick delivery: decimated to 1 Hz, with telemetry gaps)"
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
    which: str = "full"


@dataclass
class GenerationResult:
    """What the generator did: the exercise name, the commitment, the deliveries."""

    exercise: str
    seed: int
    commitment: str
    deliveries: list[Delivery] = field(default_factory=list)
    truth: Truth | None = None  # kept by the generator only; never delivered


def delivery_keywords(exercise: str, day: Day, what: str = "telemetry", which: str = "full") -> list[str]:
    """The keywords that let the analysis find a day's telemetry by repository query.

    Examples
    --------
    >>> from pyltpda.exercise.schedule import Day
    >>> delivery_keywords("week1", Day(2, "x1"))
    ['pyltpda-exercise', 'exercise-week1', 'telemetry', 'day2', 'kind-x1', 'delivery-full']
    """
    return [KEYWORD, f"exercise-{exercise}", what, day.label, f"kind-{day.kind}", f"delivery-{which}"]


def _day_t0(day: Day) -> Time:
    return Time(MISSION_START, scale="utc") + TimeDelta((day.index - 1) * 86400.0, format="sec")


def simulate_day(model: Any, day: Day, seed: int, *, force_noise: bool = False,
                 nonlinearity: float = 0.0) -> dict[str, lt.TimeSeries]:
    """Simulate one day with ``model`` (an LPF ssm); the warm-up is cut off.

    Returns the telemetry ``{"x1", "x12", "sc_x", "tm2_x"[, "guidance"]}`` as plain series
    (no simulation history) and, with ``force_noise``, ``"dg_true"``: the injected
    differential force noise per unit mass f2/m2 − f1/m1 (m s⁻²).

    ``nonlinearity`` (N⁻¹) makes TM2's capacitive actuation weakly quadratic: the applied force
    is F + nonlinearity·F², F the linear model's ``CAPACT.tm2_x``.  The extra force enters at
    ``SIGNAL_TM.tm2_x`` in a second run with the same noise (first order in the small term:
    the feedback of the extra force on F itself is of second order).
    """
    t0 = _day_t0(day)
    start = t0 - TimeDelta(WARMUP, format="sec")
    outputs = list(CHANNELS.values()) + (list(_FORCE_NOISE) if force_noise else [])
    inj = None
    inputs: dict[str, lt.TimeSeries] = {}
    if day.kind in ("x1", "x12"):
        inj = lt.lpf.injection(day.kind, fs=FS, gaps=day.gaps, pre=day.pre + WARMUP, post=day.post,
                               t0=start.isot)
        inputs[f"GUIDANCE.ifo_{day.kind}"] = inj
        span: dict[str, Any] = {}
    else:
        span = {"nsecs": WARMUP + day.nsecs, "t0": start.isot}
    if nonlinearity:
        lin = model.simulate(inputs or None, noise=NOISE_INPUTS, seed=seed, outputs=["CAPACT.tm2_x"], **span)
        f = lin["CAPACT.tm2_x"]
        inputs["SIGNAL_TM.tm2_x"] = lt.TimeSeries(float(nonlinearity) * f.y ** 2, fs=FS, t0=f.t0,
                                                  yunits="N", name="actuation nonlinearity")
        span = {}
    sim = model.simulate(inputs or None, noise=NOISE_INPUTS, seed=seed, outputs=outputs, **span)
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


def quick_look(sim: dict[str, lt.TimeSeries], day: Day, seed: int, *,
               gaps_per_day: float = 1e-4) -> dict[str, lt.TimeSeries]:
    """The day's quick delivery: the telemetry decimated to :data:`QUICK_FS`, with gaps.

    The readouts and forces are low-passed and decimated (``resample``, as the on-board
    quick-look stream); then whole packets are lost: about ``gaps_per_day`` × the day's length
    gaps of 30–240 s each, at seeded random times away from the ends — their samples are
    missing (the series are unevenly sampled).  The injected guidance, reconstructed on ground
    from the telecommands, has no gaps: it is the 10 Hz reconstruction sampled at 1 Hz.

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> from pyltpda.exercise.schedule import Day
    >>> y = lt.TimeSeries(np.zeros(100000), fs=10, t0="2016-03-01T00:00:00", yunits="m", name="x1")
    >>> q = quick_look({"x1": y}, Day(1, "noise", nsecs=10000.0), 1)["x1"]
    >>> q.fs is None, 9000 < len(q) < 10000, q.t0 == y.t0
    (True, True, True)
    """
    factor = round(FS / QUICK_FS)
    ss = np.random.SeedSequence([int(seed), int(day.index), 0x9A95])
    rng = np.random.default_rng(ss)
    first = next(iter(sim.values()))
    n = len(first) // factor
    keep = np.ones(n, dtype=bool)
    for _ in range(max(1, round(gaps_per_day * n / QUICK_FS))):
        length = int(rng.uniform(30.0, 240.0) * QUICK_FS)
        start = int(rng.uniform(0.05, 0.95) * n)
        keep[start:start + length] = False
    keep[0] = keep[-1] = True  # a gap is bounded by samples: the span stays the day's
    x = np.arange(n) / QUICK_FS
    out = {}
    for name, ts in sim.items():
        if name == "guidance":
            y, xs = np.ascontiguousarray(ts.y[:n * factor:factor]), None
        else:
            y = np.ascontiguousarray(lt.resample(ts, QUICK_FS).y[:n][keep])
            xs = x[keep]
        kw: dict[str, Any] = {"fs": QUICK_FS} if xs is None else {"x": xs}
        out[name] = lt.TimeSeries(y, t0=ts.t0, yunits=ts.yunits, name=ts.name,
                                  description=f"{ts.description} {QUICK_MARK}", **kw)
    return out


def _day_seeds(seed: int, n: int) -> list[int]:
    ss = np.random.SeedSequence([int(seed), 0x5EED])
    return [int(c.generate_state(1)[0]) for c in ss.spawn(n)]


def realistic_effects(realistic: bool | Sequence[str] | Mapping[str, float]) -> dict[str, float]:
    """The model mismatch asked for: all of :data:`REALISTIC` (True), some of it by name, or
    given values.

    Examples
    --------
    >>> realistic_effects(["CAPACT_TM2_NL"])
    {'CAPACT_TM2_NL': 5000000.0}
    >>> realistic_effects(False)
    {}
    """
    if isinstance(realistic, bool):
        return dict(REALISTIC) if realistic else {}
    items = dict(realistic) if isinstance(realistic, Mapping) else {k: REALISTIC.get(k) for k in realistic}
    for k, v in items.items():
        if k not in REALISTIC or v is None:
            raise ParameterError(f"exercise: realistic effect {k!r} is not one of {sorted(REALISTIC)}")
    return {k: float(v) for k, v in items.items() if v is not None}


def simulate_exercise(seed: int, plan: Sequence[Day], *, exercise: str | None = None,
                      noise: str = "2016", realistic: bool | Sequence[str] | Mapping[str, float] = False,
                      progress: bool | None = None) -> tuple[Truth, list[dict[str, lt.TimeSeries]]]:
    """Draw the truth and simulate every day of ``plan`` (nothing stored): (truth, telemetry).

    ``realistic``: see :func:`realistic_effects`.
    """
    if noise not in lt.lpf.NOISE_CONFIGURATIONS:
        raise ParameterError(f"exercise: {noise=} must be one of {sorted(lt.lpf.NOISE_CONFIGURATIONS)}")
    name = exercise or f"seed{int(seed)}"
    params = draw_truth(seed)
    extra = realistic_effects(realistic)
    nonlinearity = extra.get("CAPACT_TM2_NL", 0.0)
    model = lt.ssm_model("LPF", version=noise, **params,
                         **{k: v for k, v in extra.items() if k != "CAPACT_TM2_NL"})
    seeds = _day_seeds(seed, len(plan))
    sims: list[dict[str, lt.TimeSeries]] = []
    dg_f: np.ndarray | None = None
    dg_p: list[np.ndarray] = []
    with _progress(total=len(plan), desc="exercise: simulate", enabled=progress) as bar:
        for day, s in zip(plan, seeds, strict=True):
            sim = simulate_day(model, day, s, force_noise=day.kind == "long", nonlinearity=nonlinearity)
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
             schedule: Sequence[Day] | None = None, noise: str = "2016",
             realistic: bool | Sequence[str] | Mapping[str, float] = False,
             delivery: str = "both", progress: bool | None = None) -> GenerationResult:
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
    realistic : bool, sequence of str or dict
        Add the model mismatch of :data:`~pyltpda.exercise.schedule.REALISTIC` (all of it, the
        named effects, or effects with given values: see :func:`realistic_effects`).
    delivery : {"both", "quick", "full"}
        Which deliveries of every day: the quick stream (:func:`quick_look`), the full
        telemetry, or both (quick first).
    progress : bool, optional
        Show a progress bar (default: when on a terminal).

    Returns
    -------
    GenerationResult
    """
    from pyltpda.repository import Repository

    which = _deliveries(delivery)
    plan = list(schedule) if schedule is not None else default_schedule(days=days, duration=duration)
    truth, sims = simulate_exercise(seed, plan, exercise=exercise, noise=noise, realistic=realistic,
                                    progress=progress)
    repo = repository if isinstance(repository, Repository) else Repository(repository)
    commitment = seal_truth(truth_store, truth)
    result = GenerationResult(exercise=truth.exercise, seed=int(seed), commitment=commitment, truth=truth)
    try:
        for w in which:
            result.deliveries += deliver(repo, truth.exercise, commitment, plan, sims, which=w, seed=seed)
    finally:
        if repo is not repository:
            repo.close()
    return result


def _deliveries(delivery: str) -> tuple[str, ...]:
    if delivery == "both":
        return DELIVERIES
    if delivery not in DELIVERIES:
        raise ParameterError(f"exercise: {delivery=} must be 'both', 'quick' or 'full'")
    return (delivery,)


def deliver(repo: Any, exercise: str, commitment: str, plan: Sequence[Day],
            sims: Sequence[dict[str, lt.TimeSeries]], *, which: str = "full", seed: int = 1) -> list[Delivery]:
    """Submit one delivery (``"quick"`` or ``"full"``) of every day of ``plan`` to ``repo``."""
    _deliveries(which)
    out = []
    for day, sim in zip(plan, sims, strict=True):
        data = quick_look(sim, day, seed) if which == "quick" else sim
        # the published commitment rides in every delivered object's description
        objs = [lt.TimeSeries(o.y, **({"fs": o.fs} if o.fs is not None else {"x": o.x}), t0=o.t0,
                              yunits=o.yunits, name=o.name,
                              description=f"{o.description} [sealed truth sha256:{commitment}]")
                for o in data.values()]
        first = objs[0]
        what = ("quick-look stream (decimated to 1 Hz, with telemetry gaps)" if which == "quick"
                else "full telemetry (10 Hz)")
        res = repo.submit(
            objs,
            experiment_title=f"LPF operational exercise {exercise}: {day.title}",
            experiment_description=(
                f"Simulated LISA Pathfinder telemetry of the operational exercise {exercise!r}, "
                f"{day.title.lower()} (schedule kind {day.kind!r}), {what}; the parameters are "
                f"sealed (truth commitment sha256:{commitment})."),
            analysis_description=(f"{which} delivery by the data-generation team: interferometer "
                                  "readouts, commanded forces" +
                                  (", injected guidance" if "guidance" in data else "")),
            quantity="telemetry",
            keywords=delivery_keywords(exercise, day, which=which),
        )
        out.append(Delivery(day=day, uuids={k: o.uuid for k, o in zip(data, objs, strict=True)},
                            collection_id=res.collection_id, t0=first.t0.isot,
                            nsecs=float(first.nsecs), which=which))
    return out
