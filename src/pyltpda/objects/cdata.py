"""Constants and N-dimensional arrays with units (LTPDA's ``cdata``)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from pyltpda._methods import CDataMethods
from pyltpda.errors import XAxisError
from pyltpda.objects.base import as_subclass
from pyltpda.objects.data import DataObject, as_data_array, as_dy
from pyltpda.units import display_unit
from pyltpda.validation import as_unit

__all__ = ["CData"]


class CData(DataObject, CDataMethods):
    """A constant, vector or N-d array with units and optional uncertainty.

    Examples
    --------
    >>> import pyltpda as lt
    >>> c = lt.CData(9.81, yunits="m s^-2", dy=0.01)
    >>> float(c), c.yunits
    (9.81, Unit("m / s2"))
    """

    __slots__ = ()

    def __new__(cls, y: Any, *, yunits: Any = "", dy: Any = None, name: str = "",
                description: str = "") -> CData:
        from pyltpda.objects.constructors import cdata

        return as_subclass(cdata(y, yunits=yunits, dy=dy, name=name, description=description), cls)

    @classmethod
    def _build(cls, y: Any, *, yunits: Any = "", dy: Any = None, name: str = "", description: str = "",
               copy: bool = True, procinfo: Mapping[str, Any] | None = None) -> CData:
        yarr = as_data_array(y) if copy else y
        return cls._make(y=yarr, dy=as_dy(dy, yarr.shape) if copy else dy, yunits=as_unit(yunits, "yunits"),
                         name=name, description=description, procinfo=procinfo)

    @property
    def value(self) -> Any:
        """The value as a Python scalar (0-d data) or the array."""
        return self._y.item() if self._y.ndim == 0 else self._y

    @property
    def unit(self) -> Any:
        """Alias of ``yunits``.

        With ``.value`` and ``.unit`` a CData reads as a Quantity to astropy, which unwraps it
        before pyltpda is asked when a Quantity comes first (``quantity * cdata`` is a
        Quantity): the alias makes astropy use the CData's units instead of taking it as a
        dimensionless number, and ``astropy.units.Quantity(cdata)`` keep them.
        """
        return self._yunits

    def __float__(self) -> float:
        if self._y.size != 1:
            raise TypeError(f"only a single-valued CData converts to float (size {self._y.size})")
        return float(self._y.reshape(-1)[0].real) if not self.is_complex else float(self._y.reshape(-1)[0])

    def __complex__(self) -> complex:
        return complex(self._y.reshape(-1)[0])

    def __len__(self) -> int:
        return int(self._y.size)

    def _check_same_axis(self, other: Any, op: str) -> None:
        if isinstance(other, CData) and self._y.shape != other._y.shape and \
                self._y.size != 1 and other._y.size != 1:
            try:
                np.broadcast_shapes(self._y.shape, other._y.shape)
            except ValueError:
                raise XAxisError(f"{op}: shapes {self._y.shape} and {other._y.shape} "
                                 "do not broadcast") from None

    @classmethod
    def _from_state(cls, meta: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> CData:
        common = cls._common_from_state(meta, arrays)
        return cls._build(common["y"], yunits=common["yunits"], dy=common["dy"], name=common["name"],
                          description=common["description"], copy=False)

    def __repr__(self) -> str:
        units = display_unit(self._yunits) or "dimensionless"
        if self._y.size == 1:
            val = self._y.reshape(-1)[0]
            err = f" ± {self._dy.reshape(-1)[0]:g}" if self._dy is not None else ""
            return f"<CData {self.name!r}: {val:g}{err} [{units}]>"
        return f"<CData {self.name!r}: shape {self._y.shape} [{units}]>"
