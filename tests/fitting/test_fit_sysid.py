"""System identification: sysid (linear, lsq, mcmc), crb and mcmc on LTPDA's harmonic-oscillator
example (reference case 4), LTPDA's annealing and jump schedules (case 6), the marginal likelihood,
emcee, parallel chains, and the bad-input cases."""

import numpy as np
import pytest

import pyltpda as lt
from pyltpda.errors import ParameterError, UnitsError, XAxisError
from pyltpda.fitting import _mcmc
from pyltpda.testing import assert_rebuilds

FS, SIGMA = 10.0, 0.1
OUT = "HARMONIC_OSC_1D.position"
TRUE = {"K": 0.1, "VBETA": 0.1}


def _model():
    return lt.ssm_model("HARMONIC_OSC_1D", K=0.1, VBETA=0.1, M=1.0).discretize(1 / FS)


@pytest.fixture(scope="module")
def case4():
    """LTPDA's MCMC example: K = VBETA = 0.1, M = 1, fs = 10 Hz, 300 s, a 0.2 Hz sine force and
    white readout noise σ = 0.1.  100 s are simulated first and dropped, so that the analysed
    stretch starts in the periodic steady state (the frequency-domain model o = H·s is exact)."""
    m = _model()
    inj = lt.TimeSeries.sine(fs=FS, nsecs=400, f=0.2, amplitude=1.0, yunits="N", name="force")
    sim = m.simulate({"COMMAND.Force": inj}, noise={"NOISE.readout": SIGMA ** 2}, seed=4)
    cut = [100, 400]
    exp = {"inputs": {"COMMAND.Force": lt.split(inj, times=cut)[0]},
           "outputs": {OUT: lt.split(sim[OUT], times=cut)[0]}}
    noise = {OUT: 2 * SIGMA ** 2 / FS}        # one-sided PSD of white noise of variance σ²
    return m, exp, noise


def test_case4_linear_lsq_mcmc_and_crb(case4):
    m, exp, noise = case4
    names = ["K", "VBETA"]
    c = lt.crb(m, exp, noise, names, [0.1, 0.1], f=(0.01, 1.0))
    # the CRB of this experiment from the analytic response H = 1/(K − Mω² + iωVBETA) at 0.2 Hz:
    # all the information is in the sine's bin.  r̃ = u/sqrt(Σ), Σ = N fs S/4, u = ∂H/∂θ · F_k
    # with F_k = N A/(2i) the sine's DFT; F = Re(u uᴴ)/Σ.
    # (the zero-order-hold model differs from the continuous one at 0.2 Hz by a phase, which
    # cancels in F, and ~1e-3 in magnitude)
    N, A, w = 3000, 1.0, 2 * np.pi * 0.2
    H = 1 / (0.1 - w ** 2 + 1j * w * 0.1)
    dH = np.array([-H ** 2, -1j * w * H ** 2])
    u = dH * N * A / 2j
    Sig = N * FS * noise[OUT] / 4
    F = np.real(np.outer(u.conj(), u)) / Sig
    assert np.allclose(c.std, np.sqrt(np.diag(np.linalg.inv(F))), rtol=0.02)
    lin = lt.sysid(m, exp, noise, names, [0.12, 0.08], f=(0.01, 1.0), method="linear")
    lsq = lt.sysid(m, exp, noise, names, [0.12, 0.08], f=(0.01, 1.0), method="lsq")
    mc = lt.sysid(m, exp, noise, names, [0.1, 0.1], f=(0.01, 1.0), method="mcmc", nsamples=2500,
                  chains=4, seed=11, workers=1)
    truth = np.array([0.1, 0.1])
    # the tolerances: MCMC within 3σ of the truth, R̂ ≤ 1.2, posterior σ within 20 % of the
    # CRB (ESS ≈ 800 per parameter: the σ estimate itself is good to ~2 %); linear and lsq within
    # 1σ of the MCMC mean
    assert np.all(np.abs(mc.values - truth) < 3 * mc.std), (mc.values, mc.std)
    assert np.all(mc.rhat <= 1.2), mc.rhat
    assert np.all(np.abs(mc.std / c.std - 1) < 0.2), mc.std / c.std
    assert np.all(mc.ess > 500)
    for p in (lin, lsq):
        assert np.all(np.abs(p.values - mc.values) < mc.std), (p.method, p.values, mc.values)
        assert np.allclose(p.std, c.std, rtol=0.05)
    assert lin.info["converged"] and lsq.info["converged"]
    assert np.allclose(lin.values, lsq.values, rtol=1e-6)
    # χ²/dof of the Whittle likelihood at the estimate: Σ|r̃|² over 2·Nf·1 real dof; 594 dof, so
    # a 4σ band is 1 ± 4·sqrt(2/594) = 1 ± 0.23
    assert abs(lin.chi2 - 1) < 0.23
    assert mc.chains.shape == (4, 2500, 2) and mc.loglik.shape == (4, 2500)
    assert 0.2 < float(np.mean(mc.acceptance)) < 0.8
    assert mc.units == (lt.parse_unit("kg s^-2"), lt.parse_unit("kg s^-1"))
    assert set(mc.procinfo) >= {"seconds", "seconds_per_evaluation"}
    fitted = lin.to_model()
    assert fitted.parameters["K"].value == pytest.approx(lin.values[0])
    assert "R-hat" in mc.table()


