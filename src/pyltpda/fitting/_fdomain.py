"""Frequency-domain likelihoods of system-identification experiments (pure arrays, picklable).

Notation: for each experiment, the DFTs of the (windowed) input and output
series at the fit frequencies, ``S[k, i]`` and ``Y[k, a]``; the model's
frequency response ``H(f_k; θ)``; the residual ``r_k = Y_k − H_k S_k``.

*Whittle* likelihood (LTPDA's, exact for Gaussian stationary noise and
independent bins)::

    log L(θ) = −½ Σ_experiments Σ_k r_kᴴ Σ_k⁻¹ r_k

with ``Σ_k = (fs Σw²/4) · S_n(f_k)ᵀ``, where S_n is the one-sided noise
cross-spectral matrix of the outputs in pyltpda's convention
``S_n[a, b] = cpsd(a, b) = 2⟨conj(X_a) X_b⟩ / (fs Σw²)`` and Σw² the window's
sum of squares (N for no window).  ``Σ_k`` is half the covariance
E[r rᴴ] of the DFT coefficients, so that −½ rᴴ Σ⁻¹ r is the exact complex
Gaussian log-density; for no window Σ_k = (N/2)(fs/2) S_n: LTPDA's "spectra
to variance" factor Nsamples·fs/2 with Nsamples the number of one-sided FFT
frequencies N/2.  The transpose turns ⟨conj(X_a) X_b⟩ into E[X_a conj(X_b)].

*Marginal* likelihood (noise marginalised over an unknown spectrum; Vitale
et al., Phys. Rev. D 90, 042003 (2014))::

    log L(θ) = −N_avs Σ_k log det P̂_r(f_k),   P̂_r = (1/N_avs) Σ_j r_j r_jᴴ

over the DFTs of N_avs non-overlapping segments j of the residual.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from pyltpda.errors import ParameterError
from pyltpda.ssm import _freqresp

__all__ = ["Experiment", "Problem", "SSMEvaluator", "choose_kernel"]


class SSMEvaluator:
    """H(f; θ) of a state-space model from its recipe (no object, no history; picklable)."""

    def __init__(self, recipe: Any, fixed: Any, timestep: float, names: Sequence[str],
                 in_idx: Sequence[int], out_idx: Sequence[int], base: dict[str, float],
                 kernel: str = "lu") -> None:
        self.kernel = kernel
        self.scale: np.ndarray | None = None   # the balancing of the first model evaluated
        self.recipe = recipe
        self.fixed = tuple(fixed)
        self.timestep = float(timestep)
        self.names = tuple(names)
        self.in_idx = list(in_idx)
        self.out_idx = list(out_idx)
        self.base = dict(base)

    def core(self, theta: np.ndarray) -> Any:
        from pyltpda.ssm.model import replay

        values = dict(self.base)
        values.update(zip(self.names, (float(t) for t in theta), strict=True))
        return replay(self.recipe, self.fixed, values)

    def form(self, theta: np.ndarray, check_stable: bool = True, kernel: str | None = None
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
        """The kernel's matrices (M, Bq, Cq, D) at θ (``kernel``: "lu", "hessenberg" or "schur",
        default the evaluator's); None when the model is unstable or cannot be built there."""
        try:
            core = self.core(theta)
        except (ParameterError, ValueError, ZeroDivisionError, FloatingPointError,
                np.linalg.LinAlgError):
            return None
        A = core.A
        if not np.all(np.isfinite(A)):
            return None
        kernel = kernel or self.kernel
        # the Schur form holds the eigenvalues: its stability check costs nothing more
        if check_stable and kernel != "schur" and not _freqresp.is_stable(A, self.timestep):
            return None
        B = core.B[:, self.in_idx]
        C = core.C[self.out_idx, :]
        D = core.D[np.ix_(self.out_idx, self.in_idx)]
        if self.scale is None or self.scale.size != A.shape[0]:
            self.scale = _freqresp.balance_scale(A) if A.shape[0] else np.ones(0)
        try:
            M, Bq, Cq = _freqresp.form(A, B, C, kernel, self.scale)
        except (ValueError, np.linalg.LinAlgError):
            return None
        if check_stable and kernel == "schur" and not _freqresp.stable_eigenvalues(
                _freqresp.schur_eigenvalues(M), self.timestep):
            return None
        return M, Bq, Cq, np.ascontiguousarray(D)

    def response(self, form: tuple[np.ndarray, ...], s: np.ndarray, kernel: str | None = None
                 ) -> np.ndarray:
        M, Bq, Cq, D = form
        return _freqresp.response(M, Bq, Cq, D, s, kernel or self.kernel)


