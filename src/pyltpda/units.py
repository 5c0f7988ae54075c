"""Units on top of :mod:`astropy.units`, with LTPDA's string spelling.

LTPDA writes units as space-separated factors with ``^`` exponents, for
example ``"m s^-2 Hz^-1/2"`` or ``"m^2 Hz^-1"``.  :func:`parse_unit` accepts
those strings as well as everything astropy accepts, and :func:`format_unit`
writes a unit back in LTPDA's spelling so that files and scripts stay
readable for LTPDA users.

Examples
--------
>>> from pyltpda.units import parse_unit, format_unit
>>> u = parse_unit("m s^-2 Hz^-1/2")
>>> format_unit(u)
'm s^-2 Hz^-1/2'
>>> format_unit(parse_unit("m") * parse_unit("m"))
'm^2'
"""

from __future__ import annotations

import functools
import re
from fractions import Fraction
from typing import Any

import astropy.units as u

from pyltpda.errors import UnitsError

__all__ = ["DIMENSIONLESS", "UnitLike", "format_unit", "parse_unit", "same_unit"]

UnitLike = str | u.UnitBase | None
DIMENSIONLESS = u.dimensionless_unscaled

# LTPDA spellings that astropy does not know (or knows differently).
_ALIASES = {
    "": "",
    "-": "",
    "1": "",
    "empty": "",
    "ct": "count",
    "counts": "count",
    "cycles": "cycle",
    "deg": "deg",
    "sec": "s",
    "Ohm": "Ohm",
}

_FACTOR = re.compile(r"^\(?\s*([A-Za-z_µ%][A-Za-z0-9_µ]*)\s*\)?\s*"
                     r"(?:\^\s*\(?\s*([-+]?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?(?:/\d+)?)\s*\)?)?$")


#: Longest unit string :func:`parse_unit` accepts (stored files are read with it too).
MAX_UNIT_LENGTH = 1000


@functools.lru_cache(maxsize=1024)
def _parse_string(text: str) -> u.UnitBase:
    text = text.strip()
    if text in _ALIASES and _ALIASES[text] == "":
        return DIMENSIONLESS
    # LTPDA style first: factors separated by spaces, exponents with ^.
    factors = text.replace("*", " ").split()
    if factors and all(_FACTOR.match(f) for f in factors):
        result: u.UnitBase = DIMENSIONLESS
        for factor in factors:
            m = _FACTOR.match(factor)
            assert m is not None
            name, exp = m.group(1), m.group(2)
            name = _ALIASES.get(name, name)
            try:
                base = u.Unit(name, parse_strict="raise")
            except ValueError as exc:
                raise UnitsError(f"unit {text!r}: unknown unit {name!r}") from exc
            if exp is not None and "/" not in exp and any(c in exp for c in ".eE"):
                result = result * base ** float(exp)  # a decimal power, as written
                continue
            try:
                power = Fraction(exp) if exp is not None else Fraction(1)
            except ZeroDivisionError:
                raise UnitsError(f"unit {text!r}: power {exp!r} divides by zero") from None
            result = result * base ** (power if power.denominator != 1 else int(power))
        return result
    try:
        return u.Unit(text, parse_strict="raise")
    except ValueError as exc:
        raise UnitsError(f"cannot parse unit {text!r}: {exc}") from exc


def parse_unit(value: Any) -> u.UnitBase:
    """Return an astropy unit for ``value``.

    Parameters
    ----------
    value : str, astropy unit, Quantity of value 1, or None
        ``None`` and ``""`` mean dimensionless.  Strings may use LTPDA's
        spelling (``"m s^-2 Hz^-1/2"``) or astropy's (``"m / (s2 Hz(1/2))"``).

    Returns
    -------
    astropy.units.UnitBase

    Raises
    ------
    pyltpda.errors.UnitsError
        When the string names an unknown unit.

    Examples
    --------
    >>> parse_unit("m^2 Hz^-1") == parse_unit("m2 / Hz")
    True
    """
    if value is None:
        return DIMENSIONLESS
    if isinstance(value, u.UnitBase):
        return value
    if isinstance(value, u.Quantity) and value.isscalar and value.value == 1:
        return value.unit
    if isinstance(value, str):
        if len(value) > MAX_UNIT_LENGTH:
            raise UnitsError(f"unit string of {len(value)} characters is longer than "
                             f"{MAX_UNIT_LENGTH} (no real unit needs that many)")
        return _parse_string(value)
    raise UnitsError(f"unit={value!r} is neither a string nor an astropy unit")


_ORDER = {name: i for i, name in enumerate(
    ["m", "kg", "g", "s", "N", "J", "W", "V", "A", "Ohm", "C", "F", "T", "K", "rad", "deg", "sr",
     "count", "ct", "cycle", "Hz"])}


def _fmt_power(p: Any) -> str:
    frac = Fraction(p).limit_denominator(1000)
    if float(frac) != float(p):  # not a simple fraction: the exact decimal
        return f"({float(p)!r})"
    return str(frac.numerator) if frac.denominator == 1 else f"{frac.numerator}/{frac.denominator}"


@functools.lru_cache(maxsize=1024)
def format_unit(unit: u.UnitBase) -> str:
    """Write ``unit`` in LTPDA's spelling (``"m s^-2 Hz^-1/2"``); ``""`` for dimensionless.

    Examples
    --------
    >>> import astropy.units as u
    >>> format_unit(u.m / u.s**2)
    'm s^-2'
    """
    unit = parse_unit(unit)
    if unit == DIMENSIONLESS:
        return ""
    if isinstance(unit, u.CompositeUnit):
        scale, bases, powers = unit.scale, unit.bases, unit.powers
    else:
        scale, bases, powers = 1.0, [unit], [1]
    parts = []
    if scale != 1.0:
        parts.append(repr(float(scale)))
    # Positive powers first, then LTPDA's habitual order (length, mass, time ... frequency last).
    pairs = sorted(zip(bases, powers, strict=True),
                   key=lambda bp: (bp[1] < 0, _ORDER.get(bp[0].to_string(), len(_ORDER))))
    for base, power in pairs:
        name = base.to_string()
        parts.append(name if power == 1 else f"{name}^{_fmt_power(power)}")
    return " ".join(parts)


def same_unit(a: u.UnitBase, b: u.UnitBase) -> bool:
    """True when ``a`` and ``b`` are the same unit (not merely convertible)."""
    return a == b
