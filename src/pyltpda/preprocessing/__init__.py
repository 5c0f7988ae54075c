"""Time-domain preprocessing: split, select, interp, detrend, resample and the rest of LTPDA's toolkit.

Every public function here is a recorded operation (history, ``rebuild``,
scripts) and, where it applies to one object, also a method of
:class:`~pyltpda.TimeSeries` (and of spectra / XYData where it makes sense):
``ts.detrend(order=2)`` is ``lt.detrend(ts, order=2)``.  The array algorithms
live in :mod:`pyltpda.preprocessing._kernels` and know nothing of objects.
"""

from pyltpda.preprocessing.conditioning import (
    bin_data,
    detrend,
    diff,
    gapfilling,
    integrate,
    offset,
    scale,
    smoother,
    spikecleaning,
    timeaverage,
)
from pyltpda.preprocessing.sampling import (
    consolidate,
    delay,
    downsample,
    dsmean,
    fixfs,
    heterodyne,
    interp,
    interpmissing,
    resample,
    upsample,
)
from pyltpda.preprocessing.segments import (
    find,
    join,
    pad,
    removeval,
    select,
    sort,
    split,
    timeshift,
    zeropad,
)
from pyltpda.preprocessing.timespan import Timespan, common_interval, timespan_of

__all__ = [
    "Timespan",
    "bin_data",
    "common_interval",
    "consolidate",
    "delay",
    "detrend",
    "diff",
    "downsample",
    "dsmean",
    "find",
    "fixfs",
    "gapfilling",
    "heterodyne",
    "integrate",
    "interp",
    "interpmissing",
    "join",
    "offset",
    "pad",
    "removeval",
    "resample",
    "scale",
    "select",
    "smoother",
    "sort",
    "spikecleaning",
    "split",
    "timeaverage",
    "timeshift",
    "timespan_of",
    "upsample",
    "zeropad",
]
