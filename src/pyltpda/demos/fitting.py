"""Demo part: system identification of a simulated experiment, with the MCMC's corner plot.

A damped oscillator (LTPDA's HARMONIC_OSC_1D, K = VBETA = 0.1) is driven by a
0.2 Hz force and read out with white noise, as in LTPDA's MCMC example.  Its
stiffness and damping are estimated from the frequency-domain likelihood —
the Cramér–Rao bound, the linearised fit and a short Metropolis–Hastings
run — and the posterior is drawn as a corner plot.  A damped-sine curve fit
(``xfit``) of the same kind of data closes the part.
"""

from __future__ import annotations

import numpy as np

import pyltpda as lt
from pyltpda.demos import DemoContext

OUT = "HARMONIC_OSC_1D.position"


def run(ctx: DemoContext) -> None:
    fs, sigma = 10.0, 0.1
    truth = np.array([0.1, 0.1])
    model = lt.ssm_model("HARMONIC_OSC_1D", K=0.1, VBETA=0.1).discretize(1 / fs)
    force = lt.TimeSeries.sine(fs=fs, nsecs=400, f=0.2, amplitude=1.0, yunits="N", name="force")
    sim = model.simulate({"COMMAND.Force": force}, noise={"NOISE.readout": sigma ** 2}, seed=20160301)
    cut = [100, 400]  # drop the start-up transient: the analysed stretch is periodic
    experiment = {"inputs": {"COMMAND.Force": lt.split(force, times=cut)[0]},
                  "outputs": {OUT: lt.split(sim[OUT], times=cut)[0]}}
    noise = {OUT: 2 * sigma ** 2 / fs}
    names = ["K", "VBETA"]
    band = (0.01, 1.0)
    bound = lt.crb(model, experiment, noise, names, truth, f=band)
    linear = lt.sysid(model, experiment, noise, names, [0.12, 0.08], f=band)
    chain = lt.mcmc(model, experiment, noise, names, [0.12, 0.08], f=band, nsamples=2000, chains=2,
                    seed=7)
    ctx.say("  Cramér–Rao bound:\n    " + bound.table().replace("\n", "\n    "))
    ctx.say("  linearised fit:\n    " + linear.table().replace("\n", "\n    "))
    ctx.say("  MCMC:\n    " + chain.table().replace("\n", "\n    "))
    ctx.objects["sysid_linear"] = linear
    ctx.objects["sysid_mcmc"] = chain
    ctx.check(bool(np.all(np.abs(linear.values - truth) < 4 * linear.std)),
              "the linearised estimates are within 4σ of the simulated values")
    ctx.check(bool(np.all(np.abs(chain.values - linear.values) < chain.std)),
              "the MCMC mean agrees with the linearised fit within 1σ")
    ctx.check(bool(np.all(chain.rhat < 1.2)), f"the chains have converged (R̂ = {np.round(chain.rhat, 3)})")
    ctx.check(bool(np.all(np.abs(chain.std / bound.std - 1) < 0.25)),
              "the posterior widths are those of the Cramér–Rao bound (within 25 %)")
    ctx.check(lt.rebuild(linear).equals(linear), "the fit rebuilds from its history")
    fig = chain.plot(truths=truth)
    path = ctx.output / "fitting_corner.png"
    fig.savefig(path)
    ctx.say(f"  wrote {path}")

    # a damped sine in white noise: nonlinear least squares with the safe expression evaluator
    t = np.arange(0, 30, 0.1)
    rng = np.random.default_rng(3)
    ring = lt.TimeSeries(1.5 * np.exp(-t / 6) * np.sin(2 * np.pi * 0.7 * t + 0.3) + rng.normal(0, 0.1, t.size),
                         fs=10, yunits="V", dy=np.full(t.size, 0.1), name="ring-down")
    fit = lt.xfit(ring, "A*exp(-t/tau)*sin(2*pi*f0*t + phi)",
                  p0={"A": 1.0, "tau": 5.0, "f0": 0.69, "phi": 0.0},
                  units={"A": "V", "tau": "s", "f0": "Hz", "phi": "rad"})
    ctx.say("  damped sine:\n    " + fit.table().replace("\n", "\n    "))
    ctx.check(bool(np.all(np.abs(fit.values - [1.5, 6.0, 0.7, 0.3]) < 4 * fit.std)),
              "the damped-sine parameters are within 4σ of the simulated values")
    path = ctx.output / "fitting_ringdown.png"
    fit.plot().savefig(path)
    ctx.say(f"  wrote {path}")
