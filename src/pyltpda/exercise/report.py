"""The exercise report: one HTML file with its plots embedded, and ``summary.json``.

Plots: the telemetry of each day, each injection with the fitted model's response and the
residuals, the MCMC posterior (corner plot, truths marked after unblinding), the noise spectra of
the noise-only day, and the Δg ASD against the LPF and LISA requirements, the published 2016
level and (after unblinding) the injected force noise.  Tables: estimates with σ and the CRB,
after unblinding the truth and the pulls; the rebuild verification done by a second process.
"""

from __future__ import annotations

import base64
import html
import io
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

import pyltpda as lt
from pyltpda.exercise.analysis import Analysis
from pyltpda.exercise.schedule import Truth

__all__ = ["DG_BAND", "dg_comparison", "summary", "write_report"]


#: The band of the Δg level and of the comparison with the injected force noise.
DG_BAND = (1e-3, 30e-3)
PUBLISHED_2016 = 5.2e-15  # m s^-2 Hz^-1/2, 0.7-20 mHz (docs/references.md, LISA Pathfinder: published figures)


def dg_comparison(a: Analysis, truth: Truth | None) -> dict[str, Any]:
    """The Δg level over 1–30 mHz and, with the truth, its ratio to the injected force noise."""
    asd = a.dg_asd
    f = np.asarray(asd.f)
    y = np.asarray(asd.y)
    band = (f >= DG_BAND[0]) & (f <= DG_BAND[1])
    out: dict[str, Any] = {"band": list(DG_BAND), "f": f[band].tolist(), "asd": y[band].tolist(),
                           "level": float(np.sqrt(np.mean(y[band] ** 2)))}
    if truth is not None and truth.dg_f:
        ref = np.exp(np.interp(np.log(f[band]), np.log(truth.dg_f), np.log(truth.dg_asd)))
        ratio = y[band] / ref
        out.update(true_asd=ref.tolist(), ratio=ratio.tolist(),
                   max_deviation=float(np.max(np.abs(ratio - 1))),
                   true_level=float(np.sqrt(np.mean(ref ** 2))))
    return out


def summary(a: Analysis, truth: Truth | None, *, rebuild: Mapping[str, Any] | None = None,
            timing: Mapping[str, float] | None = None, extra: Mapping[str, Any] | None = None
            ) -> dict[str, Any]:
    """The machine-readable summary (``summary.json``)."""
    final = a.final
    params: dict[str, Any] = {}
    for i, name in enumerate(final.names):
        est = float(final.values[i])
        sig = float(final.std[i]) if final.std is not None else float("nan")
        crb = float(a.crb.std[i]) if a.crb.std is not None else float("nan")
        row: dict[str, Any] = {"estimate": est, "sigma": sig, "crb": crb, "sigma_over_crb": sig / crb,
                               "linear_estimate": float(a.linear.values[i]),
                               "linear_sigma": float(a.linear.std[i]) if a.linear.std is not None else None,
                               "true": None, "pull": None}
        if truth is not None:
            tv = float(truth.parameters[name])
            row["true"] = tv
            row["pull"] = (est - tv) / sig
            row["linear_pull"] = (row["linear_estimate"] - tv) / row["linear_sigma"]
        params[name] = row
    out: dict[str, Any] = {
        "exercise": a.exercise,
        "unblinded": truth is not None,
        "commitment": a.commitment,
        "method": final.method,
        "parameters": params,
        "delta_g": dg_comparison(a, truth),
        "days": [{"kind": d.kind, "t0": d.t0, "delivery": d.delivery,
                  "nsecs": float(d.series["x1"].nsecs)} for d in a.days],
        "submitted": dict(a.submitted),
    }
    if a.mcmc is not None:
        out["mcmc"] = {"rhat": [float(v) for v in a.mcmc.rhat] if a.mcmc.rhat is not None else None,
                       "acceptance": [float(v) for v in a.mcmc.acceptance]
                       if a.mcmc.acceptance is not None else None}
    if truth is not None:
        out["truth"] = {"seed": truth.seed, "noise": truth.noise, "realistic": dict(truth.realistic)}
    if rebuild is not None:
        out["rebuild"] = dict(rebuild)
    if timing is not None:
        out["timing"] = {k: round(float(v), 2) for k, v in timing.items()}
    if extra:
        out.update(extra)
    return out


