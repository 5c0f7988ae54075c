"""Demo part: a glitch removed, a trend taken out, a segment cut (the preprocessing toolkit)."""

from __future__ import annotations

import numpy as np

import pyltpda as lt
from pyltpda.demos import DemoContext

GLITCH_AT = 12_345  # sample index of the injected glitch
SEGMENT = (100.0, 1900.0)  # seconds from t0


def run(ctx: DemoContext) -> None:
    data = ctx.objects["data"]
    fs = data.fs
    glitch = np.zeros(len(data))
    glitch[GLITCH_AT] = 5e-8
    spike = lt.TimeSeries(glitch, fs=fs, t0=data.t0, toffset=data.toffset, yunits="m", name="glitch")
    drift = lt.TimeSeries.from_expression("1e-12*t + 3e-10", fs=fs, nsecs=data.nsecs, t0=data.t0,
                                          yunits="m", name="drift")
    raw = (data + spike + drift).set_name("x1 raw")
    ctx.say(f"  raw: {raw!r}")

    despiked = raw.spikecleaning(kspike=5.0)
    spikes = despiked.procinfo["spikes"].tolist()
    ctx.say(f"  spikecleaning replaced samples {spikes}")
    ctx.check(spikes == [GLITCH_AT], f"the glitch at sample {GLITCH_AT} is found and nothing else")
    ctx.check(abs(despiked.y[GLITCH_AT] - data.y[GLITCH_AT] - drift.y[GLITCH_AT]) < 5e-10,
              "the glitch sample is replaced by a value on the signal")

    detrended = despiked.detrend(order=1)
    slope = np.polyfit(detrended.x, detrended.y, 1)[0]
    ctx.say(f"  slope after detrend(order=1): {slope:.3g} m/s (drift was 1e-12 m/s)")
    ctx.check(abs(slope) < 1e-15 and abs(detrended.y.mean()) < 1e-20, "the trend is taken out")

    clean, = detrended.split(times=list(SEGMENT))
    clean = clean.set_name("x1 clean")
    ctx.say(f"  segment: {clean!r}, starts {clean.start.isot} UTC")
    ctx.check(len(clean) == int((SEGMENT[1] - SEGMENT[0]) * fs) and clean.t0 == data.t0
              and clean.x[0] == SEGMENT[0], f"segment {SEGMENT[0]:g}–{SEGMENT[1]:g} s cut, t0 kept")
    reference, = data.split(times=list(SEGMENT))
    err = float(np.abs(clean.y - reference.y).max())
    ctx.check(err < 1e-10, f"the clean segment matches the original data to {err:.2g} m "
                           "(less than the 5e-11 m noise level × 2)")
    ctx.check(lt.rebuild(clean).equals(clean), "rebuild of the cleaned series equals it")
    steps = [s.op for s in clean.history.steps()]
    ctx.say("  history: " + " → ".join(dict.fromkeys(steps)))
    ctx.objects["clean"] = clean

    fig = lt.iplot(raw, clean, title="preprocessing: raw (glitch, drift) and clean segment")
    fig.savefig(ctx.output / "preprocessing_clean.png")
    ctx.say(f"  wrote {ctx.output / 'preprocessing_clean.png'}")
