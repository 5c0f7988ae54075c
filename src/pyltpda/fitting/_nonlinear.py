"""Nonlinear fitting kernels: least squares, Jacobians, covariance and degeneracy diagnosis (arrays)."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
from scipy import optimize

from pyltpda.errors import ParameterError, ParameterTypeError

__all__ = ["bounds_arrays", "central_jacobian", "check_start", "covariance", "degenerate",
           "least_squares", "start_vector"]

_EPS3 = np.finfo(np.float64).eps ** (1.0 / 3.0)


def start_vector(p0: Any, names: Sequence[str] | None, what: str = "p0") -> tuple[list[str] | None, np.ndarray]:
    """(names or None, values) from ``p0`` given as a dict or a sequence."""
    if isinstance(p0, Mapping):
        keys = [str(k) for k in p0]
        try:
            vals = np.array([float(p0[k]) for k in p0], dtype=np.float64)
        except (TypeError, ValueError):
            raise ParameterError(f"{what} values must be real numbers: {dict(p0)!r}") from None
        return keys, vals
    if p0 is None:
        return None, np.zeros(0)
    if isinstance(p0, str):
        raise ParameterTypeError(f"{what}={p0!r} must be a dict {{name: value}} or a list of numbers")
    try:
        vals = np.asarray(p0, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise ParameterError(f"{what}={p0!r} must be numbers") from None
    if names is not None and vals.size != len(names):
        raise ParameterError(f"{what} has {vals.size} values for {len(names)} parameters "
                             f"({', '.join(names)})")
    return (list(names) if names is not None else None), vals


def bounds_arrays(bounds: Any, names: Sequence[str], what: str = "bounds") -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) arrays from ``{name: (lo, hi)}`` or ``(lo_list, hi_list)``; None = unbounded."""
    p = len(names)
    lo = np.full(p, -np.inf)
    hi = np.full(p, np.inf)
    if bounds is None:
        return lo, hi
    if isinstance(bounds, Mapping):
        from pyltpda.fitting._models import suggest

        for k, pair in bounds.items():
            if k not in names:
                raise ParameterError(f"{what}[{k!r}]: no parameter {k!r}{suggest(str(k), names)} "
                                     f"(parameters: {', '.join(names)})")
            i = list(names).index(k)
            try:
                a, b = pair
            except (TypeError, ValueError):
                raise ParameterError(f"{what}[{k!r}]={pair!r} must be a pair (lower, upper)") from None
            lo[i] = -np.inf if a is None else float(a)
            hi[i] = np.inf if b is None else float(b)
    else:
        try:
            a, b = bounds
            lo = np.broadcast_to(np.asarray([-np.inf if v is None else v for v in np.atleast_1d(a)],
                                            dtype=float), (p,)).copy()
            hi = np.broadcast_to(np.asarray([np.inf if v is None else v for v in np.atleast_1d(b)],
                                            dtype=float), (p,)).copy()
        except (TypeError, ValueError):
            raise ParameterError(f"{what}={bounds!r} must be a dict {{name: (lo, hi)}} or a pair "
                                 f"(lower values, upper values) for {p} parameters") from None
    bad = ~(lo < hi) | np.isnan(lo) | np.isnan(hi)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ParameterError(f"{what} of {names[i]!r}: lower {float(lo[i])!r} must be below upper "
                             f"{float(hi[i])!r}")
    return lo, hi


def check_start(x0: np.ndarray, names: Sequence[str], lo: np.ndarray, hi: np.ndarray,
                what: str = "p0") -> None:
    """Start values must be finite and inside the bounds (the error names the parameter)."""
    for i, n in enumerate(names):
        v, a, b = float(x0[i]), float(lo[i]), float(hi[i])
        if not np.isfinite(v):
            raise ParameterError(f"{what}[{n!r}]={v!r} must be finite")
        if not a <= v <= b:
            raise ParameterError(f"{what}[{n!r}]={v!r} is outside the bounds ({a!r}, {b!r})")


