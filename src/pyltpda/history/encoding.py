"""Encoding operation parameters as JSON values, and decoding them again.

Parameters are recorded as plain JSON: numbers, strings, booleans, None,
lists and string-keyed dicts.  Other values are tagged dicts:

====================  ==========================================
value                 encoded as
====================  ==========================================
numpy array           ``{"__array__": sha256}`` (an :class:`ArrayRef`)
pyltpda object        ``{"__parent__": i}`` (``parents[i]``)
tuple                 ``{"__tuple__": [...]}``
complex               ``{"__complex__": [re, im]}``
inf / nan             ``{"__float__": "inf"}``
astropy unit          ``{"__unit__": "m s^-2"}``
astropy Time          ``{"__time__": [jd1, jd2]}`` (UTC, exact)
astropy Quantity      ``{"__quantity__": [value, unit]}``
====================  ==========================================

Nothing is ever evaluated when decoding: tags map to a fixed set of
constructors and anything else is a :class:`~pyltpda.errors.HistoryError`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

import astropy.units as u
import numpy as np
from astropy.time import Time

from pyltpda.errors import HistoryError, ParameterTypeError
from pyltpda.history.node import ArrayRef, ParentRef
from pyltpda.units import format_unit, parse_unit

__all__ = ["decode", "encode", "is_pyltpda_object"]

_ALLOWED_KINDS = frozenset("biufc")


def is_pyltpda_object(value: Any) -> bool:
    return getattr(value, "_is_pyltpda_object", False) is True


class Encoder:
    """Encodes one call's parameters, collecting the objects met as parents."""

    def __init__(self) -> None:
        self.parents: list[Any] = []
        self._parent_index: dict[int, int] = {}

    def parent(self, obj: Any) -> ParentRef:
        key = id(obj)
        if key not in self._parent_index:
            self._parent_index[key] = len(self.parents)
            self.parents.append(obj)
        return ParentRef(self._parent_index[key])

    def encode(self, value: Any, where: str) -> Any:
        if value is None or isinstance(value, bool | str):
            return value
        if isinstance(value, int | np.integer) and not isinstance(value, np.bool_):
            return int(value)
        if isinstance(value, np.bool_):
            return bool(value)
        if isinstance(value, float | np.floating):
            return float(value)
        if isinstance(value, complex | np.complexfloating):
            return {"__complex__": [float(value.real), float(value.imag)]}
        if is_pyltpda_object(value):
            return self.parent(value)
        if isinstance(value, ArrayRef):
            return value
        if isinstance(value, u.Quantity):
            if value.isscalar:
                return {"__quantity__": [self.encode(value.value.item(), where), format_unit(value.unit)]}
            return {"__quantity__": [self.encode(np.asarray(value.value), where), format_unit(value.unit)]}
        if isinstance(value, np.ndarray):
            if value.dtype.kind not in _ALLOWED_KINDS:
                raise ParameterTypeError(f"{where}: arrays of dtype {value.dtype} cannot be recorded")
            return ArrayRef(value)
        if isinstance(value, u.UnitBase):
            return {"__unit__": format_unit(value)}
        if isinstance(value, Time):
            t = value.utc
            if not t.isscalar:
                raise ParameterTypeError(f"{where}: only scalar times can be recorded")
            return {"__time__": [float(t.jd1), float(t.jd2)]}
        if isinstance(value, tuple):
            return {"__tuple__": [self.encode(v, f"{where}[{i}]") for i, v in enumerate(value)]}
        if isinstance(value, list):
            return [self.encode(v, f"{where}[{i}]") for i, v in enumerate(value)]
        if isinstance(value, Mapping):
            out = {}
            for k, v in value.items():
                if not isinstance(k, str) or k.startswith("__"):
                    raise ParameterTypeError(f"{where}: dict key {k!r} cannot be recorded "
                                             "(keys must be strings not starting with '__')")
                out[k] = self.encode(v, f"{where}[{k!r}]")
            return out
        raise ParameterTypeError(
            f"{where}={value!r}: a value of type {type(value).__name__} cannot be recorded in a history")


