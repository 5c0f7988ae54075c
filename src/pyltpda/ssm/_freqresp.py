"""Fast frequency responses of state-space models (pure arrays; numba).

H(s_k) = C (s_k I − A)⁻¹ B + D at many points s_k (s = 2πif, or z = e^{2πif·dt}
for discrete models) is the hot loop of every frequency-domain fit.  The
state matrix is reduced once to upper Hessenberg form, A = Q Hq Qᵀ
(:func:`scipy.linalg.hessenberg`), so that C (sI − A)⁻¹ B = (C Q)(sI − Hq)⁻¹(Qᵀ B).
Each shifted Hessenberg matrix is then factorised by Gaussian elimination with
partial pivoting between neighbouring rows (the only rows that can hold a
non-zero below the diagonal): n²/2 complex operations per frequency, plus
n²/2 per input column for the back substitution — against n³/3 for a dense
solve.  The compiled kernel works on blocks of frequencies held as separate
real and imaginary arrays, with the pivoting written branch-free, so that
the innermost loops run over frequencies and vectorise.

Laub, "Efficient multivariable frequency response computations",
IEEE Trans. Autom. Control 26 (1981) 407 describes the Hessenberg method.
"""

from __future__ import annotations

import warnings

import numba
import numpy as np
from scipy import linalg

from pyltpda.errors import ParameterError

__all__ = ["METHODS", "balance", "form", "freqresp", "hessenberg_form", "is_stable", "lu_form",
           "points", "response", "response_to", "schur_form"]

METHODS = ("lu", "hessenberg", "schur")

_BLOCK = 64  # frequencies per block: the factors of one block stay in cache