def test_mcmc_rebuilds_and_round_trips(case4, tmp_path):
    m, exp, noise = case4
    p = lt.mcmc(m, exp, noise, ["K", "VBETA"], [0.1, 0.1], f=(0.01, 1.0), nsamples=300, chains=2,
                seed=3, workers=1)
    path = tmp_path / "chain.lt"
    p.save(path)
    q = lt.load(path)
    assert q.equals(p) and np.array_equal(q.chains, p.chains) and q.burnin == p.burnin
    assert q.to_model().parameters["VBETA"].value == pytest.approx(p.values[1])
    repo = lt.Repository.init(f"sqlite:///{tmp_path / 'r.db'}")
    try:
        res = repo.submit(p, experiment_title="mcmc test", experiment_description="a chain of two",
                          analysis_description="system identification round trip")
        back = repo.retrieve(res.ids[0])
        assert back.equals(p) and isinstance(back, lt.Pest)
        assert lt.rebuild(back).equals(p)          # the seeded chains replay bit for bit
    finally:
        repo.close()
    fig = p.plot()
    assert len(fig.axes) == 4
    assert len(p.plot(kind="trace").axes) == 3
    draws = p.sample(50, seed=1)
    assert draws.shape == (50, 2)
    script = p.history.to_script()
    assert "lt.mcmc(" in script and "seed=3" in script


def test_parallel_chains_equal_sequential(case4):
    m, exp, noise = case4
    kw = {"f": (0.01, 1.0), "nsamples": 300, "chains": 2, "seed": 21}
    a = lt.mcmc(m, exp, noise, ["K", "VBETA"], [0.1, 0.1], workers=1, **kw)
    b = lt.mcmc(m, exp, noise, ["K", "VBETA"], [0.1, 0.1], workers=2, **kw)
    assert np.array_equal(a.chains, b.chains) and np.array_equal(a.loglik, b.loglik)


def test_chain_runner_is_a_picklable_plain_function(case4):
    import pickle

    from pyltpda.fitting._setup import build_problem

    m, exp, noise = case4
    problem, _ = build_problem(m, exp, noise, ["K", "VBETA"], np.array([0.1, 0.1]), f=(0.01, 1.0))
    st = _mcmc.ChainSettings(problem, np.array([0.1, 0.1]), np.diag([1e-5, 1e-5]), 50,
                             np.array([0.0, 0.0]), np.array([1.0, 1.0]))
    st2 = pickle.loads(pickle.dumps(st))
    r1, r2 = _mcmc.run_chain(5, st), _mcmc.run_chain(5, st2)
    assert np.array_equal(r1.samples, r2.samples)


def test_emcee_sampler(case4):
    m, exp, noise = case4
    p = lt.mcmc(m, exp, noise, ["K", "VBETA"], [0.1, 0.1], f=(0.01, 1.0), nsamples=200, chains=2,
                walkers=6, seed=5, sampler="emcee")
    assert p.chains.shape == (6, 200, 2) and p.info["sampler"] == "emcee"
    assert np.all(np.abs(p.values - [0.1, 0.1]) < 4 * p.std)
    assert_rebuilds(p)


