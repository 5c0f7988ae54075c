"""Filter banks: filters in series or in parallel (LTPDA ``filterbank``)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from pyltpda._methods import FilterBankMethods
from pyltpda.errors import InvalidObjectError, ParameterError, ParameterTypeError, UnitsError
from pyltpda.filters.miir import DigitalFilter
from pyltpda.history.registry import operation
from pyltpda.objects.base import as_subclass, object_types
from pyltpda.units import display_unit

__all__ = ["FilterBank"]

MODES = ("parallel", "series")


class FilterBank(DigitalFilter, FilterBankMethods):
    """Digital filters applied in ``"series"`` (one after another) or ``"parallel"`` (outputs summed).

    All filters must share ``fs``.  In series the ounits of each filter must be
    the iunits of the next; in parallel all must have the same units.  The
    bank's state (``procinfo["state"]`` after filtering) is the concatenation of
    its filters' states.

    Examples
    --------
    >>> import pyltpda as lt
    >>> a = lt.MIIR.lowpass(order=2, fc=1.0, fs=10.0)
    >>> b = lt.MFIR([0.5, 0.5], fs=10.0)
    >>> bank = lt.FilterBank([a, b], mode="series")
    >>> bool(abs(bank.resp([0.3]).y[0] - a.resp([0.3]).y[0] * b.resp([0.3]).y[0]) < 1e-14)
    True
    """

    __slots__ = ("_filters", "_mode")
    _filters: tuple[Any, ...]
    _mode: str

    def __new__(cls, filters: Any, mode: str = "parallel", *, name: str = "",
                description: str = "") -> FilterBank:
        return as_subclass(_filterbank_op(list(filters), mode=mode, name=name, description=description), cls)

    @classmethod
    def _build(cls, *, filters: Any, mode: str, name: str = "", description: str = "") -> FilterBank:
        if mode not in MODES:
            raise ParameterError(f"mode={mode!r} must be 'parallel' or 'series'")
        if not isinstance(filters, list | tuple):
            raise ParameterTypeError(f"FilterBank: filters={filters!r} must be a list of MIIR, MFIR or "
                                     "FilterBank objects")
        flist = list(filters)
        if not flist:
            raise ParameterError("FilterBank needs at least one filter")
        for i, f in enumerate(flist):
            if not isinstance(f, DigitalFilter):
                raise ParameterError(f"filters[{i}] is a {type(f).__name__}, not an MIIR, MFIR or FilterBank")
        fs = flist[0].fs
        for i, f in enumerate(flist[1:], 1):
            if abs(f.fs - fs) > 1e-12 * fs:
                raise ParameterError(f"filters[{i}].fs={f.fs!r} Hz != filters[0].fs={fs!r} Hz")
        if mode == "series":
            for i in range(1, len(flist)):
                if flist[i - 1].ounits != flist[i].iunits:
                    raise UnitsError(f"series: filters[{i - 1}] ounits [{display_unit(flist[i - 1].ounits)}] "
                                     f"!= filters[{i}] iunits [{display_unit(flist[i].iunits)}]")
            iu, ou = flist[0].iunits, flist[-1].ounits
        else:
            for i, f in enumerate(flist[1:], 1):
                if f.iunits != flist[0].iunits or f.ounits != flist[0].ounits:
                    raise UnitsError(f"parallel: filters[{i}] units {f._units_text()} != "
                                     f"filters[0] units {flist[0]._units_text()}")
            iu, ou = flist[0].iunits, flist[0].ounits
        return cls._make(filters=tuple(flist), mode=mode, fs=float(fs), iunits=iu, ounits=ou, name=name,
                         description=description)

    @property
    def filters(self) -> tuple[Any, ...]:
        """The filters, in order."""
        return self._filters

    @property
    def mode(self) -> str:
        return self._mode

    def __len__(self) -> int:
        return len(self._filters)

    def __getitem__(self, i: int) -> Any:
        return self._filters[i]

    @property
    def state_size(self) -> int:
        return sum(f.state_size for f in self._filters)

    def _split(self, state: np.ndarray | None) -> list[np.ndarray | None]:
        if state is None:
            return [None] * len(self._filters)
        out: list[np.ndarray | None] = []
        i = 0
        for f in self._filters:
            out.append(state[i:i + f.state_size])
            i += f.state_size
        return out

    def _response(self, f: np.ndarray) -> np.ndarray:
        if self._mode == "series":
            h = np.ones(np.shape(f), dtype=complex)
            for flt in self._filters:
                h *= flt._response(f)
            return h
        h = np.zeros(np.shape(f), dtype=complex)
        for flt in self._filters:
            h += flt._response(f)
        return h

    def _apply(self, x: np.ndarray, state: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        states = self._split(state)
        finals = []
        if self._mode == "series":
            y = x
            for flt, st in zip(self._filters, states, strict=True):
                y, zf = flt._apply(y, st)
                finals.append(zf)
            return y, np.concatenate(finals) if finals else np.zeros(0)
        acc = np.zeros(0)
        for k, (flt, st) in enumerate(zip(self._filters, states, strict=True)):
            yi, zf = flt._apply(x, st)
            acc = yi if k == 0 else acc + yi
            finals.append(zf)
        return acc, np.concatenate(finals)

    def _steady_state(self, x0: Any) -> np.ndarray:
        parts = []
        level = x0
        for flt in self._filters:
            parts.append(flt._steady_state(level))
            if self._mode == "series":
                level = level * flt._dc_gain().real
        return np.concatenate(parts) if parts else np.zeros(0)

    def _state(self) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        meta = self._common_meta()
        meta.update(mode=self._mode, fs=self._fs)
        children = []
        arrays: dict[str, np.ndarray] = {}
        for i, f in enumerate(self._filters):
            m, a = f._state()
            children.append({"type": f.type_name, "meta": m, "arrays": sorted(a)})
            for k, v in a.items():
                arrays[f"{i}.{k}"] = v
        meta["filters"] = children
        return meta, arrays

    @classmethod
    def _from_state(cls, meta: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> FilterBank:
        try:
            filters = []
            for i, child in enumerate(meta["filters"]):
                klass = object_types()[child["type"]]
                if not issubclass(klass, DigitalFilter):
                    raise InvalidObjectError(f"filter bank member of type {child['type']!r}")
                filters.append(klass._from_state(child["meta"],
                                                 {k: arrays[f"{i}.{k}"] for k in child["arrays"]}))
            common = cls._common_from_meta(meta)
            return cls._build(filters=filters, mode=meta["mode"], name=common["name"],
                              description=common["description"])
        except (KeyError, TypeError, ParameterError) as exc:
            raise InvalidObjectError(f"bad FilterBank state: {exc}") from None

    def _summary(self) -> dict[str, Any]:
        s = super()._summary()
        s.update(mode=self._mode, filters=len(self._filters), fs=f"{self._fs:g} Hz")
        return s

    def __repr__(self) -> str:
        return (f"<FilterBank {self.name!r}: {len(self._filters)} filters in {self._mode}, "
                f"fs={self._fs:g} Hz, {self._units_text()}>")


@operation("FilterBank", category="filters", script="function:lt.FilterBank")
def _filterbank_op(filters: Any, *, mode: str = "parallel", name: str = "",
                   description: str = "") -> FilterBank:
    """Make a filter bank (see :class:`pyltpda.FilterBank`).

    Parameters
    ----------
    filters : list of MIIR, MFIR or FilterBank
        At least one filter, all at the same ``fs``.  In series the ``ounits`` of each
        must be the ``iunits`` of the next; in parallel all must have the same units.
    mode : {"parallel", "series"}
        Sum the filters' outputs (default) or apply them one after another.
    name, description : str
        Free text kept with the bank (default ``""``).
    """
    return FilterBank._build(filters=filters, mode=mode, name=name, description=description)
