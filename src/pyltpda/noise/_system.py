"""Discrete noise-shaping systems driven by unit-variance white noise (pure arrays).

A :class:`NoiseSystem` is ``s[k+1] = A s[k] + B w[k]``, ``y[k] = C s[k] + D w[k]``
with ``w[k]`` independent N(0, I).  Started from a state drawn from the
stationary distribution N(0, P), P = A P Aᵀ + B Bᵀ, the output is a
stationary process from its first sample: no warm-up, no transient.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from pyltpda.noise import _kernels, _stream

__all__ = ["NoiseSystem", "psd_factor", "stationary_cov"]


def psd_factor(P: np.ndarray) -> np.ndarray:
    """T with T Tᵀ = P for a symmetric positive semi-definite P (Cholesky, else eigen)."""
    if P.size == 0:
        return np.zeros_like(P)
    try:
        return np.linalg.cholesky(P)
    except np.linalg.LinAlgError:
        w, V = np.linalg.eigh((P + P.T) / 2)
        return V * np.sqrt(np.clip(w, 0.0, None))


def stationary_cov(A: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """P with P = A P Aᵀ + Q (A stable), symmetrised.

    In the eigenbasis of A the solution is elementwise,
    P̃_ij = Q̃_ij / (1 − λ_i λ̄_j), which is exact to rounding even for poles
    close to the unit circle; a badly conditioned or defective eigenbasis falls
    back to scipy's Lyapunov solver.
    """
    n = A.shape[0]
    if n == 0:
        return np.zeros((0, 0))
    lam, V = np.linalg.eig(A)
    if np.linalg.cond(V) < 1e6:
        Vi = np.linalg.inv(V)
        Qt = Vi @ Q @ Vi.conj().T
        Pt = Qt / (1.0 - lam[:, None] * lam.conj()[None, :])
        P = (V @ Pt @ V.conj().T).real
    else:
        P = sla.solve_discrete_lyapunov(A, Q)
    return (P + P.T) / 2


@dataclass(frozen=True, eq=False)
class NoiseSystem:
    """A discrete state-space noise shaper; see the module docstring."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    #: stationary state covariance; computed from A and B when not given (empty)
    P: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))

    def __post_init__(self) -> None:
        for name in ("A", "B", "C", "D"):
            object.__setattr__(self, name, np.ascontiguousarray(getattr(self, name), dtype=np.float64))
        if self.P.shape != self.A.shape:
            object.__setattr__(self, "P", stationary_cov(self.A, self.B @ self.B.T))
        object.__setattr__(self, "_tri", _kernels.tridiagonal(self.A))
        object.__setattr__(self, "_T0", psd_factor(self.P))

    @property
    def nstates(self) -> int:
        return self.A.shape[0]

    @property
    def ninputs(self) -> int:
        return self.B.shape[1]

    @property
    def noutputs(self) -> int:
        return self.C.shape[0]

    def initial_state(self, seed: int) -> np.ndarray:
        """A state drawn from the stationary distribution N(0, P)."""
        return np.ascontiguousarray(self._T0 @ _stream.initial_normals(seed, self.nstates))  # type: ignore[attr-defined]

    def _chunk(self, s: np.ndarray, w: np.ndarray, y: np.ndarray) -> None:
        tri = self._tri  # type: ignore[attr-defined]
        if tri is not None:
            _kernels.run_tridiag(tri[0], tri[1], tri[2], self.B, self.C, self.D, s, w, y)
        else:
            _kernels.run_dense(self.A, self.B, self.C, self.D, s, w, y)

    def generate(self, seed: int, count: int, *, start: int = 0,
                 state: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Output rows ``start … start+count−1`` of the stream ``seed``; returns (y, final state).

        Without ``state`` the system starts from :meth:`initial_state`.
        """
        s = self.initial_state(seed) if state is None else np.array(state, dtype=np.float64)
        y = np.empty((count, self.noutputs))
        i = 0
        for w in _stream.normal_blocks(seed, start, count, self.ninputs):
            self._chunk(s, w, y[i:i + w.shape[0]])
            i += w.shape[0]
        return y, s

    def apply(self, w: np.ndarray, state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Filter given inputs ``w`` (N, ninputs) from ``state``; returns (y, final state)."""
        s = np.array(state, dtype=np.float64)
        w = np.ascontiguousarray(w, dtype=np.float64)
        y = np.empty((w.shape[0], self.noutputs))
        step = _stream.BLOCK
        for i in range(0, w.shape[0], step):
            self._chunk(s, w[i:i + step], y[i:i + step])
        return y, s

    def whiten(self, x: np.ndarray, *, stationary: bool = True) -> tuple[np.ndarray, int]:
        """Whiten x (N, noutputs), a realisation of this system's output: unit-variance white noise.

        The output is the normalised innovation sequence L⁻¹(x[k] − C ŝ[k]) of
        the Kalman predictor started from the stationary distribution
        (``stationary=True``; without, from a known zero state), so it is
        white from the first sample; once the predictor has reached its
        steady state (the number of samples that took is returned) the rest
        runs through the steady-state inverse filter.  Needs an invertible D
        (a minimum-phase system).
        """
        x = np.ascontiguousarray(x, dtype=np.float64)
        P = self.P if stationary else np.zeros_like(self.P)
        out = np.empty_like(x)
        k, s, L, K = _kernels.kalman_whiten(self.A, self.B, self.C, self.D, np.ascontiguousarray(P), x, out,
                                            1e-12)
        if k < x.shape[0]:
            Li = np.linalg.inv(L)
            Aw = np.ascontiguousarray(self.A - K @ self.C)
            Cw = np.ascontiguousarray(-Li @ self.C)
            rest = np.empty((x.shape[0] - k, self.noutputs))
            step = _stream.BLOCK
            for i in range(0, rest.shape[0], step):
                _kernels.run_dense(Aw, np.ascontiguousarray(K), Cw, np.ascontiguousarray(Li), s,
                                   x[k + i:k + i + step], rest[i:i + step])
            out[k:] = rest
        return out, int(k)

    def response(self, f: np.ndarray, fs: float) -> np.ndarray:
        """Frequency response (nf, noutputs, ninputs) at f (Hz): C (zI − A)⁻¹ B + D."""
        z = np.exp(2j * np.pi * np.asarray(f, dtype=float) / fs)
        n = self.nstates
        if n == 0:
            return np.broadcast_to(self.D, (z.size, *self.D.shape)).astype(complex)
        out = np.empty((z.size, self.noutputs, self.ninputs), dtype=complex)
        eye = np.eye(n)
        for i in range(0, z.size, 512):
            zk = z[i:i + 512, None, None]
            out[i:i + 512] = self.C @ np.linalg.solve(zk * eye - self.A, self.B) + self.D
        return out
