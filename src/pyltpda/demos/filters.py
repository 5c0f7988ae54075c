"""Demo part: a pole-zero model, an IIR filter designed from it, applied to the data; a Bode plot."""

from __future__ import annotations

import numpy as np

import pyltpda as lt
from pyltpda.demos import DemoContext


def _bode(model: lt.PZModel, flt: lt.MIIR, f: np.ndarray):
    return lt.plot.bode(model, flt, f=f, labels=[f"{model.name} (analog)", f"MIIR at fs={flt.fs:g} Hz (bilinear)"],
                        linestyles=["-", "--"],
                        title="Bode plot of the pole-zero model and its digital filter")


def run(ctx: DemoContext) -> None:
    data = ctx.objects["data"]
    fs = data.fs
    # A second-order lowpass (a damped resonance at 0.2 Hz, Q = 2) from m to m, plus a real zero
    model = lt.PZModel(gain=1.0, poles=[(0.2, 2.0), 1.0], zeros=[2.0], iunits="m", ounits="m",
                       name="resonance")
    ctx.say(repr(model))
    flt = lt.MIIR.from_model(model, fs=fs, prewarp=0.05, name="resonance IIR")
    ctx.say(repr(flt))
    r_model, r_filter = model.resp([0.05]), flt.resp([0.05])
    ctx.check(abs(r_filter.y[0] / r_model.y[0] - 1) < 1e-12,
              "digital response equals the analog one at the 0.05 Hz pre-warp frequency")
    out = data.filter(flt, initial="steady").set_name("filtered")
    ctx.say(repr(out))
    # the 0.05 Hz sine passes with the model's gain and phase
    t = out.t
    c = np.exp(-2j * np.pi * 0.05 * t)
    ratio = np.sum(out.y[2000:] * c[2000:]) / np.sum(data.y[2000:] * c[2000:])
    ctx.check(abs(ratio / r_model.y[0] - 1) < 0.02,
              f"the 0.05 Hz line is scaled by H(0.05 Hz) = {abs(r_model.y[0]):.4f}∠"
              f"{np.degrees(np.angle(r_model.y[0])):.1f}° (measured {abs(ratio):.4f}∠"
              f"{np.degrees(np.angle(ratio)):.1f}°)")
    half = len(data) // 2
    a = lt.TimeSeries(data.y[:half], fs=fs, yunits=data.yunits).filter(flt)
    b = lt.TimeSeries(data.y[half:], fs=fs, yunits=data.yunits).filter(flt, state=a.procinfo["state"])
    whole = lt.TimeSeries(data.y, fs=fs, yunits=data.yunits).filter(flt)
    ctx.check(np.allclose(np.concatenate([a.y, b.y]), whole.y, rtol=0, atol=1e-12 * np.max(np.abs(whole.y))),
              "filtering in two halves (passing the state) equals filtering the whole series")
    ctx.check(lt.rebuild(out).equals(out), "the filtered series rebuilds from its history")
    fig = _bode(model, flt, np.logspace(-3, np.log10(fs / 2 * 0.999), 400))
    path = ctx.output / "filters_bode.png"
    fig.savefig(path)
    ctx.say(f"  wrote {path}")
    # fit the model's response back by vector fitting
    meas = model.resp(f1=1e-3, f2=4.0, nf=400)
    fit = lt.sdomain_fit(meas, min_order=1, max_order=6, fittol=1e-8)
    ctx.check(fit.procinfo["order"] == 3 and fit.procinfo["relerr"] < 1e-8,
              f"sdomain_fit recovers the 3-pole model (order {fit.procinfo['order']}, "
              f"relative error {fit.procinfo['relerr']:.1e})")
    ctx.objects["filters_model"] = model
    ctx.objects["filters_miir"] = flt
    ctx.objects["filtered"] = out
