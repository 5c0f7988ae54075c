"""Searchable per-type metadata of an object (falls back gracefully for unknown types)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["searchable", "fold"]


def fold(text: str) -> str:
    """Case-folded text used for case-insensitive search (same on SQLite and PostgreSQL)."""
    return str(text).replace("\x1f", " ").casefold()


def _finite(value: Any) -> float | None:
    try:
        v = float(value)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def _unit(obj: Any, attr: str) -> str | None:
    try:
        value = getattr(obj, attr, None)
    except Exception:
        return None
    if value is None:
        return None
    try:
        from pyltpda.units import format_unit

        return format_unit(value)[:200]
    except Exception:
        return str(value)[:200]


def searchable(obj: Any, meta: dict[str, Any], arrays: dict[str, np.ndarray]) -> dict[str, Any]:
    """Columns of the ``objects`` table for ``obj`` (each extraction guarded)."""
    out: dict[str, Any] = {"type": obj.type_name, "name": str(obj.name),
                           "description": str(getattr(obj, "description", "") or ""),
                           "yunits": None, "xunits": None, "nsamples": None, "fs": None, "t0": None,
                           "nsecs": None, "t_start": None, "t_end": None, "fmin": None, "fmax": None,
                           "model_type": None}
    y = arrays.get("y")
    if isinstance(y, np.ndarray):
        out["nsamples"] = int(y.size)
    out["yunits"] = _unit(obj, "yunits")
    out["xunits"] = _unit(obj, "xunits")
    try:
        fs = getattr(obj, "fs", None)
        out["fs"] = None if callable(fs) else _finite(fs)
        t0 = getattr(obj, "t0", None)
    except Exception:
        t0 = None
    if t0 is not None and hasattr(t0, "unix") and hasattr(t0, "isot"):
        try:
            out["t0"] = str(t0.utc.isot)
            start = float(t0.unix) + float(getattr(obj, "toffset", 0.0) or 0.0)
            x = arrays.get("x")
            if isinstance(x, np.ndarray) and x.size:
                start = float(t0.unix) + float(x.reshape(-1)[0])
            nsecs = _finite(getattr(obj, "nsecs", None))
            out["nsecs"] = nsecs
            out["t_start"] = start
            out["t_end"] = start + (nsecs or 0.0)
        except Exception:
            pass
    f = arrays.get("f")
    if isinstance(f, np.ndarray) and f.size and f.dtype.kind in "fiu":
        out["fmin"] = _finite(np.min(f))
        out["fmax"] = _finite(np.max(f))
    for key in ("model_type", "kind"):
        try:
            value = getattr(obj, key, None)
        except Exception:
            value = None
        if callable(value) or value is None:
            value = meta.get(key)
        if isinstance(value, str) and value:
            out["model_type"] = value[:200]
            break
    if out["model_type"] is None and any(
            c.__name__ in _MODEL_BASES or "Model" in c.__name__ or "Filter" in c.__name__
            for c in type(obj).__mro__):
        out["model_type"] = obj.type_name[:200]
    if out["model_type"] is not None:  # models: output and input units
        out["yunits"] = out["yunits"] or _unit(obj, "ounits")
        out["xunits"] = out["xunits"] or _unit(obj, "iunits")
    return out


_MODEL_BASES = frozenset({"TransferObject", "TransferModel", "DigitalFilter", "SSM", "FilterBank"})
