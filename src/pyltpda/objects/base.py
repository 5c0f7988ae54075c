"""The common base of every pyltpda object.

Objects are immutable: their attributes cannot be assigned, their arrays are
read-only, and every operation returns a new object.  Each object carries

* ``name`` and ``description`` (free text),
* ``uuid`` (unique per object, new for every result),
* ``history`` (a :class:`~pyltpda.history.History` over the node that made it),
* ``procinfo`` (read-only mapping of side outputs, e.g. a filter's final state).

Subclasses declare their data in ``__slots__`` and implement
``_state()``/``_from_state()`` (what a file stores) and ``_compare()`` (what
equality means).
"""

from __future__ import annotations

import uuid as _uuid
from collections.abc import Mapping
from types import MappingProxyType
from typing import Any, ClassVar

import numpy as np

from pyltpda._methods import LTPDAObjectMethods
from pyltpda.errors import HistoryError, InvalidObjectError

__all__ = ["LTPDAObject", "as_subclass", "object_types", "readonly"]

_TYPES: dict[str, type[LTPDAObject]] = {}


def readonly(array: Any, *, dtype: Any = None, copy: bool = True) -> np.ndarray:
    """A read-only float/complex (or given dtype) array; copies unless ``copy=False``."""
    arr = np.array(array, dtype=dtype, copy=copy) if copy else np.asarray(array, dtype=dtype)
    if arr.flags.writeable:
        if not copy and arr.base is None and not arr.flags.owndata:
            arr = arr.copy()
        arr.flags.writeable = False
    return arr


def freeze(value: Any) -> Any:
    """Read-only version of an array (copied if writeable), mapping (proxy) or list (tuple)."""
    if isinstance(value, np.ndarray):
        if value.flags.writeable:
            value = value.copy()
            value.flags.writeable = False
        return value
    if isinstance(value, Mapping):
        return MappingProxyType({k: freeze(v) for k, v in value.items()})
    if isinstance(value, list):
        return tuple(freeze(v) for v in value)
    return value


def as_subclass(obj: Any, cls: type) -> Any:
    """``obj`` (made by a base class's constructor) as an instance of ``cls``.

    ``MyTS(...)`` for ``class MyTS(TimeSeries)`` runs TimeSeries's recorded constructor, then
    the recorded :func:`~pyltpda.objects.constructors.as_type` step, so that the object and
    its rebuild are both ``MyTS``.  Subclasses may add methods, not stored state.
    """
    if type(obj) is cls:
        return obj
    from pyltpda.objects.constructors import as_type

    return as_type(obj, type_name=cls.type_name)  # type: ignore[attr-defined]


def object_types() -> Mapping[str, type[LTPDAObject]]:
    """The registered object classes, by type name (used by the file reader)."""
    return MappingProxyType(_TYPES)


