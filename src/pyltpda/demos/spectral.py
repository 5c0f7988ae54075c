"""Demo part: a Welch PSD and an LPSD of the demo data, plotted together."""

from __future__ import annotations

import numpy as np

import pyltpda as lt
from pyltpda.demos import DemoContext


def run(ctx: DemoContext) -> None:
    data = ctx.objects["data"]
    psd = data.psd(navs=16)
    lpsd = data.lpsd()
    ctx.objects["psd"] = psd
    ctx.objects["lpsd"] = lpsd
    ctx.say(f"  psd : {psd!r}, navs={psd.navs}, enbw={psd.enbw:.3g} Hz, window {psd.procinfo['win']}")
    ctx.say(f"  lpsd: {lpsd!r}, averages {int(lpsd.navs.min())}–{int(lpsd.navs.max())}")

    # the 0.05 Hz line stands out in both
    for name, s in (("psd", psd), ("lpsd", lpsd)):
        f_peak = s.f[np.argmax(s.y)]
        ctx.check(abs(f_peak - 0.05) < 3 * float(np.max(np.atleast_1d(s.enbw))),
                  f"{name}: the strongest line is at {f_peak:.4g} Hz (the 0.05 Hz signal)")
    # both estimators agree on the white noise floor between 0.5 and 4 Hz
    band_p = (psd.f > 0.5) & (psd.f < 4)
    band_l = (lpsd.f > 0.5) & (lpsd.f < 4)
    ratio = float(np.median(lpsd.y[band_l]) / np.median(psd.y[band_p]))
    ctx.check(abs(ratio - 1) < 0.1, f"LPSD and PSD agree on the noise floor (ratio {ratio:.3f})")
    ctx.check(lt.rebuild(lpsd).equals(lpsd), "the LPSD rebuilds from its history bit for bit")

    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 4.5), layout="constrained")
    ax = fig.add_subplot(1, 1, 1)
    unit = lt.format_unit(data.yunits)
    ax.loglog(psd.f[1:], np.sqrt(psd.y[1:]), lw=0.8, color="0.6", label=f"Welch ASD (navs={psd.navs})")
    ax.loglog(lpsd.f, np.sqrt(lpsd.y), lw=1.4, color="C3", label="LPSD ASD (log-frequency bins)")
    ax.set_xlabel("Frequency [Hz]")
    ax.set_ylabel(f"ASD [{unit} Hz^-1/2]")
    ax.set_title(f"{data.name}: Welch and LPSD")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    path = ctx.output / "spectral_psd_lpsd.png"
    fig.savefig(path, dpi=110)
    ctx.say(f"  wrote {path}")
