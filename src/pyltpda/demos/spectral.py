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

    fig = lt.iplot(psd, lpsd, colors=["0.6", "C3"], linewidths=[0.8, 1.4],
                   labels=[f"Welch PSD (navs={psd.navs})", "LPSD (log-frequency bins)"],
                   title=f"{data.name}: Welch and LPSD")
    path = ctx.output / "spectral_psd_lpsd.png"
    fig.savefig(path, dpi=110)
    ctx.say(f"  wrote {path}")
