"""Shared checks and helpers of the spectral operation wrappers."""

from __future__ import annotations

from typing import Any

import astropy.units as u
import numpy as np

from pyltpda import validation
from pyltpda.errors import ParameterError, SuspiciousParameterWarning
from pyltpda.objects.timeseries import TimeSeries
from pyltpda.spectral.windows import Window

__all__ = ["SCALES", "check_olap", "check_pair", "check_series",
           "check_scale", "scaled_units"]

#: Output scalings: power spectral density, amplitude spectral density, power spectrum, amplitude spectrum.
SCALES = ("PSD", "ASD", "PS", "AS")


def check_series(ts: Any, where: str, name: str = "ts") -> np.ndarray:
    """The real, finite, evenly sampled samples of ``ts`` (raises a clear error otherwise)."""
    validation.evenly_sampled(ts, where, name)
    y = ts.y
    if y.dtype.kind == "c":
        raise ParameterError(f"{where}: complex data is not supported (series {ts.name!r})")
    if y.size < 2:
        raise ParameterError(f"{where}: len(data)={y.size} is too short for a spectrum")
    bad = ~np.isfinite(y)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ParameterError(f"{where}: data {name}={ts.name!r} contains {int(bad.sum())} non-finite values "
                             f"(first: y[{i}]={float(y[i])!r}); remove or fill them first")
    return y


def check_pair(a: TimeSeries, b: Any, where: str) -> tuple[np.ndarray, np.ndarray]:
    """The samples of two series that share start time, rate and length (see
    :func:`pyltpda.validation.aligned` for the tolerances)."""
    xa = check_series(a, where, "ts")
    xb = check_series(b, where, "other")
    validation.aligned(a, b, where, ("ts", "other"))
    return xa, xb


def check_olap(olap: Any, window: Window) -> float:
    if olap is None:
        return window.rov
    ov = validation.as_float(olap, "olap", minimum=0.0, maximum=100.0, high="exclusive")
    if 0.0 < ov < 1.0:
        validation.warn(f"olap={olap!r} is a percentage: {ov:g} % overlap; for {ov * 100:g} % give "
                        f"olap={ov * 100:g}", SuspiciousParameterWarning)
    return ov


def check_scale(scale: Any, allowed: tuple[str, ...] = SCALES) -> str:
    return validation.one_of(scale, "scale", allowed)


def scaled_units(unit: u.UnitBase, scale: str) -> u.UnitBase:
    return {"PSD": unit**2 / u.Hz, "ASD": unit / u.Hz**0.5, "PS": unit**2, "AS": unit}[scale]


def check_positive_int(value: Any, name: str, minimum: int = 1) -> int:
    return validation.as_int(value, name, minimum=minimum)


def to_amplitude(p: np.ndarray, dp: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """sqrt of a power estimate and its first-order standard deviation."""
    a = np.sqrt(p)
    with np.errstate(divide="ignore", invalid="ignore"):
        da = np.where(a > 0, dp / (2.0 * np.where(a > 0, a, 1.0)), np.sqrt(dp))
    return a, da