def choose_kernel(evaluator: SSMEvaluator, theta: np.ndarray, grids: Sequence[np.ndarray],
                  npoints: int = 32, rtol: float = 1e-10) -> tuple[str, float]:
    """(kernel, its error): the fastest of "schur", "hessenberg" that is accurate at θ, else "lu".

    A kernel is accurate when, on the fitted paths at up to ``npoints`` frequencies of each
    grid, it agrees with the dense LU kernel to ``rtol`` times the largest response of each
    output (an orthogonal reduction can lose digits on models whose states span many orders of
    magnitude).  The error returned is that of the kernel chosen (of Hessenberg when LU is).
    """
    lu = evaluator.form(theta, check_stable=False, kernel="lu")
    if lu is None:
        return "lu", float("nan")
    picks = [s[np.unique(np.linspace(0, s.size - 1, min(npoints, s.size)).astype(int))] for s in grids]
    ref = [evaluator.response(lu, pick, "lu") for pick in picks]
    worst = float("nan")
    for kernel in ("schur", "hessenberg"):
        fast = evaluator.form(theta, check_stable=False, kernel=kernel)
        if fast is None:
            continue
        worst = 0.0
        for pick, a in zip(picks, ref, strict=True):
            b = evaluator.response(fast, pick, kernel)
            peak = np.abs(a).max(axis=(0, 2))[None, :, None]
            with np.errstate(invalid="ignore", divide="ignore"):
                err = np.where(peak > 0, np.abs(b - a) / peak, np.where(np.abs(b - a) > 0, np.inf, 0.0))
            worst = max(worst, float(np.max(err)) if err.size else 0.0)
        if worst <= rtol:
            return kernel, worst
    return "lu", worst


@dataclass
class Experiment:
    """One experiment in the frequency domain (arrays only)."""

    grid: int                 # index of its frequency grid in Problem.grids
    in_cols: np.ndarray       # columns of the evaluator's inputs used here
    out_cols: np.ndarray      # rows of the evaluator's outputs used here
    S: np.ndarray             # (nk, ni) input DFT  (whittle)  or (nseg, nk, ni) (marginal)
    Y: np.ndarray             # (nk, no) output DFT (whittle)  or (nseg, nk, no)
    Linv: np.ndarray | None = None  # (nk, no, no): Σ_k = L Lᴴ, whitening r̃ = L⁻¹ r


