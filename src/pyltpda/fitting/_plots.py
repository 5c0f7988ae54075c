"""Figures of fit results: corner plots, chain traces, fit and residuals (matplotlib Figure only)."""

from __future__ import annotations

from typing import Any

import numpy as np

from pyltpda.errors import ParameterError
from pyltpda.units import format_unit

__all__ = ["corner", "plot_pest"]


def _label(name: str, unit: Any) -> str:
    text = format_unit(unit)
    return f"{name} [{text}]" if text else name


def corner(samples: np.ndarray | None, names: list[str], *, mean: np.ndarray | None = None,
           cov: np.ndarray | None = None, truths: Any = None, bins: int = 30,
           labels: list[str] | None = None, title: str = "") -> Any:
    """A corner plot: 1-D histograms on the diagonal, 2-D histograms below.

    With ``samples`` None, draws the Gaussian N(mean, cov): densities on the
    diagonal and the 1σ and 2σ ellipses below.
    """
    from matplotlib.figure import Figure

    p = len(names)
    labels = labels or names
    size = min(2.4 * p, 12.0)
    fig = Figure(figsize=(max(size, 3.0), max(size, 3.0)), layout="constrained")
    axes = fig.subplots(p, p, squeeze=False)
    truths_a = None if truths is None else np.asarray(truths, dtype=float).reshape(-1)
    if samples is None and (mean is None or cov is None):
        raise ValueError("corner: give samples, or mean and cov")
    if samples is not None:
        lo = np.percentile(samples, 0.5, axis=0)
        hi = np.percentile(samples, 99.5, axis=0)
    else:
        assert mean is not None and cov is not None
        s = np.sqrt(np.clip(np.diag(cov), 0, None))
        lo, hi = mean - 3.5 * s, mean + 3.5 * s
    span = np.where(hi > lo, hi - lo, np.abs(lo) * 1e-6 + 1e-300)
    lo, hi = lo - 0.05 * span, hi + 0.05 * span
    for i in range(p):
        for j in range(p):
            ax = axes[i, j]
            if j > i:
                ax.set_visible(False)
                continue
            if i == j:
                if samples is not None:
                    ax.hist(samples[:, i], bins=bins, range=(lo[i], hi[i]), color="C0",
                            histtype="stepfilled", alpha=0.6)
                else:
                    assert mean is not None and cov is not None
                    x = np.linspace(lo[i], hi[i], 200)
                    sd = np.sqrt(cov[i, i]) if cov[i, i] > 0 else 1.0
                    ax.plot(x, np.exp(-0.5 * ((x - mean[i]) / sd) ** 2), color="C0")
                ax.set_yticks([])
            else:
                if samples is not None:
                    ax.hist2d(samples[:, j], samples[:, i], bins=bins,
                              range=[[lo[j], hi[j]], [lo[i], hi[i]]], cmap="Blues")
                else:
                    assert mean is not None and cov is not None
                    sub = cov[np.ix_([j, i], [j, i])]
                    w, v = np.linalg.eigh(sub)
                    t = np.linspace(0, 2 * np.pi, 200)
                    for k in (1.0, 2.0):
                        pts = (v @ (np.sqrt(np.clip(w, 0, None))[:, None]
                                    * np.vstack([np.cos(t), np.sin(t)]))) * k
                        ax.plot(mean[j] + pts[0], mean[i] + pts[1], color="C0")
                ax.set_ylim(lo[i], hi[i])
                if truths_a is not None:
                    ax.axhline(truths_a[i], color="C3", lw=0.8)
            ax.set_xlim(lo[j], hi[j])
            if truths_a is not None:
                ax.axvline(truths_a[j], color="C3", lw=0.8)
            if i == p - 1:
                ax.set_xlabel(labels[j])
            else:
                ax.set_xticklabels([])
            if j == 0 and i > 0:
                ax.set_ylabel(labels[i])
            elif j > 0 or i == 0:
                ax.set_yticklabels([]) if i != j else None
    if title:
        fig.suptitle(title)
    return fig


