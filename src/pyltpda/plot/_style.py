"""Per-trace style options and labels shared by the plot functions."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from pyltpda.errors import ParameterError
from pyltpda.units import DIMENSIONLESS, display_unit

__all__ = ["axis_label", "check_limits", "check_scale", "default_colors", "per_trace"]


def _is_single_color(value: Any) -> bool:
    return isinstance(value, tuple) and len(value) in (3, 4) and all(
        isinstance(c, int | float | np.number) for c in value)


def per_trace(value: Any, n: int, name: str, *, where: str = "iplot") -> list[Any]:
    """``value`` for each of ``n`` traces: one value for all, or a sequence of ``n``."""
    if value is None:
        return [None] * n
    if isinstance(value, str | int | float | np.number) or (name == "colors" and _is_single_color(value)):
        return [value] * n
    if isinstance(value, Sequence | np.ndarray):
        items = list(value)
        if len(items) != n:
            raise ParameterError(f"{where}: {name} gives {len(items)} values for {n} traces "
                                 f"(give one value, or one per trace)")
        return items
    raise ParameterError(f"{where}: {name}={value!r} must be a value or a list of one per trace")


def check_scale(value: Any, name: str, *, where: str = "iplot") -> str | None:
    if value is None:
        return None
    if value not in ("linear", "log", "symlog", "logit"):
        raise ParameterError(f"{where}: {name}={value!r} must be 'linear' or 'log' "
                             "(or 'symlog', 'logit')")
    return str(value)


def check_limits(value: Any, name: str, *, where: str = "iplot") -> tuple[float, float] | None:
    if value is None:
        return None
    try:
        lo, hi = value
        lo, hi = float(lo), float(hi)
    except (TypeError, ValueError):
        raise ParameterError(f"{where}: {name}={value!r} must be a pair (low, high)") from None
    if not (np.isfinite(lo) and np.isfinite(hi)) or lo >= hi:
        raise ParameterError(f"{where}: {name}={value!r} must be finite with low < high")
    return lo, hi


def default_colors() -> list[Any]:
    import matplotlib

    colors = matplotlib.rcParams["axes.prop_cycle"].by_key().get("color")
    return list(colors) if colors else ["C0", "C1", "C2", "C3", "C4", "C5", "C6", "C7", "C8", "C9"]


def axis_label(quantity: str, unit: Any) -> str:
    """``"PSD [m² Hz⁻¹]"``-style label (units typeset); the quantity alone when dimensionless."""
    if unit is None or unit == DIMENSIONLESS:
        return quantity
    return f"{quantity} [{display_unit(unit, style='latex')}]"
