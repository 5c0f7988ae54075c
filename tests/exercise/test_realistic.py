"""``--realistic``: the generator adds effects the analysis model lacks; the fit is biased and the
exercise reports it."""

from __future__ import annotations

import numpy as np

from pyltpda.exercise import REALISTIC, default_schedule
from pyltpda.exercise.analysis import Telemetry, analyse_telemetry
from pyltpda.exercise.generation import simulate_exercise
from pyltpda.exercise.report import summary


def test_model_mismatch_biases_the_fit():
    """S12 cross-talk 3e-4 and readout delays 0.35 s instead of 0.3 s: the same seed that is
    recovered within 3σ without them (test_exercise) is off by more than 10σ in some parameter —
    far beyond noise (|z| > 10 has probability 1e-23) — and the summary records the mismatch."""
    plan = default_schedule(duration=0.5)
    truth, sims = simulate_exercise(1, plan, realistic=True, progress=False)
    assert truth.realistic == REALISTIC
    days = [Telemetry(kind=d.kind, t0=str(d.index), series=s) for d, s in zip(plan, sims, strict=True)]
    a = analyse_telemetry(days, truth.exercise, mcmc=False, progress=False)
    s = summary(a, truth)
    pulls = np.array([s["parameters"][n]["pull"] for n in a.linear.names])
    print("realistic pulls", pulls.round(1))
    assert np.max(np.abs(pulls)) > 10, pulls
    assert s["truth"]["realistic"] == REALISTIC