# -- figures ----------------------------------------------------------------------------------

def _png(fig: Any) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    return base64.b64encode(buf.getvalue()).decode()


def _fig_telemetry(a: Analysis) -> Figure:
    fig = Figure(figsize=(10, 2.2 * len(a.days)))
    axes = fig.subplots(len(a.days), 1, squeeze=False)[:, 0]
    for ax, d in zip(axes, a.days, strict=True):
        t = np.asarray(d.series["x1"].x)
        step = max(1, t.size // 4000)
        ax.plot(t[::step] / 3600, d.series["x1"].y[::step] * 1e9, lw=0.6, label="x1")
        ax.plot(t[::step] / 3600, d.series["x12"].y[::step] * 1e9, lw=0.6, label="x12")
        if "guidance" in d.series:
            g = d.series["guidance"]
            gs = max(1, len(g) // 4000)
            ax.plot(np.asarray(g.x)[::gs] / 3600, -g.y[::gs] * 1e9, lw=0.6, ls=":",
                    color="k", label="−guidance")
        ax.set_ylabel("nm")
        ax.set_title(f"{d.kind} day, {d.t0} UTC ({d.delivery} delivery)", fontsize=9)
        ax.legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("time since the day's t0 [h]")
    fig.tight_layout()
    return fig


def _fig_fits(a: Analysis) -> Figure:
    model = lt.ssm_model("LTP", **a.final.as_dict())
    n = len(a.experiments)
    fig = Figure(figsize=(10, 3.2 * n))
    axes = fig.subplots(n, 2, squeeze=False)
    for k, e in enumerate(a.experiments):
        port, inj = next(iter(e["inputs"].items()))
        sim = model.simulate({port: inj}, outputs=["DELAY_IFO.x1", "DELAY_IFO.x12"])
        for j, out in enumerate(("DELAY_IFO.x1", "DELAY_IFO.x12")):
            ax = axes[k, j]
            meas = _raw_output(a, k, j)
            t = np.arange(len(meas)) / float(meas.fs or 10.0) / 3600
            step = max(1, t.size // 4000)
            ax.plot(t[::step], meas.y[::step] * 1e9, lw=0.6, label="measured")
            ax.plot(t[::step], sim[out].y[::step] * 1e9, lw=0.6, ls="--", label="fitted model")
            ax.plot(t[::step], (meas.y - sim[out].y)[::step] * 1e9, lw=0.6, label="residual")
            ax.set_title(f"{port} → {out}", fontsize=9)
            ax.set_ylabel("nm")
            ax.set_xlabel("h")
            ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def _raw_output(a: Analysis, k: int, j: int) -> lt.TimeSeries:
    """The k-th injection's measured x1 (j = 0) or x12 (j = 1), from the start of the injection."""
    day = [d for d in a.days if d.kind in ("x1", "x12")][k]
    series = day.prepared or day.series
    start = len(series["x1"]) - len(a.experiments[k]["outputs"]["WHITENED.x1"])
    return lt.TimeSeries(series[("x1", "x12")[j]].y[start:], fs=series["x1"].fs or 10.0, yunits="m")


def _fig_spectra(a: Analysis) -> Figure:
    fig = Figure(figsize=(8, 4.5))
    ax = fig.subplots()
    for k, s in a.spectra.items():
        f = np.asarray(s.f)
        ok = f > 0
        ax.loglog(f[ok], np.sqrt(np.asarray(s.y)[ok]), lw=0.8, label=f"{k} (noise day)")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("ASD [m Hz$^{-1/2}$]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("noise spectra (Welch, BH92, 10 averages)")
    fig.tight_layout()
    return fig


def _fig_dg(a: Analysis, truth: Truth | None) -> Figure:
    asd = a.dg_asd
    f = np.asarray(asd.f)
    fig = Figure(figsize=(8, 5))
    ax = fig.subplots()
    ax.loglog(f, np.asarray(asd.y) * 1e15, "o-", ms=3, label="Δg (fitted parameters)")
    if truth is not None and truth.dg_f:
        ax.loglog(truth.dg_f, np.asarray(truth.dg_asd) * 1e15, "k--", lw=1,
                  label="injected differential force noise (truth)")
    fb = np.logspace(-3, np.log10(30e-3), 50)
    ax.loglog(fb, lt.lpf.requirement("LPF", fb).y * 1e15, lw=1, label="LPF requirement")
    ax.loglog(f, lt.lpf.requirement("LISA", f).y * 1e15, lw=1, label="LISA requirement (×√2)")
    ax.hlines(PUBLISHED_2016 * 1e15, 0.7e-3, 20e-3, colors="grey", linestyles=":",
              label="Armano et al. 2016: 5.2 fm s⁻² Hz⁻¹ᐟ²")
    ax.axvspan(*DG_BAND, color="0.9", zorder=0)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("Δg ASD [fm s$^{-2}$ Hz$^{-1/2}$]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def _fig_corner(a: Analysis, truth: Truth | None) -> Any:
    p = a.final
    truths = [truth.parameters[n] for n in p.names] if truth is not None else None
    return p.plot(kind="corner", truths=truths)


def _table(s: Mapping[str, Any]) -> str:
    rows = ["<tr><th>parameter</th><th>estimate</th><th>σ</th><th>CRB</th><th>σ/CRB</th>"
            "<th>true</th><th>pull</th></tr>"]
    for name, r in s["parameters"].items():
        true = "sealed" if r["true"] is None else f"{r['true']:.6g}"
        pull = "—" if r["pull"] is None else f"{r['pull']:+.2f}"
        flag = "" if r["pull"] is None or abs(r["pull"]) <= 3 else " class='bad'"
        rows.append(f"<tr{flag}><td>{html.escape(name)}</td><td>{r['estimate']:.8g}</td>"
                    f"<td>{r['sigma']:.3g}</td><td>{r['crb']:.3g}</td><td>{r['sigma_over_crb']:.3f}</td>"
                    f"<td>{true}</td><td>{pull}</td></tr>")
    return "<table>" + "".join(rows) + "</table>"


def _deliveries_table(s: Mapping[str, Any]) -> str:
    d = s["deliveries"]
    rows = ["<tr><th>parameter</th><th>quick stream: estimate ± σ</th><th>pull</th>"
            "<th>full telemetry: estimate ± σ</th><th>pull</th><th>shift / σ(full)</th></tr>"]
    for name, q in d["quick"]["parameters"].items():
        f = s["parameters"][name]
        qp = "—" if q["pull"] is None else f"{q['pull']:+.2f}"
        fp = "—" if f["pull"] is None else f"{f['pull']:+.2f}"
        rows.append(f"<tr><td>{html.escape(name)}</td><td>{q['estimate']:.8g} ± {q['sigma']:.3g}</td>"
                    f"<td>{qp}</td><td>{f['estimate']:.8g} ± {f['sigma']:.3g}</td><td>{fp}</td>"
                    f"<td>{(q['estimate'] - f['estimate']) / f['sigma']:+.2f}</td></tr>")
    sup = "".join(f"<li>{html.escape(o)} → {html.escape(n)}</li>" for o, n in d["superseded"].items())
    return ("<h2>Two deliveries</h2><p>Every day was delivered twice: first the quick-look stream "
            "(decimated to 1 Hz, with telemetry gaps), analysed at once; then the full 10 Hz "
            f"telemetry. The {len(d['superseded'])} results were rebuilt from their own histories with "
            f"the {d['replaced_inputs']} quick-stream inputs replaced by the full delivery (no new "
            "script), and submitted as superseding the quick-look results (the repository's lineage "
            "records it: <code>repo.lineage(uuid).superseded_by</code>).</p><table>"
            + "".join(rows) + "</table><details><summary>superseded results (old → new uuid)"
            "</summary><ul>" + sup + "</ul></details>")


def _bias_table(s: Mapping[str, Any]) -> str:
    eff = s.get("truth", {}).get("realistic") or {}
    rows = "".join(f"<li>{html.escape(k)} = {v:g}</li>" for k, v in eff.items())
    biased = [(n, r["pull"]) for n, r in s["parameters"].items() if r["pull"] is not None and abs(r["pull"]) > 3]
    lines = "".join(f"<li>{html.escape(n)}: biased by {p:+.1f} σ</li>" for n, p in biased)
    return ("<h2>Model mismatch</h2><p>The generator's model had effects the analysis model lacks:</p>"
            f"<ul>{rows}</ul><p>Estimates off the truth by more than 3σ (the biases they cause):</p>"
            f"<ul>{lines or '<li>none</li>'}</ul>")


def write_report(output: Path, a: Analysis, truth: Truth | None, summ: Mapping[str, Any], *,
                 bias_note: str | None = None) -> Path:
    """Write ``report.html`` (plots embedded) and ``summary.json`` into ``output``."""
    output.mkdir(parents=True, exist_ok=True)
    (output / "summary.json").write_text(json.dumps(summ, indent=2, sort_keys=True))
    figs = [("Telemetry of each day", _fig_telemetry(a)),
            ("Injections, the fitted model's response and the residuals", _fig_fits(a)),
            ("Posterior (MCMC)" if a.mcmc is not None else "Gaussian approximation",
             _fig_corner(a, truth)),
            ("Noise spectra of the noise-only day", _fig_spectra(a)),
            ("Δg: differential acceleration of the long noise run", _fig_dg(a, truth))]
    dg = summ["delta_g"]
    rb = summ.get("rebuild")
    parts = [f"<h1>LPF operational exercise {html.escape(a.exercise)}</h1>",
             "<p>Telemetry simulated with sealed parameters, delivered day by day into the "
             "repository, found there by query and analysed blind: linearised fit of the "
             "closed-loop LTP model, Cramér–Rao bound, MCMC, Δg with the fitted parameters.</p>",
             "<h2>Estimates</h2>", _table(summ),
             f"<p>Truth: {'unblinded (commitment checked)' if truth is not None else 'sealed'}."
             f" Commitment sha256:{html.escape(str(a.commitment))}</p>",
             f"<p>Δg level over {dg['band'][0] * 1e3:g}–{dg['band'][1] * 1e3:g} mHz: "
             f"{dg['level'] * 1e15:.2f} fm s⁻² Hz⁻¹ᐟ²"
             + (f"; injected force noise {dg['true_level'] * 1e15:.2f}, largest per-bin deviation "
                f"{100 * dg['max_deviation']:.1f} %" if "max_deviation" in dg else "") + ".</p>"]
    if bias_note:
        parts.append(f"<p class='bad'>{html.escape(bias_note)}</p>")
    if summ.get("truth", {}).get("realistic"):
        parts.append(_bias_table(summ))
    if "deliveries" in summ:
        parts.append(_deliveries_table(summ))
    if rb is not None:
        ok = "agree" if rb.get("agree") else "DO NOT agree"
        parts.append(f"<h2>Rebuild in a second process</h2><p>The {len(rb.get('objects', []))} "
                     f"current submitted results, retrieved from the repository and rebuilt from their "
                     f"histories by a separate process, <b>{ok}</b> with the submitted ones.</p><ul>"
                     + "".join(f"<li>{html.escape(o['name'])}: {html.escape(o['status'])}</li>"
                               for o in rb.get("objects", [])) + "</ul>")
    for title, fig in figs:
        parts.append(f"<h2>{html.escape(title)}</h2><img src='data:image/png;base64,{_png(fig)}'/>")
    page = ("<!DOCTYPE html><html><head><meta charset='utf-8'><title>pyltpda exercise "
            f"{html.escape(a.exercise)}</title><style>body{{font-family:sans-serif;max-width:1100px;"
            "margin:auto}}table{{border-collapse:collapse}}td,th{{border:1px solid #999;padding:3px 8px}}"
            ".bad{{color:#b00}}img{{max-width:100%}}</style></head><body>"
            + "\n".join(parts) + "</body></html>")
    path = output / "report.html"
    path.write_text(page)
    return path
