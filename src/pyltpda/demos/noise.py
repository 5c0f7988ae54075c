"""Demo part: coloured noise from a PSD model and its whitened version, spectra against the model."""

from __future__ import annotations

import astropy.units as u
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
    # few averages, fine resolution: below 3 mHz the model falls as f^-6, and the default 100
    # averages would smear the window's main lobe over a decade of that slope (a 5x bias at 1 mHz)
    sx = x.lpsd(kdes=10, jdes=300)
    sw = w.lpsd(jdes=150)  # white: no slope to smear, so the default 100 averages
    hi = (sx.f > 1e-2) & (sx.f < 4)
    ratio = float(np.mean(sx.y[hi] / np.interp(sx.f[hi], f, S)))
    ctx.check(abs(ratio - 1) < 0.05, f"generated PSD / model above 10 mHz = {ratio:.3f}")
    flat = float(np.mean(sw.y[(sw.f > 1e-3) & (sw.f < 4)]) * fs / 2)
    ctx.check(abs(flat - 1) < 0.05, f"whitened PSD · fs/2 = {flat:.3f} (unit-variance white noise)")
    ctx.check(lt.rebuild(x).equals(x), "the coloured series rebuilds from its seed bit for bit")

    # drawn with pyltpda's own plots, into one two-panel layout (axes=)
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 6), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    band = (float(sx.f[0]), fs / 2)
    lt.iplot(sx.sqrt(), model.sqrt(), axes=top, labels=["noisegen1d (LPSD)", "model"],
             colors=["C0", "k"], linestyles=["-", "--"], linewidths=[1.2, 0.8], xlim=band)
    white = lt.FrequencySeries(np.ones(sw.f.size), f=sw.f, name="white, unit variance")
    lt.iplot(sw * (fs / 2 * u.Hz), white, axes=bottom, labels=["whiten1d (LPSD · fs/2)", "white, unit variance"],
             colors=["C3", "k"], linestyles=["-", "--"], linewidths=[1.2, 0.8], yscale="linear",
             ylim=(0, 2), xlim=band)
    fig.suptitle("Coloured noise from a PSD model, and whitened")
    path = ctx.output / "noise_coloured_whitened.png"
    fig.savefig(path, dpi=110)
    ctx.say(f"  wrote {path}")
