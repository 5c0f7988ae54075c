"""The operational exercise: blind recovery, σ against the CRB, Δg, blindness, rebuild, report,
the two deliveries (quick-look analysis rebuilt on the full telemetry, superseded in the lineage).

A shortened exercise (``duration=0.5``: a 20 000 s noise day and a 50 000 s long run; the
injection days keep their full sine trains) is run once per module; three other seeds are
analysed with the linearised fit (their MCMC runs are ``slow``).
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

import pyltpda as lt
from pyltpda.errors import RepositoryError
from pyltpda.exercise import FIT_PARAMETERS, PRIOR, default_schedule, draw_truth, read_truth
from pyltpda.exercise.analysis import Telemetry, analyse_telemetry, find_telemetry
from pyltpda.exercise.deliveries import superseded
from pyltpda.exercise.generation import simulate_exercise
from pyltpda.exercise.run import run_exercise

SHORT = 0.5
# the module fixture runs a whole exercise: keep this module's tests on one xdist worker
pytestmark = pytest.mark.xdist_group("exercise")


@pytest.fixture(scope="module")
def default_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("exercise")
    return run_exercise(out, seed=1, duration=SHORT, nsamples=2000, chains=2, progress=False)


def test_blind_recovery_and_sigma_at_the_crb(default_run):
    """Acceptance 1 on the default seed: every parameter within 3σ of the sealed truth, the MCMC σ
    within 30 % of the CRB.

    Tolerance of σ/CRB: the MCMC σ of a chain with effective sample size n scatters by
    1/√(2n) relative; the 30 % acceptance is at least a 4σ bound when 4/√(2 n_min) ≤ 0.3,
    which is asserted first.  The pulls are N(0, 1) if the fit is right: |pull| < 3 for all five
    fails with probability 1.3 % for a random seed (this seed is fixed).
    """
    s = default_run.summary
    a = default_run.analysis
    assert s["unblinded"] and s["method"] == "mcmc"
    ess = np.asarray(a.mcmc.ess)
    assert 4 / np.sqrt(2 * ess.min()) <= 0.3, ess
    truth = draw_truth(1)
    for name in FIT_PARAMETERS:
        r = s["parameters"][name]
        assert r["true"] == truth[name]
        assert r["pull"] == pytest.approx((r["estimate"] - r["true"]) / r["sigma"])
        assert abs(r["pull"]) < 3, (name, r)
        assert abs(r["sigma_over_crb"] - 1) < 0.3, (name, r)
        # the estimate is not the prior's centre: the data moved it by many σ
        assert abs(r["estimate"] - PRIOR[name][0]) > 10 * r["sigma"] or \
            abs(r["true"] - PRIOR[name][0]) < 10 * r["sigma"]


def test_delta_g_equals_the_injected_force_noise(default_run):
    """Acceptance 3: Δg of the long run with the fitted parameters against the injected
    differential force noise, per log-frequency bin over 1–30 mHz, within 10 %.

    Both ASDs are of the same noise realisation with the same estimator, so the estimator's own
    scatter cancels; what remains is the readout noise's (2πf)² x12 term (≈ 2.6 % in ASD at
    30 mHz for 34.8 fm Hz⁻¹ᐟ² against 5.2 fm s⁻² Hz⁻¹ᐟ²) and the fit errors (≪ 1 %)."""
    dg = default_run.summary["delta_g"]
    assert dg["band"] == [1e-3, 30e-3]
    assert len(dg["ratio"]) >= 5
    assert dg["max_deviation"] < 0.10, dg["ratio"]
    # the level is the 2016 noise configuration's: 5.2 fm s^-2 Hz^-1/2 within the χ² scatter of
    # the few bins (≥ 5 bins, most with many averages: 30 % is > 4σ of the band mean)
    assert dg["level"] == pytest.approx(5.2e-15, rel=0.3)


def test_rebuild_in_a_second_process_agrees(default_run):
    """Acceptance 5: every submitted result, retrieved from the repository and rebuilt in a
    separate process, is bit-identical (same machine and build)."""
    rb = default_run.summary["rebuild"]
    names = {o["name"] for o in rb["objects"]}
    assert {"sysid linear", "crb", "sysid mcmc", "delta_g 1", "delta_g ASD"} <= names
    assert rb["agree"], rb
    assert all(o["status"] == "bit-identical" for o in rb["objects"]), rb


def test_report_and_summary(default_run):
    out = default_run.report.parent
    s = json.loads((out / "summary.json").read_text())
    assert s == json.loads(json.dumps(default_run.summary))
    for r in s["parameters"].values():
        assert set(r) >= {"true", "estimate", "sigma", "crb", "pull"}
    page = default_run.report.read_text()
    assert page.count("<img src='data:image/png;base64,") == 5
    assert "agree</b>" in page and "unblinded" in page
    assert [d["kind"] for d in s["days"]] == ["noise", "x1", "x12", "long"]


def test_results_are_in_the_repository_with_history(default_run):
    repo = lt.Repository(default_run.repository)
    try:
        recs = repo.query(keywords=["pyltpda-exercise", "exercise-seed1", "result"], superseded=False)
        assert {r.name for r in recs} >= {"sysid linear", "crb", "sysid mcmc", "delta_g ASD"}
        mcmc = repo.retrieve(next(r.uuid for r in recs if r.name == "sysid mcmc"))
        assert mcmc.equals(default_run.analysis.mcmc)
        # the chain was fitted to the delivered telemetry: its ancestors are in the repository
        lin = repo.lineage(mcmc.uuid)
        assert {"x1", "x12", "GUIDANCE.ifo_x1", "GUIDANCE.ifo_x12"} <= {r.name for r in lin.ancestors}
    finally:
        repo.close()


def test_two_deliveries_quick_look_rebuilt_on_the_full_telemetry(default_run):
    """The analysis ran on the quick stream (1 Hz, gaps) and was rebuilt — not rerun — with the
    full telemetry in place of it: the first results differ, the rebuilt ones are those a direct
    analysis of the full data gives (bit for bit, and the same history node ids), and the
    repository's lineage names the superseded results."""
    s = default_run.summary
    d = s["deliveries"]
    assert [x["delivery"] for x in d["quick"]["days"]] == ["quick"] * 4
    assert [x["delivery"] for x in s["days"]] == ["full"] * 4
    # the quick look is a different (biased) result: measured 30σ in CAPACT_TM2_XX for this seed,
    # from the gaps and the 1 Hz stream; > 5σ cannot be noise between two fits of one realisation
    shifts = {n: (q["estimate"] - s["parameters"][n]["estimate"]) / s["parameters"][n]["sigma"]
              for n, q in d["quick"]["parameters"].items()}
    assert max(abs(v) for v in shifts.values()) > 5, shifts

    repo = lt.Repository(default_run.repository)
    try:
        full = find_telemetry(repo, "seed1", delivery="full")
        quick = find_telemetry(repo, "seed1", delivery="quick")
        links = superseded(repo, "seed1")
        current = {r.name: r.uuid for r in repo.query(keywords=["exercise-seed1", "result"], superseded=False)}
        old = {r.name: r.uuid for r in repo.query(keywords=["exercise-seed1", "result"], superseded=True)}
        lin = repo.lineage(current["sysid mcmc"])
    finally:
        repo.close()
    # lineage: every quick-look result superseded by the rebuilt one of the same name
    assert links == d["superseded"] and len(links) == len(current) == len(old) == 7
    assert {old[n]: current[n] for n in current} == links
    assert [r.uuid for r in lin.supersedes] == [old["sysid mcmc"]]
    fitted_from = {day.series[k].uuid for day in full if day.kind != "long" for k in day.series
                   if k in ("x1", "x12", "guidance")}
    assert {r.uuid for r in lin.ancestors} == fitted_from
    assert not {r.uuid for r in lin.ancestors} & {o.uuid for day in quick for o in day.series.values()}

    # a direct analysis of the full delivery: the same linearised fit and CRB, bit for bit
    a = default_run.analysis
    direct = analyse_telemetry(full, "seed1", mcmc=False, seed=1, progress=False)
    assert direct.linear.values.tobytes() == a.linear.values.tobytes()
    assert direct.crb.std.tobytes() == a.crb.std.tobytes()
    assert a.linear.history.node.parents[0].id == direct.linear.history.node.id  # set_name on top
    # the rebuilt MCMC started from that linearised fit, on the full telemetry only
    mc_nodes = {n.id for n in a.mcmc.history.nodes()}
    assert direct.linear.history.node.id in mc_nodes
    assert all(o.history.node.id not in mc_nodes for day in quick for o in day.series.values())


