"""Frequency series: spectra and frequency responses on a frequency grid ``f``."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import astropy.units as u
import numpy as np

from pyltpda._methods import FrequencySeriesMethods
from pyltpda.errors import InvalidObjectError, XAxisError
from pyltpda.objects.base import as_subclass, freeze
from pyltpda.objects.data import Series, as_data_array, as_dy, as_number
from pyltpda.units import display_unit
from pyltpda.validation import as_unit, in_units

__all__ = ["FrequencySeries"]


def _scalar_or_array(value: Any, name: str, shape: tuple[int, ...]) -> float | np.ndarray | None:
    if value is None:
        return None
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InvalidObjectError(f"{name}={value!r} must be a number or an array of numbers") from None
    if arr.ndim and arr.shape != shape:
        raise InvalidObjectError(f"{name} has shape {arr.shape} but y has shape {shape}")
    if arr.ndim == 0:
        return float(arr)
    out = arr.copy()
    out.flags.writeable = False
    return out


class FrequencySeries(Series, FrequencySeriesMethods):
    """A spectrum or frequency response.

    Parameters
    ----------
    y : array_like
        Values, real (spectral densities) or complex (transfer functions).
    f : array_like
        Frequencies in Hz, strictly increasing, non-negative.
    yunits : str or unit
    fs : float, optional
        Sampling frequency of the data the spectrum came from.
    dy : array_like, optional
        Standard uncertainty of each value.
    enbw : float or array, optional
        Equivalent noise bandwidth (Hz), per bin when an array.
    navs : int or array, optional
        Number of averages, per bin when an array (LPSD).

    Examples
    --------
    >>> import pyltpda as lt
    >>> s = lt.FrequencySeries([1.0, 2.0], f=[0.1, 0.2], yunits="m^2 Hz^-1")
    >>> s.f
    array([0.1, 0.2])
    """

    __slots__ = ("_enbw", "_f", "_fs", "_navs")
    _enbw: Any
    _f: np.ndarray
    _fs: float | None
    _navs: Any
    xunits = u.Hz

    def __new__(cls, y: Any, *, f: Any, yunits: Any = "", fs: float | None = None, dy: Any = None,
                name: str = "", description: str = "", enbw: Any = None,
                navs: Any = None) -> FrequencySeries:
        from pyltpda.objects.constructors import frequencyseries

        return as_subclass(frequencyseries(y, f=f, yunits=yunits, fs=fs, dy=dy, name=name,
                               description=description, enbw=enbw, navs=navs), cls)

    @classmethod
    def _build(cls, y: Any, *, f: Any, yunits: Any = "", fs: float | None = None, dy: Any = None,
               name: str = "", description: str = "", enbw: Any = None, navs: Any = None,
               copy: bool = True, procinfo: Mapping[str, Any] | None = None) -> FrequencySeries:
        yarr = as_data_array(y) if copy else y
        farr = as_data_array(in_units(f, "f", u.Hz), "f") if copy else f
        if yarr.ndim != 1 or farr.ndim != 1 or farr.dtype.kind == "c":
            raise InvalidObjectError("y and f must be 1-D and f real")
        if farr.shape != yarr.shape:
            raise InvalidObjectError(f"len(f)={farr.size} != len(y)={yarr.size}")
        if copy:
            if not np.all(np.isfinite(farr)) or np.any(farr < 0):
                raise InvalidObjectError("f must be finite and non-negative")
            if np.any(np.diff(farr) <= 0):
                raise InvalidObjectError("f must be strictly increasing")
        if fs is not None:
            fs = as_number(fs, "fs", u.Hz)
            if not np.isfinite(fs) or fs <= 0:
                raise InvalidObjectError(f"fs={fs!r} must be positive")
        if isinstance(navs, np.ndarray) and navs.ndim:
            navs_v: Any = freeze(navs)  # per-bin averages (LPSD): frozen like every array of ours
            if navs_v.shape != yarr.shape:
                raise InvalidObjectError(f"navs has shape {navs_v.shape} but y has shape {yarr.shape}")
        else:
            navs_v = None if navs is None else (_scalar_or_array(navs, "navs", yarr.shape))
            if isinstance(navs_v, float) and navs_v.is_integer():
                navs_v = int(navs_v)
        return cls._make(y=yarr, dy=as_dy(dy, yarr.shape) if copy else dy, yunits=as_unit(yunits, "yunits"),
                         f=farr, fs=fs, enbw=_scalar_or_array(enbw, "enbw", yarr.shape), navs=navs_v,
                         name=name, description=description, procinfo=procinfo)

    @property
    def f(self) -> np.ndarray:
        """Frequencies (Hz)."""
        return self._f

    @property
    def x(self) -> np.ndarray:
        return self._f

    @property
    def fs(self) -> float | None:
        return self._fs

    @property
    def enbw(self) -> float | np.ndarray | None:
        return self._enbw

    @property
    def navs(self) -> int | np.ndarray | None:
        return self._navs

    def _check_same_axis(self, other: Any, op: str) -> None:
        if not isinstance(other, FrequencySeries):
            raise XAxisError(f"{op}: cannot combine a FrequencySeries with a {type(other).__name__}")
        if len(self) != len(other):
            raise XAxisError(f"{op}: lengths differ: {len(self)} != {len(other)} frequencies")
        if not np.array_equal(self._f, other._f):
            i = int(np.flatnonzero(self._f != other._f)[0])
            raise XAxisError(f"{op}: frequency grids differ (f[{i}]={float(self._f[i])!r} Hz vs "
                             f"{float(other._f[i])!r} Hz)")

    def _state(self) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        meta, arrays = super()._state()
        arrays["f"] = self._f
        meta["fs"] = self._fs
        for key in ("enbw", "navs"):
            value = getattr(self, "_" + key)
            if isinstance(value, np.ndarray):
                arrays[key] = value
            else:
                meta[key] = value
        return meta, arrays

    @classmethod
    def _from_state(cls, meta: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> FrequencySeries:
        common = cls._common_from_state(meta, arrays)
        if "f" not in arrays:
            raise InvalidObjectError("FrequencySeries has no 'f' array")
        try:
            return cls._build(common["y"], f=arrays["f"], yunits=common["yunits"], fs=meta.get("fs"),
                              dy=common["dy"], name=common["name"], description=common["description"],
                              enbw=arrays.get("enbw", meta.get("enbw")),
                              navs=arrays.get("navs", meta.get("navs")), copy=False)
        except (TypeError, ValueError) as exc:
            raise InvalidObjectError(f"bad FrequencySeries metadata: {exc}") from None

    def _summary(self) -> dict[str, Any]:
        s = super()._summary()
        if len(self):
            s["f"] = f"{self._f[0]:g} – {self._f[-1]:g} Hz"
        if self._fs:
            s["fs"] = f"{self._fs:g} Hz"
        return s

    def __repr__(self) -> str:
        rng = f"{self._f[0]:g}–{self._f[-1]:g} Hz" if len(self) else "empty"
        units = display_unit(self._yunits) or "dimensionless"
        kind = ", complex" if self.is_complex else ""
        return f"<FrequencySeries {self.name!r}: {len(self)} bins, f={rng}, yunits=[{units}]{kind}>"
