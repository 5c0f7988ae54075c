"""Shared checks and helpers of the spectral operation wrappers."""

from __future__ import annotations

from typing import Any

import astropy.units as u
import numpy as np

from pyltpda.errors import ParameterError, XAxisError
from pyltpda.objects.timeseries import TimeSeries
from pyltpda.spectral.windows import Window

__all__ = ["SCALES", "check_olap", "check_pair", "check_series",
           "check_scale", "scaled_units"]

#: Output scalings: power spectral density, amplitude spectral density, power spectrum, amplitude spectrum.
SCALES = ("PSD", "ASD", "PS", "AS")


def check_series(ts: Any, where: str) -> np.ndarray:
    """The real, finite, evenly sampled samples of ``ts`` (raises a clear error otherwise)."""
    if not isinstance(ts, TimeSeries):
        raise ParameterError(f"{where}: needs a TimeSeries, got {type(ts).__name__}")
    if ts.fs is None:
        raise ParameterError(f"{where}: {ts.name or 'the series'!s} is unevenly sampled (fs=None); "
                             "resample it first")
    y = ts.y
    if y.dtype.kind == "c":
        raise ParameterError(f"{where}: complex data is not supported (series {ts.name!r})")
    if y.size < 2:
        raise ParameterError(f"{where}: len(data)={y.size} is too short for a spectrum")
    bad = ~np.isfinite(y)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ParameterError(f"{where}: data {ts.name!r} contains {int(bad.sum())} non-finite values "
                             f"(first: y[{i}]={float(y[i])!r}); remove or fill them first")
    return y


def check_pair(a: TimeSeries, b: Any, where: str) -> tuple[np.ndarray, np.ndarray]:
    xa = check_series(a, where)
    xb = check_series(b, where)
    if a.fs != b.fs:
        raise XAxisError(f"{where}: sampling frequencies differ: fs={a.fs!r} Hz != other.fs={b.fs!r} Hz")
    if len(a) != len(b):
        raise XAxisError(f"{where}: lengths differ: len={len(a)} != len(other)={len(b)}")
    return xa, xb


def check_olap(olap: Any, window: Window) -> float:
    if olap is None:
        return window.rov
    if isinstance(olap, bool) or not isinstance(olap, int | float | np.number) or not (
            0.0 <= float(olap) < 100.0):
        raise ParameterError(f"olap={olap!r} must be a percentage in [0, 100)")
    return float(olap)


def check_scale(scale: Any, allowed: tuple[str, ...] = SCALES) -> str:
    if not isinstance(scale, str) or scale.upper() not in allowed:
        raise ParameterError(f"scale={scale!r} must be one of {', '.join(allowed)}")
    return scale.upper()


def scaled_units(unit: u.UnitBase, scale: str) -> u.UnitBase:
    return {"PSD": unit**2 / u.Hz, "ASD": unit / u.Hz**0.5, "PS": unit**2, "AS": unit}[scale]


def check_positive_int(value: Any, name: str, minimum: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or int(value) < minimum:
        raise ParameterError(f"{name}={value!r} must be an integer >= {minimum}")
    return int(value)


def to_amplitude(p: np.ndarray, dp: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """sqrt of a power estimate and its first-order standard deviation."""
    a = np.sqrt(p)
    with np.errstate(divide="ignore", invalid="ignore"):
        da = np.where(a > 0, dp / (2.0 * np.where(a > 0, a, 1.0)), np.sqrt(dp))
    return a, da
