"""Demo part: a harmonic oscillator in closed loop with a PD controller, simulated with noise.

Builds LTPDA's HARMONIC_OSC_1D, a filtered PD controller whose input and
output blocks are named after the oscillator's output and command blocks,
assembles the loop by block names, discretises it at 10 Hz, simulates it
with force and readout noise, compares the simulated position spectrum with
the predicted one, and plots the open- and closed-loop Bode responses.
"""

from __future__ import annotations

import numpy as np
from scipy import signal

import pyltpda as lt
from pyltpda.demos import DemoContext

POS = "HARMONIC_OSC_1D.position"


def controller(kp: float = 3.0, kd: float = 4.0, tau: float = 0.2) -> lt.SSM:
    """F = −(kp + kd s/(1 + s τ)) x_measured + F_dist."""
    return lt.SSM(A=[[-1 / tau]], B=[[1.0, 0.0]], C=[[kd / tau**2]], D=[[-(kp + kd / tau), 1.0]],
                  inputs=[lt.Block("HARMONIC_OSC_1D", [("position", "m", "measured position")]),
                          lt.Block("FORCE_NOISE", [("F", "N", "force disturbance")])],
                  states=[lt.Block("PD", [("z", "m", "derivative filter state")])],
                  outputs=[lt.Block("COMMAND", [("Force", "N", "control force")])],
                  name="PD controller")


def run(ctx: DemoContext) -> None:
    plant = lt.ssm_model("HARMONIC_OSC_1D", M=1.0, K=0.2, VBETA=0.05)
    loop = lt.assemble(plant, controller(), name="oscillator loop")
    ctx.say(repr(loop))
    ctx.say("  inputs:  " + ", ".join(loop.input_names))
    ctx.say("  outputs: " + ", ".join(loop.output_names))
    fs = 10.0
    dloop = loop.discretize(1 / fs)
    ctx.check(bool(np.all(np.abs(dloop.poles()) < 1)), "the discretised closed loop is stable")

    force_var, readout_var = 1e-4, 1e-8
    noise = {"FORCE_NOISE.F": force_var, "NOISE.readout": readout_var}
    nsamples = 2**17
    out = dloop.simulate(noise=noise, nsamples=nsamples, seed=20160301, t0="2016-03-01T12:00:00")
    pos = out[POS]
    ctx.objects["ssm_loop"] = dloop
    ctx.objects["ssm_position"] = pos
    ctx.say(f"  simulated {pos!r}")
    ctx.check(lt.rebuild(pos).equals(pos), "the noisy simulation rebuilds bit for bit from its history")

    nperseg = 4096
    f, pxx = signal.welch(pos.y, fs=fs, window="hann", nperseg=nperseg, detrend=False)
    band = (f > 10 * fs / nperseg) & (f < 0.45 * fs)
    pred = dloop.psd(noise=noise, f=f[band])[POS]
    ratio = pxx[band] / pred.y
    k_eff = 0.95 * 2 * nsamples / nperseg
    ctx.check(abs(float(np.mean(ratio)) - 1) < 5 / np.sqrt(k_eff * band.sum() / 2),
              f"Welch PSD of the simulation / predicted PSD = {np.mean(ratio):.3f} on average")

    fb = np.logspace(-3, np.log10(0.4 * fs), 400)  # the internal method has a zero at Nyquist
    open_loop = plant.bode("COMMAND.Force", POS, f=fb)[f"COMMAND.Force->{POS}"]
    closed = loop.bode("FORCE_NOISE.F", POS, f=fb)[f"FORCE_NOISE.F->{POS}"]
    closed_d = dloop.bode("FORCE_NOISE.F", POS, f=fb)[f"FORCE_NOISE.F->{POS}"]
    fig = lt.plot.bode(open_loop, closed, closed_d, linestyles=["-", "-", "--"],
                       labels=["plant F → x", "closed loop F_dist → x", "closed loop, discretised (10 Hz)"],
                       title="HARMONIC_OSC_1D with a PD controller")
    path = ctx.output / "ssm_bode.png"
    fig.savefig(path)
    ctx.say(f"  wrote {path}")
    s = 2j * np.pi * fb
    P = 1 / (s**2 + 0.05 * s + 0.2)
    C = 3.0 + 4.0 * s / (1 + 0.2 * s)
    ctx.check(bool(np.allclose(closed.y, P / (1 + P * C), rtol=1e-9)),
              "closed-loop response equals P/(1 + P C)")
