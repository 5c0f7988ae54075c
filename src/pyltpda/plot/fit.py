"""Plots of fit results: data with the fitted model and residuals; MCMC chains (corner, trace).

These are the helpers that fit results (``lt.Pest.plot()``) call; they take
plain arrays and data objects, so they work for any fitter:

* :func:`fit_residuals` — data and model together, residuals underneath
  (normalised by ``dy`` when the data have uncertainties);
* :func:`corner` — the one- and two-parameter marginal distributions of samples;
* :func:`trace` — each parameter's samples against step, one line per chain.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from pyltpda.errors import ParameterError
from pyltpda.plot._figure import figure_of, finish, new_figure, target_axes
from pyltpda.plot._style import axis_label, check_limits, check_scale

__all__ = ["corner", "fit_residuals", "trace"]

#: Fractions of a 2-D Gaussian inside its 1σ and 2σ contours: 1 − exp(−k²/2).
SIGMA_LEVELS_2D = (1.0 - np.exp(-0.5), 1.0 - np.exp(-2.0))


def _model_values(data: Any, model: Any, x: np.ndarray) -> np.ndarray:
    from pyltpda.models.base import TransferObject
    from pyltpda.objects.data import DataObject

    if isinstance(model, TransferObject):
        return np.asarray(model._response(np.asarray(x, dtype=float)), dtype=complex)
    if isinstance(model, DataObject):
        values = np.asarray(model.y).reshape(-1)
        if model.yunits != data.yunits:
            try:
                values = values * float(model.yunits.to(data.yunits))
            except Exception:
                raise ParameterError(f"fit_residuals: the model is in [{model.yunits}] but the data in "
                                     f"[{data.yunits}]") from None
    elif callable(model):
        values = np.asarray(model(np.asarray(x)))
    else:
        values = np.asarray(model)
    values = values.reshape(-1) if values.ndim else np.full(len(x), values)
    if values.size != len(x):
        raise ParameterError(f"fit_residuals: the model has {values.size} values for {len(x)} data points")
    return values


def fit_residuals(data: Any, model: Any, *, normalized: bool | None = None, axes: Any = None,
                  title: str | None = None, filename: Any = None,
                  labels: Sequence[str] = ("data", "model"), xscale: str | None = None,
                  yscale: str | None = None, xlim: Any = None) -> Any:
    """Data and fitted model in one panel, the residuals (data − model) below.

    Parameters
    ----------
    data : TimeSeries, FrequencySeries or XYData
        The fitted data (``dy``, when present, gives error bars and the
        normalisation of the residuals).
    model : data object, model/filter, callable or array
        The fit on the data's x: a data object of the same length, a model or
        filter (evaluated at the data's frequencies), ``f(x) -> y``, or values.
    normalized : bool, optional
        Residuals in units of ``dy`` (default: when the data have ``dy``).
    axes : two matplotlib Axes, optional
        (data and model, residuals).
    title : str, optional
    filename : path, optional
    labels : (str, str)
        Legend entries of the data and the model.
    xscale, yscale : {"linear", "log"}, optional
        Default: log-log for spectra, linear otherwise.
    xlim : (low, high), optional

    Returns
    -------
    pyltpda.plot.Figure
        Axes 0: data and model; axes 1: residuals.

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> x = np.linspace(0, 1, 11)
    >>> data = lt.XYData(2 * x + 0.1 * np.cos(7 * x), x=x, yunits="m", dy=0.1, name="d")
    >>> fig = lt.plot.fit_residuals(data, 2 * x)
    >>> fig.axes[1].get_ylabel()
    'Normalised residual [σ]'
    """
    from pyltpda.objects import FrequencySeries, TimeSeries, XYData

    if not isinstance(data, TimeSeries | FrequencySeries | XYData):
        raise ParameterError(f"fit_residuals: data must be a TimeSeries, FrequencySeries or XYData, "
                             f"got {type(data).__name__}")
    if len(labels) != 2:
        raise ParameterError(f"fit_residuals: labels={labels!r} must be two strings (data, model)")
    spectral = isinstance(data, FrequencySeries)
    x = np.asarray(data.x, dtype=float)
    y = np.asarray(data.y).reshape(-1)
    dy = None if data.dy is None else np.asarray(data.dy, dtype=float).reshape(-1)
    m = _model_values(data, model, x)
    normalized = (dy is not None) if normalized is None else bool(normalized)
    if normalized and dy is None:
        raise ParameterError("fit_residuals: normalized=True needs data with dy")
    cplx = np.iscomplexobj(y) or np.iscomplexobj(m)
    logx = (check_scale(xscale, "xscale", where="fit_residuals") or ("log" if spectral else "linear")) == "log"
    logy = (check_scale(yscale, "yscale", where="fit_residuals")
            or ("log" if spectral and (cplx or np.all(y[x > 0].real > 0)) else "linear")) == "log"
    if axes is None:
        fig, grid = new_figure(2, 1, sharex=True, figsize=(8.0, 5.5))
        top, bottom = grid[0, 0], grid[1, 0]
    else:
        top, bottom = target_axes(axes, 2, "fit_residuals")
        fig = figure_of(top)
    keep = x > 0 if logx else np.ones(x.shape, dtype=bool)
    shown_y = np.abs(y) if cplx else y.real
    shown_m = np.abs(m) if cplx else m.real
    if dy is not None:
        top.errorbar(x[keep], shown_y[keep], yerr=dy[keep], fmt="o", markersize=3, label=labels[0],
                     color="C0", elinewidth=0.8)
    else:
        top.plot(x[keep], shown_y[keep], "o", markersize=3, label=labels[0], color="C0")
    top.plot(x[keep], shown_m[keep], "-", label=labels[1], color="C1")
    top.set_ylabel(axis_label("Magnitude" if cplx else "Value", data.yunits))
    resid = y - m
    if normalized:
        assert dy is not None
        r = np.abs(resid) / dy if cplx else resid.real / dy
        rlabel = "Normalised residual [σ]"
    elif cplx:
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.abs(resid) / np.abs(m)
        rlabel = "Relative residual |data − model| / |model|"
    else:
        r = resid.real
        rlabel = axis_label("Residual", data.yunits)
    bottom.plot(x[keep], r[keep], "o", markersize=3, color="C0")
    bottom.axhline(0.0, color="0.3", linewidth=0.8)
    if normalized and not cplx:
        for level in (-1.0, 1.0):
            bottom.axhline(level, color="0.5", linewidth=0.6, linestyle="--")
    bottom.set_ylabel(rlabel)
    xlabel = "Frequency [Hz]" if spectral else (
        f"Time from {data.t0.utc.isot} UTC [s]" if isinstance(data, TimeSeries) else axis_label("x", data.xunits))
    bottom.set_xlabel(xlabel)
    for ax in (top, bottom):
        if logx:
            ax.set_xscale("log")
        if xlim is not None:
            ax.set_xlim(*check_limits(xlim, "xlim", where="fit_residuals"))  # type: ignore[misc]
        ax.grid(True, which="both", alpha=0.3)
    if logy:
        top.set_yscale("log")
    top.legend(loc="best")
    return finish(fig, title=title, filename=filename)


def _samples(samples: Any, names: Sequence[str] | None, burn: int, where: str) -> tuple[np.ndarray, list[str]]:
    """(chains, steps, parameters) array and the parameter names."""
    arr = np.asarray(samples, dtype=float)
    if arr.ndim == 1:
        arr = arr[None, :, None]
    elif arr.ndim == 2:
        arr = arr[None, :, :]
    elif arr.ndim != 3:
        raise ParameterError(f"{where}: samples must be (steps, parameters) or (chains, steps, parameters), "
                             f"got shape {arr.shape}")
    if isinstance(burn, bool) or not isinstance(burn, int | np.integer) or not 0 <= burn < arr.shape[1]:
        raise ParameterError(f"{where}: burn={burn!r} must be an integer in [0, {arr.shape[1]})")
    arr = arr[:, burn:, :]
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{where}: samples contain non-finite values")
    p = arr.shape[2]
    if names is None:
        names = [f"p{i}" for i in range(p)]
    names = [str(n) for n in names]
    if len(names) != p:
        raise ParameterError(f"{where}: {len(names)} names for {p} parameters")
    return arr, names


def _per_param(values: Any, p: int, name: str, where: str) -> list[Any]:
    if values is None:
        return [None] * p
    items = list(values)
    if len(items) != p:
        raise ParameterError(f"{where}: {name} gives {len(items)} values for {p} parameters")
    return items


def _density_levels(h: np.ndarray, fractions: Sequence[float]) -> list[float]:
    """Histogram heights whose super-level sets hold ``fractions`` of the samples."""
    flat = np.sort(h.reshape(-1))[::-1]
    cum = np.cumsum(flat)
    total = cum[-1]
    out = []
    for frac in sorted(fractions, reverse=True):
        i = int(np.searchsorted(cum, frac * total))
        out.append(float(flat[min(i, flat.size - 1)]))
    levels = sorted(set(out))
    return levels


def corner(samples: Any, names: Sequence[str] | None = None, *, units: Sequence[Any] | None = None,
           truths: Sequence[float | None] | None = None, bins: int = 30, burn: int = 0,
           levels: Sequence[float] = SIGMA_LEVELS_2D, quantiles: Sequence[float] = (0.16, 0.5, 0.84),
           smooth: float = 1.0, color: str = "C0", axes: Any = None, title: str | None = None, filename: Any = None) -> Any:
    """Corner plot: each parameter's histogram, and every pair's 2-D distribution.

    Parameters
    ----------
    samples : array_like
        ``(steps, parameters)`` or ``(chains, steps, parameters)`` (chains are pooled).
    names : list of str, optional
        Parameter names (default ``p0, p1, ...``).
    units : list of str or units, optional
        Each parameter's units, for the axis labels.
    truths : list of float or None, optional
        Reference values drawn as lines (None: none for that parameter).
    bins : int
        Histogram bins per parameter.
    burn : int
        Leave out the first ``burn`` steps of every chain.
    levels : list of float
        Probability contained in each 2-D contour (default 1σ and 2σ of a
        2-D Gaussian: 39.3 % and 86.5 %).
    quantiles : list of float
        Quantiles marked on the histograms; the title of each histogram gives
        the median and the 16/84 % interval.
    smooth : float
        Width (in bins) of the Gaussian smoothing of the 2-D histograms before
        contouring (0: none).
    color : str
    axes : (p, p) array of matplotlib Axes, optional
    title : str, optional
    filename : path, optional

    Returns
    -------
    pyltpda.plot.Figure
        Axes row by row: ``fig.axes[i * p + j]`` shows parameter j (x) against i (y).

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> rng = np.random.default_rng(1)
    >>> fig = lt.plot.corner(rng.normal(size=(2000, 2)), ["a", "b"], units=["m", "s"])
    >>> fig.axes[2].get_xlabel(), fig.axes[2].get_ylabel()
    ('a [$\\\\mathrm{m}$]', 'b [$\\\\mathrm{s}$]')
    """
    arr, names = _samples(samples, names, burn, "corner")
    flat = arr.reshape(-1, arr.shape[2])
    p = flat.shape[1]
    if isinstance(bins, bool) or not isinstance(bins, int | np.integer) or bins < 2:
        raise ParameterError(f"corner: bins={bins!r} must be an integer >= 2")
    if not all(0 < float(lv) < 1 for lv in levels):
        raise ParameterError(f"corner: levels={levels!r} must be probabilities in (0, 1)")
    units = _per_param(units, p, "units", "corner")
    truths = _per_param(truths, p, "truths", "corner")
    if axes is None:
        size = min(2.2 * p + 0.8, 14.0)
        fig, grid = new_figure(p, p, figsize=(size, size))
    else:
        grid = np.asarray(target_axes(axes, p * p, "corner"), dtype=object).reshape(p, p)
        fig = figure_of(grid[0, 0])
    ranges = []
    for j in range(p):
        lo, hi = np.quantile(flat[:, j], [0.001, 0.999])
        if hi <= lo:
            lo, hi = lo - 0.5, hi + 0.5
        pad = 0.05 * (hi - lo)
        ranges.append((lo - pad, hi + pad))
    labels = [axis_label(n, un) if un is not None else n for n, un in zip(names, units, strict=True)]
    for i in range(p):
        for j in range(p):
            ax = grid[i, j]
            if j > i:
                ax.set_axis_off()
                continue
            if i == j:
                ax.hist(flat[:, j], bins=bins, range=ranges[j], histtype="step", color=color)
                q = np.quantile(flat[:, j], quantiles)
                for v in q:
                    ax.axvline(v, color=color, linestyle="--", linewidth=0.8)
                if len(q) == 3:
                    ax.set_title(f"{names[j]} = {q[1]:.4g} +{q[2] - q[1]:.2g} −{q[1] - q[0]:.2g}",
                                 fontsize=9)
                ax.set_yticks([])
                if truths[j] is not None:
                    ax.axvline(float(truths[j]), color="C3")
            else:
                from scipy.ndimage import gaussian_filter

                h, xe, ye = np.histogram2d(flat[:, j], flat[:, i], bins=bins, range=[ranges[j], ranges[i]])
                h = gaussian_filter(h, smooth) if smooth else h
                xc, yc = (xe[1:] + xe[:-1]) / 2, (ye[1:] + ye[:-1]) / 2
                thin = flat[:: max(1, flat.shape[0] // 2000)]
                ax.plot(thin[:, j], thin[:, i], ".", markersize=1.5, color=color, alpha=0.25,
                        rasterized=True)
                lv = _density_levels(h, levels)
                if len(lv) and h.max() > 0:
                    ax.contour(xc, yc, h.T, levels=lv, colors=color, linewidths=1.0)
                if truths[j] is not None:
                    ax.axvline(float(truths[j]), color="C3")
                if truths[i] is not None:
                    ax.axhline(float(truths[i]), color="C3")
                ax.set_ylim(*ranges[i])
            ax.set_xlim(*ranges[j])
            if i == p - 1:
                ax.set_xlabel(labels[j])
            else:
                ax.tick_params(labelbottom=False)
            if j == 0 and i > 0:
                ax.set_ylabel(labels[i])
            elif i != j:
                ax.tick_params(labelleft=False)
    return finish(fig, title=title, filename=filename)


def trace(samples: Any, names: Sequence[str] | None = None, *, units: Sequence[Any] | None = None,
          burn: int = 0, truths: Sequence[float | None] | None = None, axes: Any = None,
          title: str | None = None, filename: Any = None) -> Any:
    """Trace plot: each parameter's samples against step, one line per chain.

    Parameters
    ----------
    samples : array_like
        ``(steps, parameters)`` or ``(chains, steps, parameters)``.
    names : list of str, optional
    units : list of str or units, optional
    burn : int
        Steps left out at the start of every chain (they are drawn shaded).
    truths : list of float or None, optional
    axes : list of matplotlib Axes, optional
        One per parameter.
    title : str, optional
    filename : path, optional

    Returns
    -------
    pyltpda.plot.Figure

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> fig = lt.plot.trace(np.zeros((3, 100, 2)), ["a", "b"])
    >>> len(fig.axes[0].lines), fig.axes[1].get_xlabel()
    (3, 'Step')
    """
    arr, names = _samples(samples, names, 0, "trace")
    nchains, nsteps, p = arr.shape
    if isinstance(burn, bool) or not isinstance(burn, int | np.integer) or not 0 <= burn < nsteps:
        raise ParameterError(f"trace: burn={burn!r} must be an integer in [0, {nsteps})")
    units = _per_param(units, p, "units", "trace")
    truths = _per_param(truths, p, "truths", "trace")
    if axes is None:
        fig, grid = new_figure(p, 1, sharex=True, figsize=(8.0, 1.2 + 1.6 * p))
        flat = list(grid.flat)
    else:
        flat = target_axes(axes, p, "trace")
        fig = figure_of(flat[0])
    steps = np.arange(nsteps)
    for k, ax in enumerate(flat):
        for c in range(nchains):
            ax.plot(steps, arr[c, :, k], linewidth=0.6, alpha=0.8)
        if burn:
            ax.axvspan(0, burn, color="0.85", zorder=0)
        if truths[k] is not None:
            ax.axhline(float(truths[k]), color="C3")
        ax.set_ylabel(axis_label(names[k], units[k]) if units[k] is not None else names[k])
        ax.grid(True, alpha=0.3)
    flat[-1].set_xlabel("Step")
    return finish(fig, title=title, filename=filename)

