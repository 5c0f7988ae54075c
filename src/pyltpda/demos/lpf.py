"""Demo part: the LISA Pathfinder closed loop — Bode plot, a simulated noise run, its Δg ASD.

Builds the 1-D LTP (continuous, for the Bode plot) and LPF (discrete 10 Hz, with the 2016 noise
configuration) models from their blocks, checks the state-space loop against the
transfer-function form, simulates a noise run, converts it to Δg with the commanded forces and
plots its ASD (LPF's log-frequency estimator) against the LPF and LISA requirements.  The
controllers are stand-ins and the noise models reconstructions (see docs/lpf.md).
"""

from __future__ import annotations

import numpy as np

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
    # one magnitude/phase pair per unit (m/m and m/N): no axis claims a unit one of its traces lacks
    fig = lt.plot.bode(list(ss.values()), labels=[f"{i} → {o}" for i, o in ss],
                       title="LPF 1-D closed loop (stand-in controllers)")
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
    fr = np.logspace(-4, 0, 200)
    reqs = [lt.lpf.requirement(which, fr) for which in ("LPF", "LISA")]
    fig = lt.iplot(asd, *reqs, markers=["o", None, None], linestyles=["-", "--", ":"], ylim=(1e-15, 1e-10),
                   labels=["simulated Δg (2016 noise configuration)", *(r.name for r in reqs)],
                   title=f"Δg of a {nsecs:.0f} s simulated noise run")
    fig.axes[0].fill_between(asd.f, asd.procinfo["asd_lower"], asd.procinfo["asd_upper"], alpha=0.3,
                             color=fig.axes[0].lines[0].get_color(), label="68 % band")
    fig.axes[0].legend(loc="best")
    path = ctx.output / "lpf_dg_asd.png"
    fig.savefig(path)
    ctx.say(f"  wrote {path}")
