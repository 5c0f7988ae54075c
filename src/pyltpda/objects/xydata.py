"""Generic x-y data with units on both axes."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import astropy.units as u
import numpy as np

from pyltpda._methods import XYDataMethods
from pyltpda.errors import InvalidObjectError, XAxisError
from pyltpda.objects.base import as_subclass
from pyltpda.objects.data import Series, as_data_array, as_dy
from pyltpda.units import display_unit, format_unit, parse_unit
from pyltpda.validation import as_unit

__all__ = ["XYData"]


class XYData(Series, XYDataMethods):
    """y against x, each with units.

    Examples
    --------
    >>> import pyltpda as lt
    >>> d = lt.XYData([1.0, 4.0, 9.0], x=[1.0, 2.0, 3.0], xunits="V", yunits="m")
    >>> d.xunits
    Unit("V")
    """

    __slots__ = ("_x", "_xunits")
    _x: np.ndarray
    _xunits: u.UnitBase

    def __new__(cls, y: Any, *, x: Any, xunits: Any = "", yunits: Any = "", dy: Any = None,
                name: str = "", description: str = "") -> XYData:
        from pyltpda.objects.constructors import xydata

        return as_subclass(xydata(y, x=x, xunits=xunits, yunits=yunits, dy=dy, name=name, description=description), cls)

    @classmethod
    def _build(cls, y: Any, *, x: Any, xunits: Any = "", yunits: Any = "", dy: Any = None,
               name: str = "", description: str = "", copy: bool = True,
               procinfo: Mapping[str, Any] | None = None) -> XYData:
        yarr = as_data_array(y) if copy else y
        xarr = as_data_array(x, "x") if copy else x
        if xarr.dtype.kind == "c":
            raise InvalidObjectError("x must be real")
        if yarr.ndim != 1 or xarr.shape != yarr.shape:
            raise InvalidObjectError(f"x and y must be 1-D of equal length (x {xarr.shape}, y {yarr.shape})")
        return cls._make(y=yarr, x=xarr, dy=as_dy(dy, yarr.shape) if copy else dy,
                         xunits=as_unit(xunits, "xunits"), yunits=as_unit(yunits, "yunits"),
                         name=name, description=description, procinfo=procinfo)

    @property
    def x(self) -> np.ndarray:
        return self._x

    @property
    def xunits(self) -> u.UnitBase:
        return self._xunits

    def _check_same_axis(self, other: Any, op: str) -> None:
        if not isinstance(other, XYData):
            raise XAxisError(f"{op}: cannot combine XYData with a {type(other).__name__}")
        if self._xunits != other._xunits:
            raise XAxisError(f"{op}: x units differ: [{display_unit(self._xunits)}] != "
                             f"[{display_unit(other._xunits)}]")
        super()._check_same_axis(other, op)

    def _state(self) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        meta, arrays = super()._state()
        arrays["x"] = self._x
        meta["xunits"] = format_unit(self._xunits)
        return meta, arrays

    @classmethod
    def _from_state(cls, meta: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> XYData:
        common = cls._common_from_state(meta, arrays)
        if "x" not in arrays:
            raise InvalidObjectError("XYData has no 'x' array")
        return cls._build(common["y"], x=arrays["x"], xunits=parse_unit(str(meta.get("xunits", ""))),
                          yunits=common["yunits"], dy=common["dy"], name=common["name"],
                          description=common["description"], copy=False)

    def __repr__(self) -> str:
        return (f"<XYData {self.name!r}: {len(self)} points, xunits=[{display_unit(self._xunits)}], "
                f"yunits=[{display_unit(self._yunits)}]>")
