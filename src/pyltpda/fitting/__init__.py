"""Fitting models to data: vector fitting in s and z (later: least squares, MCMC)."""

from pyltpda.fitting.vectfit import sdomain_fit, zdomain_fit

__all__ = ["sdomain_fit", "zdomain_fit"]
