"""Spectral estimation: windows, Welch-family and log-frequency (LPSD) estimators.

Importing this package registers the operations ``psd``, ``asd``, ``cpsd``,
``tfe``, ``cohere`` (Welch), ``lpsd``, ``lcpsd``, ``ltfe``, ``lcohere``
(Tröbs & Heinzel's log-frequency method), ``spectrogram``, ``psdconf``,
``getdof`` and ``linedetect``; all are also methods of
:class:`~pyltpda.objects.timeseries.TimeSeries` (or of
:class:`~pyltpda.objects.frequencyseries.FrequencySeries` for the last three).
"""

from pyltpda.spectral.analysis import getdof, linedetect, psdconf, spectrogram
from pyltpda.spectral.lpsd import lcohere, lcpsd, lpsd, ltfe
from pyltpda.spectral.welch import asd, cohere, cpsd, psd, tfe
from pyltpda.spectral.windows import DEFAULT_WINDOW, Window, windows

__all__ = ["DEFAULT_WINDOW", "Window", "asd", "cohere", "cpsd", "getdof", "lcohere", "lcpsd", "linedetect",
           "lpsd", "ltfe", "psd", "psdconf", "spectrogram", "tfe", "windows"]
