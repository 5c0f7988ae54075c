"""Minimum-phase spectral factors on a uniform frequency grid (pure arrays).

A one-sided PSD S(f) of a real discrete-time process at fs is the squared
magnitude of a causal, stable, minimum-phase filter driven by unit-variance
white noise: S = (2/fs) |H(e^{2πif/fs})|².  The grid has ``nfft/2 + 1`` bins
``f_j = j fs/nfft`` (0 … fs/2).

* 1 channel — the real cepstrum: c = IFFT(ln|H|), folded onto n ≥ 0
  (c₀, 2c₁, …, c_{nfft/2}), H_min = exp(FFT(c_folded)).  Exact up to the
  time-aliasing of the cepstrum, which is small when the grid resolves the
  spectrum's finest feature (see :func:`grid_size`).
* N channels — Wilson's algorithm (G. T. Wilson, SIAM J. Appl. Math. 23
  (1972) 420): Newton iteration ψ ← ψ [ψ⁻¹ M ψ⁻ᴴ + I]₊ for ψ ψᴴ = M, where
  [·]₊ keeps the causal half of the lag sequence (lag 0 halved), started
  from the diagonal of one-channel factors.  M here is the spectral matrix in
  the convention M_ij = ⟨X_i conj(X_j)⟩·(fs/2); pyltpda's cpsd(a, b) =
  ⟨conj(A) B⟩ is its complex conjugate, which the callers take care of.
"""

from __future__ import annotations

import numpy as np

from pyltpda.errors import ConvergenceError

__all__ = ["grid_size", "minphase", "wilson"]

MIN_NFFT = 1 << 12
MAX_NFFT = 1 << 22


def grid_size(fs: float, f_low: float, *, oversample: float = 8.0, max_nfft: int = MAX_NFFT) -> int:
    """nfft (a power of two) with bin spacing fs/nfft <= f_low/oversample, clipped."""
    want = oversample * fs / max(f_low, 1e-300)
    n = MIN_NFFT
    while n < want and n < max_nfft:
        n *= 2
    return n


def minphase(mag: np.ndarray) -> np.ndarray:
    """The minimum-phase response with magnitude ``mag`` (> 0) on bins 0 … nfft/2."""
    nfft = 2 * (mag.size - 1)
    c = np.fft.irfft(np.log(mag), n=nfft)
    c[1:nfft // 2] *= 2.0
    c[nfft // 2 + 1:] = 0.0
    return np.exp(np.fft.rfft(c))


def _causal(g: np.ndarray, nfft: int) -> np.ndarray:
    """[g]₊ of a (nbins, N, N) Hermitian-spectrum array on bins 0 … nfft/2."""
    lags = np.fft.irfft(g, n=nfft, axis=0)
    lags[0] *= 0.5
    lags[nfft // 2 + 1:] = 0.0
    lags[nfft // 2] *= 0.5
    return np.fft.rfft(lags, axis=0)


def wilson(M: np.ndarray, *, tol: float = 1e-12, max_iter: int = 100) -> tuple[np.ndarray, int, float]:
    """Minimum-phase factor ψ (nbins, N, N) with ψ ψᴴ = M on bins 0 … nfft/2.

    ``M`` must be Hermitian positive definite at every bin and real at bins
    0 and nfft/2 (a real process).  Returns (ψ, iterations, relative error
    max |ψψᴴ − M| / max |M| per bin).
    """
    nb, N, _ = M.shape
    nfft = 2 * (nb - 1)
    psi = np.zeros_like(M, dtype=complex)
    for i in range(N):
        psi[:, i, i] = minphase(np.sqrt(np.maximum(M[:, i, i].real, 1e-300)))
    scale = np.max(np.abs(M), axis=(1, 2))
    eye = np.eye(N)
    err = np.inf
    for it in range(1, max_iter + 1):
        inv = np.linalg.inv(psi)
        g = inv @ M @ np.conj(np.swapaxes(inv, 1, 2)) + eye
        psi = psi @ _causal(g, nfft)
        err = float(np.max(np.abs(psi @ np.conj(np.swapaxes(psi, 1, 2)) - M).max(axis=(1, 2)) / scale))
        if err < tol:
            return psi, it, err
    if err < 1e-6:
        return psi, max_iter, err
    raise ConvergenceError(f"the spectral factorisation did not converge: relative error {err:.3g} "
                           f"after {max_iter} iterations")