def encode(params: Mapping[str, Any]) -> tuple[dict[str, Any], list[Any]]:
    """Encode ``params``; return the encoded dict and the list of parent objects."""
    enc = Encoder()
    out = {name: enc.encode(value, name) for name, value in params.items()}
    return out, enc.parents


def decode(value: Any, *, parent: Callable[[int], Any], array: Callable[[ArrayRef], Any]) -> Any:
    """Decode an encoded value; ``parent(i)`` and ``array(ref)`` resolve references."""
    if value is None or isinstance(value, bool | int | float | str):
        return value
    if isinstance(value, ArrayRef):
        return array(value)
    if isinstance(value, ParentRef):
        return parent(value.index)
    if isinstance(value, list):
        return [decode(v, parent=parent, array=array) for v in value]
    if isinstance(value, dict):
        if len(value) == 1:
            (tag, payload), = value.items()
            if tag.startswith("__"):
                return _decode_tag(tag, payload, parent, array)
        return {k: decode(v, parent=parent, array=array) for k, v in value.items()}
    raise HistoryError(f"cannot decode recorded value of type {type(value).__name__}")


def _decode_tag(tag: str, payload: Any, parent: Callable, array: Callable) -> Any:
    try:
        if tag == "__tuple__":
            return tuple(decode(v, parent=parent, array=array) for v in payload)
        if tag == "__complex__":
            re, im = payload
            return complex(float(re), float(im))
        if tag == "__float__":
            if payload not in ("inf", "-inf", "nan"):
                raise HistoryError(f"bad float tag {payload!r}")
            return float(payload)
        if tag == "__unit__":
            return parse_unit(str(payload))
        if tag == "__time__":
            jd1, jd2 = payload
            return Time(float(jd1), float(jd2), format="jd", scale="utc")
        if tag == "__quantity__":
            val, unit = payload
            return decode(val, parent=parent, array=array) * parse_unit(str(unit))
        if tag == "__parent__":
            return parent(int(payload))
        if tag == "__array__":
            return array(payload)
    except HistoryError:
        raise
    except (TypeError, ValueError) as exc:
        raise HistoryError(f"malformed {tag} value {payload!r}: {exc}") from exc
    raise HistoryError(f"unknown tag {tag!r} in recorded parameters")


def to_jsonable(value: Any) -> Any:
    """Encoded parameters as pure JSON (arrays → sha tags, parents → index tags)."""
    if isinstance(value, ArrayRef):
        return {"__array__": value.sha}
    if isinstance(value, ParentRef):
        return {"__parent__": value.index}
    if isinstance(value, float) and not math.isfinite(value):
        return {"__float__": repr(value)}
    if isinstance(value, list):
        return [to_jsonable(v) for v in value]
    if isinstance(value, dict):
        return {k: to_jsonable(v) for k, v in value.items()}
    return value


def from_jsonable(value: Any, arrays: Mapping[str, ArrayRef]) -> Any:
    """Inverse of :func:`to_jsonable`: sha tags become the store's ArrayRefs."""
    if isinstance(value, list):
        return [from_jsonable(v, arrays) for v in value]
    if isinstance(value, dict):
        if len(value) == 1:
            (tag, payload), = value.items()
            if tag == "__array__":
                if not isinstance(payload, str) or payload not in arrays:
                    raise HistoryError(f"history references array {payload!r} that is not in the file")
                return arrays[payload]
            if tag == "__parent__":
                if not isinstance(payload, int) or isinstance(payload, bool):
                    raise HistoryError(f"bad parent reference {payload!r}")
                return ParentRef(payload)
            if tag == "__float__":
                if payload not in ("inf", "-inf", "nan"):
                    raise HistoryError(f"bad float tag {payload!r}")
                return float(payload)
        return {k: from_jsonable(v, arrays) for k, v in value.items()}
    return value
