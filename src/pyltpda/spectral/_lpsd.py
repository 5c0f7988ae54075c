"""LPSD — log-frequency spectral estimation (Tröbs & Heinzel 2006), pure arrays.

Two frequency planners (:func:`plan_paper`, :func:`plan_ltpda`) and one
compiled kernel (:func:`lpsd_sums`).  Nothing here knows of units or history.

The kernel, per frequency bin j (segment length L, bin number m, K segments):

* builds the window-times-phasor ``c[n] = w[n] e^{-2πi m n / L}`` block by
  block (phasor and window cosines from exact block starts times a small
  table, so no trigonometric call per sample); segments up to 32768 samples
  keep the whole table and are swept one after the other (the overlap of
  consecutive segments then comes from cache), longer ones are swept block
  by block with only a 1024-sample table (no array of length L);
* for every segment, accumulates ``Σ c[n] d[n]`` and the polynomial moments
  ``Σ P_q[n] d[n]`` of ``d = x − μ̃`` (μ̃ the segment mean from prefix sums,
  which removes the offset before any product: no cancellation);
* removes the least-squares polynomial of degree ``order`` exactly through
  the moments: ``y = Σ c d − Σ_q b_q Σ c P_q``;
* averages ``|y|²`` (and ``conj(y_x) y_y`` for two series) with Welford's
  update, so the mean and the spread come from one pass.

Bins are handed to the threads longest first (cost ``K·L``), dynamically;
each bin is computed by one thread in a fixed order, so results do not
depend on the number of threads or on the scheduling (a static greedy
assignment, ``dynamic=False``, gives the same bits).  Segment starts follow
LTPDA's core: ``start += shift``, rounded half up.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from pyltpda._numba import FASTMATH

__all__ = ["KIND_CODES", "Plan", "lpsd_sums", "plan_ltpda", "plan_paper", "segment_starts"]

KIND_CODES = {"cosine": 0, "welch": 1, "bartlett": 2, "kaiser": 3}

_BLOCK = 1024
_FULL_MAX = 32768  # segments up to this length keep their whole window-phasor table (512 KiB)
_FAST = set(FASTMATH)  # see pyltpda._numba: nothing else keeps cold and warm processes equal


class Plan:
    """Per-bin frequency plan: f, r (resolution, Hz), m (bin number), L, K, shift (segment step)."""

    __slots__ = ("K", "L", "f", "fs", "k_plan", "m", "r", "shift")

    def __init__(self, f: np.ndarray, L: np.ndarray, K: np.ndarray, shift: np.ndarray, fs: float,
                 k_plan: np.ndarray | None = None) -> None:
        self.f = f
        self.L = L.astype(np.int64)
        self.K = K.astype(np.int64)
        self.shift = shift.astype(np.float64)
        self.fs = fs
        self.r = fs / self.L
        self.m = f / self.r
        self.k_plan = self.K if k_plan is None else k_plan.astype(np.int64)

    def __len__(self) -> int:
        return int(self.f.size)


def plan_paper(n: int, fs: float, *, kdes: int, jdes: int, kmin: int, lmin: int, olap: float,
               fmin: float | None = None, fmax: float | None = None) -> Plan:
    """Tröbs & Heinzel's planner (docs/references.md, *LPSD*): log-spaced f_j, resolution from Kdes/Kmin.

    Default band: ``fmin`` = the frequency of bin 1 with the longest segment
    that still allows ``kmin`` averages, ``fmax = fs/2``.
    """
    xi = olap / 100.0
    r_avg = fs / n * (1.0 + (1.0 - xi) * (kdes - 1))
    r_min = fs / n * (1.0 + (1.0 - xi) * (kmin - 1))
    if fmin is None:
        fmin = r_min
    if fmax is None:
        fmax = fs / 2.0
    if jdes == 1:
        f = np.array([fmin])
        ratio = 1.0
    else:
        g = math.log(fmax) - math.log(fmin)
        f = fmin * np.exp(np.arange(jdes) * g / (jdes - 1))
        ratio = math.exp(g / (jdes - 1)) - 1.0
    r1 = f * ratio
    r2 = np.where(r1 >= r_avg, r1, np.where(np.sqrt(r_avg * r1) > r_min, np.sqrt(r_avg * r1), r_min))
    L = np.rint(fs / r2).astype(np.int64)
    L = np.maximum(L, max(int(lmin), 1))
    L = np.minimum(L, n)
    D = np.maximum(np.rint((1.0 - xi) * L).astype(np.int64), 1)
    K = np.floor((n - L) / D + 1).astype(np.int64)
    return Plan(f, L, K, D.astype(np.float64), fs)


def plan_ltpda(n: int, fs: float, *, kdes: int, jdes: int, lmin: int, olap: float,
               bmin: float = 1.0) -> Plan:
    """LTPDA's planner (``ltf_plan``) and its core's segment layout, quirk included.

    Frequencies start at ``f₀ = bmin fs/N`` and step by the resolution,
    ``f_{i+1} = f_i + r_i``.  LTPDA passes the overlap to its planner already
    divided by 100 and divides again, so bins are planned as for ξ ≈ 0
    (``k_plan``); its DFT core then spreads ``round((N − L)/((1 − ξ) L) + 1)``
    segments evenly over the data with the true overlap ξ (``K``).
    """
    xov = 1.0 - (olap / 100.0) / 100.0  # the quirk: overlap divided by 100 twice
    fmin = fs / n * bmin
    fmax = fs / 2.0
    fresmin = fs / n
    freslim = fresmin * (1.0 + xov * (kdes - 1))
    logfact = (n / 2.0) ** (1.0 / jdes) - 1.0
    fl, Ll, kl = [], [], []
    fi = fmin
    while fi < fmax:
        fres = fi * logfact
        if fres <= freslim:
            fres = math.sqrt(fres * freslim)
        if fres < fresmin:
            fres = fresmin
        b = fi / fres
        if b < bmin:
            fres = fi / bmin
        dftlen = int(_round_half_away(fs / fres))
        dftlen = min(dftlen, n)
        dftlen = max(dftlen, int(lmin))
        dftlen = min(dftlen, n)
        nseg = int(_round_half_away((n - dftlen) / (xov * dftlen) + 1))
        if nseg == 1:
            dftlen = n
        fres = fs / dftlen
        fl.append(fi)
        Ll.append(dftlen)
        kl.append(nseg)
        fi = fi + fres
    f = np.array(fl)
    L = np.array(Ll, dtype=np.int64)
    k_plan = np.array(kl, dtype=np.int64)
    # the core's averaging, with the true overlap
    ovfact = 1.0 / (1.0 - olap / 100.0)
    navg = np.array([max(1, int(_round_half_away((n - li) * ovfact / li + 1))) for li in L], dtype=np.int64)
    shift = np.where(navg > 1, (n - L) / np.maximum(navg - 1, 1), 1.0)
    shift = np.maximum(shift, 1.0)
    # never run past the data (LTPDA's C core would read one sample beyond it)
    for j in range(navg.size):
        while navg[j] > 1 and segment_starts(int(navg[j]), float(shift[j]))[-1] + L[j] > n:
            navg[j] -= 1
    return Plan(f, L, navg, shift, fs, k_plan=k_plan)


def _round_half_away(v: float) -> float:
    return math.floor(v + 0.5) if v >= 0 else -math.floor(-v + 0.5)


def segment_starts(K: int, shift: float) -> np.ndarray:
    """Start indices of a bin's segments: ``start += shift`` from 0, rounded half up (LTPDA's core)."""
    steps = np.full(K, float(shift))
    steps[0] = 0.0
    return np.floor(np.cumsum(steps) + 0.5).astype(np.int64)


@numba.njit(cache=True, fastmath=_FAST)
def _i0(v: float) -> float:
    # power series of the modified Bessel function I0: all terms positive, exact to rounding
    q = 0.25 * v * v
    term = 1.0
    total = 1.0
    k = 1.0
    while term > 1e-17 * total:
        term *= q / (k * k)
        total += term
        k += 1.0
    return total


@numba.njit(cache=True)
def _starts(K, shift):  # deliberately without fast-math
    """Segment starts as LTPDA's core: ``start += shift`` (in order), ``round`` half up.

    Only ever called from functions compiled without fast-math: numba compiles a callee
    with its caller's flags, and re-association would turn the sum into ``k * shift``.
    """
    out = np.empty(K, dtype=np.int64)
    start = 0.0
    for k in range(K):
        out[k] = np.int64(math.floor(start + 0.5))
        start += shift
    return out


@numba.njit(cache=True, fastmath=_FAST, inline="always")
def _seg(data, nb, cr, ci, pt, nq, order, mu, mom_row):
    """Σ c·d over one stretch of a segment (d = data − mu), adding the moments Σ P_q d to mom_row."""
    sr = 0.0
    si = 0.0
    if order <= 0:
        # order 0: the data are centred on their global mean and the segment mean is removed
        # afterwards (y = Σ c x' − μ' Σ c, μ' set in the moment row by _bin): two multiply-adds
        # per sample
        for j in range(nb):
            d = data[j]
            sr += cr[j] * d
            si += ci[j] * d
    else:
        for j in range(nb):
            d = data[j] - mu
            sr += cr[j] * d
            si += ci[j] * d
        for q in range(nq):
            sq = 0.0
            for j in range(nb):
                sq += pt[q, j] * (data[j] - mu)
            mom_row[q] += sq
    return sr, si


@numba.njit(cache=True, fastmath=_FAST, inline="always")
def _seg2(xs, ys, nb, cr, ci):
    """Both (centred) series at once, order 0: one pass over c."""
    sr = 0.0
    si = 0.0
    tr = 0.0
    ti = 0.0
    for j in range(nb):
        d = xs[j]
        e = ys[j]
        sr += cr[j] * d
        si += ci[j] * d
        tr += cr[j] * e
        ti += ci[j] * e
    return sr, si, tr, ti


@numba.njit(cache=True, fastmath=_FAST)
def _bin(x, y, two, cs_x, cs_y, mean_x, mean_y, L, m, K, starts, kind, coeffs, alpha, order, full_max,
         out):
    B = _BLOCK
    nq = order + 1
    nq1 = max(nq, 1)
    ncoef = coeffs.size
    # segments short enough get their whole c table (segment-major loop: the overlap of
    # consecutive segments is then served from cache); longer ones are done block by block
    full = full_max >= L
    mux = np.zeros(K)
    muy = np.zeros(K)
    mom_x = np.zeros((K, nq1))
    mom_y = np.zeros((K, nq1))
    for k in range(K):
        s = starts[k]
        if order == 0:
            # centred data: the segment's sum is L μ' (μ' its mean), removed after the sums
            mom_x[k, 0] = cs_x[s + L] - cs_x[s]
            if two:
                mom_y[k, 0] = cs_y[s + L] - cs_y[s]
        elif order >= 1:
            # the prefix sums are of x - mean(x): add the mean back, so that d = x - mu is small
            # (without it d carried the whole offset and Σ c d - b Σ c cancelled catastrophically)
            mux[k] = (cs_x[s + L] - cs_x[s]) / L + mean_x
            if two:
                muy[k] = (cs_y[s + L] - cs_y[s]) / L + mean_y
    acc_xr = np.zeros(K)
    acc_xi = np.zeros(K)
    acc_yr = np.zeros(K)
    acc_yi = np.zeros(K)
    gram = np.zeros((nq1, nq1))
    cp_r = np.zeros(nq1)
    cp_i = np.zeros(nq1)
    # per-bin tables of the phasor and the window cosine for offsets j < B
    er = np.empty(B)
    ei = np.empty(B)
    fr = np.empty(B)
    fi = np.empty(B)
    two_pi = 2.0 * math.pi
    for j in range(min(B, L)):
        a = -two_pi * m * j / L
        er[j] = math.cos(a)
        ei[j] = math.sin(a)
        b = two_pi * j / L
        fr[j] = math.cos(b)
        fi[j] = math.sin(b)
    clen = L if full else B
    cr_all = np.empty(clen)
    ci_all = np.empty(clen)
    pt_all = np.empty((nq1, clen if order >= 1 else 1))
    s1 = 0.0
    s2 = 0.0
    i0a = _i0(math.pi * alpha) if kind == 3 else 1.0
    tscale = 2.0 / (L - 1) if L > 1 else 0.0
    wv = np.empty(B)
    uu = np.empty(B)
    t0 = np.empty(B)
    t1 = np.empty(B)
    for n0 in range(0, L, B):
        nb = min(B, L - n0)
        off = n0 if full else 0
        cr = cr_all[off:off + nb]
        ci = ci_all[off:off + nb]
        pt = pt_all[:, off:off + nb] if order >= 1 else pt_all
        a = -two_pi * m * n0 / L
        Er, Ei = math.cos(a), math.sin(a)
        if kind == 0:
            b = two_pi * n0 / L
            Fr, Fi = math.cos(b), math.sin(b)
            c0 = coeffs[0]
            c1 = coeffs[1] if ncoef > 1 else 0.0
            for j in range(nb):
                u = Fr * fr[j] - Fi * fi[j]
                uu[j] = u
                t0[j] = 1.0
                t1[j] = u
                wv[j] = c0 + c1 * u
            for kk in range(2, ncoef):
                ck = coeffs[kk]
                for j in range(nb):
                    tn = 2.0 * uu[j] * t1[j] - t0[j]
                    t0[j] = t1[j]
                    t1[j] = tn
                    wv[j] += ck * tn
        elif kind == 1:
            for j in range(nb):
                t = 2.0 * (n0 + j) / L - 1.0
                wv[j] = 1.0 - t * t
        elif kind == 2:
            for j in range(nb):
                t = 2.0 * (n0 + j) / L - 1.0
                wv[j] = 1.0 - abs(t)
        else:
            for j in range(nb):
                t = 2.0 * (n0 + j) / L - 1.0
                wv[j] = _i0(math.pi * alpha * math.sqrt(max(0.0, 1.0 - t * t))) / i0a
        bs1 = 0.0
        bs2 = 0.0
        bcr = 0.0
        bci = 0.0
        for j in range(nb):
            w = wv[j]
            vr = w * (Er * er[j] - Ei * ei[j])
            vi = w * (Er * ei[j] + Ei * er[j])
            cr[j] = vr
            ci[j] = vi
            bs1 += w
            bs2 += w * w
            bcr += vr
            bci += vi
        s1 += bs1
        s2 += bs2
        if order == 0:
            cp_r[0] += bcr
            cp_i[0] += bci
        elif order >= 1:
            for j in range(nb):
                tt = (n0 + j) * tscale - 1.0
                pt[0, j] = 1.0
                pt[1, j] = tt
                for q in range(1, order):
                    pt[q + 1, j] = ((2 * q + 1) * tt * pt[q, j] - q * pt[q - 1, j]) / (q + 1)
            for q in range(nq):
                sr = 0.0
                si = 0.0
                for j in range(nb):
                    sr += cr[j] * pt[q, j]
                    si += ci[j] * pt[q, j]
                cp_r[q] += sr
                cp_i[q] += si
                for q2 in range(nq):
                    sg = 0.0
                    for j in range(nb):
                        sg += pt[q, j] * pt[q2, j]
                    gram[q, q2] += sg
        if full:
            continue
        for k in range(K):
            base = starts[k] + n0
            if two and order == 0:
                sr, si, tr, ti = _seg2(x[base:base + nb], y[base:base + nb], nb, cr, ci)
                acc_xr[k] += sr
                acc_xi[k] += si
                acc_yr[k] += tr
                acc_yi[k] += ti
                continue
            sr, si = _seg(x[base:base + nb], nb, cr, ci, pt, nq, order, mux[k], mom_x[k])
            acc_xr[k] += sr
            acc_xi[k] += si
            if two:
                sr, si = _seg(y[base:base + nb], nb, cr, ci, pt, nq, order, muy[k], mom_y[k])
                acc_yr[k] += sr
                acc_yi[k] += si
    if full:
        for k in range(K):
            base = starts[k]
            if two and order == 0:
                sr, si, tr, ti = _seg2(x[base:base + L], y[base:base + L], L, cr_all, ci_all)
                acc_xr[k] = sr
                acc_xi[k] = si
                acc_yr[k] = tr
                acc_yi[k] = ti
                continue
            sr, si = _seg(x[base:base + L], L, cr_all, ci_all, pt_all, nq, order, mux[k], mom_x[k])
            acc_xr[k] = sr
            acc_xi[k] = si
            if two:
                sr, si = _seg(y[base:base + L], L, cr_all, ci_all, pt_all, nq, order, muy[k], mom_y[k])
                acc_yr[k] = sr
                acc_yi[k] = si
    if order == 0:
        gram[0, 0] = L
    ginv = np.linalg.inv(gram) if order >= 1 else gram
    # Welford over segments: xx, yy, xy
    mxx = 0.0
    m2xx = 0.0
    myy = 0.0
    m2yy = 0.0
    mxr = 0.0
    mxi = 0.0
    m2xy = 0.0
    for k in range(K):
        xr = acc_xr[k]
        xi_ = acc_xi[k]
        if order == 0:
            bq = mom_x[k, 0] / L
            xr -= bq * cp_r[0]
            xi_ -= bq * cp_i[0]
        elif order >= 1:
            for q in range(nq):
                bq = 0.0
                for q2 in range(nq):
                    bq += ginv[q, q2] * mom_x[k, q2]
                xr -= bq * cp_r[q]
                xi_ -= bq * cp_i[q]
        pxx = xr * xr + xi_ * xi_
        cnt = k + 1.0
        dlt = pxx - mxx
        mxx += dlt / cnt
        m2xx += dlt * (pxx - mxx)
        if two:
            yr = acc_yr[k]
            yi = acc_yi[k]
            if order == 0:
                bq = mom_y[k, 0] / L
                yr -= bq * cp_r[0]
                yi -= bq * cp_i[0]
            elif order >= 1:
                for q in range(nq):
                    bq = 0.0
                    for q2 in range(nq):
                        bq += ginv[q, q2] * mom_y[k, q2]
                    yr -= bq * cp_r[q]
                    yi -= bq * cp_i[q]
            pyy = yr * yr + yi * yi
            dlt = pyy - myy
            myy += dlt / cnt
            m2yy += dlt * (pyy - myy)
            # conj(X) * Y
            pr = xr * yr + xi_ * yi
            pim = xr * yi - xi_ * yr
            dr = pr - mxr
            di = pim - mxi
            mxr += dr / cnt
            mxi += di / cnt
            m2xy += dr * (pr - mxr) + di * (pim - mxi)
    out[0] = mxx
    out[1] = m2xx
    out[2] = myy
    out[3] = m2yy
    out[4] = mxr
    out[5] = mxi
    out[6] = m2xy
    out[7] = s1
    out[8] = s2


@numba.njit(cache=True, parallel=True)
def _run_dynamic(x, y, two, cs_x, cs_y, mean_x, mean_y, L, m, K, shift, kind, coeffs, alpha, order, full_max, order_idx,
                 out):
    # bins longest first, handed to whichever thread is free (chunk size 1, set by the caller)
    for i in numba.prange(order_idx.size):
        j = order_idx[i]
        starts = _starts(K[j], shift[j])  # called from here: compiled without fast-math
        _bin(x, y, two, cs_x, cs_y, mean_x, mean_y, L[j], m[j], K[j], starts, kind, coeffs, alpha, order,
             full_max, out[j])


@numba.njit(cache=True, parallel=True)
def _run(x, y, two, cs_x, cs_y, mean_x, mean_y, L, m, K, shift, kind, coeffs, alpha, order, full_max, assign, counts,
         out):
    nthreads = counts.size
    for t in numba.prange(nthreads):
        for i in range(counts[t]):
            j = assign[t, i]
            starts = _starts(K[j], shift[j])
            _bin(x, y, two, cs_x, cs_y, mean_x, mean_y, L[j], m[j], K[j], starts, kind, coeffs, alpha, order, full_max,
                 out[j])


def _assign(cost: np.ndarray, nthreads: int) -> tuple[np.ndarray, np.ndarray]:
    """Greedy longest-processing-time assignment of bins to threads."""
    order = np.argsort(-cost, kind="stable")
    loads = np.zeros(nthreads)
    lists: list[list[int]] = [[] for _ in range(nthreads)]
    for j in order:
        t = int(np.argmin(loads))
        lists[t].append(int(j))
        loads[t] += cost[j]
    width = max(1, max(len(v) for v in lists))
    assign = np.zeros((nthreads, width), dtype=np.int64)
    counts = np.zeros(nthreads, dtype=np.int64)
    for t, v in enumerate(lists):
        assign[t, : len(v)] = v
        counts[t] = len(v)
    return assign, counts


def _prefix(x: np.ndarray) -> np.ndarray:
    cs = np.empty(x.size + 1)
    cs[0] = 0.0
    body = cs[1:]
    np.subtract(x, x.mean(), out=body)      # no temporary of the data's size
    np.add.accumulate(body, out=body)
    return cs


def lpsd_sums(x: np.ndarray, y: np.ndarray | None, plan: Plan, *, kind: str, coeffs: tuple[float, ...],
              alpha: float, order: int, chunks: int = 1, progress_bar: object = None,
              full_max: int = _FULL_MAX, dynamic: bool = True) -> np.ndarray:
    """Raw per-bin averages; returns an array (nbins, 9):

    ``[⟨|X|²⟩, M2_xx, ⟨|Y|²⟩, M2_yy, Re⟨X̄Y⟩, Im⟨X̄Y⟩, M2_xy, Σw, Σw²]`` where ``M2`` is
    the sum of squared deviations over the K segments (Welford).
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    two = y is not None
    yy = np.ascontiguousarray(y, dtype=np.float64) if two else x
    cs_x = _prefix(x) if order >= 0 else np.zeros(1)
    cs_y = (_prefix(yy) if order >= 0 else np.zeros(1)) if two else cs_x
    mean_x = float(x.mean()) if order >= 0 else 0.0  # the offset _prefix removed
    mean_y = (float(yy.mean()) if order >= 0 else 0.0) if two else mean_x
    if order == 0:
        # order 0 sums the centred data (the offset removed before any product, so no
        # cancellation); the kernel then needs no subtraction per sample
        x = x - mean_x
        yy = yy - mean_y if two else x
        mean_x = mean_y = 0.0
    nbins = len(plan)
    out = np.zeros((nbins, 9))
    cost = plan.K * plan.L.astype(np.float64) + plan.L
    nthreads = numba.get_num_threads()
    c = np.asarray(coeffs if coeffs else (1.0,), dtype=np.float64)
    code = KIND_CODES[kind]
    # bins in chunks of comparable cost so a progress bar can advance
    order_idx = np.arange(nbins)
    if chunks > 1:
        edges = np.searchsorted(np.cumsum(cost), np.linspace(0, cost.sum(), chunks + 1)[1:-1])
        groups = np.split(order_idx, edges)
    else:
        groups = [order_idx]
    for g in groups:
        if g.size == 0:
            continue
        sub = np.zeros((g.size, 9))
        if dynamic:
            order_idx = np.argsort(-cost[g], kind="stable").astype(np.int64)
            old = numba.set_parallel_chunksize(1)
            try:
                _run_dynamic(x, yy, two, cs_x, cs_y, mean_x, mean_y, plan.L[g], plan.m[g], plan.K[g], plan.shift[g], code, c,
                             float(alpha), int(order), int(full_max), order_idx, sub)
            finally:
                numba.set_parallel_chunksize(old)
        else:
            assign, counts = _assign(cost[g], nthreads)
            _run(x, yy, two, cs_x, cs_y, mean_x, mean_y, plan.L[g], plan.m[g], plan.K[g], plan.shift[g], code, c,
                 float(alpha), int(order), int(full_max), assign, counts, sub)
        out[g] = sub
        if progress_bar is not None:
            progress_bar.update(int(g.size))  # type: ignore[attr-defined]
    return out