def test_the_telemetry_does_not_reveal_the_truth(default_run):
    """Acceptance 4 (SQLite): the truth lives in a separate file the analysis never opens; the
    delivered telemetry carries no simulation history, and no truth value is anywhere in the
    repository file; the published commitment pins the sealed truth."""
    repo = lt.Repository(default_run.repository)
    try:
        days = find_telemetry(repo, "seed1")
    finally:
        repo.close()
    truth = default_run.truth
    for d in days:
        for ts in d.series.values():
            script = ts.history.to_script()
            assert "FEEPS_XX" not in script and "ssm_model" not in script
    db = default_run.repository.removeprefix("sqlite:///")
    blob = Path(db).read_bytes()
    for name, value in truth.parameters.items():
        assert repr(value).encode() not in blob, name
    sealed = default_run.truth_store
    assert sealed != db and Path(sealed).read_bytes().find(repr(truth.parameters["FEEPS_XX"]).encode()) > 0
    commitment = default_run.analysis.commitment
    assert re.fullmatch("[0-9a-f]{64}", commitment)
    assert read_truth(sealed, "seed1", commitment=commitment) == truth
    with pytest.raises(RepositoryError, match="commitment"):
        read_truth(sealed, "seed1", commitment="0" * 64)
    with pytest.raises(RepositoryError, match="no truth"):
        read_truth(sealed, "seed999")


