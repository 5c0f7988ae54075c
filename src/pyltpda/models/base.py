"""Common machinery of transfer-function models and filters.

:class:`TransferObject` is the base of every object with a frequency response
(``PZModel``, ``Rational``, ``ParFrac``, ``MIIR``, ``MFIR``, ``FilterBank``): it
holds input and output units and implements the response evaluation used by
the recorded ``resp`` operation.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import astropy.units as u
import numpy as np

from pyltpda.errors import InvalidObjectError, ParameterError
from pyltpda.objects.base import LTPDAObject
from pyltpda.units import display_unit, format_unit, parse_unit
from pyltpda.validation import as_int, check_size, one_of

__all__ = ["TransferModel", "TransferObject", "frequency_grid"]


class TransferObject(LTPDAObject):
    """Base of objects with a frequency response and input/output units."""

    __slots__ = ("_iunits", "_ounits")
    _iunits: u.UnitBase
    _ounits: u.UnitBase

    @property
    def iunits(self) -> u.UnitBase:
        """Units of the input signal."""
        return self._iunits

    @property
    def ounits(self) -> u.UnitBase:
        """Units of the output signal."""
        return self._ounits

    @property
    def units(self) -> u.UnitBase:
        """Units of the response: ``ounits / iunits``."""
        return self._ounits / self._iunits

    def _response(self, f: np.ndarray) -> np.ndarray:  # pragma: no cover - overridden
        raise NotImplementedError

    def plot(self, f: Any = None, **kwargs: Any) -> Any:
        """Bode plot (magnitude and phase); returns the :class:`pyltpda.plot.Figure`.

        ``f``: the frequencies (default: the model's band, as ``resp``); other
        keywords go to :func:`pyltpda.iplot` (e.g. ``axes=``, data to draw with it
        via :func:`pyltpda.plot.bode`).

        Examples
        --------
        >>> import pyltpda as lt
        >>> fig = lt.PZModel(poles=[(1.0, 5.0)], name="p").plot()
        >>> fig.axes[1].get_ylabel()
        'Phase [deg]'
        """
        from pyltpda.plot import iplot

        return iplot(self, f=f, **kwargs)

    def _default_band(self) -> tuple[float, float]:  # pragma: no cover - overridden
        raise NotImplementedError

    def _fs_of_response(self) -> float | None:
        return None

    def _common_meta(self) -> dict[str, Any]:
        return {"name": self.name, "description": self.description,
                "iunits": format_unit(self._iunits), "ounits": format_unit(self._ounits)}

    @staticmethod
    def _common_from_meta(meta: Mapping[str, Any]) -> dict[str, Any]:
        try:
            return {"name": str(meta.get("name", "")), "description": str(meta.get("description", "")),
                    "iunits": parse_unit(str(meta.get("iunits", ""))),
                    "ounits": parse_unit(str(meta.get("ounits", "")))}
        except (TypeError, ValueError) as exc:
            raise InvalidObjectError(f"bad model metadata: {exc}") from None

    def _units_text(self) -> str:
        i = display_unit(self._iunits) or "1"
        o = display_unit(self._ounits) or "1"
        return f"[{i}] -> [{o}]"

    def _summary(self) -> dict[str, Any]:
        s = super()._summary()
        s["iunits"] = display_unit(self._iunits) or "(dimensionless)"
        s["ounits"] = display_unit(self._ounits) or "(dimensionless)"
        return s


class TransferModel(TransferObject):
    """Base of continuous-time (s-domain) models with a pure delay."""

    __slots__ = ("_delay",)
    _delay: float

    @property
    def delay(self) -> float:
        """Pure delay τ in seconds: the response is multiplied by exp(−2πi f τ)."""
        return self._delay

    def __truediv__(self, other: Any) -> Any:
        """``a / b``: ``a`` in series with ``1/b`` — a gain's reciprocal or the model's inverse.

        ``a * b`` and ``a + b`` are the recorded operations ``series`` and ``parallel``.
        """
        from pyltpda.models.ops import inverse, series

        if isinstance(other, int | float | np.integer | np.floating) and not isinstance(other, bool):
            return series(self, 1.0 / other)  # numpy scalars are gains too, as in series()
        return series(self, inverse(other))

    def zpk(self) -> tuple[np.ndarray, np.ndarray, float]:  # pragma: no cover - overridden
        """(zeros, poles, k) in the s-plane (rad/s), H(s) = k Π(s − z)/Π(s − p) (delay excluded)."""
        raise NotImplementedError

    def _default_band(self) -> tuple[float, float]:
        z, p, _ = self.zpk()
        roots = np.concatenate([z, p])
        freqs = np.abs(roots[roots != 0]) / (2 * np.pi)
        if freqs.size == 0:
            return 1e-3, 1e3
        return float(freqs.min()) / 10.0, float(freqs.max()) * 10.0


def _finite_positive(value: Any, what: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{what}={value!r} must be a number") from None
    if not np.isfinite(v) or v <= 0:
        raise ParameterError(f"{what}={value!r} must be a positive finite frequency (Hz)")
    return v


#: A frequency-response point counts as this many samples against the size limit
#: (:func:`pyltpda.validation.max_samples`): each costs a complex evaluation per pole and zero.
FREQUENCY_COST = 32


def frequency_grid(obj: TransferObject, f: Any, f1: Any, f2: Any, nf: int, scale: str) -> np.ndarray:
    """The frequencies of a response: given array, a FrequencySeries' grid, or a range."""
    from pyltpda.objects.data import Series

    if f is not None:
        if isinstance(f, Series):
            arr = np.asarray(f.x, dtype=float)
        else:
            arr = np.atleast_1d(np.asarray(f))
            if arr.dtype.kind not in "biuf" or arr.ndim != 1:
                raise ParameterError(f"f={f!r} must be a 1-D array of frequencies (Hz)")
            arr = arr.astype(float)
        if arr.size == 0:
            raise ParameterError("f=[] gives no frequencies")
        check_size(arr.size * FREQUENCY_COST, f"f with {arr.size} frequencies", opname="resp")
        if not np.all(np.isfinite(arr)) or np.any(arr < 0):
            raise ParameterError("f must be finite and non-negative (Hz)")
        if np.any(np.diff(arr) <= 0):
            raise ParameterError("f must be strictly increasing")
        return arr
    lo, hi = obj._default_band()
    lo = lo if f1 is None else _finite_positive(f1, "f1")
    hi = hi if f2 is None else _finite_positive(f2, "f2")
    if hi <= lo:
        raise ParameterError(f"f2={hi!r} must be > f1={lo!r}")
    nf = as_int(nf, "nf", minimum=2, opname="resp")
    # each frequency costs a complex evaluation per pole and zero
    check_size(nf * FREQUENCY_COST, f"nf={nf!r} frequencies", opname="resp")
    scale = one_of(scale, "scale", ("log", "lin"), opname="resp")
    if scale == "log":
        grid = np.logspace(np.log10(lo), np.log10(hi), int(nf))
    elif scale == "lin":
        grid = np.linspace(lo, hi, int(nf))
    else:
        raise ParameterError(f"scale={scale!r} must be 'log' or 'lin'")
    grid[0], grid[-1] = lo, hi
    return grid