class LTPDAObject(LTPDAObjectMethods):
    """Base class of all pyltpda objects (immutable, with history)."""

    __slots__ = ("__weakref__", "_description", "_history", "_name", "_procinfo", "_uuid")
    _description: str
    _history: Any
    _name: str
    _procinfo: Mapping[str, Any]
    _uuid: str
    _is_pyltpda_object: ClassVar[bool] = True
    _all_slots: ClassVar[tuple[str, ...]] = ()
    type_name: ClassVar[str] = "LTPDAObject"

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        slots: list[str] = []
        for klass in reversed(cls.__mro__):
            for s in getattr(klass, "__dict__", {}).get("__slots__", ()):
                if s != "__weakref__" and s not in slots:
                    slots.append(s)
        cls._all_slots = tuple(slots)
        if "type_name" not in cls.__dict__:
            cls.type_name = cls.__name__
        _TYPES[cls.type_name] = cls

    # -- construction -------------------------------------------------------------------
    @classmethod
    def _make(cls, *, name: str = "", description: str = "",
              procinfo: Mapping[str, Any] | None = None, **fields: Any) -> Any:
        """Internal constructor: no copies, no validation beyond the subclass's, no history."""
        obj = object.__new__(cls)
        set_ = object.__setattr__
        if not isinstance(name, str) or not isinstance(description, str):
            from pyltpda.validation import as_str

            as_str(name, "name")
            as_str(description, "description")
        set_(obj, "_name", name)
        set_(obj, "_description", description)
        set_(obj, "_uuid", str(_uuid.uuid4()))
        set_(obj, "_history", None)
        set_(obj, "_procinfo", freeze(dict(procinfo or {})))
        for key, value in fields.items():
            set_(obj, "_" + key, value)
        return obj

    def _copy(self, **changes: Any) -> Any:
        new = object.__new__(type(self))
        set_ = object.__setattr__
        for slot in self._all_slots:
            set_(new, slot, getattr(self, slot, None))
        for key, value in changes.items():
            if key == "procinfo":
                value = freeze(dict(value or {}))
            set_(new, "_" + key, value)
        set_(new, "_uuid", str(_uuid.uuid4()))
        return new

    def _replace(self, **changes: Any) -> Any:
        """A copy with some fields changed (internal: records no history)."""
        return self._copy(history=None, **changes)

    def _with_history(self, node: Any) -> Any:
        from pyltpda.history.history import History

        return self._copy(history=History(node))

    def __setattr__(self, key: str, value: Any) -> None:
        raise AttributeError(f"{type(self).__name__} objects are immutable: cannot set {key!r}; "
                             "operations return new objects")

    def __delattr__(self, key: str) -> None:
        raise AttributeError(f"{type(self).__name__} objects are immutable: cannot delete {key!r}")

    def __copy__(self) -> Any:
        return self

    def __deepcopy__(self, memo: Any) -> Any:
        return self

    def __reduce__(self) -> Any:
        raise TypeError(f"{type(self).__name__} objects are not picklable by design; "
                        "use obj.save(path) / pyltpda.load(path)")

    # -- common attributes --------------------------------------------------------------
    @property
    def name(self) -> str:
        return self._name

    @property
    def description(self) -> str:
        return self._description

    @property
    def uuid(self) -> str:
        return self._uuid

    @property
    def procinfo(self) -> Mapping[str, Any]:
        return self._procinfo

    @property
    def history(self) -> Any:
        if self._history is None:
            raise HistoryError(f"this {type(self).__name__} was made outside a recorded operation")
        return self._history

    # -- files --------------------------------------------------------------------------
    def save(self, path: Any) -> None:
        """Save this object with its full history to ``path`` (pyltpda's native format).

        Examples
        --------
        >>> import pyltpda as lt, tempfile, os
        >>> ts = lt.TimeSeries([1.0, 2.0, 3.0], fs=1.0, yunits="m", name="a")
        >>> path = os.path.join(tempfile.mkdtemp(), "a.lt")
        >>> ts.save(path)
        >>> lt.load(path).equals(ts)
        True
        """
        from pyltpda.io.native import save

        save(self, path)

    def plot(self, **kwargs: Any) -> Any:
        """Plot the object (see :func:`pyltpda.iplot`); returns the :class:`pyltpda.plot.Figure`."""
        from pyltpda.plot import plot_object

        return plot_object(self, **kwargs)

    # -- state and comparison (subclasses extend) ---------------------------------------
    def _state(self) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        """(JSON metadata, named arrays) that fully describe the object's data."""
        raise NotImplementedError  # pragma: no cover - every concrete type overrides

    @classmethod
    def _from_state(cls, meta: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> Any:
        raise NotImplementedError  # pragma: no cover

    def differences(self, other: Any) -> list[str]:
        """Where ``self`` and ``other`` differ (data bit for bit, units, metadata).

        uuid, history timestamps and procinfo entries named ``time`` are ignored.
        """
        if type(other) is not type(self):
            return [f"type: {type(self).__name__} != {type(other).__name__}"]
        diffs: list[str] = []
        meta_a, arr_a = self._state()
        meta_b, arr_b = other._state()
        for key in sorted(set(meta_a) | set(meta_b)):
            if _json_differs(meta_a.get(key), meta_b.get(key)):
                diffs.append(f"{key}: {meta_a.get(key)!r} != {meta_b.get(key)!r}")
        for key in sorted(set(arr_a) | set(arr_b)):
            a, b = arr_a.get(key), arr_b.get(key)
            if a is None or b is None:
                if (a is None) != (b is None):
                    diffs.append(f"{key}: present in only one object")
                continue
            if a.shape != b.shape or a.dtype != b.dtype:
                diffs.append(f"{key}: shape/dtype {a.shape}/{a.dtype} != {b.shape}/{b.dtype}")
            elif not _bitwise_equal(a, b):
                bad = np.flatnonzero(~_elementwise_equal(a, b))
                diffs.append(f"{key}: {bad.size} of {a.size} values differ (first at index {bad[0]})")
        return diffs

    def equals(self, other: Any) -> bool:
        """True when the data, units and metadata are identical (see :meth:`differences`)."""
        return not self.differences(other)

    def max_difference(self, other: Any) -> tuple[float, float]:
        """(largest absolute, largest relative) difference of the arrays of two objects.

        The relative difference of an array is ``max|a − b| / max(max|a|, max|b|)``: relative to
        the array's largest magnitude, so that values near a zero crossing do not dominate.
        Arrays in only one object, or of other shapes, give ``(inf, inf)``; NaN equals NaN.
        """
        _, arr_a = self._state()
        _, arr_b = other._state()
        worst_abs = worst_rel = 0.0
        for key in set(arr_a) | set(arr_b):
            a, b = arr_a.get(key), arr_b.get(key)
            if a is None or b is None or a.shape != b.shape:
                return float("inf"), float("inf")
            if a.dtype.kind not in "fc" or b.dtype.kind not in "fc":
                if not np.array_equal(a, b):
                    return float("inf"), float("inf")
                continue
            if a.size == 0:
                continue
            both_nan = np.isnan(a) & np.isnan(b)
            if np.any(np.isnan(a) != np.isnan(b)):
                return float("inf"), float("inf")
            d = np.where(both_nan, 0.0, np.abs(np.asarray(a) - np.asarray(b)))
            dmax = float(np.max(d)) if d.size else 0.0
            scale = float(max(np.nanmax(np.abs(a), initial=0.0), np.nanmax(np.abs(b), initial=0.0)))
            worst_abs = max(worst_abs, dmax)
            worst_rel = max(worst_rel, dmax / scale if scale > 0 else (0.0 if dmax == 0 else float("inf")))
        return worst_abs, worst_rel

    def allclose(self, other: Any, *, rtol: float = 1e-9, atol: float = 0.0) -> bool:
        """True when ``other`` has the same type, metadata and units, and arrays within tolerance.

        Each array may differ by ``atol + rtol · max|value|`` (its largest magnitude): the
        comparison pyltpda's reproducibility guarantee uses across machines, where results agree
        to rounding but not bit for bit (``docs/design.md``, "Reproducibility").

        Parameters
        ----------
        other : pyltpda object
            The object to compare with.
        rtol : float
            Tolerance relative to each array's largest magnitude.
        atol : float
            Absolute tolerance, in the array's units.

        Examples
        --------
        >>> import pyltpda as lt
        >>> a = lt.TimeSeries([1.0, 2.0], fs=1.0, yunits="m")
        >>> a.allclose(a * (1 + 1e-12)), a.allclose(a * 1.01)
        (True, False)
        """
        if type(other) is not type(self):
            return False
        meta_a, _ = self._state()
        meta_b, _ = other._state()
        if any(_json_differs(meta_a.get(k), meta_b.get(k)) for k in set(meta_a) | set(meta_b)):
            return False
        _, arr_a = self._state()
        _, arr_b = other._state()
        for key in set(arr_a) | set(arr_b):
            a, b = arr_a.get(key), arr_b.get(key)
            if a is None or b is None or a.shape != b.shape:
                return False
            if a.dtype.kind not in "fc" or b.dtype.kind not in "fc":
                if not np.array_equal(a, b):
                    return False
                continue
            if np.any(np.isnan(a) != np.isnan(b)):
                return False
            ok = ~np.isnan(a)
            scale = float(np.max(np.abs(a[ok]), initial=0.0))
            if np.any(np.abs(a[ok] - b[ok]) > atol + rtol * scale):
                return False
        return True

    __hash__ = object.__hash__

    def _repr_html_(self) -> str:
        import html

        rows = "".join(f"<tr><th style='text-align:left'>{html.escape(k)}</th><td>{html.escape(str(v))}</td></tr>"
                       for k, v in self._summary().items())
        return (f"<div><b>{html.escape(type(self).__name__)}</b> "
                f"<code>{html.escape(self.name)}</code><table>{rows}</table></div>")

    def _summary(self) -> dict[str, Any]:
        return {"name": self.name, "description": self.description, "uuid": self.uuid}


def _json_differs(a: Any, b: Any) -> bool:
    if isinstance(a, float) and isinstance(b, float) and np.isnan(a) and np.isnan(b):
        return False
    if isinstance(a, list | tuple) and isinstance(b, list | tuple):
        return len(a) != len(b) or any(_json_differs(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() != b.keys() or any(_json_differs(a[k], b[k]) for k in a)
    return bool(a != b)


def _bitwise_equal(a: np.ndarray, b: np.ndarray) -> bool:
    a = np.ascontiguousarray(a)
    b = np.ascontiguousarray(b)
    return a.tobytes() == b.tobytes() if a.size < 1_000_000 else bool(
        np.array_equal(a.view(np.uint8), b.view(np.uint8)))


def _elementwise_equal(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    eq = a == b
    if a.dtype.kind in "fc":
        eq |= np.isnan(a) & np.isnan(b)
    return np.asarray(eq).reshape(-1)


def check_finite_array(name: str, value: np.ndarray) -> None:
    """Raise InvalidObjectError naming the first non-finite element of ``value``."""
    bad = ~np.isfinite(value)
    if bad.any():
        i = int(np.flatnonzero(bad.reshape(-1))[0])
        raise InvalidObjectError(f"{name} contains a non-finite value at index {i}: "
                                 f"{value.reshape(-1)[i]!r}")
