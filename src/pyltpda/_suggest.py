"""'Did you mean ...?' hints for error messages about mistyped names.

A hint is only useful when it is a plausible typo: ``difflib``'s similarity ratio alone suggests
``'floor'`` for ``'foo'`` and ``'sinh'`` for ``'x'``-like short names.  So a candidate must also be
within a few edits of what was typed: at most one edit for names up to five characters, one per
three characters beyond that.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable

__all__ = ["closest", "did_you_mean", "edit_distance"]


def edit_distance(a: str, b: str) -> int:
    """Levenshtein distance (insertions, deletions, substitutions) between two strings.

    Examples
    --------
    >>> edit_distance("sinn", "sin"), edit_distance("foo", "floor"), edit_distance("", "ab")
    (1, 2, 2)
    """
    if len(a) < len(b):
        a, b = b, a
    previous = list(range(len(b) + 1))
    for i, ca in enumerate(a, 1):
        current = [i]
        for j, cb in enumerate(b, 1):
            current.append(min(previous[j] + 1, current[j - 1] + 1, previous[j - 1] + (ca != cb)))
        previous = current
    return previous[-1]


def _max_edits(name: str) -> int:
    return max(1, len(name) // 3)


def closest(name: str, choices: Iterable[str], *, n: int = 3, cutoff: float = 0.6) -> list[str]:
    """The choices closest to ``name`` (case-insensitive), best first.

    A choice qualifies when ``difflib``'s similarity is at least ``cutoff`` and it is within
    ``max(1, len(name) // 3)`` edits of ``name``.
    """
    options = list(dict.fromkeys(str(c) for c in choices))
    lowered: dict[str, str] = {}
    for c in options:
        lowered.setdefault(c.lower(), c)
    typed = str(name).lower()
    hits = difflib.get_close_matches(typed, list(lowered), n=len(lowered) or 1, cutoff=cutoff)
    limit = _max_edits(typed)
    near = [h for h in hits if edit_distance(typed, h) <= limit]
    near.sort(key=lambda h: edit_distance(typed, h))  # stable: ties keep difflib's order
    return [lowered[h] for h in near[:n]]


def did_you_mean(name: str, choices: Iterable[str]) -> str:
    """``"; did you mean 'Hanning'?"`` (or ``""`` when nothing is close).

    Examples
    --------
    >>> did_you_mean("hanningg", ["BH92", "Hanning", "Hamming"])
    "; did you mean 'Hanning'?"
    >>> did_you_mean("bh-92", ["BH92", "Hanning"])
    "; did you mean 'BH92'?"
    >>> did_you_mean("sinn", ["sin", "sinh", "sinc", "cos"])
    "; did you mean 'sin', 'sinh' or 'sinc'?"
    >>> did_you_mean("foo", ["floor", "cos"])
    ''
    """
    hits = closest(name, choices)
    if not hits:
        return ""
    if len(hits) == 1:
        return f"; did you mean {hits[0]!r}?"
    return "; did you mean " + ", ".join(repr(h) for h in hits[:-1]) + f" or {hits[-1]!r}?"
