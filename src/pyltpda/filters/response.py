"""The frequency response ``resp`` of every model and filter."""

from __future__ import annotations

from typing import Any

import numpy as np

from pyltpda.errors import ParameterError
from pyltpda.filters.bank import FilterBank
from pyltpda.filters.mfir import MFIR
from pyltpda.filters.miir import MIIR
from pyltpda.history.registry import operation
from pyltpda.models.base import TransferObject, frequency_grid
from pyltpda.models.pzmodel import PZModel
from pyltpda.models.rational import ParFrac, Rational
from pyltpda.objects.base import readonly
from pyltpda.objects.frequencyseries import FrequencySeries
from pyltpda.objects.naming import derived

__all__ = ["resp"]


@operation("resp", category="models", methods=(PZModel, Rational, ParFrac, MIIR, MFIR, FilterBank))
def resp(model: Any, f: Any = None, *, f1: float | None = None, f2: float | None = None, nf: int = 1000,
         scale: str = "log") -> FrequencySeries:
    """The complex frequency response as a FrequencySeries with units ounits/iunits.

    Parameters
    ----------
    model : PZModel, Rational, ParFrac, MIIR, MFIR or FilterBank
    f : array_like or FrequencySeries, optional
        Frequencies (Hz, increasing), or a series whose frequency grid to use.
    f1, f2, nf, scale : optional
        Without ``f``: ``nf`` frequencies from ``f1`` to ``f2`` spaced ``"log"`` or
        ``"lin"``.  Defaults: a decade beyond the model's lowest and highest
        root frequencies; for filters fs/10⁴ to fs/2.

    Examples
    --------
    >>> import pyltpda as lt
    >>> r = lt.PZModel(poles=[1.0], delay=0.1).resp([1.0])
    >>> import numpy as np
    >>> round(float(np.degrees(np.angle(r.y[0]))), 9)
    -81.0
    >>> len(lt.MIIR.lowpass(order=2, fc=1.0, fs=10.0).resp(nf=5))
    5
    """
    if not isinstance(model, TransferObject):
        raise ParameterError(f"model must be a model or filter, got {type(model).__name__}")
    freqs = frequency_grid(model, f, f1, f2, nf, scale)
    y = model._response(freqs)
    y = readonly(np.asarray(y, dtype=complex), copy=False)
    fr = readonly(freqs, copy=False)  # our own copy (or an already read-only grid)
    return FrequencySeries._build(y, f=fr, yunits=model.units, fs=model._fs_of_response(),
                                  name=derived("resp", model.name))
