"""Demo part: coloured noise from a PSD model and its whitened version, spectra against the model."""

from __future__ import annotations

import numpy as np

import pyltpda as lt
from pyltpda.demos import DemoContext


def run(ctx: DemoContext) -> None:
    fs, fc = 10.0, 1e-4
    f = np.concatenate([[0.0], np.logspace(-6, np.log10(fs / 2), 2000)])
    f2 = f**2 + fc**2
    S = (6e-12) ** 2 + (3e-15) ** 2 * (1 + (3e-3) ** 2 / f2) / ((2 * np.pi) ** 4 * f2**2)
    model = lt.FrequencySeries(S, f=f, yunits="m^2 Hz^-1", name="LPF-like displacement noise")
    x = lt.noisegen1d(model, fs=fs, nsecs=4e4, seed=13)
    w = x.whiten1d(model)
    ctx.objects["coloured_noise"] = x
    ctx.objects["whitened_noise"] = w
    ctx.say(f"  noisegen1d: {x!r}, filter order {x.procinfo['order']}, PSD fit error "
            f"{x.procinfo['max_error']:.2g}")
    sx = x.lpsd(jdes=150)
    sw = w.lpsd(jdes=150)
    hi = (sx.f > 1e-2) & (sx.f < 4)
    ratio = float(np.mean(sx.y[hi] / np.interp(sx.f[hi], f, S)))
    ctx.check(abs(ratio - 1) < 0.05, f"generated PSD / model above 10 mHz = {ratio:.3f}")
    flat = float(np.mean(sw.y[(sw.f > 1e-3) & (sw.f < 4)]) * fs / 2)
    ctx.check(abs(flat - 1) < 0.05, f"whitened PSD · fs/2 = {flat:.3f} (unit-variance white noise)")
    ctx.check(lt.rebuild(x).equals(x), "the coloured series rebuilds from its seed bit for bit")

    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 6), layout="constrained")
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    ax1.loglog(sx.f, np.sqrt(sx.y), color="C0", lw=1.2, label="noisegen1d (LPSD)")
    ax1.loglog(f[1:], np.sqrt(S[1:]), color="k", lw=0.8, ls="--", label="model")
    ax1.set_ylabel("ASD [m Hz^-1/2]")
    ax1.set_xlim(sx.f[0], fs / 2)
    ax1.legend()
    ax1.grid(True, which="both", alpha=0.3)
    ax2.semilogx(sw.f, sw.y * fs / 2, color="C3", lw=1.2, label="whiten1d (LPSD · fs/2)")
    ax2.axhline(1.0, color="k", lw=0.8, ls="--", label="white, unit variance")
    ax2.set_ylim(0, 2)
    ax2.set_xlabel("Frequency [Hz]")
    ax2.set_ylabel("PSD · fs/2")
    ax2.legend()
    ax2.grid(True, which="both", alpha=0.3)
    fig.suptitle("Coloured noise from a PSD model, and whitened")
    path = ctx.output / "noise_coloured_whitened.png"
    fig.savefig(path, dpi=110)
    ctx.say(f"  wrote {path}")
