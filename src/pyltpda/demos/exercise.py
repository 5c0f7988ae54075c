"""Demo part (the main job): the operational exercise, generated and analysed blind.

A four-day mission (noise only, x1 injection, x12 injection, long noise run) simulated with
sealed parameters, delivered into an SQLite repository twice a day (the quick-look stream, then
the full telemetry), found there by the analysis, fitted (linearised fit, CRB, MCMC) on the quick
stream, converted to Δg, rebuilt on the full telemetry (superseding the quick-look results),
verified in a second process and unblinded:
``report.html``, ``summary.json``, ``repository.db`` and ``sealed/truth.db`` in the output
folder (docs/exercise.md).
"""

from __future__ import annotations

import time

from pyltpda.demos import DemoContext


def run(ctx: DemoContext) -> None:
    from pyltpda.exercise.run import run_exercise

    t = time.perf_counter()
    res = run_exercise(ctx.output, seed=1)
    s = res.summary
    ctx.say(f"  exercise {s['exercise']}: {len(s['days'])} days, {time.perf_counter() - t:.0f} s")
    for name, r in s["parameters"].items():
        ctx.say(f"    {name:18s} {r['estimate']:.8g} ± {r['sigma']:.2g} (CRB {r['crb']:.2g}); "
                f"true {r['true']:.8g}, pull {r['pull']:+.2f}")
    pulls = [abs(r["pull"]) for r in s["parameters"].values()]
    ratios = [abs(r["sigma_over_crb"] - 1) for r in s["parameters"].values()]
    ctx.check(max(pulls) < 3, f"every parameter within 3σ of the sealed truth (largest {max(pulls):.2f})")
    ctx.check(max(ratios) < 0.3, f"MCMC σ within 30 % of the CRB (largest deviation {max(ratios):.1%})")
    dg = s["delta_g"]
    ctx.check(dg["max_deviation"] < 0.1,
              f"Δg = injected force noise over 1–30 mHz within 10 % ({dg['max_deviation']:.1%}); "
              f"level {dg['level'] * 1e15:.2f} fm s^-2 Hz^-1/2")
    d = s["deliveries"]
    moved = max(abs(q["estimate"] - s["parameters"][n]["estimate"]) / s["parameters"][n]["sigma"]
                for n, q in d["quick"]["parameters"].items())
    ctx.check(len(d["superseded"]) == len(s["submitted"]),
              f"the {len(d['superseded'])} quick-look results rebuilt on the full telemetry and "
              f"superseded in the repository (largest change {moved:.1f} σ)")
    ctx.check(bool(s["rebuild"]["agree"]), "every current result rebuilt in a second process agrees")
    ctx.say(f"  wrote {res.report} and {res.report.parent / 'summary.json'}")
