"""'Did you mean ...?' hints for error messages about mistyped names."""

from __future__ import annotations

import difflib
from collections.abc import Iterable

__all__ = ["closest", "did_you_mean"]


def closest(name: str, choices: Iterable[str], *, n: int = 3, cutoff: float = 0.6) -> list[str]:
    """The choices closest to ``name`` (case-insensitive), best first."""
    options = list(dict.fromkeys(str(c) for c in choices))
    lowered: dict[str, str] = {}
    for c in options:
        lowered.setdefault(c.lower(), c)
    hits = difflib.get_close_matches(str(name).lower(), list(lowered), n=n, cutoff=cutoff)
    return [lowered[h] for h in hits]


def did_you_mean(name: str, choices: Iterable[str]) -> str:
    """``"; did you mean 'Hanning'?"`` (or ``""`` when nothing is close).

    Examples
    --------
    >>> did_you_mean("hanningg", ["BH92", "Hanning", "Hamming"])
    "; did you mean 'Hanning' or 'Hamming'?"
    >>> did_you_mean("bh-92", ["BH92", "Hanning"])
    "; did you mean 'BH92'?"
    >>> did_you_mean("xyz", ["BH92"])
    ''
    """
    hits = closest(name, choices)
    if not hits:
        return ""
    if len(hits) == 1:
        return f"; did you mean {hits[0]!r}?"
    return "; did you mean " + ", ".join(repr(h) for h in hits[:-1]) + f" or {hits[-1]!r}?"
