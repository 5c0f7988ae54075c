"""Figures of fit results, drawn with :mod:`pyltpda.plot` (one Figure type, ``axes=``, ``title=``,
``filename=`` everywhere): corner plots of chains or of the Gaussian approximation, chain traces,
and the data with the fit and its residuals."""

from __future__ import annotations

from typing import Any

import numpy as np

from pyltpda.errors import ParameterError
from pyltpda.plot import _figure

__all__ = ["gaussian_corner", "plot_pest"]


def gaussian_corner(mean: np.ndarray, cov: np.ndarray, labels: list[str], *, truths: Any = None,
                    axes: Any = None) -> Any:
    """Corner plot of N(mean, cov): densities on the diagonal, the 1σ and 2σ ellipses below."""
    p = mean.size
    if axes is None:
        size = max(min(2.4 * p, 12.0), 3.0)
        fig, grid = _figure.new_figure(p, p, figsize=(size, size))
        flat = list(grid.flat)
    else:
        flat = _figure.target_axes(axes, p * p, "Pest.plot")
        fig = _figure.figure_of(flat[0])
    truths_a = None if truths is None else np.asarray(truths, dtype=float).reshape(-1)
    s = np.sqrt(np.clip(np.diag(cov), 0, None))
    lo, hi = mean - 3.5 * s, mean + 3.5 * s
    span = np.where(hi > lo, hi - lo, np.abs(lo) * 1e-6 + 1e-300)
    lo, hi = lo - 0.05 * span, hi + 0.05 * span
    t = np.linspace(0, 2 * np.pi, 200)
    for i in range(p):
        for j in range(p):
            ax = flat[i * p + j]
            if j > i:
                ax.set_visible(False)
                continue
            if i == j:
                x = np.linspace(lo[i], hi[i], 200)
                sd = s[i] if s[i] > 0 else 1.0
                ax.plot(x, np.exp(-0.5 * ((x - mean[i]) / sd) ** 2), color="C0")
                ax.set_yticks([])
            else:
                w, v = np.linalg.eigh(cov[np.ix_([j, i], [j, i])])
                for k in (1.0, 2.0):
                    pts = (v @ (np.sqrt(np.clip(w, 0, None))[:, None] * np.vstack([np.cos(t), np.sin(t)]))) * k
                    ax.plot(mean[j] + pts[0], mean[i] + pts[1], color="C0")
                ax.set_ylim(lo[i], hi[i])
                if truths_a is not None:
                    ax.axhline(truths_a[i], color="C3", lw=0.8)
                if j == 0:
                    ax.set_ylabel(labels[i])
                else:
                    ax.set_yticklabels([])
            ax.set_xlim(lo[j], hi[j])
            if truths_a is not None:
                ax.axvline(truths_a[j], color="C3", lw=0.8)
            if i == p - 1:
                ax.set_xlabel(labels[j])
            else:
                ax.set_xticklabels([])
    return fig


def _fit_data(pest: Any) -> Any:
    """The fitted data as a data object on the fit's x (the series itself when it is one)."""
    from pyltpda.objects import FrequencySeries, TimeSeries, XYData

    fit = pest._fit
    data = pest._fitdata
    x = np.asarray(fit["x"])
    if isinstance(data, TimeSeries | FrequencySeries | XYData) and len(data) == x.size \
            and np.array_equal(np.asarray(data.x, dtype=float), x.astype(float)):
        return data
    xunits = pest.info.get("xunits", "") if pest.model is not None and pest.model.get("kind") == "line" \
        else getattr(data, "xunits", "")
    return XYData(np.asarray(fit["y"]), x=x, dy=fit.get("dy"), xunits=xunits or "",
                  yunits=getattr(data, "yunits", ""), name=getattr(data, "name", "") or "data")


def plot_pest(pest: Any, *, kind: str | None = None, truths: Any = None, bins: int = 30,
              axes: Any = None, title: str | None = None, filename: Any = None) -> Any:
    """The default figure of a Pest (see :meth:`Pest.plot`)."""
    from pyltpda.plot.fit import corner, fit_residuals, trace
    from pyltpda.units import format_unit

    if kind is None:
        kind = "fit" if pest.chains is None and pest._fit is not None and "yfit" in pest._fit else "corner"
    names, units = list(pest.names), list(pest.units)
    heading = title if title is not None else (pest.name or pest.method)
    if kind == "corner":
        if pest.chains is not None:
            return corner(pest.chains, names, units=units, truths=truths, bins=bins, burn=pest.burnin,
                          axes=axes, title=heading, filename=filename)
        if pest.cov is None:
            raise ParameterError("plot: this Pest has neither a chain nor a covariance")
        labels = [f"{n} [{format_unit(un)}]" if format_unit(un) else n for n, un in zip(names, units, strict=True)]
        fig = gaussian_corner(np.asarray(pest.values), np.asarray(pest.cov), labels, truths=truths, axes=axes)
        return _figure.finish(fig, title=heading, filename=filename)
    if kind == "trace":
        if pest.chains is None:
            raise ParameterError("plot(kind='trace') needs MCMC chains")
        p = len(names)
        if axes is None:  # the log posterior on top, then one panel per parameter
            fig, grid = _figure.new_figure(p + 1, 1, sharex=True, figsize=(8.0, 1.8 * (p + 1)))
            flat = list(grid[:, 0])
        else:
            flat = _figure.target_axes(axes, p + 1, "Pest.plot")
            fig = _figure.figure_of(flat[0])
        steps = np.arange(pest.chains.shape[1])
        for c in range(pest.chains.shape[0]):
            flat[0].plot(steps, pest.logpost[c], lw=0.6)
        flat[0].set_ylabel("log posterior")
        if pest.burnin:
            flat[0].axvline(pest.burnin, color="k", ls="--", lw=0.8)
        trace(pest.chains, names, units=units, burn=pest.burnin, truths=truths, axes=flat[1:])
        return _figure.finish(fig, title=heading, filename=filename)
    if kind == "fit":
        if pest._fit is None or "yfit" not in pest._fit:
            raise ParameterError("plot(kind='fit') needs a curve fit")
        return fit_residuals(_fit_data(pest), np.asarray(pest._fit["yfit"]), axes=axes,
                             labels=("data", "fit"), title=heading, filename=filename)
    raise ParameterError(f"kind={kind!r} must be 'corner', 'trace' or 'fit'")