@dataclass
class Problem:
    """Everything a likelihood evaluation needs (picklable: plain arrays and the evaluator)."""

    evaluator: SSMEvaluator
    grids: list[np.ndarray]   # s or z points of each distinct frequency grid
    experiments: list[Experiment]
    likelihood: str = "whittle"
    navs: int = 1
    nres: int = 0            # number of complex residuals (whittle)
    extra: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        # one matrix of input spectra per frequency grid, one column per experiment (per segment
        # for the marginal likelihood): every experiment costs one right-hand side of the kernel
        nin = len(self.evaluator.in_idx)
        self._U: list[tuple[np.ndarray, np.ndarray]] = []
        self._cols: list[tuple[int, int]] = [(0, 0)] * len(self.experiments)
        for g, s in enumerate(self.grids):
            blocks = []
            start = 0
            for k, e in enumerate(self.experiments):
                if e.grid != g:
                    continue
                if self.likelihood == "whittle":
                    Ue = np.zeros((s.size, nin, 1), dtype=np.complex128)
                    Ue[:, e.in_cols, 0] = e.S
                else:
                    nseg = e.S.shape[0]
                    Ue = np.zeros((s.size, nin, nseg), dtype=np.complex128)
                    Ue[:, e.in_cols, :] = np.transpose(e.S, (1, 2, 0))
                blocks.append(Ue)
                self._cols[k] = (start, Ue.shape[2])
                start += Ue.shape[2]
            U = np.concatenate(blocks, axis=2) if blocks else np.zeros((s.size, nin, 0), complex)
            U = np.transpose(U, (1, 2, 0))  # (inputs, columns, frequencies) for the kernel
            self._U.append((np.ascontiguousarray(U.real), np.ascontiguousarray(U.imag)))

    @property
    def names(self) -> tuple[str, ...]:
        return self.evaluator.names

    def responses(self, theta: np.ndarray, check_stable: bool = True) -> list[np.ndarray] | None:
        """The model's output spectra H·U on every grid (nk, outputs, columns); None if unstable."""
        form = self.evaluator.form(theta, check_stable)
        if form is None:
            return None
        M, Bq, Cq, D = form
        kernel = self.evaluator.kernel
        return [_freqresp.response_to(M, Bq, Cq, D, s, Ur, Ui, kernel)
                for s, (Ur, Ui) in zip(self.grids, self._U, strict=True)]

    def _model_outputs(self, Ys: list[np.ndarray], k: int) -> np.ndarray:
        e = self.experiments[k]
        start, count = self._cols[k]
        out = Ys[e.grid][:, e.out_cols, start:start + count]
        if self.likelihood == "whittle":
            return out[:, :, 0]
        return np.transpose(out, (2, 0, 1))  # (nseg, nk, no)

    def whitened(self, theta: np.ndarray, check_stable: bool = True) -> np.ndarray | None:
        """The whitened residuals r̃ of every experiment, concatenated (complex); None if unstable."""
        Ys = self.responses(theta, check_stable)
        if Ys is None:
            return None
        parts = []
        for k, e in enumerate(self.experiments):
            r = e.Y - self._model_outputs(Ys, k)
            assert e.Linv is not None
            parts.append(np.einsum("kab,kb->ka", e.Linv, r).reshape(-1))
        return np.concatenate(parts)

    def raw_residuals(self, theta: np.ndarray, check_stable: bool = False) -> np.ndarray | None:
        """The residuals o − H s of every segment and experiment (marginal likelihood), flat."""
        Ys = self.responses(theta, check_stable)
        if Ys is None:
            return None
        return np.concatenate([(e.Y - self._model_outputs(Ys, k)).reshape(-1)
                               for k, e in enumerate(self.experiments)])

    def residual_vector(self, theta: np.ndarray, check_stable: bool = False) -> np.ndarray:
        """Real vector [Re r̃, Im r̃] with ½‖·‖² = −log L (whittle); large where undefined.

        For the marginal likelihood: the unwhitened segment residuals (for derivative steps only).
        """
        if self.likelihood != "whittle":
            raw = self.raw_residuals(theta, check_stable)
            if raw is None:
                return np.full(2 * self.nres, 1e150)
            return np.concatenate([raw.real, raw.imag])
        w = self.whitened(theta, check_stable)
        if w is None:
            return np.full(2 * self.nres, 1e150)
        return np.concatenate([w.real, w.imag])

    def loglik(self, theta: np.ndarray) -> float:
        """log L(θ) (up to a constant); −inf where the model is unstable or undefined."""
        if self.likelihood == "whittle":
            w = self.whitened(theta)
            if w is None:
                return -np.inf
            val = -0.5 * float(np.vdot(w, w).real)
            return val if np.isfinite(val) else -np.inf
        Ys = self.responses(theta)
        if Ys is None:
            return -np.inf
        total = 0.0
        for k, e in enumerate(self.experiments):
            r = e.Y - self._model_outputs(Ys, k)  # (nseg, nk, no)
            P = np.einsum("jka,jkb->kab", r, r.conj()) / r.shape[0]
            sign, logdet = np.linalg.slogdet(P)
            if np.any(sign.real <= 0):
                return -np.inf
            total += -self.navs * float(np.sum(logdet))
        return total if np.isfinite(total) else -np.inf


def whitening(S: np.ndarray, f: np.ndarray, outputs: Sequence[str]) -> np.ndarray:
    """L⁻¹ for every Σ_k = L Lᴴ (Cholesky); not positive definite: error naming the frequency."""
    nk, n, _ = S.shape
    herm = 0.5 * (S + np.conj(np.swapaxes(S, 1, 2)))
    try:
        L = np.linalg.cholesky(herm)
    except np.linalg.LinAlgError:
        for k in range(nk):
            try:
                np.linalg.cholesky(herm[k])
            except np.linalg.LinAlgError:
                w = np.linalg.eigvalsh(herm[k])
                raise ParameterError(
                    f"the noise cross-spectral matrix of {', '.join(outputs)} is not positive "
                    f"definite at f={float(f[k])!r} Hz (eigenvalues {w.tolist()!r})") from None
        raise  # pragma: no cover
    eye = np.broadcast_to(np.eye(n), (nk, n, n))
    return np.linalg.solve(L, eye)
