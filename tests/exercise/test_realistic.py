"""``--realistic``: the generator adds effects the analysis model lacks; the fit is biased and the
exercise reports it."""

from __future__ import annotations

import numpy as np

from pyltpda.exercise import REALISTIC, default_schedule
from pyltpda.exercise.analysis import Telemetry, analyse_telemetry
from pyltpda.exercise.generation import simulate_exercise
from pyltpda.exercise.report import _bias_table, summary

PLAN = default_schedule(duration=0.5)


def _pulls(realistic):
    truth, sims = simulate_exercise(1, PLAN, realistic=realistic, progress=False)
    days = [Telemetry(kind=d.kind, t0=str(d.index), series=s) for d, s in zip(PLAN, sims, strict=True)]
    a = analyse_telemetry(days, truth.exercise, mcmc=False, progress=False)
    s = summary(a, truth)
    return s, {n: s["parameters"][n]["pull"] for n in a.linear.names}


def test_model_mismatch_biases_the_fit():
    """S12 cross-talk 3e-4, readout delays 0.35 s instead of 0.3 s and the actuation
    nonlinearity: the same seed that is recovered within 3σ without them (test_exercise) is off
    by more than 10σ in some parameter — far beyond noise (|z| > 10 has probability 1e-23) — and
    the summary and the report's mismatch section record it."""
    s, pulls = _pulls(True)
    print("realistic pulls", pulls)
    assert max(abs(v) for v in pulls.values()) > 10, pulls
    assert s["truth"]["realistic"] == REALISTIC
    page = _bias_table(s)
    assert "CAPACT_TM2_NL = 5e+06" in page
    for n, v in pulls.items():
        assert (f"{n}: biased by {v:+.1f} σ" in page) == (abs(v) > 3)


def test_actuation_nonlinearity_alone_biases_the_actuation_gain():
    """The weak quadratic actuation nonlinearity on its own (a 0.2 % gain error at the x12
    injection's peak force): the fitted TM2 actuation gain moves away from the truth.  Both fits
    see the same noise realisation (same seed), so the change of pull is the bias alone; it was
    measured to scale linearly (+0.53σ at 3e5 N⁻¹), ~9σ at the default 5e6 N⁻¹: asserting > 4σ
    leaves room, and the nominal run's pull is within 3σ."""
    _s0, nominal = _pulls(False)
    _s1, biased = _pulls(["CAPACT_TM2_NL"])
    print("nominal", nominal, "nonlinear", biased)
    assert abs(nominal["CAPACT_TM2_XX"]) < 3
    assert abs(biased["CAPACT_TM2_XX"]) - abs(nominal["CAPACT_TM2_XX"]) > 4, (nominal, biased)
    assert abs(biased["CAPACT_TM2_XX"]) > 3
    # the other parameters move less than the one the nonlinearity acts on
    others = [abs(biased[n] - nominal[n]) for n in nominal if n != "CAPACT_TM2_XX"]
    assert max(others) < abs(biased["CAPACT_TM2_XX"] - nominal["CAPACT_TM2_XX"])
    assert np.isfinite(list(biased.values())).all()
