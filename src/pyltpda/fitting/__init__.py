"""Fitting models to data: vector fitting in s and z, linear and nonlinear least squares,
frequency-domain likelihoods for system identification, Fisher matrices and MCMC.

Every estimator returns a :class:`Pest` (recorded, storable, rebuildable).
"""

from pyltpda.fitting._models import fit_function, fit_functions, register_fit_function
from pyltpda.fitting.linear import linfit, lscov, polyfit
from pyltpda.fitting.pest import Pest, to_model
from pyltpda.fitting.sysid import crb, mcmc, sysid
from pyltpda.fitting.vectfit import sdomain_fit, zdomain_fit
from pyltpda.fitting.xfit import fit_psd, xfit

__all__ = ["Pest", "crb", "fit_function", "fit_functions", "fit_psd", "linfit", "lscov", "mcmc",
           "polyfit", "register_fit_function", "sdomain_fit", "sysid", "to_model", "xfit",
           "zdomain_fit"]