def default_steps(theta: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Central-difference steps ε^(1/3)·max(|θ|, typical scale)."""
    width = np.where(np.isfinite(hi - lo), hi - lo, np.inf)
    typ = np.where(theta != 0, np.abs(theta), np.minimum(1.0, width))
    return _EPS3 * typ


def central_jacobian(fun: Callable[[np.ndarray], np.ndarray], theta: np.ndarray, steps: np.ndarray,
                     lo: np.ndarray | None = None, hi: np.ndarray | None = None) -> np.ndarray:
    """∂fun/∂θ by central differences (one-sided next to a bound); fun returns a real vector."""
    cols = []
    for i in range(theta.size):
        h = float(steps[i])
        tp, tm = theta.copy(), theta.copy()
        up = theta[i] + h
        dn = theta[i] - h
        if hi is not None and up > hi[i]:
            tp[i] = theta[i]
            tm[i] = theta[i] - 2 * h
            denom = 2 * h
        elif lo is not None and dn < lo[i]:
            tp[i] = theta[i] + 2 * h
            tm[i] = theta[i]
            denom = 2 * h
        else:
            tp[i], tm[i] = up, dn
            denom = up - dn
        cols.append((np.asarray(fun(tp)) - np.asarray(fun(tm))) / denom)
    return np.column_stack(cols) if cols else np.zeros((0, 0))


def degenerate(F: np.ndarray, names: Sequence[str], rcond: float = 1e-13) -> str | None:
    """None if the Fisher matrix ``F`` is invertible, else a sentence naming degenerate parameters."""
    d = np.sqrt(np.clip(np.diag(F), 0.0, None))
    zero = [n for n, di in zip(names, d, strict=True) if not di > 0 or not np.isfinite(di)]
    if zero:
        return (f"the data do not depend on {', '.join(zero)} (zero derivative): "
                "those parameters cannot be estimated")
    Fn = F / np.outer(d, d)
    w, v = np.linalg.eigh((Fn + Fn.T) / 2)
    if w[0] > rcond * w[-1]:
        return None
    vec = v[:, 0] / np.max(np.abs(v[:, 0]))
    involved = [(n, c) for n, c in zip(names, vec, strict=True) if abs(c) > 0.05]
    combo = " ".join(f"{c:+.2f}·{n}" for n, c in involved)
    return (f"the Fisher matrix is singular (condition {w[-1] / max(w[0], 1e-300):.3g}): "
            f"parameters {', '.join(n for n, _ in involved)} are degenerate "
            f"(the combination {combo}, in units of each parameter's own scale, is not constrained)")


def covariance(F: np.ndarray, names: Sequence[str]) -> np.ndarray:
    """F⁻¹ (with scaling for conditioning); a singular F is a ParameterError naming the parameters."""
    msg = degenerate(F, names)
    if msg is not None:
        raise ParameterError(msg)
    d = np.sqrt(np.diag(F))
    Fn = F / np.outer(d, d)
    cov = np.linalg.inv((Fn + Fn.T) / 2) / np.outer(d, d)
    return (cov + cov.T) / 2


def least_squares(residual: Callable[[np.ndarray], np.ndarray], x0: np.ndarray, lo: np.ndarray,
                  hi: np.ndarray, *, max_nfev: int | None = None, xtol: float = 1e-12,
                  ftol: float = 1e-12, gtol: float = 1e-12) -> Any:
    """:func:`scipy.optimize.least_squares` with tight tolerances: Levenberg–Marquardt (MINPACK)
    without bounds, trust-region reflective with bounds."""
    bounded = bool(np.any(np.isfinite(lo)) or np.any(np.isfinite(hi)))
    with np.errstate(all="ignore"):
        if not bounded and residual(x0).size >= x0.size:
            return optimize.least_squares(residual, x0, method="lm", x_scale="jac", xtol=xtol,
                                          ftol=ftol, gtol=gtol, max_nfev=max_nfev)
        return optimize.least_squares(residual, x0, bounds=(lo, hi), method="trf", x_scale="jac",
                                      jac="2-point", xtol=xtol, ftol=ftol, gtol=gtol,
                                      max_nfev=max_nfev)