@pytest.mark.parametrize("seed", [2, 3, 4])
def test_other_seeds_linear_fit(seed):
    """Acceptance 1 on three other seeds, with the linearised fit (its σ is the inverse Fisher
    matrix at the estimate); the MCMC runs, with σ against the CRB, are the slow test below."""
    plan = default_schedule(duration=SHORT)
    truth, sims = simulate_exercise(seed, plan, progress=False)
    days = [Telemetry(kind=d.kind, t0=str(d.index), series=s) for d, s in zip(plan, sims, strict=True)]
    a = analyse_telemetry(days, truth.exercise, mcmc=False, progress=False)
    true = np.array([truth.parameters[n] for n in a.linear.names])
    pulls = (a.linear.values - true) / a.linear.std
    print(seed, pulls.round(2))
    assert np.all(np.abs(pulls) < 3), pulls


@pytest.mark.slow
@pytest.mark.parametrize("seed", [2, 3, 4])
def test_other_seeds_mcmc(seed):
    plan = default_schedule(duration=SHORT)
    truth, sims = simulate_exercise(seed, plan, progress=False)
    days = [Telemetry(kind=d.kind, t0=str(d.index), series=s) for d, s in zip(plan, sims, strict=True)]
    a = analyse_telemetry(days, truth.exercise, nsamples=2500, chains=2, seed=seed, progress=False)
    true = np.array([truth.parameters[n] for n in a.mcmc.names])
    pulls = (a.mcmc.values - true) / a.mcmc.std
    assert 4 / np.sqrt(2 * np.asarray(a.mcmc.ess).min()) <= 0.3
    assert np.all(np.abs(pulls) < 3), pulls
    assert np.all(np.abs(a.mcmc.std / a.crb.std - 1) < 0.3), a.mcmc.std / a.crb.std


def test_the_analysis_model_pickles_for_chain_processes():
    """The analysis model assembles a user-built block; its fixed cores must pickle (the MCMC
    chains run in processes) and rebuild the same frequency response."""
    import pickle

    from pyltpda.exercise.analysis import analysis_model

    m = analysis_model()
    fixed = pickle.loads(pickle.dumps(m._fixed))
    assert [c.A.tolist() for c in fixed] == [c.A.tolist() for c in m._fixed]
    f = [1e-3, 1e-2]
    h = m.bode("GUIDANCE.ifo_x12", "WHITENED.dx12", f=f)["GUIDANCE.ifo_x12->WHITENED.dx12"].y
    g = lt.ssm_model("LTP").bode("GUIDANCE.ifo_x12", "DELAY_IFO.x12", f=f)["GUIDANCE.ifo_x12->DELAY_IFO.x12"].y
    z = np.exp(-2j * np.pi * np.asarray(f) * 0.1)
    np.testing.assert_allclose(h, (1 - z) * g, rtol=1e-10)   # the first difference, exactly
