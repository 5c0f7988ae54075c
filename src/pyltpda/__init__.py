"""pyltpda — analysis of data from precision experiments, with replayable history.

Every object (time series, spectra, models, filters, state-space models,
fit results) is immutable and carries the history of the operations that
made it; :func:`rebuild` re-runs that history and ``obj.history.to_script()``
writes it as a standalone Python script.

>>> import pyltpda as lt
>>> ts = lt.TimeSeries.sine(fs=10, nsecs=10, f=1.0, yunits="m")
>>> (ts * 2).yunits
Unit("m")
"""

from pyltpda import errors, plot
from pyltpda._version import __version__
from pyltpda.history import History, Verification, describe, operation, operations, rebuild, verify
from pyltpda.io import export_hdf5, export_text, import_hdf5, import_text, load, load_all, save
from pyltpda.objects import CData, FrequencySeries, LTPDAObject, TimeSeries, XYData
from pyltpda.objects.constructors import as_type
from pyltpda.plot import iplot
from pyltpda.units import display_unit, format_unit, parse_unit, set_unit_style

__all__ = [
    "CData",
    "FrequencySeries",
    "History",
    "LTPDAObject",
    "TimeSeries",
    "Verification",
    "XYData",
    "__version__",
    "as_type",
    "describe",
    "display_unit",
    "errors",
    "export_hdf5",
    "export_text",
    "import_hdf5",
    "import_text",
    "format_unit",
    "iplot",
    "load",
    "load_all",
    "operation",
    "operations",
    "parse_unit",
    "plot",
    "rebuild",
    "save",
    "set_unit_style",
    "verify",
]

# Each area adds its public names below, in its own section:
#   from pyltpda.<area> import A, B
#   __all__ += ["A", "B"]

# --- preprocessing ---
from pyltpda import preprocessing
from pyltpda.preprocessing import (
    Timespan,
    bin_data,
    common_interval,
    consolidate,
    delay,
    detrend,
    diff,
    downsample,
    dsmean,
    find,
    fixfs,
    gapfilling,
    heterodyne,
    integrate,
    interp,
    interpmissing,
    join,
    offset,
    pad,
    removeval,
    resample,
    scale,
    select,
    smoother,
    sort,
    spikecleaning,
    split,
    timeaverage,
    timeshift,
    upsample,
    zeropad,
)

__all__ += ["Timespan", "bin_data", "common_interval", "consolidate", "delay", "detrend", "diff",
            "downsample", "dsmean", "find", "fixfs", "gapfilling", "heterodyne", "integrate",
            "interp", "interpmissing", "join", "offset", "pad", "preprocessing", "removeval",
            "resample", "scale", "select", "smoother", "sort", "spikecleaning", "split",
            "timeaverage", "timeshift", "upsample", "zeropad"]

# --- spectral ---
from pyltpda.spectral import (
    Window,
    asd,
    cohere,
    cpsd,
    getdof,
    lcohere,
    lcpsd,
    linedetect,
    lpsd,
    ltfe,
    psd,
    psdconf,
    spectrogram,
    tfe,
    windows,
)

__all__ += ["Window", "asd", "cohere", "cpsd", "getdof", "lcohere", "lcpsd", "linedetect", "lpsd", "ltfe",
            "psd", "psdconf", "spectrogram", "tfe", "windows"]

# --- models and filters ---
from pyltpda.filters import MFIR, MIIR, FilterBank
from pyltpda.fitting import sdomain_fit, zdomain_fit
from pyltpda.models import ParFrac, PZModel, Rational

__all__ += ["FilterBank", "MFIR", "MIIR", "PZModel", "ParFrac", "Rational", "sdomain_fit", "zdomain_fit"]

# --- state-space models ---
from pyltpda import ssm
from pyltpda.ssm import SSM, Block, Port, assemble, ssm_model, ssm_models

__all__ += ["SSM", "Block", "Port", "assemble", "ssm", "ssm_model", "ssm_models"]

# --- LISA Pathfinder models ---
from pyltpda import lpf

__all__ += ["lpf"]

# --- repository ---
# Imported lazily: `import pyltpda` does not import SQLAlchemy (``lt.Repository`` does).
from typing import TYPE_CHECKING

from pyltpda import repository  # noqa: F401  (registers `pyltpda repo`; light, see its __getattr__)

if TYPE_CHECKING:
    from pyltpda.repository.store import Repository

__all__ += ["Repository"]

# noise generation and whitening
from pyltpda import noise
from pyltpda.noise import (
    build_whitener1d,
    firwhiten,
    noisegen,
    noisegen1d,
    noisegen1d_filter,
    noisegen2d,
    whiten1d,
    whiten2d,
)

__all__ += ["build_whitener1d", "firwhiten", "noise", "noisegen", "noisegen1d", "noisegen1d_filter",
            "noisegen2d", "whiten1d", "whiten2d"]

# fitting and parameter estimation
from pyltpda import fitting
from pyltpda.fitting import Pest, crb, fit_psd, linfit, lscov, mcmc, polyfit, sysid, xfit

__all__ += ["Pest", "crb", "fit_psd", "fitting", "linfit", "lscov", "mcmc", "polyfit", "sysid", "xfit"]


def __getattr__(name: str) -> object:
    if name == "Repository":
        from pyltpda.repository.store import Repository

        globals()["Repository"] = Repository
        return Repository
    raise AttributeError(f"module 'pyltpda' has no attribute {name!r}")
