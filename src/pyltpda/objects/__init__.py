"""The data objects."""

from pyltpda.objects import arithmetic as _arithmetic  # noqa: F401  (registers operators)
from pyltpda.objects import constructors as _constructors  # noqa: F401
from pyltpda.objects.base import LTPDAObject
from pyltpda.objects.cdata import CData
from pyltpda.objects.data import DataObject, Series
from pyltpda.objects.frequencyseries import FrequencySeries
from pyltpda.objects.timeseries import TimeSeries
from pyltpda.objects.xydata import XYData

__all__ = ["CData", "DataObject", "FrequencySeries", "LTPDAObject", "Series", "TimeSeries", "XYData"]