def _traces(pest: Any) -> Any:
    from matplotlib.figure import Figure

    chains = pest.chains
    p = chains.shape[2]
    fig = Figure(figsize=(8, 1.8 * (p + 1)), layout="constrained")
    axes = fig.subplots(p + 1, 1, sharex=True, squeeze=False)[:, 0]
    n = np.arange(chains.shape[1])
    for c in range(chains.shape[0]):
        axes[0].plot(n, pest.logpost[c], lw=0.6)
        for i in range(p):
            axes[i + 1].plot(n, chains[c, :, i], lw=0.6)
    axes[0].set_ylabel("log posterior")
    for i in range(p):
        axes[i + 1].set_ylabel(_label(pest.names[i], pest.units[i]))
    for ax in axes:
        if pest.burnin:
            ax.axvline(pest.burnin, color="k", ls="--", lw=0.8)
    axes[-1].set_xlabel("sample")
    return fig


def _fit_figure(pest: Any) -> Any:
    from matplotlib.figure import Figure

    fit = pest._fit
    x, y, yfit = fit["x"], fit["y"], fit["yfit"]
    dy = fit.get("dy")
    data = pest._fitdata
    xunits = getattr(data, "xunits", "") if pest.model is None or pest.model.get("kind") != "line" \
        else pest.info.get("xunits", "")
    yunits = getattr(data, "yunits", "")
    complex_ = np.iscomplexobj(y) or np.iscomplexobj(yfit)
    logxy = type(data).__name__ == "FrequencySeries"
    fig = Figure(figsize=(8, 6), layout="constrained")
    ax, axr = fig.subplots(2, 1, sharex=True, height_ratios=[2, 1])
    if complex_:
        ax.plot(x, np.abs(y), ".", ms=3, label="|data|")
        ax.plot(x, np.abs(yfit), "-", label="|fit|")
        axr.plot(x, np.abs(y - yfit), ".", ms=3)
        axr.set_ylabel(_label("|residual|", yunits))
    else:
        if dy is not None and y.size <= 2000:
            ax.errorbar(x, y, yerr=dy, fmt=".", ms=3, lw=0.6, label="data")
        else:
            ax.plot(x, y, ".", ms=3, label="data")
        order = np.argsort(x)
        ax.plot(x[order], yfit[order], "-", label="fit")
        r = y - yfit
        if dy is not None and np.all(dy > 0):
            axr.plot(x, r / dy, ".", ms=3)
            axr.set_ylabel("residual / dy")
        else:
            axr.plot(x, r, ".", ms=3)
            axr.set_ylabel(_label("residual", yunits))
        axr.axhline(0.0, color="k", lw=0.6)
    if logxy:
        ax.set_xscale("log")
        if complex_ or np.all(y > 0):
            ax.set_yscale("log")
    ax.set_ylabel(_label("y", yunits))
    axr.set_xlabel(_label("x", xunits))
    ax.legend()
    ax.set_title(f"{pest.method}: " + ", ".join(
        f"{n}={v:.4g}" for n, v in zip(pest.names, pest.values, strict=True))[:120])
    return fig


def plot_pest(pest: Any, *, kind: str | None = None, truths: Any = None, bins: int = 30,
              filename: Any = None) -> Any:
    """The default figure of a Pest (see :meth:`Pest.plot`)."""
    if kind is None:
        if pest.chains is not None:
            kind = "corner"
        elif pest._fit is not None and "yfit" in pest._fit:
            kind = "fit"
        else:
            kind = "corner"
    labels = [_label(n, un) for n, un in zip(pest.names, pest.units, strict=True)]
    if kind == "corner":
        if pest.chains is not None:
            fig = corner(pest.chain, list(pest.names), truths=truths, bins=bins, labels=labels,
                         title=pest.name or pest.method)
        elif pest.cov is not None:
            fig = corner(None, list(pest.names), mean=np.asarray(pest.values), cov=np.asarray(pest.cov),
                         truths=truths, labels=labels, title=pest.name or pest.method)
        else:
            raise ParameterError("plot: this Pest has neither a chain nor a covariance")
    elif kind == "trace":
        if pest.chains is None:
            raise ParameterError("plot(kind='trace') needs MCMC chains")
        fig = _traces(pest)
    elif kind == "fit":
        if pest._fit is None or "yfit" not in pest._fit:
            raise ParameterError("plot(kind='fit') needs a curve fit")
        fig = _fit_figure(pest)
    else:
        raise ParameterError(f"kind={kind!r} must be 'corner', 'trace' or 'fit'")
    if filename is not None:
        fig.savefig(filename)
    return fig
