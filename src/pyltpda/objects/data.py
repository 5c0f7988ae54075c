"""Data objects: the shared machinery of y/dy data with units.

:class:`DataObject` holds ``y`` (real or complex, read-only), an optional
uncertainty ``dy`` of the same shape and ``yunits``.  :class:`Series` adds an
x axis.  Concrete types live in :mod:`timeseries`, :mod:`frequencyseries`,
:mod:`xydata` and :mod:`cdata`.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import astropy.units as u
import numpy as np

from pyltpda._methods import DataObjectMethods
from pyltpda.errors import InvalidObjectError, ParameterError, UnitsError, XAxisError
from pyltpda.objects.base import LTPDAObject, readonly
from pyltpda.units import display_unit, format_unit, parse_unit

__all__ = ["DataObject", "Series", "as_data_array", "as_dy", "as_number", "split_quantity"]


def as_data_array(y: Any, name: str = "y") -> np.ndarray:
    """Copy ``y`` into a read-only float64 or complex128 array."""
    if isinstance(y, u.Quantity):
        y = y.value
    arr = np.asarray(y)
    if arr.dtype.kind not in "biufc":
        raise InvalidObjectError(f"{name} must be numeric, got dtype {arr.dtype}")
    dtype = np.complex128 if arr.dtype.kind == "c" else np.float64
    if arr.dtype == dtype and _frozen(arr):
        return arr  # already an immutable array of ours: no copy
    return readonly(arr, dtype=dtype)


def _frozen(arr: np.ndarray) -> bool:
    """True when no writeable array shares ``arr``'s memory through its base chain."""
    a: Any = arr
    while isinstance(a, np.ndarray):
        if a.flags.writeable:
            return False
        a = a.base
    return a is None


def as_number(value: Any, name: str, unit: u.UnitBase | None = None) -> float:
    """A real number (a Quantity converted to ``unit``), or ParameterError quoting ``name``."""
    if isinstance(value, u.Quantity) and unit is not None:
        try:
            value = value.to_value(unit)
        except u.UnitConversionError:
            raise UnitsError(f"{name}={value!r} cannot be converted to [{unit}]") from None
    try:
        return float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name}={value!r} must be a real number") from None


def split_quantity(value: Any, units: Any, name: str, *, adopt: bool = True) -> tuple[Any, Any]:
    """(values, units) of ``value``: a Quantity's values converted to ``units``, or, when no
    units are given and ``adopt``, its own units; anything else unchanged."""
    if not isinstance(value, u.Quantity):
        return value, units
    if adopt and (units is None or (isinstance(units, str) and units.strip() == "")):
        return value.value, value.unit
    try:
        return value.to_value(parse_unit(units)), units
    except u.UnitConversionError:
        raise UnitsError(f"{name} in [{display_unit(value.unit) or 'dimensionless'}] cannot be converted to "
                         f"[{display_unit(parse_unit(units)) or 'dimensionless'}]") from None


def as_dy(dy: Any, shape: tuple[int, ...]) -> np.ndarray | None:
    if dy is None:
        return None
    arr = as_data_array(dy, "dy")
    if arr.dtype.kind == "c":
        raise InvalidObjectError("dy must be real")
    if arr.shape == ():
        arr = readonly(np.full(shape, float(arr)))
    if arr.shape != shape:
        raise InvalidObjectError(f"dy has shape {arr.shape} but y has shape {shape}")
    if np.any(arr < 0):
        raise InvalidObjectError("dy must be non-negative")
    return arr


class DataObject(LTPDAObject, DataObjectMethods):
    """Base of objects holding ``y`` values with units and optional uncertainties."""

    __slots__ = ("_dy", "_y", "_yunits")
    _dy: np.ndarray | None
    _y: np.ndarray
    _yunits: u.UnitBase

    @property
    def y(self) -> np.ndarray:
        """The values (read-only array)."""
        return self._y

    @property
    def dy(self) -> np.ndarray | None:
        """Standard uncertainty of ``y`` (read-only array), or None."""
        return self._dy

    @property
    def yunits(self) -> u.UnitBase:
        return self._yunits

    @property
    def data(self) -> u.Quantity:
        """``y`` as an astropy Quantity (a view; read-only)."""
        return u.Quantity(self._y, self._yunits, copy=False)

    @property
    def is_complex(self) -> bool:
        return self._y.dtype.kind == "c"

    def __len__(self) -> int:
        return int(self._y.shape[0]) if self._y.ndim else 1

    def __array__(self, dtype: Any = None, copy: Any = None) -> np.ndarray:
        return np.asarray(self._y, dtype=dtype)

    # The arithmetic operators (``+``, ``*``, ``-x``, ``abs``, ...) are recorded operations,
    # declared with the @operation decorator in arithmetic.py.  numpy's ufuncs and functions
    # on objects dispatch to the same operations.
    def __pos__(self) -> Any:
        return self

    def __array_ufunc__(self, ufunc: Any, method: str, *inputs: Any, **kwargs: Any) -> Any:
        from pyltpda.objects.arithmetic import array_ufunc

        return array_ufunc(ufunc, method, inputs, kwargs)

    def __array_function__(self, func: Any, types: Any, args: Any, kwargs: Any) -> Any:
        from pyltpda.objects.arithmetic import array_function

        return array_function(func, args, kwargs)

    def _state(self) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        meta = {"name": self.name, "description": self.description,
                "yunits": format_unit(self._yunits)}
        arrays = {"y": self._y}
        if self._dy is not None:
            arrays["dy"] = self._dy
        return meta, arrays

    @staticmethod
    def _common_from_state(meta: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> dict[str, Any]:
        y = arrays.get("y")
        if y is None:
            raise InvalidObjectError("object has no 'y' array")
        dy = arrays.get("dy")
        if dy is not None and dy.shape != y.shape:
            raise InvalidObjectError(f"dy shape {dy.shape} != y shape {y.shape}")
        return {"y": y, "dy": dy, "yunits": parse_unit(str(meta.get("yunits", ""))),
                "name": str(meta.get("name", "")), "description": str(meta.get("description", ""))}

    def _summary(self) -> dict[str, Any]:
        s = super()._summary()
        s["length"] = self._y.size
        s["yunits"] = display_unit(self._yunits) or "(dimensionless)"
        s["dtype"] = str(self._y.dtype)
        s["uncertainty"] = "yes" if self._dy is not None else "no"
        return s


class Series(DataObject):
    """A 1-D data object with an x axis."""

    __slots__ = ()
    xunits: u.UnitBase = u.dimensionless_unscaled

    @property
    def x(self) -> np.ndarray:  # pragma: no cover - overridden
        raise NotImplementedError

    def _check_same_axis(self, other: Series, op: str) -> None:
        if len(self) != len(other):
            raise XAxisError(f"{op}: lengths differ: len({self.name or 'a'})={len(self)} "
                             f"!= len({other.name or 'b'})={len(other)}")
        if not np.array_equal(self.x, other.x):
            raise XAxisError(f"{op}: x axes differ (first x {self.x[0]!r} vs {other.x[0]!r})")
