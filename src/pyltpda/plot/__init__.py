"""Plots with matplotlib: every function returns a :class:`Figure` and takes ``axes=``.

* :func:`iplot` — time series on one absolute time axis, spectra, transfer
  functions (Bode) with models, XY data; units per axis, per-trace style;
* :func:`bode` — magnitude and phase of models, filters and measured transfer functions;
* :func:`spectrogram` — a colour map with a colour bar;
* :func:`plot_history` — an object's history graph (``obj.history.plot()``);
* :func:`fit_residuals`, :func:`corner`, :func:`trace` — fit results and MCMC chains.

Figures display inline in Jupyter, ``fig.show()`` works in scripts, and with an
interactive backend ``plt.show()`` shows them; headless, nothing is kept in
pyplot (see :mod:`pyltpda.plot._figure`).
"""

from pyltpda.plot._figure import Figure
from pyltpda.plot.core import bode, iplot, plot_object
from pyltpda.plot.fit import corner, fit_residuals, trace
from pyltpda.plot.history import plot_history
from pyltpda.plot.spectrogram import spectrogram

__all__ = ["Figure", "bode", "corner", "fit_residuals", "iplot", "plot_history", "plot_object",
           "spectrogram", "trace"]
