"""How results are named: one rule for every operation.

* An operation that **transforms** a signal keeps its name: arithmetic (the first
  data operand's name), elementwise maths, filtering, preprocessing (``detrend``,
  ``split``, ``diff``, ``resample``, ``heterodyne`` ...), unit conversion.
* An operation that **derives a new quantity** names the result after that quantity,
  around its inputs' names: ``psd(x12)``, ``tfe(x1,x12)``, ``mean(x12)``,
  ``integral(x12)``, ``resp(model)``, ``dof(psd(x12))``.  Unnamed inputs give the bare
  quantity (``psd``, not ``psd()``).
* When one call returns several results that mean different things, each adds a
  label in brackets: ``psd(x12) [lower 95%]``, ``x12 [I]``.  (Segments from ``split``
  are the same signal: they keep the name.)

``set_name`` renames a result (and is recorded); ``iplot(labels=...)`` relabels a plot only.
"""

from __future__ import annotations

__all__ = ["derived", "part"]


def derived(quantity: str, *names: str) -> str:
    """``"quantity(a,b)"`` — the name of a quantity derived from inputs named ``names``.

    Examples
    --------
    >>> derived("tfe", "x1", "x12"), derived("psd", "")
    ('tfe(x1,x12)', 'psd')
    """
    if not any(names):
        return quantity
    return f"{quantity}({','.join(names)})"


def part(name: str, label: str) -> str:
    """``"name [label]"`` — one of several results of a call that mean different things.

    Examples
    --------
    >>> part("psd(x12)", "lower 95%"), part("", "I")
    ('psd(x12) [lower 95%]', '[I]')
    """
    return f"{name} [{label}]" if name else f"[{label}]"
