"""Digital filters: MIIR (second-order sections), MFIR, FilterBank; applying them to data."""

from pyltpda.filters import response as _response  # noqa: F401  (registers resp)
from pyltpda.filters.apply import fftfilt, filter, filtfilt
from pyltpda.filters.bank import FilterBank
from pyltpda.filters.mfir import MFIR
from pyltpda.filters.miir import MIIR, DigitalFilter
from pyltpda.filters.response import resp

__all__ = ["DigitalFilter", "FilterBank", "MFIR", "MIIR", "fftfilt", "filter", "filtfilt", "resp"]