def balance_scale(A: np.ndarray) -> np.ndarray:
    """The diagonal power-of-two scaling T (as a vector) that balances A (LAPACK's gebal)."""
    n = A.shape[0]
    with np.errstate(invalid="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)   # scipy warns on zero rows (shift registers)
        _, (scale, _perm) = linalg.matrix_balance(A, permute=False, separate=True)
    if not np.all(np.isfinite(scale) & (scale > 0)):
        scale = np.ones(n)
    return np.asarray(scale, dtype=np.float64)


def balance(A: np.ndarray, B: np.ndarray, C: np.ndarray, scale: np.ndarray | None = None
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(T⁻¹AT, T⁻¹B, CT) for the diagonal power-of-two scaling T that balances A (exact).

    Models assembled from blocks in physical units (m, N, controller states) are badly
    scaled; an orthogonal reduction of the raw matrix mixes their scales and loses digits
    (up to 8 on the LPF closed loop), the balanced one does not.  Any positive ``scale`` gives
    an exact similarity (powers of two: no rounding); a fit re-uses the one of its start point.
    """
    if scale is None:
        scale = balance_scale(A)
    return (A * scale[None, :]) / scale[:, None], B / scale[:, None], C * scale[None, :]


def hessenberg_form(A: np.ndarray, B: np.ndarray, C: np.ndarray, scale: np.ndarray | None = None
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(Hq, Qᵀ T⁻¹B, C T Q): A balanced by a diagonal scaling T (:func:`balance`), then reduced,
    T⁻¹AT = Q Hq Qᵀ with Hq upper Hessenberg."""
    A = np.asarray(A, dtype=np.float64)
    B = np.asarray(B, dtype=np.float64)
    C = np.asarray(C, dtype=np.float64)
    if A.shape[0] == 0:
        return A.copy(), B, C
    A, B, C = balance(A, B, C, scale)
    H, Q = linalg.hessenberg(A, calc_q=True, check_finite=False)
    return (np.ascontiguousarray(H), np.ascontiguousarray(Q.T @ B),
            np.ascontiguousarray(C @ Q))


def schur_form(A: np.ndarray, B: np.ndarray, C: np.ndarray, scale: np.ndarray | None = None
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(T, Zᵀ T⁻¹B, C T Z): A balanced by a diagonal scaling T (:func:`balance`), then its real
    Schur form T⁻¹AT = Z T Zᵀ (T quasi upper triangular: 2 × 2 diagonal blocks for complex pairs).

    (sI − T) is then solved by back substitution alone: n²/2 real-by-complex operations per
    frequency and right-hand side, a quarter of the Hessenberg kernel's work.  The reduction is
    orthogonal, as Hessenberg's (the same caveat on badly scaled models).
    """
    A = np.asarray(A, dtype=np.float64)
    B = np.asarray(B, dtype=np.float64)
    C = np.asarray(C, dtype=np.float64)
    if A.shape[0] == 0:
        return A.copy(), B, C
    A, B, C = balance(A, B, C, scale)
    T, Z = linalg.schur(A, output="real", check_finite=False)
    return (np.ascontiguousarray(T), np.ascontiguousarray(Z.T @ B),
            np.ascontiguousarray(C @ Z))


def schur_eigenvalues(T: np.ndarray) -> np.ndarray:
    """The eigenvalues of a real quasi upper triangular matrix (from its diagonal blocks)."""
    n = T.shape[0]
    lam = T.diagonal().astype(np.complex128)
    i = 0
    while i < n - 1:
        if T[i + 1, i] != 0.0:
            a, b, c, d = T[i, i], T[i, i + 1], T[i + 1, i], T[i + 1, i + 1]
            half = 0.5 * (a + d)
            disc = complex(0.25 * (a - d) ** 2 + b * c)
            root = np.sqrt(disc)
            lam[i], lam[i + 1] = half + root, half - root
            i += 2
        else:
            i += 1
    return lam


def points(f: np.ndarray, dt: float) -> np.ndarray:
    """s = 2πif (continuous, dt = 0) or z = e^{2πif·dt} (discrete)."""
    f = np.asarray(f, dtype=np.float64)
    if dt == 0:
        return 2j * np.pi * f
    return np.exp(2j * np.pi * f * dt)


def is_stable(A: np.ndarray, dt: float, margin: float = 0.0) -> bool:
    """True when every eigenvalue of A is in the open left half plane (dt = 0) or unit disc."""
    if A.shape[0] == 0:
        return True
    try:
        lam = np.linalg.eigvals(A)
    except np.linalg.LinAlgError:
        return False
    return stable_eigenvalues(lam, dt, margin)


def stable_eigenvalues(lam: np.ndarray, dt: float, margin: float = 0.0) -> bool:
    """:func:`is_stable` from the eigenvalues ``lam`` (e.g. :func:`schur_eigenvalues`)."""
    if lam.size == 0:
        return True
    if not np.all(np.isfinite(lam)):
        return False
    if dt == 0:
        return bool(np.max(lam.real) < -margin)
    return bool(np.max(np.abs(lam)) < 1.0 - margin)


@numba.njit(cache=True, error_model="numpy")  # no fast-math: results reproducible bit for bit
def _kernel(H, Gr, Gi, Cq, sr, si, out):
    # right-hand sides G[:, c, k] (complex, per frequency); out[k, a, c] = (Cq X)[a, c]
    n = H.shape[0]
    m = Gr.shape[1]
    p = Cq.shape[0]
    nf = sr.shape[0]
    blk = _BLOCK
    Ur = np.empty((n, n, blk))
    Ui = np.empty((n, n, blk))
    Rr = np.empty((n, blk))
    Ri = np.empty((n, blk))
    Xr = np.empty((n, m, blk))
    Xi = np.empty((n, m, blk))
    xr = np.empty((m, blk))
    xi = np.empty((m, blk))
    sw = np.empty(blk)
    lr = np.empty(blk)
    li = np.empty(blk)
    for k0 in range(0, nf, blk):
        nb = min(blk, nf - k0)
        # the running row starts as row 0 of (sI - H), the running right-hand side as row 0 of B
        for j in range(n):
            h = -H[0, j]
            for b in range(nb):
                Rr[j, b] = h
                Ri[j, b] = 0.0
        for b in range(nb):
            Rr[0, b] += sr[k0 + b]
            Ri[0, b] += si[k0 + b]
        for c in range(m):
            for b in range(nb):
                xr[c, b] = Gr[0, c, k0 + b]
                xi[c, b] = Gi[0, c, k0 + b]
        for i in range(n - 1):
            c0 = -H[i + 1, i]  # the sub-diagonal of sI - H: real, the same at every frequency
            for b in range(nb):
                ar = Rr[i, b]
                ai = Ri[i, b]
                s_ = 1.0 if c0 * c0 > ar * ar + ai * ai else 0.0  # pivot on the larger row
                pr = ar + s_ * (c0 - ar)
                pi_ = ai - s_ * ai
                orr = c0 + s_ * (ar - c0)
                oi = s_ * ai
                den = pr * pr + pi_ * pi_
                lr[b] = (orr * pr + oi * pi_) / den
                li[b] = (oi * pr - orr * pi_) / den
                sw[b] = s_
                Ur[i, i, b] = pr
                Ui[i, i, b] = pi_
            for j in range(i + 1, n):
                h = -H[i + 1, j]
                if j == i + 1:
                    for b in range(nb):
                        vr = h + sr[k0 + b]
                        vi = si[k0 + b]
                        pr = Rr[j, b]
                        pi_ = Ri[j, b]
                        s_ = sw[b]
                        ur = pr + s_ * (vr - pr)
                        ui = pi_ + s_ * (vi - pi_)
                        wr = vr + s_ * (pr - vr)
                        wi = vi + s_ * (pi_ - vi)
                        Ur[i, j, b] = ur
                        Ui[i, j, b] = ui
                        Rr[j, b] = wr - (lr[b] * ur - li[b] * ui)
                        Ri[j, b] = wi - (lr[b] * ui + li[b] * ur)
                else:
                    for b in range(nb):
                        pr = Rr[j, b]
                        pi_ = Ri[j, b]
                        s_ = sw[b]
                        ur = pr + s_ * (h - pr)
                        ui = pi_ - s_ * pi_
                        wr = h + s_ * (pr - h)
                        wi = s_ * pi_
                        Ur[i, j, b] = ur
                        Ui[i, j, b] = ui
                        Rr[j, b] = wr - (lr[b] * ur - li[b] * ui)
                        Ri[j, b] = wi - (lr[b] * ui + li[b] * ur)
            for c in range(m):
                for b in range(nb):
                    hr = Gr[i + 1, c, k0 + b]
                    hi = Gi[i + 1, c, k0 + b]
                    pr = xr[c, b]
                    pi_ = xi[c, b]
                    s_ = sw[b]
                    ur = pr + s_ * (hr - pr)
                    ui = pi_ + s_ * (hi - pi_)
                    wr = hr + s_ * (pr - hr)
                    wi = hi + s_ * (pi_ - hi)
                    Xr[i, c, b] = ur
                    Xi[i, c, b] = ui
                    xr[c, b] = wr - (lr[b] * ur - li[b] * ui)
                    xi[c, b] = wi - (lr[b] * ui + li[b] * ur)
        for b in range(nb):
            Ur[n - 1, n - 1, b] = Rr[n - 1, b]
            Ui[n - 1, n - 1, b] = Ri[n - 1, b]
        for c in range(m):
            for b in range(nb):
                Xr[n - 1, c, b] = xr[c, b]
                Xi[n - 1, c, b] = xi[c, b]
        # back substitution with the upper triangular factor, in place
        for i in range(n - 1, -1, -1):
            for q in range(i + 1, n):  # each row of U read once for every right-hand side
                for c in range(m):
                    for b in range(nb):
                        ur = Ur[i, q, b]
                        ui = Ui[i, q, b]
                        yr = Xr[q, c, b]
                        yi = Xi[q, c, b]
                        Xr[i, c, b] -= ur * yr - ui * yi
                        Xi[i, c, b] -= ur * yi + ui * yr
            for c in range(m):
                for b in range(nb):
                    ur = Ur[i, i, b]
                    ui = Ui[i, i, b]
                    den = ur * ur + ui * ui
                    ar = Xr[i, c, b]
                    ai = Xi[i, c, b]
                    Xr[i, c, b] = (ar * ur + ai * ui) / den
                    Xi[i, c, b] = (ai * ur - ar * ui) / den
        for a in range(p):
            for c in range(m):
                for b in range(nb):
                    accr = 0.0
                    acci = 0.0
                    for q in range(n):
                        w = Cq[a, q]
                        accr += w * Xr[q, c, b]
                        acci += w * Xi[q, c, b]
                    out[k0 + b, a, c] = complex(accr, acci)


@numba.njit(cache=True, error_model="numpy")  # no fast-math: results reproducible bit for bit
def _lu_kernel(A, Gr, Gi, Cq, sr, si, out, blk):
    # dense LU with partial pivoting of (s I − A) for blocks of frequencies: the eliminations
    # run over the frequencies of a block (vectorised), the row exchanges frequency by frequency
    n = A.shape[0]
    m = Gr.shape[1]
    p = Cq.shape[0]
    nf = sr.shape[0]
    Mr = np.empty((n, n, blk))
    Mi = np.empty((n, n, blk))
    Xr = np.empty((n, m, blk))
    Xi = np.empty((n, m, blk))
    ir = np.empty(blk)
    ii = np.empty(blk)
    lr = np.empty(blk)
    li = np.empty(blk)
    for k0 in range(0, nf, blk):
        nb = min(blk, nf - k0)
        for i in range(n):
            for j in range(n):
                a = -A[i, j]
                for b in range(nb):
                    Mr[i, j, b] = a
                    Mi[i, j, b] = 0.0
            for b in range(nb):
                Mr[i, i, b] += sr[k0 + b]
                Mi[i, i, b] += si[k0 + b]
            for c in range(m):
                for b in range(nb):
                    Xr[i, c, b] = Gr[i, c, k0 + b]
                    Xi[i, c, b] = Gi[i, c, k0 + b]
        for k in range(n):
            for b in range(nb):
                best = -1.0
                piv = k
                for i in range(k, n):
                    v = Mr[i, k, b] * Mr[i, k, b] + Mi[i, k, b] * Mi[i, k, b]
                    if v > best:
                        best = v
                        piv = i
                if piv != k:
                    for j in range(k, n):
                        t = Mr[k, j, b]
                        Mr[k, j, b] = Mr[piv, j, b]
                        Mr[piv, j, b] = t
                        t = Mi[k, j, b]
                        Mi[k, j, b] = Mi[piv, j, b]
                        Mi[piv, j, b] = t
                    for c in range(m):
                        t = Xr[k, c, b]
                        Xr[k, c, b] = Xr[piv, c, b]
                        Xr[piv, c, b] = t
                        t = Xi[k, c, b]
                        Xi[k, c, b] = Xi[piv, c, b]
                        Xi[piv, c, b] = t
                pr = Mr[k, k, b]
                pi_ = Mi[k, k, b]
                den = pr * pr + pi_ * pi_
                ir[b] = pr / den
                ii[b] = -pi_ / den
            for i in range(k + 1, n):
                for b in range(nb):
                    ar = Mr[i, k, b]
                    ai = Mi[i, k, b]
                    lr[b] = ar * ir[b] - ai * ii[b]
                    li[b] = ar * ii[b] + ai * ir[b]
                for j in range(k + 1, n):
                    for b in range(nb):
                        ur = Mr[k, j, b]
                        ui = Mi[k, j, b]
                        Mr[i, j, b] -= lr[b] * ur - li[b] * ui
                        Mi[i, j, b] -= lr[b] * ui + li[b] * ur
                for c in range(m):
                    for b in range(nb):
                        ur = Xr[k, c, b]
                        ui = Xi[k, c, b]
                        Xr[i, c, b] -= lr[b] * ur - li[b] * ui
                        Xi[i, c, b] -= lr[b] * ui + li[b] * ur
        for i in range(n - 1, -1, -1):
            for q in range(i + 1, n):
                for c in range(m):
                    for b in range(nb):
                        ur = Mr[i, q, b]
                        ui = Mi[i, q, b]
                        yr = Xr[q, c, b]
                        yi = Xi[q, c, b]
                        Xr[i, c, b] -= ur * yr - ui * yi
                        Xi[i, c, b] -= ur * yi + ui * yr
            for c in range(m):
                for b in range(nb):
                    ur = Mr[i, i, b]
                    ui = Mi[i, i, b]
                    den = ur * ur + ui * ui
                    ar = Xr[i, c, b]
                    ai = Xi[i, c, b]
                    Xr[i, c, b] = (ar * ur + ai * ui) / den
                    Xi[i, c, b] = (ai * ur - ar * ui) / den
        for a in range(p):
            for c in range(m):
                for b in range(nb):
                    accr = 0.0
                    acci = 0.0
                    for q in range(n):
                        w = Cq[a, q]
                        accr += w * Xr[q, c, b]
                        acci += w * Xi[q, c, b]
                    out[k0 + b, a, c] = complex(accr, acci)


@numba.njit(cache=True, error_model="numpy")  # no fast-math: results reproducible bit for bit
def _schur_kernel(T, Gr, Gi, Cq, sr, si, out):  # pragma: no cover - compiled
    # back substitution with (s I − T), T real quasi upper triangular, for blocks of frequencies;
    # right-hand sides G[:, c, k]; out[k, a, c] = (Cq X)[a, c]
    n = T.shape[0]
    m = Gr.shape[1]
    p = Cq.shape[0]
    nf = sr.shape[0]
    blk = _BLOCK
    Xr = np.empty((n, m, blk))
    Xi = np.empty((n, m, blk))
    two = np.zeros(n, dtype=np.bool_)  # row i starts a 2 × 2 diagonal block
    for i in range(n - 1):
        if T[i + 1, i] != 0.0:
            two[i] = True
    for k0 in range(0, nf, blk):
        nb = min(blk, nf - k0)
        for i in range(n):
            for c in range(m):
                for b in range(nb):
                    Xr[i, c, b] = Gr[i, c, k0 + b]
                    Xi[i, c, b] = Gi[i, c, k0 + b]
        i = n - 1
        while i >= 0:
            if i > 0 and two[i - 1]:
                j = i - 1  # rows j, i: the 2 × 2 block [[a, b], [c, d]]
                for q in range(i + 1, n):
                    t0 = T[j, q]
                    t1 = T[i, q]
                    for c in range(m):
                        for b in range(nb):
                            yr = Xr[q, c, b]
                            yi = Xi[q, c, b]
                            Xr[j, c, b] += t0 * yr
                            Xi[j, c, b] += t0 * yi
                            Xr[i, c, b] += t1 * yr
                            Xi[i, c, b] += t1 * yi
                ta = T[j, j]
                tb = T[j, i]
                tc = T[i, j]
                td = T[i, i]
                for c in range(m):
                    for b in range(nb):
                        # [[s − a, −b], [−c, s − d]] [x_j, x_i] = [r_j, r_i]
                        pr = sr[k0 + b] - ta
                        pi_ = si[k0 + b]
                        qr = sr[k0 + b] - td
                        qi = si[k0 + b]
                        detr = pr * qr - pi_ * qi - tb * tc
                        deti = pr * qi + pi_ * qr
                        rjr = Xr[j, c, b]
                        rji = Xi[j, c, b]
                        rir = Xr[i, c, b]
                        rii = Xi[i, c, b]
                        # numerators (s − d) r_j + b r_i and c r_j + (s − a) r_i
                        njr = qr * rjr - qi * rji + tb * rir
                        nji = qr * rji + qi * rjr + tb * rii
                        nir = tc * rjr + pr * rir - pi_ * rii
                        nii = tc * rji + pr * rii + pi_ * rir
                        den = detr * detr + deti * deti
                        Xr[j, c, b] = (njr * detr + nji * deti) / den
                        Xi[j, c, b] = (nji * detr - njr * deti) / den
                        Xr[i, c, b] = (nir * detr + nii * deti) / den
                        Xi[i, c, b] = (nii * detr - nir * deti) / den
                i -= 2
            else:
                for q in range(i + 1, n):
                    t0 = T[i, q]
                    for c in range(m):
                        for b in range(nb):
                            Xr[i, c, b] += t0 * Xr[q, c, b]
                            Xi[i, c, b] += t0 * Xi[q, c, b]
                td = T[i, i]
                for c in range(m):
                    for b in range(nb):
                        pr = sr[k0 + b] - td
                        pi_ = si[k0 + b]
                        den = pr * pr + pi_ * pi_
                        ar = Xr[i, c, b]
                        ai = Xi[i, c, b]
                        Xr[i, c, b] = (ar * pr + ai * pi_) / den
                        Xi[i, c, b] = (ai * pr - ar * pi_) / den
                i -= 1
        for a in range(p):
            for c in range(m):
                for b in range(nb):
                    accr = 0.0
                    acci = 0.0
                    for q in range(n):
                        w = Cq[a, q]
                        accr += w * Xr[q, c, b]
                        acci += w * Xi[q, c, b]
                    out[k0 + b, a, c] = complex(accr, acci)


def _run(method: str, M: np.ndarray, Gr: np.ndarray, Gi: np.ndarray, Cq: np.ndarray, s: np.ndarray,
         out: np.ndarray) -> None:
    sr, si = np.ascontiguousarray(s.real), np.ascontiguousarray(s.imag)
    Cq = np.ascontiguousarray(Cq, dtype=np.float64)
    if method == "hessenberg":
        _kernel(M, Gr, Gi, Cq, sr, si, out)
    elif method == "schur":
        _schur_kernel(M, Gr, Gi, Cq, sr, si, out)
    else:
        n = M.shape[0]
        _lu_kernel(np.ascontiguousarray(M), Gr, Gi, Cq, sr, si, out,
                   max(4, min(64, 32768 // max(n * n, 1))))


def lu_form(A: np.ndarray, B: np.ndarray, C: np.ndarray, scale: np.ndarray | None = None
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The balanced (T⁻¹AT, T⁻¹B, CT), for the dense LU kernel."""
    A = np.asarray(A, dtype=np.float64)
    B = np.asarray(B, dtype=np.float64)
    C = np.asarray(C, dtype=np.float64)
    if A.shape[0] == 0:
        return A.copy(), B, C
    Ab, Bb, Cb = balance(A, B, C, scale)
    return np.ascontiguousarray(Ab), np.ascontiguousarray(Bb), np.ascontiguousarray(Cb)


def form(A: np.ndarray, B: np.ndarray, C: np.ndarray, method: str, scale: np.ndarray | None = None
         ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The matrices the kernel of ``method`` ("hessenberg", "schur" or "lu") works on."""
    if method == "hessenberg":
        return hessenberg_form(A, B, C, scale)
    if method == "schur":
        return schur_form(A, B, C, scale)
    return lu_form(A, B, C, scale)


def response(H: np.ndarray, Bq: np.ndarray, Cq: np.ndarray, D: np.ndarray, s: np.ndarray,
             method: str = "hessenberg") -> np.ndarray:
    """(len(s), p, m) responses Cq (s I − H)⁻¹ Bq + D of a :func:`form` (no checks)."""
    p, m = D.shape
    out = np.empty((s.size, p, m), dtype=np.complex128)
    if H.shape[0] == 0 or p == 0 or m == 0 or s.size == 0:
        out[:] = D
        return out
    n = H.shape[0]
    Gr = np.broadcast_to(np.asarray(Bq, dtype=np.float64)[:, :, None], (n, m, s.size))
    Gi = np.broadcast_to(np.zeros((1, 1, 1)), (n, m, s.size))
    _run(method, H, Gr, Gi, Cq, s, out)
    out += D
    return out


def response_to(H: np.ndarray, Bq: np.ndarray, Cq: np.ndarray, D: np.ndarray, s: np.ndarray,
                Ur: np.ndarray, Ui: np.ndarray, method: str = "hessenberg") -> np.ndarray:
    """(len(s), p, r): the responses H(s_k) U_k to given input spectra U = Ur + i·Ui.

    ``Ur``, ``Ui`` have shape (m, r, len(s)) (inputs, columns, frequencies): one
    right-hand side per column of U instead of one per input, so an experiment
    injecting on several inputs costs one back substitution.
    """
    p, m = D.shape
    r = Ur.shape[1]
    nf = s.size
    n = H.shape[0]
    out = np.empty((nf, p, r), dtype=np.complex128)
    if n == 0 or p == 0 or r == 0 or nf == 0:
        out[:] = 0.0
    else:
        B = np.asarray(Bq, dtype=np.float64)
        Gr = (B @ Ur.reshape(m, r * nf)).reshape(n, r, nf)
        Gi = (B @ Ui.reshape(m, r * nf)).reshape(n, r, nf)
        _run(method, H, Gr, Gi, Cq, s, out)
    if np.any(D):
        Dr = (D @ Ur.reshape(m, r * nf)).reshape(p, r, nf)
        Di = (D @ Ui.reshape(m, r * nf)).reshape(p, r, nf)
        out += np.transpose(Dr + 1j * Di, (2, 0, 1))
    return out


def freqresp(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, f: np.ndarray,
             dt: float = 0.0, method: str = "lu") -> np.ndarray:
    """H[k] = C (s_k I − A)⁻¹ B + D, shape (len(f), p, m); s = 2πif or z = e^{2πif dt}.

    ``method="lu"`` (default) factorises the balanced s I − A densely at every
    frequency: as accurate as a dense solve.  ``"hessenberg"`` reduces the
    balanced matrix once and costs n²/2 per frequency instead of n³/3; an
    orthogonal reduction can lose digits on models whose states span many
    orders of magnitude (the LPF loop: 1e-4 relative on small couplings), so
    callers check it against ``"lu"`` before relying on it.  A response that
    is infinite (a pole on the frequency axis) is a
    :class:`~pyltpda.errors.ParameterError` naming the frequencies.
    """
    f = np.asarray(f, dtype=np.float64)
    M, Bq, Cq = form(A, B, C, method)
    out = response(M, Bq, Cq, np.asarray(D, dtype=np.float64), points(f, dt), method)
    if not np.all(np.isfinite(out)):
        bad = np.unique(np.nonzero(~np.isfinite(out))[0])
        raise ParameterError(f"the response is infinite at f={[float(x) for x in f[bad[:3]]]!r} Hz "
                             "(a pole on the frequency axis)")
    return out
