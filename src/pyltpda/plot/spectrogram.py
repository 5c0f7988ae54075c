"""Spectrograms as a colour map (time × frequency) with a colour bar."""

from __future__ import annotations

from typing import Any

import numpy as np

from pyltpda.errors import ParameterError
from pyltpda.plot._figure import figure_of, finish, new_figure, target_axes
from pyltpda.plot._style import axis_label, check_limits, check_scale

__all__ = ["spectrogram"]

_NAMES = {"PSD": "PSD", "ASD": "ASD", "PS": "Power spectrum", "AS": "Amplitude spectrum"}


def _edges(centres: np.ndarray, log: bool) -> np.ndarray:
    """Cell edges around ``centres`` (geometric midpoints on a log axis)."""
    c = np.asarray(centres, dtype=float)
    if c.size == 1:
        return np.array([c[0] / 2, c[0] * 2]) if log else np.array([c[0] - 0.5, c[0] + 0.5])
    if log:
        lc = np.log(c)
        mid = (lc[1:] + lc[:-1]) / 2
        return np.exp(np.concatenate([[2 * lc[0] - mid[0]], mid, [2 * lc[-1] - mid[-1]]]))
    mid = (c[1:] + c[:-1]) / 2
    return np.concatenate([[2 * c[0] - mid[0]], mid, [2 * c[-1] - mid[-1]]])


def spectrogram(obj: Any, *, axes: Any = None, title: str | None = None, filename: Any = None,
                cmap: str = "viridis", cscale: str = "log", clim: Any = None, yscale: str = "linear",
                xlim: Any = None, ylim: Any = None, colorbar: bool = True) -> Any:
    """Draw a spectrogram (from ``ts.spectrogram()``) as a colour map with a colour bar.

    Time runs along x (segment centres, seconds from the series' ``t0``),
    frequency along y; the colour is the spectral density.

    Parameters
    ----------
    obj : CData
        The result of :func:`pyltpda.spectrogram` (``y[frequency, segment]``).
    axes : matplotlib Axes, optional
        Draw into this Axes (the colour bar takes room from it).
    title : str, optional
    filename : path, optional
        Also save the figure there.
    cmap : str
        Colour map name (default ``"viridis"``).
    cscale : {"log", "linear"}
        Colour scale (default log: spectra span decades).
    clim : (low, high), optional
        Colour limits.
    yscale : {"linear", "log"}
        Frequency axis scale (log leaves out the DC row).
    xlim, ylim : (low, high), optional
        Axis limits.
    colorbar : bool
        Draw the colour bar (default True).

    Returns
    -------
    pyltpda.plot.Figure

    Examples
    --------
    >>> import pyltpda as lt
    >>> s = lt.TimeSeries.sine(fs=10, nsecs=100, f=2.0, yunits="m").spectrogram(nfft=100)
    >>> fig = lt.plot.spectrogram(s)
    >>> fig.axes[0].get_ylabel(), fig.axes[1].get_ylabel()
    ('Frequency [Hz]', 'PSD [$\\\\mathrm{m^{2}\\\\,Hz^{-1}}$]')
    """
    from matplotlib.colors import LogNorm, Normalize

    from pyltpda.objects import CData

    info = getattr(obj, "procinfo", {})
    if not isinstance(obj, CData) or np.ndim(obj.y) != 2 or "f" not in info or "t" not in info:
        raise ParameterError(f"spectrogram: obj must be the CData made by ts.spectrogram(), "
                             f"got {type(obj).__name__}")
    if cscale not in ("log", "linear"):
        raise ParameterError(f"spectrogram: cscale={cscale!r} must be 'log' or 'linear'")
    yscale = check_scale(yscale, "yscale", where="spectrogram") or "linear"
    clim = check_limits(clim, "clim", where="spectrogram")
    f = np.asarray(info["f"], dtype=float)
    t = np.asarray(info["t"], dtype=float)
    z = np.abs(np.asarray(obj.y, dtype=complex)) if obj.is_complex else np.asarray(obj.y, dtype=float)
    if yscale == "log":
        keep = f > 0
        f, z = f[keep], z[keep]
    if axes is None:
        fig, grid = new_figure(1, 1, figsize=(8.0, 4.0))
        ax = grid[0, 0]
    else:
        ax = target_axes(axes, 1, "spectrogram")[0]
        fig = figure_of(ax)
    if cscale == "log":
        positive = z[np.isfinite(z) & (z > 0)]
        lo, hi = clim if clim is not None else (
            (float(positive.min()), float(positive.max())) if positive.size else (1e-300, 1.0))
        norm: Any = LogNorm(vmin=lo, vmax=hi)
        z = np.where(z > 0, z, np.nan)
    else:
        norm = Normalize(*(clim if clim is not None else (np.nanmin(z), np.nanmax(z))))
    mesh = ax.pcolormesh(_edges(t, False), _edges(f, yscale == "log"), z, cmap=cmap, norm=norm,
                         shading="flat")
    ax.set_yscale(yscale)
    t0 = info.get("t0")
    ax.set_xlabel(f"Time from {t0} UTC [s]" if t0 else "Time [s]")
    ax.set_ylabel("Frequency [Hz]")
    if xlim is not None:
        ax.set_xlim(*check_limits(xlim, "xlim", where="spectrogram"))  # type: ignore[misc]
    if ylim is not None:
        ax.set_ylim(*check_limits(ylim, "ylim", where="spectrogram"))  # type: ignore[misc]
    if colorbar:
        quantity = _NAMES.get(str(info.get("scale", "")), "Value")
        cb = fig.colorbar(mesh, ax=ax)
        cb.set_label(axis_label(quantity, obj.yunits))
    if obj.name:
        ax.set_title(obj.name)
    return finish(fig, title=title, filename=filename)
