"""Demo part: the LISA Pathfinder closed loop — Bode plot, a simulated noise run, its Δg ASD.

Builds the 1-D LTP (continuous, for the Bode plot) and LPF (discrete 10 Hz, with the 2016 noise
configuration) models from their blocks, checks the state-space loop against the
transfer-function form, simulates a noise run, converts it to Δg with the commanded forces and
plots its ASD (LPF's log-frequency estimator) against the LPF and LISA requirements.  The
controllers are stand-ins and the noise models reconstructions (see docs/lpf.md).
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

import pyltpda as lt
from pyltpda.demos import DemoContext

OUTS = ["DELAY_IFO.x1", "DELAY_IFO.x12", "DFACS.sc_x", "DFACS.tm2_x"]
NOISE = dict.fromkeys(("DIST_IFO_READOUT_NOISE", "DIST_TM_NOISE", "DIST_FEEPS_NOISE", "DIST_CAPACT_NOISE"), 1.0)


def run(ctx: DemoContext) -> None:
    ltp = lt.ssm_model("LTP", continuous=True)
    ctx.say(repr(ltp))
    f = np.logspace(-4, 0, 400)
    paths = [("GUIDANCE.ifo_x1", "DELAY_IFO.x1"), ("GUIDANCE.ifo_x12", "DELAY_IFO.x12"),
             ("GUIDANCE.ifo_x1", "DELAY_IFO.x12"), ("DIST_TM.tm2_x", "DELAY_IFO.x12")]
    ss = {p: ltp.bode(p[0], p[1], f=f)[f"{p[0]}->{p[1]}"] for p in paths}
    tf = lt.lpf.tf_model()
    worst = max(float(np.max(np.abs(tf.bode(i, o, f=f)[f"{i}->{o}"].y / ss[(i, o)].y - 1)))
                for i, o in paths)
    ctx.check(worst < 1e-8, f"assembled LTP = transfer-function form (max rel diff {worst:.1e})")
    fig = Figure(figsize=(8, 6))
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    for (i, o), h in ss.items():
        ax1.loglog(h.f, np.abs(h.y), label=f"{i} → {o} [{lt.format_unit(h.yunits)}]")
        ax2.semilogx(h.f, np.degrees(np.angle(h.y)))
    ax1.set_ylabel("|H|")
    ax2.set_ylabel("phase [deg]")
    ax2.set_xlabel("frequency [Hz]")
    ax1.legend(fontsize=7)
    for ax in (ax1, ax2):
        ax.grid(True, which="both", alpha=0.3)
    fig.suptitle("LPF 1-D closed loop (stand-in controllers)")
    path = ctx.output / "lpf_bode.png"
    fig.savefig(path)
    ctx.say(f"  wrote {path}")

    lpf = lt.ssm_model("LPF")
    nsecs = 40000.0
    out = lpf.simulate(noise=NOISE, nsecs=nsecs, outputs=OUTS, seed=20160607,
                       t0="2016-03-01T00:00:00")
    _a1, a12 = lt.lpf.ifo2acc(out["DELAY_IFO.x1"], out["DELAY_IFO.x12"], f_sc=out["DFACS.sc_x"],
                             f_x2=out["DFACS.tm2_x"])
    asd = lt.lpf.dg_asd(a12)
    ctx.objects["lpf_dg_asd"] = asd
    band = (asd.f >= 0.7e-3) & (asd.f <= 20e-3)
    level = float(asd.y[band].mean())
    # a 4e4 s run has 5 bins in the band with >= 9 averages: the band mean scatters by ~7 %
    ctx.check(abs(level / 5.2e-15 - 1) < 0.3,
              f"Delta g between 0.7 and 20 mHz: {level * 1e15:.2f} fm s^-2 Hz^-1/2 (2016: 5.2)")
    fig = Figure(figsize=(8, 5))
    ax = fig.subplots()
    lo, hi = asd.procinfo["asd_lower"], asd.procinfo["asd_upper"]
    ax.fill_between(asd.f, lo, hi, alpha=0.3, label="68 % band")
    ax.loglog(asd.f, asd.y, "o-", label="simulated Δg (2016 noise configuration)")
    fr = np.logspace(-4, 0, 200)
    for which, style in (("LPF", "--"), ("LISA", ":")):
        r = lt.lpf.requirement(which, fr)
        ax.loglog(r.f, r.y, style, label=r.name)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("Δg ASD [m s⁻² Hz⁻¹ᐟ²]")
    ax.set_ylim(1e-15, 1e-10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.suptitle(f"Δg of a {nsecs:.0f} s simulated noise run")
    path = ctx.output / "lpf_dg_asd.png"
    fig.savefig(path)
    ctx.say(f"  wrote {path}")
