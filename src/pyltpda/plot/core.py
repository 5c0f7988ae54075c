"""``iplot``: LTPDA's everyday view of data objects and models.

* Time series are drawn on one absolute time axis: the reference is the
  earliest start among them (or ``t0=``), and each series is offset by its own
  start, so a series starting 60 s later is drawn 60 s to the right.
* Each y axis carries one unit.  Series in two different units get a second y
  axis on the right; more units get one panel each (``arrangement=``).  A label
  never claims a unit that one of its traces does not have.
* Spectra are drawn on log-log axes without the DC bin, labelled with what they
  are (PSD, ASD, ...) and their units; ``dy`` is drawn as a band, ``conf=`` draws
  the χ² confidence band of :func:`pyltpda.psdconf` instead.
* Complex data (transfer functions, cross spectra) and models/filters are drawn
  as Bode plots (magnitude and phase); models are evaluated on the data's
  frequencies, and drawn as lines while the data are drawn as points.
* A 2-D spectrogram (from ``ts.spectrogram()``) is drawn as a colour map
  (see :func:`pyltpda.plot.spectrogram`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from pyltpda.errors import ParameterError
from pyltpda.plot._figure import figure_of, finish, new_figure, target_axes
from pyltpda.plot._style import (
    axis_label,
    check_limits,
    check_scale,
    default_colors,
    per_trace,
)

__all__ = ["bode", "iplot", "plot_object"]

_ARRANGEMENTS = ("auto", "single", "twin", "panels", "subplots")
_COMPLEX = ("absdeg", "absrad", "realimag")
_SCALE_NAMES = {"PSD": "PSD", "ASD": "ASD", "PS": "Power spectrum", "AS": "Amplitude spectrum"}


@dataclass
class _Trace:
    obj: Any
    x: np.ndarray
    y: np.ndarray
    dy: np.ndarray | None
    unit: Any
    label: str
    quantity: str
    model: bool = False
    band: tuple[np.ndarray, np.ndarray] | None = None
    band_label: str | None = None
    style: dict[str, Any] = field(default_factory=dict)

    @property
    def is_complex(self) -> bool:
        return bool(np.iscomplexobj(self.y))


def _flatten(objs: Sequence[Any]) -> list[tuple[Any, str]]:
    """Objects with a fallback label: lists/tuples are unpacked, dicts give their keys."""
    out: list[tuple[Any, str]] = []
    for obj in objs:
        if isinstance(obj, Mapping):
            out.extend((v, str(k)) for k, v in obj.items())
        elif isinstance(obj, list | tuple):
            out.extend(_flatten(obj))
        else:
            out.append((obj, ""))
    return out


def _kind(obj: Any) -> str:
    from pyltpda.models.base import TransferObject
    from pyltpda.objects import CData, FrequencySeries, TimeSeries, XYData

    if isinstance(obj, TimeSeries):
        return "time"
    if isinstance(obj, FrequencySeries | TransferObject):
        return "frequency"
    if isinstance(obj, XYData):
        return "xy"
    if isinstance(obj, CData):
        return "index"
    raise ParameterError(f"iplot: cannot plot a {type(obj).__name__} (give TimeSeries, FrequencySeries, "
                         "XYData, CData, models or filters)")


def _quantity(obj: Any, kind: str) -> str:
    info = getattr(obj, "procinfo", {})
    if kind == "frequency":
        hz = None if obj.is_complex else _hz_power(getattr(obj, "yunits", None))
        if "scale" in info and not obj.is_complex:
            scale = str(info["scale"]).upper()
            # the estimator's label holds only while the units still say so: the square root of
            # a PSD keeps the PSD's processing info but is an amplitude spectral density (a
            # half-integer power of Hz; data in Hz make the integer part anything)
            half = None if hz is None else (hz % 1.0 == 0.5)
            stale = (scale == "PSD" and half is True) or (scale == "ASD" and half is False)
            if not stale:
                return _SCALE_NAMES.get(str(info["scale"]), str(info["scale"]))
        if info.get("type") in ("MS", "C"):
            return "Coherence"
        if hz == -0.5:
            return "ASD"  # per root hertz is an amplitude spectral density, whoever made it
        if hz == -1.0 and str(info.get("scale", "")).upper() == "ASD":
            return "PSD"  # a squared ASD
    if kind == "time":
        return "Amplitude"
    return ""


def _hz_power(unit: Any) -> float | None:
    import astropy.units as u

    try:
        powers = dict(zip(unit.bases, unit.powers, strict=True))
    except AttributeError:
        return None
    return float(powers[u.Hz]) if u.Hz in powers else None


def _model_grid(models: list[Any], data_f: list[np.ndarray], f: Any) -> np.ndarray | None:
    if f is not None:
        grid = np.asarray(getattr(f, "f", f), dtype=float).reshape(-1)
        if grid.size == 0 or not np.all(np.isfinite(grid)):
            raise ParameterError("iplot: f must be a non-empty array of finite frequencies")
        return grid
    positive = [x[x > 0] for x in data_f if np.any(x > 0)]
    if not positive:
        return None  # each model on its own default band
    lo = min(float(x.min()) for x in positive)
    hi = max(float(x.max()) for x in positive)
    return np.geomspace(lo, hi, 600) if hi > lo else np.array([lo])


def _traces(items: list[tuple[Any, str]], kind: str, *, t0: Any, f: Any, conf: float | None,
            labels: list[Any]) -> tuple[list[_Trace], str]:
    from pyltpda.models.base import TransferObject, frequency_grid
    from pyltpda.objects.timeseries import as_time

    traces: list[_Trace] = []
    xlabel = ""
    if kind == "time":
        import astropy.units as u

        ref = as_time(t0, "t0") if t0 is not None else min((o.start for o, _ in items), key=lambda t: t.jd)
        xlabel = f"Time from {ref.utc.isot} UTC [s]"
    models = [o for o, _ in items if isinstance(o, TransferObject)]
    grid = _model_grid(models, [o.f for o, _ in items if not isinstance(o, TransferObject)], f) \
        if kind == "frequency" and models else None
    for (obj, fallback), label in zip(items, labels, strict=True):
        text = label if label is not None else (obj.name or fallback or type(obj).__name__)
        if isinstance(obj, TransferObject):
            freqs = grid if grid is not None else frequency_grid(obj, None, None, None, 600, "log")
            y = np.asarray(obj._response(np.asarray(freqs, dtype=float)), dtype=complex)
            traces.append(_Trace(obj, np.asarray(freqs, dtype=float), y, None, obj.units, text,
                                 "Magnitude", model=True))
            continue
        y = np.asarray(obj.y).reshape(-1)
        dy = None if obj.dy is None else np.asarray(obj.dy).reshape(-1)
        if kind == "time":
            x = np.asarray(obj.x) + (obj.t0 - ref).to_value(u.s)
        elif kind == "frequency":
            x = np.asarray(obj.f)
            xlabel = "Frequency [Hz]"
        elif kind == "xy":
            x = np.asarray(obj.x)
            xlabel = axis_label("x", obj.xunits)
        else:
            x = np.arange(y.size, dtype=float)
            xlabel = "Index"
        trace = _Trace(obj, x, y, dy, obj.yunits, text, _quantity(obj, kind))
        if conf is not None:
            if kind != "frequency" or trace.is_complex:
                raise ParameterError("iplot: conf= draws the confidence band of a spectrum "
                                     "(psd, asd, lpsd...); it does not apply to "
                                     f"{type(obj).__name__} {text!r}")
            lo, hi = obj.psdconf(conf=conf)
            trace.band, trace.band_label = (np.asarray(lo.y), np.asarray(hi.y)), f"{conf:g}% confidence"
        traces.append(trace)
    if kind == "frequency":
        xlabel = "Frequency [Hz]"
    if kind == "xy":
        xunits = {o.xunits for o, _ in items}
        if len(xunits) > 1:
            raise ParameterError("iplot: these XYData have different x units; plot them separately")
    return traces, xlabel


def _groups(traces: list[_Trace], arrangement: str) -> list[list[int]]:
    if arrangement == "subplots":
        return [[i] for i in range(len(traces))]
    by_unit: dict[Any, list[int]] = {}
    for i, t in enumerate(traces):
        by_unit.setdefault(t.unit, []).append(i)
    groups = list(by_unit.values())
    if arrangement == "single" and len(groups) > 1:
        units = ", ".join(f"[{_unit_text(traces[g[0]].unit)}]" for g in groups)
        raise ParameterError(f"iplot: arrangement='single' but the traces have different units ({units}); "
                             "use arrangement='twin' (two units), 'panels' or 'subplots'")
    return groups


def _unit_text(unit: Any) -> str:
    from pyltpda.units import display_unit

    return display_unit(unit) or "dimensionless"


def _mask_log(x: np.ndarray, y: np.ndarray, logx: bool, logy: bool) -> tuple[np.ndarray, np.ndarray]:
    keep = np.ones(x.shape, dtype=bool)
    if logx:
        keep &= x > 0  # the DC bin (and negative frequencies) have no place on a log axis
    y = np.asarray(y, dtype=float)
    if logy:
        y = np.where(y > 0, y, np.nan)  # a gap, not a line to the axis edge
    return x[keep], y[keep]


def _draw_band(ax: Any, x: np.ndarray, lo: np.ndarray, hi: np.ndarray, logx: bool, logy: bool,
               color: Any, label: str | None) -> None:
    keep = (x > 0) if logx else np.ones(x.shape, dtype=bool)
    x, lo, hi = x[keep], np.asarray(lo, dtype=float)[keep], np.asarray(hi, dtype=float)[keep]
    if logy:
        # A lower bound <= 0 runs off the bottom of a log axis; the band is drawn to there.
        floor = np.nanmin(np.where(hi > 0, hi, np.nan)) * 1e-6 if np.any(hi > 0) else 1e-300
        lo = np.where(lo > 0, lo, floor)
        hi = np.where(hi > 0, hi, floor)
    ax.fill_between(x, lo, hi, color=color, alpha=0.25, linewidth=0, label=label)


def _draw_trace(axs: list[Any], t: _Trace, logx: bool, logy: bool, complex_mode: str,
                errorbands: bool, data_as_points: bool) -> Any:
    style = {k: v for k, v in t.style.items() if v is not None}
    if data_as_points and not t.model:
        style.setdefault("marker", "o")
        style.setdefault("markersize", 3)
        style.setdefault("linestyle", "none")
    if t.is_complex or len(axs) == 2:
        y = t.y.astype(complex)
        if complex_mode == "realimag":
            top, bottom = y.real, y.imag
            logy_top = False
        else:
            top = np.abs(y)
            phase = np.unwrap(np.angle(y))
            bottom = np.degrees(phase) if complex_mode == "absdeg" else phase
            logy_top = logy
        x1, y1 = _mask_log(t.x, top, logx, logy_top)
        line, = axs[0].plot(x1, y1, label=t.label, **style)
        x2, y2 = _mask_log(t.x, bottom, logx, False)
        style2 = dict(style, color=line.get_color())
        axs[1].plot(x2, y2, label=t.label, **style2)
        return line
    x1, y1 = _mask_log(t.x, t.y.real, logx, logy)
    line, = axs[0].plot(x1, y1, label=t.label, **style)
    if t.band is not None:
        _draw_band(axs[0], t.x, t.band[0], t.band[1], logx, logy, line.get_color(), t.band_label)
    elif errorbands and t.dy is not None:
        _draw_band(axs[0], t.x, t.y.real - t.dy, t.y.real + t.dy, logx, logy, line.get_color(), None)
    return line


def _quantity_label(traces: list[_Trace], fallback: str) -> str:
    names = list(dict.fromkeys(t.quantity for t in traces if t.quantity))
    return ", ".join(names) if names else fallback


def iplot(*objs: Any, axes: Any = None, arrangement: str = "auto", title: str | None = None,
          filename: Any = None, colors: Any = None, linestyles: Any = None, markers: Any = None,
          linewidths: Any = None, labels: Any = None, xlim: Any = None, ylim: Any = None,
          xscale: str | None = None, yscale: str | None = None, logx: bool | None = None,
          logy: bool | None = None, errorbands: bool = True, conf: float | None = None,
          t0: Any = None, f: Any = None, complex_plot: str = "absdeg", legend: bool = True) -> Any:
    """Plot data objects and models together; returns the :class:`pyltpda.plot.Figure`.

    Parameters
    ----------
    *objs : TimeSeries, FrequencySeries, XYData, CData, models or filters
        Lists and tuples are unpacked (``iplot(ts.split(...))``); a dict
        (``model.simulate(...)``) plots its values, labelled by key when unnamed.
        All must share the kind of x axis (time, frequency, x, index).
    axes : matplotlib Axes or list of Axes, optional
        Draw into an existing layout instead of a new figure: one Axes per
        panel, two per panel of complex data (magnitude, phase), in order.
    arrangement : {"auto", "single", "twin", "panels", "subplots"}
        ``"auto"``: one axis when all traces have the same units, a second y axis
        for two units (real data), one panel per unit otherwise.  ``"single"``
        refuses different units; ``"subplots"`` gives each trace a panel.
    title : str, optional
    filename : path, optional
        Also save the figure there (format from the extension).
    colors, linestyles, markers, linewidths, labels : value or list, optional
        Per-trace style: one value for every trace, or a list with one per trace.
        ``labels`` replace the legend entries (default: the objects' names).
    xlim, ylim : (low, high), optional
        Axis limits; ``ylim`` applies to every magnitude/value axis, or give a
        list with one pair per panel.
    xscale, yscale : {"linear", "log"}, optional
        Axis scales.  Default: log-log for spectra and Bode magnitudes
        (linear y when a spectrum has values <= 0), linear otherwise.
    logx, logy : bool, optional
        Older spelling of ``xscale="log"`` / ``yscale="log"``.
    errorbands : bool
        Draw ``dy`` as a ±1σ band (default True).
    conf : float, optional
        For spectra: draw the ``conf`` percent χ² confidence band
        (:func:`pyltpda.psdconf`) instead of ``dy``.
    t0 : time, optional
        Reference time of the time axis (default: the earliest start).
    f : array_like or FrequencySeries, optional
        Frequencies at which to evaluate models (default: the data's
        frequency range, or each model's default band).
    complex_plot : {"absdeg", "absrad", "realimag"}
        How complex data are drawn: magnitude and phase in degrees (Bode,
        default) or radians, or real and imaginary parts.
    legend : bool
        Draw legends (default True).

    Returns
    -------
    pyltpda.plot.Figure
        The figure (with ``axes=``: the figure that holds them).

    Examples
    --------
    >>> import pyltpda as lt
    >>> a = lt.TimeSeries.sine(fs=10, nsecs=10, f=0.5, yunits="m", name="a", t0="2016-03-01T12:00:00")
    >>> b = lt.TimeSeries.sine(fs=10, nsecs=10, f=0.5, yunits="m", name="b", t0="2016-03-01T12:01:00")
    >>> fig = lt.iplot(a, b)
    >>> fig.axes[0].get_ylabel(), fig.axes[0].get_xlabel()
    ('Amplitude [$\\\\mathrm{m}$]', 'Time from 2016-03-01T12:00:00.000 UTC [s]')
    >>> [round(float(line.get_xdata()[0]), 9) for line in fig.axes[0].lines]
    [0.0, 60.0]
    """
    if arrangement not in _ARRANGEMENTS:
        raise ParameterError(f"iplot: arrangement={arrangement!r} must be one of {', '.join(_ARRANGEMENTS)}")
    if complex_plot not in _COMPLEX:
        raise ParameterError(f"iplot: complex_plot={complex_plot!r} must be one of {', '.join(_COMPLEX)}")
    items = _flatten(objs)
    if not items:
        raise ParameterError("iplot: give at least one object")
    kinds = {_kind(o) for o, _ in items}
    if len(kinds) != 1:
        names = sorted({type(o).__name__ for o, _ in items})
        raise ParameterError(f"iplot: cannot draw {' and '.join(names)} on one x axis "
                             f"({', '.join(sorted(kinds))}); plot them separately")
    kind = kinds.pop()
    if kind == "index" and any(np.ndim(o.y) > 1 for o, _ in items):
        if len(items) == 1 and {"f", "t"} <= set(items[0][0].procinfo):
            from pyltpda.plot.spectrogram import spectrogram

            return spectrogram(items[0][0], axes=axes, title=title, filename=filename)
        raise ParameterError("iplot: a CData of more than one dimension is drawn only when it is a "
                             "spectrogram (ts.spectrogram()), alone")
    n = len(items)
    style_lists = {
        "color": per_trace(colors, n, "colors"),
        "linestyle": per_trace(linestyles, n, "linestyles"),
        "marker": per_trace(markers, n, "markers"),
        "linewidth": per_trace(linewidths, n, "linewidths"),
    }
    label_list = per_trace(labels, n, "labels")
    xscale = check_scale(xscale, "xscale") or (("log" if logx else "linear") if logx is not None else None)
    yscale = check_scale(yscale, "yscale") or (("log" if logy else "linear") if logy is not None else None)
    xlim = check_limits(xlim, "xlim")

    traces, xlabel = _traces(items, kind, t0=t0, f=f, conf=conf, labels=label_list)
    palette = default_colors()
    for i, t in enumerate(traces):
        t.style = {k: v[i] for k, v in style_lists.items()}
        if t.style["color"] is None:
            t.style["color"] = palette[i % len(palette)]
    has_models = any(t.model for t in traces)
    groups = _groups(traces, arrangement)
    twin = (arrangement == "twin" or (arrangement == "auto" and len(groups) == 2)) and \
        not any(traces[i].is_complex or traces[i].model for g in groups for i in g)
    if arrangement == "twin" and (len(groups) != 2 or not twin):
        raise ParameterError("iplot: arrangement='twin' needs real data in exactly two units "
                             f"(got {len(groups)} unit(s))")
    panels = [[i for g in groups for i in g]] if twin else groups
    complex_panel = [any(traces[i].is_complex or traces[i].model for i in p) for p in panels]
    nrows = sum(2 if c else 1 for c in complex_panel)

    spectral = kind == "frequency"
    logx_ = (xscale == "log") if xscale is not None else spectral
    if axes is None:
        fig, grid = new_figure(nrows, 1, sharex=True)
        flat = list(grid.flat)
    else:
        flat = target_axes(axes, nrows, "iplot")
        fig = figure_of(flat[0])
    ylims = _panel_limits(ylim, len(panels))

    row = 0
    fits: list[tuple[Any, bool, bool]] = []  # (axes, log y, limits given)
    for p, members in enumerate(panels):
        axs = flat[row: row + (2 if complex_panel[p] else 1)]
        row += len(axs)
        sub_groups = groups if twin else [members]
        ax_for_group = [axs[0]] if not twin else [axs[0], axs[0].twinx()]
        for g, group in enumerate(sub_groups):
            ax = ax_for_group[g]
            gtraces = [traces[i] for i in group]
            if yscale is not None:
                logy_ = yscale == "log"
            elif complex_panel[p]:
                logy_ = spectral and complex_plot != "realimag"
            else:
                logy_ = spectral and all(np.all(t.y.real[t.x > 0] > 0) for t in gtraces)
            draw_axes = [ax] if len(axs) == 1 else [ax, axs[1]]
            for t in gtraces:
                _draw_trace(draw_axes, t, logx_, logy_, complex_plot, errorbands, has_models)
            if complex_panel[p]:
                top = "Real part" if complex_plot == "realimag" else "Magnitude"
                ax.set_ylabel(axis_label(top, gtraces[0].unit))
                axs[1].set_ylabel({"absdeg": "Phase [deg]", "absrad": "Phase [rad]",
                                   "realimag": axis_label("Imaginary part", gtraces[0].unit)}[complex_plot])
            else:
                fallback = "Amplitude" if kind == "time" else "Value"
                ax.set_ylabel(axis_label(_quantity_label(gtraces, fallback), gtraces[0].unit))
            if logy_:
                ax.set_yscale("log")
            limits = ylims[p]
            if limits is not None:
                ax.set_ylim(*limits)
            fits.append((ax, logy_, limits is not None))
            if len(axs) == 2 and g == 0:
                fits.append((axs[1], False, False))
        if legend:
            handles, names = [], []
            for ax in ax_for_group:
                h, lab = ax.get_legend_handles_labels()
                handles += h
                names += lab
            if handles:
                axs[0].legend(handles, names, loc="best")
        for ax in axs:
            ax.grid(True, which="both", alpha=0.3)
    for ax in flat:
        if logx_:
            ax.set_xscale("log")
        elif xscale is not None:
            ax.set_xscale(xscale)
        if xlim is not None:
            ax.set_xlim(*xlim)
    for ax, log, given in fits:
        if not given and (log or xlim is not None):
            _fit_limits(ax, log, xlim)
    flat[-1].set_xlabel(xlabel)
    for ax in flat[:-1]:
        if not ax.get_shared_x_axes().joined(ax, flat[-1]):
            ax.set_xlabel(xlabel)  # the caller's own layout: each axis says what x is
    return finish(fig, title=title, filename=filename)


def _panel_limits(ylim: Any, npanels: int) -> list[tuple[float, float] | None]:
    if ylim is None:
        return [None] * npanels
    if isinstance(ylim, Sequence) and ylim and all(isinstance(v, Sequence) or v is None for v in ylim):
        if len(ylim) != npanels:
            raise ParameterError(f"iplot: ylim gives {len(ylim)} pairs for {npanels} panels")
        return [check_limits(v, "ylim") for v in ylim]
    pair = check_limits(ylim, "ylim")
    return [pair] * npanels


def _visible(x: Any, y: Any, log: bool, xr: tuple[float, float] | None) -> np.ndarray:
    xa, ya = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    keep = np.isfinite(ya)
    if xr is not None:
        keep &= (xa >= xr[0]) & (xa <= xr[1])
    if log:
        keep &= ya > 0
    return np.asarray(ya[keep])


def _fit_limits(ax: Any, log: bool, xr: tuple[float, float] | None) -> None:
    """Scale y to what is visible: the lines (within ``xr``) and their bands; on a log axis
    only the positive values, and bands no more than three decades below the lines (a band
    whose lower bound is <= 0 runs off the bottom instead of squashing the data)."""
    from matplotlib.collections import PolyCollection

    lines = [_visible(ln.get_xdata(), ln.get_ydata(), log, xr) for ln in ax.lines]
    vertices: list[Any] = [np.asarray(path.vertices) for coll in ax.collections
                           if isinstance(coll, PolyCollection) for path in coll.get_paths()]
    bands = [_visible(v[:, 0], v[:, 1], log, xr) for v in vertices]
    ys = np.concatenate(lines) if lines else np.zeros(0)
    if not ys.size:
        return
    lo, hi = float(ys.min()), float(ys.max())
    band = np.concatenate(bands) if bands else np.zeros(0)
    if log:
        band = band[band >= lo * 1e-3]
    if band.size:
        lo, hi = min(lo, float(band.min())), max(hi, float(band.max()))
    if log:
        pad = (hi / lo) ** 0.04 if hi > lo else 2.0
        ax.set_ylim(lo / pad, hi * pad)
    else:
        span = (hi - lo) or abs(hi) or 1.0
        ax.set_ylim(lo - 0.05 * span, hi + 0.05 * span)


def bode(*objs: Any, f: Any = None, **kwargs: Any) -> Any:
    """Bode plot (magnitude and phase) of models, filters and transfer-function data together.

    Models and filters are evaluated at ``f`` (default: the data's frequency
    range); the data are drawn as points and the models as lines.  Other
    keywords as :func:`iplot`.

    Parameters
    ----------
    *objs : models, filters, complex FrequencySeries (``tfe``, ``resp``)
    f : array_like or FrequencySeries, optional
    **kwargs
        As :func:`iplot` (``axes=``, ``colors=``, ``title=``...).

    Returns
    -------
    pyltpda.plot.Figure

    Examples
    --------
    >>> import pyltpda as lt
    >>> m = lt.PZModel(poles=[(1.0, 5.0)], name="m")
    >>> fig = lt.plot.bode(m.resp(f=[0.1, 1.0, 10.0]), m)
    >>> [ax.get_ylabel() for ax in fig.axes]
    ['Magnitude', 'Phase [deg]']
    """
    return iplot(*objs, f=f, **kwargs)


def plot_object(obj: Any, **kwargs: Any) -> Any:
    """``obj.plot()``: plot a single object (see :func:`iplot`)."""
    return iplot(obj, **kwargs)
