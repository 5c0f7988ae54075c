"""Reference case 5: a two-input, two-output closed loop with five parameters, two experiments.

``test_case5_ltp_model``: the LTP model (``lt.ssm_model("LTP")``) with the LTPDA training's five
parameters and injections in x1 and x12.  ``test_case5_closed_loop_of_builtin_models``: the same
check on a loop assembled from built-in models (:func:`pyltpda.fitting._testmodels.closed_loop`: a
harmonic oscillator and a spring-mass-damper, each held by a lead/low-pass controller, with a cross
term), with the noise estimated from a noise-only stretch, as in the LPF procedure.
"""

import numpy as np
import pytest

import pyltpda as lt
from pyltpda.fitting._testmodels import CLOSED_LOOP_TRUTH, closed_loop

FS = 10.0
OUTS = ["HARMONIC_OSC_1D.position", "SMD.OBS"]
NOISE_IN = {"NOISE.readout": 1e-6, "DIST_SMD.S": 1e-6, "DIST_SMD.F": 1e-8}


def _experiment(model, port, seed, nsecs=2000.0, on=(100.0, 1700.0), sigma=1e-2):
    """A white-noise injection switched on inside the record, so the loop starts and ends at rest
    (apart from the noise) and o = H·s holds for the record's DFT."""
    rng = np.random.default_rng(seed)
    y = rng.normal(0, sigma, int(nsecs * FS))
    t = np.arange(y.size) / FS
    y[(t < on[0]) | (t >= on[1])] = 0.0
    inj = lt.TimeSeries(y, fs=FS, yunits="m", name=f"inj {port}")
    sim = model.simulate({port: inj}, noise=NOISE_IN, outputs=OUTS, seed=seed + 100)
    return {"inputs": {port: inj}, "outputs": dict(sim)}


def test_case5_closed_loop_of_builtin_models():
    names = list(CLOSED_LOOP_TRUTH)
    truth = np.array([CLOSED_LOOP_TRUTH[n] for n in names])
    m = closed_loop()
    assert m.nstates == 20 and m.is_discrete
    exps = [_experiment(m, "GUIDANCE.x1", 1), _experiment(m, "GUIDANCE.x2", 2)]
    # the CRB from the model's own noise spectrum (SSM.psd returns H S Hᴴ, the complex conjugate
    # of pyltpda's cpsd(a, b) convention that sysid's noise models use)
    f = np.linspace(1e-4, 5.0, 20001)
    S = m.psd(noise=NOISE_IN, outputs=OUTS, f=f, cross=True)
    cross = S[f"{OUTS[0]},{OUTS[1]}"]
    model_noise = {OUTS[0]: S[OUTS[0]], OUTS[1]: S[OUTS[1]],
                   f"{OUTS[0]},{OUTS[1]}": lt.FrequencySeries(np.conj(cross.y), f=cross.f, yunits=cross.yunits)}
    band = (1e-3, 1.0)
    c = lt.crb(m, exps, model_noise, names, truth, f=band)
    # the noise estimated from a noise-only stretch (the LPF procedure)
    quiet = m.simulate(noise=NOISE_IN, outputs=OUTS, nsamples=int(8000 * FS), seed=7)
    x0 = truth * 1.05
    p = lt.sysid(m, exps, dict(quiet), names, x0, f=band, method="linear", noise_navs=20)
    # the tolerances: every parameter within 3σ of the truth, σ within 25 % of the CRB
    pulls = (p.values - truth) / p.std
    print("case 5 pulls", pulls.round(2), "sigma/CRB", (p.std / c.std).round(3))
    assert np.all(np.abs(pulls) < 3), pulls
    assert np.all(np.abs(p.std / c.std - 1) < 0.25), p.std / c.std
    assert p.info["converged"]
    assert [list(e["inputs"]) for e in p.info["experiments"]] == [["GUIDANCE.x1"], ["GUIDANCE.x2"]]
    loop = p.to_model()
    assert loop.parameters["SMD_B"].value == pytest.approx(p.values[4])


LTP_TRUTH = {"FEEPS_XX": 0.82, "CAPACT_TM2_XX": 1.08, "IFO_X12X1": 4e-4,
             "EOM_TM1_STIFF_XX": 1.3e-6, "EOM_TM2_STIFF_XX": 1.9e-6}
LTP_START = {"FEEPS_XX": 1.0, "CAPACT_TM2_XX": 1.0, "IFO_X12X1": 1e-4,
             "EOM_TM1_STIFF_XX": 1e-6, "EOM_TM2_STIFF_XX": 1e-6}


def test_case5_ltp_model():
    """The LTPDA training's system identification (LPF.md §2.3, §3.6): injections in x1 and x12,
    outputs DELAY_IFO.x1 and DELAY_IFO.x12, white readout noise added to the outputs (its PSD is
    then known exactly); every parameter within 3σ, σ within 25 % of the CRB."""
    m = lt.ssm_model("LTP", dim=1, continuous=False, **LTP_TRUTH)
    outs = ["DELAY_IFO.x1", "DELAY_IFO.x12"]
    levels = {outs[0]: 1e-20, outs[1]: 1e-22}   # one-sided PSDs in m²/Hz
    exps = []
    for k, (channel, port) in enumerate((("x1", "GUIDANCE.ifo_x1"), ("x12", "GUIDANCE.ifo_x12"))):
        # the loop's slowest modes decay in ~1400 s: 10 000 s of zeros after the last burst bring
        # the loop back to rest (o = H·s for the record's DFT) to ~1e-3 of the noise
        inj = lt.lpf.injection(channel=channel, fs=FS, gaps=100.0, post=10000.0)
        sim = m.simulate({port: inj}, outputs=outs)
        rng = np.random.default_rng(50 + k)
        noisy = {o: sim[o] + lt.TimeSeries(rng.normal(0, np.sqrt(levels[o] * FS / 2), len(sim[o])),
                                           fs=FS, t0=sim[o].t0, toffset=sim[o].toffset, yunits="m")
                 for o in outs}
        exps.append({"inputs": {port: inj}, "outputs": noisy})
    names = list(LTP_TRUTH)
    truth = np.array(list(LTP_TRUTH.values()))
    band = (5e-4, 0.1)    # the bursts span 0.83 … 53 mHz
    c = lt.crb(m, exps, levels, names, truth, f=band)
    p = lt.sysid(m, exps, levels, names, [LTP_START[n] for n in names], f=band, method="linear")
    pulls = (p.values - truth) / p.std
    print("LTP pulls", pulls.round(2), "sigma/CRB", (p.std / c.std).round(3), "kernel", p.info["kernel"])
    assert np.all(np.abs(pulls) < 3), pulls
    assert np.all(np.abs(p.std / c.std - 1) < 0.25), p.std / c.std
