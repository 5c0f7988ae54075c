"""Pure array algorithms for continuous-time transfer functions (no history, no units).

Conventions
-----------
* s-plane roots are in rad/s; ``s = 2πi f``.
* A pole/zero *specification* in LTPDA's form is a real frequency ``f`` (Hz), a
  pair ``(f, Q)`` for a complex-conjugate pair, or a complex s-plane root
  (rad/s; its conjugate is added).
* The pole-zero form is normalised at DC: a root ``r != 0`` contributes the
  factor ``1 - s/r``, a root at the origin the factor ``s``, so that ``gain``
  is the DC gain of the part without roots at the origin.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pyltpda.errors import ParameterError

__all__ = [
    "clean_conjugates", "group_multiplicity", "parfrac_response", "pz_response", "rational_response",
    "roots_from_spec", "spec_from_roots", "zpk_from_parfrac", "zpk_from_rational", "zpk_to_parfrac",
    "zpk_to_rational",
]

_TWO_PI = 2.0 * np.pi


def _root_pair_from_fq(f: float, q: float, what: str) -> list[complex]:
    if not np.isfinite(f):
        raise ParameterError(f"{what}: frequency f={f!r} must be finite")
    if not np.isfinite(q) and q != np.inf:
        raise ParameterError(f"{what}: Q={q!r} must be a finite positive number")
    if not q > 0:
        raise ParameterError(f"{what}: Q={q!r} must be > 0")
    w0 = _TWO_PI * f
    if q == np.inf:
        return [complex(0.0, abs(w0)), complex(0.0, -abs(w0))]
    re = -w0 / (2.0 * q)
    disc = 1.0 - 1.0 / (4.0 * q * q)
    if disc >= 0:
        im = abs(w0) * np.sqrt(disc)
        return [complex(re, im), complex(re, -im)]
    d = abs(w0) * np.sqrt(-disc)
    return [complex(re + d, 0.0), complex(re - d, 0.0)]


def roots_from_spec(items: Any, what: str) -> np.ndarray:
    """s-plane roots (complex, rad/s) from LTPDA pole/zero specifications.

    >>> roots_from_spec([1.0], "poles").round(6)
    array([-6.283185+0.j])
    >>> abs(roots_from_spec([(1.0, 10.0)], "poles")).round(6)
    array([6.283185, 6.283185])
    """
    if items is None:
        return np.zeros(0, dtype=complex)
    if isinstance(items, np.ndarray) and items.ndim == 2 and items.shape[1] == 2 and items.dtype.kind in "biuf":
        items = [tuple(row) for row in items]
    elif isinstance(items, int | float | complex | np.number):
        items = [items]
    out: list[complex] = []
    for i, item in enumerate(items):
        where = f"{what}[{i}]={item!r}"
        if isinstance(item, tuple | list | np.ndarray) and not np.isscalar(item):
            vals = list(np.asarray(item).reshape(-1))
            if len(vals) == 1:
                item = vals[0]
            elif len(vals) == 2:
                if any(isinstance(v, complex | np.complexfloating) and v.imag != 0 for v in vals):
                    raise ParameterError(f"{where}: an (f, Q) pair must be real numbers")
                out.extend(_root_pair_from_fq(float(np.real(vals[0])), float(np.real(vals[1])), where))
                continue
            else:
                raise ParameterError(f"{where}: give f, (f, Q) or a complex s-plane root")
        if isinstance(item, bool) or not isinstance(item, int | float | complex | np.number):
            raise ParameterError(f"{where}: give f (Hz), (f, Q) or a complex s-plane root (rad/s)")
        if isinstance(item, complex | np.complexfloating):
            c = complex(item)
            if not (np.isfinite(c.real) and np.isfinite(c.imag)):
                raise ParameterError(f"{where}: a root must be finite")
            if c.imag == 0:
                out.append(complex(c.real, 0.0))
            else:
                out.extend([c, c.conjugate()])
            continue
        f = float(item)
        if not np.isfinite(f):
            raise ParameterError(f"{where}: frequency must be finite")
        out.append(complex(-_TWO_PI * f, 0.0))
    return np.asarray(out, dtype=complex)


def spec_from_roots(roots: np.ndarray) -> list[Any]:
    """LTPDA specifications (f or (f, Q)) of conjugate-closed s-plane roots.

    A root at s = σ ± iω gives f = ∓|s|/2π (negative f for right-half-plane
    roots, LTPDA's sign) and Q = |s| / (2|σ|) (inf for σ = 0).
    """
    out: list[Any] = []
    for r in roots:
        if r.imag < 0:
            continue
        if r.imag == 0:
            out.append(float(-r.real / _TWO_PI))
            continue
        w0 = abs(r)
        sign = 1.0 if r.real <= 0 else -1.0
        q = np.inf if r.real == 0 else float(w0 / (2 * abs(r.real)))
        out.append((float(sign * w0 / _TWO_PI), q))
    return out


def clean_conjugates(roots: np.ndarray, rtol: float = 1e-9) -> np.ndarray:
    """Make a numerically conjugate-symmetric root set exactly symmetric and sorted.

    Roots with ``|imag| <= rtol |root|`` become real; the others are paired
    with their nearest conjugate and averaged.  Raises if a root has no
    conjugate partner.  Output order: real roots (by ascending modulus), then pairs
    (positive imaginary part first) by ascending modulus.
    """
    roots = np.asarray(roots, dtype=complex).reshape(-1)
    scale = np.maximum(np.abs(roots), 1e-300)
    is_real = np.abs(roots.imag) <= rtol * scale
    real = roots.real[is_real]
    real = real[np.lexsort((real, np.abs(real)))]
    cplx = list(roots[~is_real])
    pairs: list[complex] = []
    upper = [c for c in cplx if c.imag > 0]
    lower = [c for c in cplx if c.imag < 0]
    if len(upper) != len(lower):
        raise ParameterError(f"roots {roots!r} are not closed under complex conjugation "
                             "(the model would have complex coefficients)")
    lower_arr = np.asarray(lower, dtype=complex)
    used = np.zeros(len(lower), dtype=bool)
    for c in sorted(upper, key=lambda z: (abs(z), z.imag)):
        d = np.abs(lower_arr - c.conjugate())
        d[used] = np.inf
        j = int(np.argmin(d))
        if d[j] > max(1e-6 * abs(c), 1e-300):
            raise ParameterError(f"root {c!r} has no complex-conjugate partner")
        used[j] = True
        avg = 0.5 * (c + lower_arr[j].conjugate())
        pairs.extend([avg, avg.conjugate()])
    return np.concatenate([real.astype(complex), np.asarray(pairs, dtype=complex)])


def _factor(s: np.ndarray, r: complex) -> np.ndarray:
    return s if r == 0 else 1.0 - s * (1.0 / r)


def pz_response(f: np.ndarray, gain: float, poles: np.ndarray, zeros: np.ndarray,
                delay: float = 0.0) -> np.ndarray:
    """Response at frequencies f (Hz) of the DC-normalised pole-zero form.

    Zero and pole factors are applied in pairs (zero factor / pole factor), so
    the running product stays near the response's magnitude: no overflow for
    high orders far above the roots.

    >>> h = pz_response(np.array([1.0]), 1.0, roots_from_spec([1.0], "p"), np.zeros(0))
    >>> float(abs(h[0])) ** 2
    0.5000000000000001
    """
    fa = np.asarray(f, dtype=float)
    s = (1j * _TWO_PI) * fa
    h = np.full(s.shape, complex(gain))
    npair = min(len(zeros), len(poles))
    for i in range(npair):
        h *= _factor(s, zeros[i])
        h /= _factor(s, poles[i])
    for z in zeros[npair:]:
        h *= _factor(s, z)
    for p in poles[npair:]:
        h /= _factor(s, p)
    if delay:
        h *= np.exp((-1j * _TWO_PI * delay) * fa)
    return h


def rational_response(f: np.ndarray, num: np.ndarray, den: np.ndarray, delay: float = 0.0) -> np.ndarray:
    s = (1j * _TWO_PI) * np.asarray(f, dtype=float)
    h = np.polyval(num, s) / np.polyval(den, s)
    if delay:
        h *= np.exp((-1j * _TWO_PI * delay) * np.asarray(f, dtype=float))
    return h


def group_multiplicity(poles: np.ndarray) -> list[tuple[complex, int, int]]:
    """Groups of consecutive equal poles as (pole, start index, multiplicity)."""
    out: list[tuple[complex, int, int]] = []
    i = 0
    n = len(poles)
    while i < n:
        j = i + 1
        while j < n and poles[j] == poles[i]:
            j += 1
        out.append((complex(poles[i]), i, j - i))
        i = j
    return out


def parfrac_response(f: np.ndarray, residues: np.ndarray, poles: np.ndarray, direct: np.ndarray,
                     delay: float = 0.0) -> np.ndarray:
    """Σ r/(s-p)^m + polyval(direct, s), with scipy's convention for repeated poles."""
    s = (1j * _TWO_PI) * np.asarray(f, dtype=float)
    h = np.polyval(direct, s) if len(direct) else np.zeros_like(s)
    h = np.asarray(h, dtype=complex)
    for p, start, m in group_multiplicity(poles):
        inv = 1.0 / (s - p)
        term = inv.copy()
        for k in range(m):
            if k:
                term *= inv
            h += residues[start + k] * term
    if delay:
        h *= np.exp((-1j * _TWO_PI * delay) * np.asarray(f, dtype=float))
    return h


def gain_to_k(gain: float, poles: np.ndarray, zeros: np.ndarray) -> float:
    """zpk gain k (H = k Π(s-z)/Π(s-p)) of the DC-normalised form with DC gain ``gain``."""
    k = complex(gain)
    for p in poles:
        if p != 0:
            k *= -p
    for z in zeros:
        if z != 0:
            k /= -z
    return float(k.real)


def k_to_gain(k: float, poles: np.ndarray, zeros: np.ndarray) -> float:
    g = complex(k)
    for z in zeros:
        if z != 0:
            g *= -z
    for p in poles:
        if p != 0:
            g /= -p
    return float(g.real)


def zpk_to_rational(z: np.ndarray, p: np.ndarray, k: float) -> tuple[np.ndarray, np.ndarray]:
    num = k * np.real(np.poly(z)) if len(z) else np.array([float(k)])
    den = np.real(np.poly(p)) if len(p) else np.array([1.0])
    return np.atleast_1d(np.asarray(num, dtype=float)), np.atleast_1d(np.asarray(den, dtype=float))


def trim_poly(c: np.ndarray, what: str) -> np.ndarray:
    c = np.atleast_1d(np.asarray(c, dtype=float))
    nz = np.flatnonzero(c != 0)
    if nz.size == 0:
        return np.array([0.0])
    return c[nz[0]:]


def zpk_from_rational(num: np.ndarray, den: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    num = trim_poly(num, "num")
    den = trim_poly(den, "den")
    if num[0] == 0:
        return np.zeros(0, dtype=complex), clean_conjugates(np.roots(den)), 0.0
    z = clean_conjugates(np.roots(num)) if len(num) > 1 else np.zeros(0, dtype=complex)
    p = clean_conjugates(np.roots(den)) if len(den) > 1 else np.zeros(0, dtype=complex)
    return z, p, float(num[0] / den[0])


def _distinct(p: np.ndarray, rtol: float = 1e-9) -> bool:
    for i in range(len(p)):
        for j in range(i + 1, len(p)):
            if abs(p[i] - p[j]) <= rtol * max(abs(p[i]), abs(p[j]), 1e-300):
                return False
    return True


def zpk_to_parfrac(z: np.ndarray, p: np.ndarray, k: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Residues, poles and direct polynomial of k Π(s-z)/Π(s-p)."""
    from scipy import signal

    num, den = zpk_to_rational(z, p, k)
    if len(p) == 0:
        return np.zeros(0, dtype=complex), np.zeros(0, dtype=complex), num
    if _distinct(p):
        direct = np.atleast_1d(np.polydiv(num, den)[0]) if len(num) >= len(den) else np.zeros(0)
        res = np.empty(len(p), dtype=complex)
        for i, pi in enumerate(p):
            r = complex(k)
            for zj in z:
                r *= pi - zj
            for j, pj in enumerate(p):
                if j != i:
                    r /= pi - pj
            res[i] = r
        return res, np.asarray(p, dtype=complex).copy(), np.asarray(direct, dtype=float)
    scale = max(float(np.max(np.abs(p))), 1e-300)
    r, pp, kk = signal.residue(num, den, tol=1e-6 * scale)
    return np.asarray(r, dtype=complex), np.asarray(pp, dtype=complex), np.real(np.atleast_1d(kk)).astype(float)


def parfrac_to_rational(residues: np.ndarray, poles: np.ndarray, direct: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """num, den of Σ r/(s−p)^m + direct.

    Leading numerator coefficients that cancel to rounding noise (relative to
    the magnitudes summed into them) are dropped, so the degree is exact.
    """
    den = np.poly(poles) if len(poles) else np.array([1.0 + 0j])
    size = max(len(poles), 1)
    num: np.ndarray = np.zeros(size, dtype=complex)
    bound: np.ndarray = np.zeros(size)
    groups = group_multiplicity(poles)
    for p, start, m in groups:
        for kpow in range(1, m + 1):
            rest = list(poles)
            for _ in range(kpow):
                rest.remove(p)
            base = np.poly(rest) if rest else np.array([1.0 + 0j])
            term = residues[start + kpow - 1] * base
            num[size - len(term):] += term
            bound[size - len(term):] += np.abs(term)
    if len(direct):
        dterm = np.polymul(direct, den)
        num = np.polyadd(num, dterm)
        bound = np.polyadd(bound, np.abs(dterm))
    num_r = np.real(num)
    i = 0
    while i < len(num_r) - 1 and abs(num_r[i]) <= 1e-12 * bound[i]:
        i += 1
    num_r = num_r[i:]
    return trim_poly(num_r, "num") if np.any(num_r) else np.array([0.0]), np.real(den)


def zpk_from_parfrac(residues: np.ndarray, poles: np.ndarray, direct: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    num, den = parfrac_to_rational(residues, poles, direct)
    num = trim_poly(num, "num")
    p = np.asarray(poles, dtype=complex)
    if num[0] == 0:
        return np.zeros(0, dtype=complex), clean_conjugates(p), 0.0
    z = clean_conjugates(np.roots(num)) if len(num) > 1 else np.zeros(0, dtype=complex)
    return z, clean_conjugates(p), float(num[0] / den[0])


def cancel(poles: np.ndarray, zeros: np.ndarray, rtol: float) -> tuple[np.ndarray, np.ndarray]:
    """Remove pole/zero pairs closer than ``rtol`` (relative to their modulus)."""
    remaining = list(poles)
    keep_z: list[complex] = []
    for zz in list(zeros):
        best, bi = np.inf, -1
        for i, pp in enumerate(remaining):
            d = abs(pp - zz) / max(abs(pp), abs(zz), 1e-300) if (pp != 0 or zz != 0) else 0.0
            if d < best:
                best, bi = d, i
        if bi >= 0 and best <= rtol:
            remaining.pop(bi)
        else:
            keep_z.append(zz)
    return np.asarray(remaining, dtype=complex), np.asarray(keep_z, dtype=complex)


def as_real_vector(values: Any, what: str) -> np.ndarray:
    arr = np.atleast_1d(np.asarray(values))
    if arr.dtype.kind not in "biufc" or arr.ndim != 1:
        raise ParameterError(f"{what}={values!r} must be a 1-D array of numbers")
    if arr.dtype.kind == "c":
        if np.any(arr.imag != 0):
            raise ParameterError(f"{what}={values!r} must be real")
        arr = arr.real
    arr = arr.astype(float)
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{what}={values!r} contains a non-finite value")
    return arr


def as_complex_vector(values: Any, what: str) -> np.ndarray:
    arr = np.atleast_1d(np.asarray(values if values is not None else [], dtype=complex))
    if arr.ndim != 1:
        raise ParameterError(f"{what}={values!r} must be 1-D")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{what}={values!r} contains a non-finite value")
    return arr


def check_conjugate_pairs(residues: np.ndarray, poles: np.ndarray, rtol: float = 1e-8) -> None:
    """Raise unless (residue, pole) pairs are closed under conjugation."""
    for i, (r, p) in enumerate(zip(residues, poles, strict=True)):
        if p.imag == 0:
            if abs(r.imag) > rtol * max(abs(r), 1e-300):
                raise ParameterError(f"residues[{i}]={r!r} of the real pole {p!r} must be real")
            continue
        d = np.abs(poles - p.conjugate()) + np.abs(residues - r.conjugate())
        if float(np.min(d)) > rtol * (abs(p) + abs(r)):
            raise ParameterError(f"poles[{i}]={p!r} with residue {r!r} has no conjugate partner "
                                 "(give both members of each complex pair)")