def test_marginal_likelihood(case4):
    # Vitale et al. 2014: log L = −N_avs Σ_k log P̂_r(f_k), the noise level marginalised per bin.
    from pyltpda.fitting._setup import build_problem

    m, exp, noise = case4
    navs = 4
    theta = np.array([0.103, 0.098])
    problem, _ = build_problem(m, exp, None, ["K", "VBETA"], theta, f=(0.01, 1.0),
                               likelihood="marginal", navs=navs)
    # an independent evaluation: segment DFTs of input and output, the model's response at the
    # segment frequencies from bode, the averaged residual periodogram per bin
    u = np.asarray(exp["inputs"]["COMMAND.Force"].y).reshape(navs, -1)
    o = np.asarray(exp["outputs"][OUT].y).reshape(navs, -1)
    L = u.shape[1]
    k = np.arange(L // 2 + 1)
    fk = k * FS / L
    band = (fk >= 0.01) & (fk <= 1.0)
    h = m.set_parameters(K=theta[0], VBETA=theta[1]).bode("COMMAND.Force", OUT, f=fk[band])
    H = next(iter(h.values())).y
    r = np.fft.rfft(o, axis=1)[:, band] - H * np.fft.rfft(u, axis=1)[:, band]
    expected = -navs * np.sum(np.log(np.mean(np.abs(r) ** 2, axis=0)))
    assert problem.loglik(theta) == pytest.approx(expected, rel=1e-10)
    c = lt.crb(m, exp, noise, ["K", "VBETA"], [0.1, 0.1], f=(0.01, 1.0))
    p = lt.sysid(m, exp, None, ["K", "VBETA"], [0.11, 0.09], f=(0.01, 1.0), method="lsq",
                 likelihood="marginal", navs=navs)
    assert np.all(np.abs(p.values - [0.1, 0.1]) < 4 * c.std)
    # the curvature of the marginal likelihood scales with the residual power estimated in the
    # sine's bin from 2·navs = 8 real dof, so σ/σ_CRB ~ sqrt(χ²_8/8): its 4σ-equivalent range
    # (tail probabilities 3e-5) is 0.27 … 2.0
    ratio = p.std / c.std
    assert np.all((ratio > 0.27) & (ratio < 2.0)), ratio
    with pytest.raises(ParameterError, match="noise=None"):
        lt.sysid(m, exp, noise, ["K"], [0.1], likelihood="marginal")


def test_noise_estimated_from_a_noise_only_stretch(case4):
    m, exp, noise = case4
    quiet = m.simulate(noise={"NOISE.readout": SIGMA ** 2}, nsamples=30000, seed=8)
    p = lt.sysid(m, exp, {OUT: quiet[OUT]}, ["K", "VBETA"], [0.1, 0.1], f=(0.01, 1.0), noise_navs=20)
    q = lt.sysid(m, exp, noise, ["K", "VBETA"], [0.1, 0.1], f=(0.01, 1.0))
    # a Welch estimate with ~20 averages: each bin's level is good to ~20 %; the weights of the
    # informative bins and so σ differ from the known-noise fit by far less than 25 %
    assert np.allclose(p.std, q.std, rtol=0.25)
    assert np.all(np.abs(p.values - q.values) < q.std)
    assert p.info["experiments"][0]["noise"] == "estimated"
    assert p.info["noise_settings"]["navs"] == 20


def test_steps_given_or_automatic(case4):
    m, exp, noise = case4
    auto = lt.crb(m, exp, noise, ["K", "VBETA"], [0.1, 0.1], f=(0.01, 1.0))
    given = lt.crb(m, exp, noise, ["K", "VBETA"], [0.1, 0.1], f=(0.01, 1.0), steps={"K": 1e-5, "VBETA": 1e-5})
    assert np.allclose(auto.cov, given.cov, rtol=1e-4)
    assert list(given.info["steps"]) == [1e-5, 1e-5]
    assert all(1e-9 <= s <= 1e-2 for s in auto.info["steps"])


# -- reference case 6: LTPDA's schedules --------------------------------------------------------------

def _ltpda_beta(n, Tc, heat):
    # MCMC.computeBeta (MN 2010), written out independently
    if n <= Tc[0]:
        return 10 ** (-heat * (1 - Tc[0] / Tc[1]))
    if n <= Tc[1]:
        return 10 ** (-heat * (1 - n / Tc[1]))
    return 1.0


@pytest.mark.parametrize("Tc,heat", [((100, 1000), 2.0), ((5000, 7000), 2.0), ((10, 20), 0.5)])
def test_case6_annealing_beta(Tc, heat):
    for n in [1, 2, 9, 10, 50, 99, 100, 101, 500, 999, 1000, 1001, 5000, 6999, 7000, 7001, 20000]:
        assert _mcmc.compute_beta(n, Tc, heat) == pytest.approx(_ltpda_beta(n, Tc, heat), rel=1e-15)
    assert _mcmc.compute_beta(5, None, 2.0) == 1.0
    # the training's schedule: β = 10^(−2·0.9) ≈ 0.0158 up to 100, 1 from 1000
    assert _mcmc.compute_beta(50, (100, 1000), 2.0) == pytest.approx(10 ** -1.8)


def test_case6_jump_schedule():
    jumps = (2.0, 1e2, 1e3, 1e4)
    Tc = (1000, 2000)
    hjump = 0
    seen = {}
    for n in range(1, 3001):
        factor, hjump = _mcmc.jump_factor(n, hjump, jumps, True, Tc)
        seen[n] = factor
    # LTPDA's MCMC.jump as coded: jumps(2) at multiples of 10 that are not multiples of 25 or 100;
    # the mod-20 branch is shadowed (a multiple of 20 reaching it is a multiple of 100); jumps(4)
    # at multiples of 50 (incl. 100); jumps(1) otherwise (25, 75, ... too); 2Σ up to Tc2; Σ after
    for n in (10, 20, 30, 40, 60, 70, 80, 90, 110, 990):
        assert seen[n] == 1e2 ** 2, n
    for n in (50, 100, 150, 200, 1000):
        assert seen[n] == 1e4 ** 2, n
    for n in (1, 7, 25, 75, 125, 999):
        assert seen[n] == 4.0, n
    assert not any(v == 1e3 ** 2 for v in seen.values())
    assert all(seen[n] == 2.0 for n in range(1001, 2001))
    assert all(seen[n] == 1.0 for n in range(2001, 3001))
    # hjump: no two big jumps in a row
    assert _mcmc.jump_factor(20, 1, jumps, True, Tc) == (4.0, 0)
    assert _mcmc.jump_factor(20, 0, jumps, False, Tc) == (1.0, 0)


def test_annealed_search_chain_runs(case4):
    m, exp, noise = case4
    p = lt.mcmc(m, exp, noise, ["K", "VBETA"], [0.1, 0.1], f=(0.01, 1.0), nsamples=1200, chains=1,
                seed=9, Tc=(100, 300), heat=2.0, search=True, jumps=(2, 10, 100, 1000),
                bounds={"K": (0, 1), "VBETA": (0, 1)}, workers=1)
    assert p.burnin == 300
    assert np.all(np.abs(p.values - [0.1, 0.1]) < 5 * p.std)


# -- bad input ---------------------------------------------------------------------------------------

def test_bad_input(case4):
    m, exp, noise = case4
    args = {"f": (0.01, 1.0)}
    with pytest.raises(ParameterError, match="no parameter 'KK'.*closest: K"):
        lt.sysid(m, exp, noise, ["KK", "VBETA"], [0.1, 0.1], **args)
    with pytest.raises(ParameterError, match=r"x0\['K'\]=0.5 is outside the bounds \(0.0, 0.2\)"):
        lt.sysid(m, exp, noise, ["K", "VBETA"], [0.5, 0.1], bounds={"K": (0, 0.2)}, **args)
    with pytest.raises(ParameterError, match="singular.*parameters M, K are degenerate"):
        lt.crb(m, exp, noise, ["M", "K", "VBETA"], [1.0, 0.1, 0.1], **args)
    bad_port = {"inputs": {"COMMAND.Forc": exp["inputs"]["COMMAND.Force"]}, "outputs": exp["outputs"]}
    with pytest.raises(ParameterError, match="COMMAND.Force"):
        lt.sysid(m, bad_port, noise, ["K"], [0.1], **args)
    shifted = lt.TimeSeries(exp["outputs"][OUT].y, fs=FS, t0="1970-01-01T00:00:05", yunits="m")
    with pytest.raises(XAxisError, match="start times differ"):
        lt.sysid(m, {"inputs": exp["inputs"], "outputs": {OUT: shifted}}, noise, ["K"], [0.1], **args)
    short = lt.split(exp["outputs"][OUT], samples=[0, 2000])[0]
    with pytest.raises(XAxisError, match="lengths differ.*=2000"):
        lt.sysid(m, {"inputs": exp["inputs"], "outputs": {OUT: short}}, noise, ["K"], [0.1], **args)
    volts = lt.TimeSeries(exp["outputs"][OUT].y, fs=FS, toffset=100, yunits="V")
    with pytest.raises(UnitsError, match=r"\[V\].*\[m\]"):
        lt.sysid(m, {"inputs": exp["inputs"], "outputs": {OUT: volts}}, noise, ["K"], [0.1], **args)
    with pytest.raises(ParameterError, match="unstable at x0"):
        lt.sysid(m, exp, noise, ["K", "VBETA"], [-0.1, 0.1], **args)
    with pytest.raises(ParameterError, match="no frequency bins"):
        lt.crb(m, exp, noise, ["K"], [0.1], f=(0.0001, 0.0002))
    with pytest.raises(ParameterError, match="method='bogus'"):
        lt.sysid(m, exp, noise, ["K"], [0.1], method="bogus", **args)


def test_noise_csd_not_positive_definite_names_the_frequency():
    # two outputs with a cross-spectrum larger than allowed by the two PSDs (|S12|² > S11 S22)
    loop = lt.assemble(lt.ssm_model("HARMONIC_OSC_1D", K=0.1, VBETA=0.1),
                       lt.ssm_model("SMD"), name="two").discretize(0.1)
    inj = lt.TimeSeries.sine(fs=10, nsecs=100, f=0.2, yunits="N")
    sim = loop.simulate({"COMMAND.Force": inj, "CMD.F": inj})
    exp = {"inputs": {"COMMAND.Force": inj, "CMD.F": inj},
           "outputs": {OUT: sim[OUT], "SMD.OBS": sim["SMD.OBS"]}}
    f = np.linspace(0.0, 5.0, 501)
    cross = lt.FrequencySeries(np.where(f > 0.3, 2e-3, 1e-4) + 0j, f=f)
    noise = {OUT: 1e-3, "SMD.OBS": 1e-3, f"{OUT},SMD.OBS": cross}
    with pytest.raises(ParameterError, match=r"not positive definite at f=0.31 Hz"):
        lt.crb(loop, exp, noise, ["K"], [0.1], f=(0.01, 1.0))


def test_unstable_proposals_are_rejected_not_errors(case4):
    m, exp, noise = case4
    # a proposal much wider than the posterior: many proposals have K < 0 (an unstable oscillator)
    p = lt.mcmc(m, exp, noise, ["K", "VBETA"], [0.1, 0.1], f=(0.01, 1.0), nsamples=300, chains=1,
                seed=2, proposal_cov=np.diag([0.1 ** 2, 1e-6]), workers=1)
    assert np.all(p.chains[..., 0] > 0)
    assert p.acceptance[0] < 0.5


def test_adaptive_proposal_prior_and_simplex_start(case4):
    m, exp, noise = case4
    c = lt.crb(m, exp, noise, ["K", "VBETA"], [0.1, 0.1], f=(0.01, 1.0))
    # a Nelder–Mead start from a poor guess, an adaptive proposal and a narrow Gaussian prior on K:
    # the posterior of K is then the product of two Gaussians (likelihood σ_L = CRB, prior σ_p),
    # σ_post = (σ_L⁻² + σ_p⁻²)^(−1/2); 1600 samples × 2 chains after burn-in, ESS ≳ 300, so the σ
    # estimate is good to ~1/sqrt(2·300) = 4 % — a 4σ band of 16 %, widened to 25 % for the
    # adaptive phase's samples
    sp = c.std[0] / 2
    p = lt.mcmc(m, exp, noise, ["K", "VBETA"], [0.14, 0.06], f=(0.01, 1.0), nsamples=2000,
                chains=2, seed=4, simplex=True, adaptive=True, cov_update=200, Tc=(0, 400),
                prior={"K": ("normal", 0.1, sp)}, workers=1)
    expect = (c.std[0] ** -2 + sp ** -2) ** -0.5
    assert abs(p.std[0] / expect - 1) < 0.25, (p.std[0], expect)
    assert np.allclose(p.info["simplex_start"], [0.1, 0.1], atol=4 * max(c.std))
    lp_minus_ll = p.logpost - p.loglik
    assert np.all(lp_minus_ll <= -np.log(sp * np.sqrt(2 * np.pi)) + 1e-9)   # the normal prior


def test_mcmc_option_errors(case4):
    m, exp, noise = case4
    args = (m, exp, noise, ["K", "VBETA"], [0.1, 0.1])
    with pytest.raises(ParameterError, match="nsamples=5"):
        lt.mcmc(*args, nsamples=5)
    with pytest.raises(ParameterError, match=r"Tc=\(500, 100\)"):
        lt.mcmc(*args, nsamples=1000, Tc=(500, 100))
    with pytest.raises(ParameterError, match="search=True needs"):
        lt.mcmc(*args, nsamples=1000, search=True)
    with pytest.raises(ParameterError, match="sampler='gibbs'"):
        lt.mcmc(*args, nsamples=100, sampler="gibbs")
    with pytest.raises(ParameterError, match=r"prior\['KK'\].*closest: K"):
        lt.mcmc(*args, nsamples=100, prior={"KK": ("normal", 0, 1)})
    with pytest.raises(ParameterError, match="must be \\(kind, a, b\\)"):
        lt.mcmc(*args, nsamples=100, prior={"K": ("cauchy", 0, 1)})
