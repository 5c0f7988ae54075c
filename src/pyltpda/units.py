"""Units on top of :mod:`astropy.units`, with LTPDA's string spelling.

LTPDA writes units as space-separated factors with ``^`` exponents, for
example ``"m s^-2 Hz^-1/2"`` or ``"m^2 Hz^-1"``.  :func:`parse_unit` accepts
those strings as well as everything astropy accepts, and :func:`format_unit`
writes a unit back in LTPDA's spelling so that files and scripts stay
readable for LTPDA users.

What pyltpda *prints* (``repr``, summaries, ``pyltpda info``, repository
listings) uses one style, :func:`display_unit`: by default astropy's, the way
``ts.yunits`` itself prints (``m2 / Hz``), so the two never disagree.
``set_unit_style("ltpda")`` switches the printed style to LTPDA's
(``m^2 Hz^-1``); ``format_unit(unit)`` gives LTPDA's spelling at any time and
``display_unit(unit, style=...)`` either one.  Plots typeset units
(``style="latex"``).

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

__all__ = ["DIMENSIONLESS", "UnitLike", "display_unit", "format_unit", "parse_unit", "same_unit",
           "set_unit_style", "unit_style"]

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
                raise UnitsError(f"unit {text!r}: unknown unit {name!r}{_unit_hint(name)}") from exc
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
        # astropy's message goes on about custom units and its docs: keep what is wrong
        detail = str(exc).split(" If this is meant", 1)[0].strip()
        detail = detail.removeprefix(f"{text!r} did not parse as unit:").strip() or detail
        raise UnitsError(f"cannot parse unit {text!r}: {detail}") from exc


def _unit_hint(name: str) -> str:
    from pyltpda._suggest import did_you_mean

    names = [*u.get_current_unit_registry().registry, *(a for a in _ALIASES if a)]
    return did_you_mean(name, names)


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


_STYLES = ("astropy", "ltpda", "latex")
_STYLE = ["astropy"]


def unit_style() -> str:
    """The style in which pyltpda prints units: ``"astropy"`` (default) or ``"ltpda"``."""
    return _STYLE[0]


def set_unit_style(style: str) -> str:
    """Print units in ``style`` from now on; returns the previous style.

    Parameters
    ----------
    style : {"astropy", "ltpda"}
        ``"astropy"``: as ``obj.yunits`` prints (``m2 / Hz``, the default);
        ``"ltpda"``: LTPDA's spelling (``m^2 Hz^-1``).

    Examples
    --------
    >>> import pyltpda as lt
    >>> ts = lt.TimeSeries([1.0, 2.0], fs=1, yunits="m^2 Hz^-1")
    >>> previous = lt.set_unit_style("ltpda")
    >>> "yunits=[m^2 Hz^-1]" in repr(ts)
    True
    >>> lt.set_unit_style(previous)
    'ltpda'
    >>> "yunits=[m2 / Hz]" in repr(ts)
    True
    """
    if style not in ("astropy", "ltpda"):
        raise UnitsError(f"style={style!r} must be 'astropy' or 'ltpda'")
    previous, _STYLE[0] = _STYLE[0], style
    return previous


def display_unit(unit: Any, style: str | None = None) -> str:
    """``unit`` written for people to read; ``""`` for dimensionless.

    Parameters
    ----------
    unit : str or astropy unit
    style : {"astropy", "ltpda", "latex"}, optional
        Default: the current :func:`unit_style`.  ``"latex"`` is matplotlib
        mathtext (for plot labels).

    Examples
    --------
    >>> display_unit("m^2 Hz^-1"), display_unit("m^2 Hz^-1", style="ltpda")
    ('m2 / Hz', 'm^2 Hz^-1')
    >>> print(display_unit("m Hz^-1/2", style="latex"))
    $\\mathrm{m\\,Hz^{-1/2}}$
    """
    style = _STYLE[0] if style is None else style
    if style not in _STYLES:
        raise UnitsError(f"style={style!r} must be one of {', '.join(_STYLES)}")
    unit = parse_unit(unit)
    if unit == DIMENSIONLESS:
        return ""
    if style == "ltpda":
        return format_unit(unit)
    if style == "latex":
        return str(unit.to_string("latex_inline"))
    return str(unit.to_string())
