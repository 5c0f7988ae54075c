"""Pure array algorithms for LTI state-space models: discretisation, frequency response, PSD.

No history, no units, no blocks: matrices in, matrices out.
"""

from __future__ import annotations

import warnings

import numpy as np
from scipy import linalg

from pyltpda.errors import ParameterError

__all__ = ["DISCRETIZE_METHODS", "discretize", "freqresp", "output_psd"]

#: The discretisation methods; ``"internal"`` is LTPDA's default.
DISCRETIZE_METHODS = ("internal", "zoh", "foh", "tustin")


def expm(A: np.ndarray) -> np.ndarray:
    """Matrix exponential (:func:`scipy.linalg.expm`: scaling and squaring, Padé, Al-Mohy & Higham).

    Refuses non-finite entries with a ParameterError rather than returning NaNs.
    """
    if A.shape[0] == 0:
        return np.zeros((0, 0))
    if not np.all(np.isfinite(A)):
        raise ParameterError("expm: the matrix has non-finite entries")
    return np.asarray(linalg.expm(A))


def _zoh(A: np.ndarray, B: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """A_d = e^{A dt}, B_d = ∫₀^dt e^{Aτ} dτ B, from one exponential of the augmented matrix."""
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n] = A * dt
    M[:n, n:] = B * dt
    E = expm(M)
    return E[:n, :n], E[:n, n:]


def discretize(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, dt: float,
               method: str = "internal", antialias: bool = True
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Discrete-time matrices for a continuous model.

    * ``"zoh"``: zero-order hold, exact for piecewise-constant inputs.
    * ``"internal"`` (LTPDA): the zoh state matrices; with ``antialias`` the
      output is the mean of the states at both ends of the step:
      C_d = C (I + A_d)/2, D_d = D + C B_d / 2.
    * ``"foh"``: first-order (triangle) hold, exact for piecewise-linear inputs.
    * ``"tustin"``: bilinear transform s = (2/dt)(z − 1)/(z + 1).
    """
    n, m = B.shape
    if method in ("zoh", "internal"):
        Ad, Bd = _zoh(A, B, dt)
        if method == "internal" and antialias:
            Cd = C @ (np.eye(n) + Ad) / 2.0
            Dd = D + C @ Bd / 2.0
        else:
            Cd, Dd = C.copy(), D.copy()
        return Ad, Bd, Cd, Dd
    if method == "foh":
        M = np.zeros((n + 2 * m, n + 2 * m))
        M[:n, :n] = A * dt
        M[:n, n:n + m] = B * dt
        M[n:n + m, n + m:] = np.eye(m)
        E = expm(M)
        Phi, G1, G2 = E[:n, :n], E[:n, n:n + m], E[:n, n + m:]
        Bd = G1 + Phi @ G2 - G2
        return Phi, Bd, C.copy(), D + C @ G2
    if method == "tustin":
        alpha = dt / 2.0
        Ml = np.eye(n) - alpha * A
        if n and np.linalg.cond(Ml) > 1e14:
            raise ParameterError(f"method='tustin': I - A dt/2 is singular at dt={dt!r} "
                                 "(a pole at s = 2/dt)")
        lu = linalg.lu_factor(Ml) if n else None
        Ad = linalg.lu_solve(lu, np.eye(n) + alpha * A) if n else np.zeros((0, 0))
        Bd = linalg.lu_solve(lu, B) * dt if n else np.zeros((0, m))
        Cd = linalg.lu_solve(lu, C.T, trans=1).T if n else np.zeros((C.shape[0], 0))
        Dd = D + alpha * (Cd @ B) if n else D.copy()
        return Ad, Bd, Cd, Dd
    raise ParameterError(f"method={method!r} must be one of {', '.join(DISCRETIZE_METHODS)}")


def _points(f: np.ndarray, dt: float) -> np.ndarray:
    if dt == 0:
        return 2j * np.pi * f
    return np.exp(2j * np.pi * f * dt)


def freqresp(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, f: np.ndarray,
             dt: float = 0.0) -> np.ndarray:
    """H[k] = C (s_k I − A)⁻¹ B + D, shape (len(f), p, m); s = 2πif or z = e^{2πif dt}.

    The state matrix is balanced (diagonal similarity scaling); each frequency
    costs one LU solve in the balanced coordinates.
    """
    f = np.asarray(f, dtype=np.float64)
    n = A.shape[0]
    p, m = D.shape
    out = np.empty((f.size, p, m), dtype=np.complex128)
    out[:] = D
    if n == 0 or p == 0 or m == 0:
        return out
    # diagonal similarity balancing (as MATLAB's freqresp), then an LU solve per frequency in the
    # balanced coordinates.  Models assembled from blocks in physical units (m, N, controller
    # states) are badly scaled; an orthogonal (Hessenberg) reduction mixes their scales and lost
    # up to 8 digits on the LPF closed loop, the diagonal scaling loses none.
    with np.errstate(invalid="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)   # scipy warns on zero rows (shift registers)
        _, (scale, _perm) = linalg.matrix_balance(A, permute=False, separate=True)
    if not np.all(np.isfinite(scale) & (scale > 0)):
        scale = np.ones(n)
    A = (A * scale[None, :]) / scale[:, None]
    Bs, Cs = B / scale[:, None], C * scale[None, :]
    s = _points(f, dt)
    eye = np.eye(n)
    chunk = max(1, int(2_000_000 // max(n * n, 1)))
    for start in range(0, f.size, chunk):
        sk = s[start:start + chunk]
        M = sk[:, None, None] * eye - A  # (k, n, n)
        try:
            X = np.linalg.solve(M, np.broadcast_to(Bs, (sk.size, n, m)))
        except np.linalg.LinAlgError:
            bad = [float(fk) for fk, sv in zip(f[start:start + chunk], sk, strict=True)
                   if abs(np.linalg.det(sv * eye - A)) == 0]
            raise ParameterError(f"the response is infinite at f={bad[:3]!r} Hz (a pole on the "
                                 "frequency axis)") from None
        out[start:start + chunk] += Cs @ X
    return out


def output_psd(H: np.ndarray, S: np.ndarray) -> np.ndarray:
    """Output (cross) spectral density matrices  S_y = H S_u Hᴴ, shape (len(f), p, p)."""
    return np.einsum("kij,jl,kml->kim", H, S, H.conj(), optimize=True)
