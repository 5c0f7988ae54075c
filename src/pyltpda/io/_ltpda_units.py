"""LTPDA's unit encoding (symbol, exponent, SI prefix as a power of ten) → astropy units.

LTPDA's ``unit`` class stores parallel lists ``strs`` (symbols from its list
of supported units), ``exps`` (exponents) and ``vals`` (``int8`` powers of ten
of the SI prefixes; older files store the prefix factor itself).
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any

import astropy.units as u

from pyltpda.units import parse_unit

__all__ = ["PREFIXES", "to_astropy"]

#: LTPDA's prefixes by power of ten (``unit.supportedPrefixes``).
PREFIXES = {-24: "y", -21: "z", -18: "a", -15: "f", -12: "p", -9: "n", -6: "u", -3: "m", -2: "c",
            -1: "d", 0: "", 1: "da", 2: "h", 3: "k", 6: "M", 9: "G", 12: "T", 15: "P", 18: "E",
            21: "Z", 24: "Y"}

# LTPDA symbols spelled differently in astropy (or with another meaning there).
_SYMBOLS = {"degC": "deg_C", "ly": "lyr", "amu": "u", "Count": "count", "cycles": "cycle",
            "D": "d", "L": "l", "e": "electron", "Index": "", "arb": ""}


def _power(e: float) -> Any:
    if float(e).is_integer():
        return int(e)
    f = Fraction(e).limit_denominator(1000)
    return f if abs(float(f) - e) < 1e-12 else e


def to_astropy(factors: list[tuple[str, float, int]]) -> tuple[u.UnitBase, list[str]]:
    """The astropy unit of LTPDA ``(symbol, exponent, prefix)`` factors, and any symbols dropped.

    LTPDA's ``arb`` (arbitrary) and ``Index`` have no physical dimension; they
    become dimensionless and are reported so the caller can keep the LTPDA
    spelling as metadata.
    """
    result: u.UnitBase = u.dimensionless_unscaled
    dropped: list[str] = []
    for sym, exp, val in factors:
        if sym == "":
            continue
        name = _SYMBOLS.get(sym, sym)
        if name == "":
            dropped.append(sym)
            continue
        plain = parse_unit(name)
        prefix = PREFIXES.get(val)
        base: u.UnitBase | None = plain if val == 0 else None
        if prefix and base is None:
            try:
                cand = parse_unit(prefix + name)
                ratio = (cand / plain).decompose()
                if ratio.physical_type == "dimensionless" and abs(ratio.scale / 10.0 ** val - 1) < 1e-12:
                    base = cand  # e.g. "pm", "kHz" (never "cd" for centi-day)
            except (ValueError, u.UnitsError):
                base = None
        if base is None:
            base = u.CompositeUnit(10.0 ** val, [plain], [1])
        result = result * base ** _power(exp)
    return result, dropped
