"""Continuous-time transfer-function models: pole-zero, rational, partial fractions.

All are immutable objects with history.  ``resp`` (their frequency response)
is defined in :mod:`pyltpda.filters.response`, shared with the digital filters.
"""

from pyltpda.models import ops as _ops  # noqa: F401  (registers conversions and operators)
from pyltpda.models.base import TransferModel, TransferObject
from pyltpda.models.ops import (
           inverse,
           parallel,
           series,
           simplify,
           to_parfrac,
           to_pzmodel,
           to_rational,
)
from pyltpda.models.pzmodel import PZModel
from pyltpda.models.rational import ParFrac, Rational

__all__ = ["ParFrac", "PZModel", "Rational", "TransferModel", "TransferObject", "inverse", "parallel",
           "series", "simplify", "to_parfrac", "to_pzmodel", "to_rational"]

from pyltpda.filters import response as _response  # noqa: F401  (registers resp)
