"""Franklin's stationary noise generator for a rational continuous-time model (pure arrays).

The model H(s) = k Π(s − z)/Π(s − p) (more poles than zeros, all poles in
the open left half plane) is driven by continuous white noise of one-sided
PSD 1 (two-sided ½), so that its output has one-sided PSD |H(f)|².  With a
realisation ẏ = A y + B u, x = C y:

* the stationary state covariance P solves A P + P Aᵀ + ½ B Bᵀ = 0;
* sampled at fs, y[k+1] = E y[k] + v[k] with E = expm(A/fs) and the
  innovation covariance Q = P − E P Eᵀ (exactly the covariance of
  ∫₀^{1/fs} e^{Aτ} B u dτ, since P is stationary);
* LTPDA draws y₀ = T_init r₀, yᵢ = E yᵢ₋₁ + T_prop rᵢ (T T ᵀ = P, Q): n normal
  numbers per sample.

The samples xᵢ = C yᵢ are a stationary Gaussian sequence; its law is
reproduced exactly, with one normal number per sample, by the innovations
form of the same model (the steady-state Kalman predictor):
ŝ[k+1] = E ŝ[k] + K e[k], x[k] = C ŝ[k] + e[k], e ~ N(0, Ω), where Σ solves
the Riccati equation Σ = E Σ Eᵀ + Q − E Σ Cᵀ (C Σ Cᵀ)⁻¹ C Σ Eᵀ, Ω = C Σ Cᵀ,
K = E Σ Cᵀ / Ω, and ŝ₀ ~ N(0, P − Σ).  (Its autocovariances are
C Eᵏ P Cᵀ at every lag k, those of the sampled process.)

The realisation is a cascade of first- and second-order sections (better
conditioned than one companion matrix when the roots span decades), with
states rescaled so that P has a unit diagonal.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.linalg as sla

from pyltpda.noise._system import NoiseSystem, psd_factor, stationary_cov

__all__ = ["continuous_realisation", "design"]


def _groups(roots: np.ndarray) -> tuple[list[np.ndarray], list[float]]:
    """Conjugate pairs (as real quadratics [1, b, c]) and the real roots."""
    quads: list[np.ndarray] = []
    reals: list[float] = []
    for r in roots:
        if abs(r.imag) > 0:
            if r.imag > 0:
                quads.append(np.array([1.0, -2 * r.real, abs(r) ** 2]))
        else:
            reals.append(float(r.real))
    return quads, reals


def _sections(z: np.ndarray, p: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """(numerator, denominator) polynomials of real sections, the last strictly proper."""
    pq, pr = _groups(p)
    pr.sort(key=abs)
    dens = list(pq)
    while len(pr) >= 2:
        a, b = pr.pop(0), pr.pop(0)
        dens.append(np.array([1.0, -(a + b), a * b]))
    if pr:
        dens.append(np.array([1.0, -pr.pop()]))
    zq, zr = _groups(z)
    nums_q = list(zq)
    zr.sort(key=abs)
    while len(zr) >= 2:
        a, b = zr.pop(0), zr.pop(0)
        nums_q.append(np.array([1.0, -(a + b), a * b]))
    single = [np.array([1.0, -zr.pop()])] if zr else []
    nums: list[np.ndarray] = [np.array([1.0]) for _ in dens]
    second = [i for i, d in enumerate(dens) if d.size == 3]
    for i, q in zip(second, nums_q, strict=False):
        nums[i] = q
    for s in single:
        for i in range(len(dens)):
            if nums[i].size < dens[i].size:
                nums[i] = np.polymul(nums[i], s)
                break
    # the output section must be strictly proper (exists: fewer zeros than poles)
    last = next(i for i in range(len(dens)) if nums[i].size < dens[i].size)
    order = [i for i in range(len(dens)) if i != last] + [last]
    return [(nums[i], dens[i]) for i in order]


def _section_ss(num: np.ndarray, den: np.ndarray) -> tuple[np.ndarray, ...]:
    """Controllable canonical form of num/den (deg num <= deg den, den monic)."""
    n = den.size - 1
    num = np.concatenate([np.zeros(n + 1 - num.size), num])
    d = num[0]
    rest = num[1:] - d * den[1:]
    A = np.zeros((n, n))
    A[0, :] = -den[1:]
    if n > 1:
        A[1:, :-1] = np.eye(n - 1)
    B = np.zeros((n, 1))
    B[0, 0] = 1.0
    C = rest[None, :].copy()
    return A, B, C, np.array([[d]])


def continuous_realisation(z: np.ndarray, p: np.ndarray, k: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, C) of k Π(s − z)/Π(s − p), a cascade of real sections; each section is
    normalised to unit gain at its natural frequency, and the gain put in C."""
    A = np.zeros((0, 0))
    B = np.zeros((0, 1))
    C = np.zeros((1, 0))
    D = np.ones((1, 1))
    gain = float(k)
    for num, den in _sections(np.asarray(z, complex), np.asarray(p, complex)):
        w0 = abs(den[-1]) ** (1.0 / (den.size - 1))
        s0 = 1j * (w0 if w0 > 0 else 1.0)
        g = float(abs(np.polyval(num, s0) / np.polyval(den, s0)))
        if not np.isfinite(g) or g == 0:
            g = 1.0
        a, b, c, d = _section_ss(num / g, den)
        gain *= g
        n1, n2 = A.shape[0], a.shape[0]
        An = np.zeros((n1 + n2, n1 + n2))
        An[:n1, :n1] = A
        An[n1:, n1:] = a
        An[n1:, :n1] = b @ C
        Bn = np.vstack([B, b @ D])
        Cn = np.hstack([d @ C, c])
        A, B, C, D = An, Bn, Cn, d @ D
    return A, B, C * gain


def design(z: np.ndarray, p: np.ndarray, k: float, fs: float) -> dict[str, Any]:
    """The generator of k Π(s − z)/Π(s − p) sampled at fs (see the module docstring).

    Returns the :class:`NoiseSystem` of the innovations form (``system``), the
    stationary output variance ``variance`` = C P Cᵀ = ∫₀^∞ |H|² df, and
    LTPDA's quantities ``E``, ``P``, ``Q``, ``C`` (state basis of the cascade,
    rescaled to unit stationary variances).
    """
    A, B, C = continuous_realisation(z, p, k)
    P = sla.solve_continuous_lyapunov(A, -0.5 * (B @ B.T))
    P = (P + P.T) / 2
    t = np.sqrt(np.clip(np.diag(P), 1e-300, None))
    A = A / t[:, None] * t[None, :]
    B = B / t[:, None]
    C = C * t[None, :]
    P = sla.solve_continuous_lyapunov(A, -0.5 * (B @ B.T))
    P = (P + P.T) / 2
    E = sla.expm(A / fs)
    Q = P - E @ P @ E.T
    Q = (Q + Q.T) / 2
    Sigma = sla.solve_discrete_are(E.T, C.T, Q, np.zeros((1, 1)))
    Sigma = (Sigma + Sigma.T) / 2
    omega = float((C @ Sigma @ C.T)[0, 0])
    K = (E @ Sigma @ C.T) / omega
    root = np.sqrt(omega)
    P0 = stationary_cov(E, (K @ K.T) * omega)
    system = NoiseSystem(E, K * root, C, np.array([[root]]), P0)
    return {"system": system, "variance": float((C @ P @ C.T)[0, 0]), "E": E, "P": P, "Q": Q, "C": C,
            "T_init": psd_factor(P), "T_prop": psd_factor(Q), "K": K, "omega": omega}
