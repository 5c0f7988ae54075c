"""Plots with matplotlib (works headless)."""

from pyltpda.plot.core import iplot, plot_object

__all__ = ["iplot", "plot_object"]
