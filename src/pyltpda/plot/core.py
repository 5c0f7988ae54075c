"""Plotting data objects: time series, spectra (log-log with error bands), complex data.

Time series are drawn against seconds from their ``t0``; spectra on log-log
axes with ±dy bands; complex data as magnitude and phase panels.  Axis
labels carry units, legends come from names.  Only ``matplotlib.figure`` is
used (no pyplot state), so plotting works headless and in threads.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pyltpda.errors import ParameterError
from pyltpda.units import format_unit

__all__ = ["iplot", "plot_object"]


def _label(quantity: str, unit: Any) -> str:
    text = format_unit(unit)
    return f"{quantity} [{text}]" if text else quantity


def _new_figure(nrows: int) -> Any:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 3.2 * nrows), layout="constrained")
    axes = [fig.add_subplot(nrows, 1, i + 1) for i in range(nrows)]
    return fig, axes


def iplot(*objs: Any, axes: Any = None, title: str | None = None, filename: Any = None,
          logx: bool | None = None, logy: bool | None = None) -> Any:
    """Plot one or more objects of the same kind together; returns the matplotlib Figure.

    Parameters
    ----------
    *objs : TimeSeries, FrequencySeries, XYData or CData
    axes : list of matplotlib Axes, optional
        Draw into these (one, or two for complex data).
    title : str, optional
    filename : path, optional
        Also save the figure there (format from the extension).
    logx, logy : bool, optional
        Override the default scaling (log-log for spectra).

    Examples
    --------
    >>> import pyltpda as lt
    >>> fig = lt.iplot(lt.TimeSeries.sine(fs=10, nsecs=10, f=0.5, yunits="m", name="s"))
    >>> fig.axes[0].get_ylabel()
    'Amplitude [m]'
    """
    from pyltpda.objects import CData, FrequencySeries, TimeSeries, XYData

    if not objs:
        raise ParameterError("iplot: give at least one object")
    kinds = {type(o) for o in objs}
    if len(kinds) != 1:
        raise ParameterError(f"iplot: objects of different kinds {sorted(k.__name__ for k in kinds)}")
    cplx = any(o.is_complex for o in objs)
    if axes is None:
        fig, axes = _new_figure(2 if cplx else 1)
    else:
        axes = list(np.atleast_1d(axes))
        fig = axes[0].figure
    first = objs[0]
    spectral = isinstance(first, FrequencySeries)
    logx = spectral if logx is None else logx
    logy = spectral if logy is None else logy
    for obj in objs:
        if isinstance(obj, TimeSeries):
            x, xlabel = obj.x, f"Time from {obj.t0.isot} [s]"
        elif isinstance(obj, FrequencySeries):
            x, xlabel = obj.f, "Frequency [Hz]"
        elif isinstance(obj, XYData):
            x, xlabel = obj.x, _label("x", obj.xunits)
        elif isinstance(obj, CData):
            x, xlabel = np.arange(obj.y.size), "Index"
        else:
            raise ParameterError(f"iplot: cannot plot a {type(obj).__name__}")
        y = np.asarray(obj.y).reshape(-1)
        label = obj.name or type(obj).__name__
        if cplx:
            mag = np.abs(y)
            line, = axes[0].plot(x, mag, label=label)
            axes[1].plot(x, np.degrees(np.unwrap(np.angle(y))), color=line.get_color(), label=label)
        else:
            line, = axes[0].plot(x, y, label=label)
            if obj.dy is not None:
                dy = np.asarray(obj.dy).reshape(-1)
                lo = np.maximum(y - dy, np.finfo(float).tiny) if logy else y - dy
                axes[0].fill_between(x, lo, y + dy, color=line.get_color(), alpha=0.25, linewidth=0)
    ylabel = "Magnitude" if cplx else ("Amplitude" if isinstance(first, TimeSeries) else "Value")
    axes[0].set_ylabel(_label(ylabel, first.yunits))
    if cplx:
        axes[1].set_ylabel("Phase [deg]")
        axes[1].set_xlabel(xlabel)
        if logx:
            axes[1].set_xscale("log")
    else:
        axes[0].set_xlabel(xlabel)
    if logx:
        axes[0].set_xscale("log")
    if logy:
        axes[0].set_yscale("log")
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(loc="best")
    if title:
        axes[0].set_title(title)
    if filename is not None:
        fig.savefig(filename)
    return fig


def plot_object(obj: Any, **kwargs: Any) -> Any:
    """``obj.plot()``: plot a single object (see :func:`iplot`)."""
    return iplot(obj, **kwargs)
