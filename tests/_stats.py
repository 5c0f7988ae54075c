"""Tolerances of statistical tests, derived from the estimator's own variance.

A statistical test compares an estimate from random data with its expectation within ``K_SIGMA``
standard deviations of the estimate, the standard deviation worked out here from the number of
averages, degrees of freedom and bins, never read off the seed that happens to be used.  With
``K_SIGMA = 5`` a Gaussian statistic fails with probability 6e-7 per run: over ``pytest
--stat-seeds 50`` and every statistical test (a few thousand runs) no failure is expected.

Welch bins of white noise are correlated (the window's spectral leakage, the segments' overlap):
:func:`welch_bin_correlation` gives the exact correlation of bins ``k`` apart of a Welch average
of Gaussian white noise, from the window, the segment step and the number of segments.
"""

from __future__ import annotations

import math

import numpy as np

K_SIGMA = 5.0


def welch_bin_correlation(w: np.ndarray, step: int, navs: int, kmax: int = 16) -> np.ndarray:
    """``rho[k]``, the correlation of interior bins ``j`` and ``j + k`` of a Welch average.

    For Gaussian white noise the Fourier coefficient of segment ``a`` at bin ``j`` is
    ``X_a(j) = Σ_n w_n x_{n + a D} e^{-2πi j n / L}``; for interior bins ``cov(|X_a(j)|², |X_b(l)|²)
    = |cov(X_a(j), X_b(l))|²`` with ``|cov| ∝ |Σ_n w_n w_{n-Δ} e^{-2πi (j-l) n / L}|``,
    ``Δ = (b - a) D``.  Summed over the ``navs²`` pairs of segments: the covariance of the
    averages, normalised by its value at ``k = 0`` (which is ``2 / ν`` times the mean², ``ν`` the
    equivalent degrees of freedom).
    """
    w = np.asarray(w, dtype=float)
    n = len(w)
    cov = np.zeros(kmax + 1)
    for lag in range(-(navs - 1), navs):
        delta = abs(lag) * step
        if delta >= n:
            continue
        prod = w[delta:] * w[:n - delta]
        c = np.fft.fft(prod, n)[:kmax + 1] if n > kmax else np.fft.fft(prod, n)
        cov[:len(c)] += (navs - abs(lag)) * np.abs(c) ** 2
    return cov / cov[0]


def welch_rel_var(w: np.ndarray, step: int, navs: int) -> float:
    """``var(P̄_j) / E[P̄_j]²`` of one interior Welch bin of Gaussian white noise (``2 / ν``)."""
    w = np.asarray(w, dtype=float)
    total = 0.0
    for lag in range(-(navs - 1), navs):
        delta = abs(lag) * step
        if delta < len(w):
            total += (navs - abs(lag)) * np.sum(w[delta:] * w[:len(w) - delta]) ** 2
    return total / (navs * np.sum(w**2)) ** 2


def mean_rel_sigma(w: np.ndarray, step: int, navs: int, nbins: int) -> float:
    """Relative standard deviation of the mean of ``nbins`` adjacent interior Welch bins."""
    rho = welch_bin_correlation(w, step, navs)
    return math.sqrt(welch_rel_var(w, step, navs) * (1 + 2 * rho[1:].sum()) / nbins)


def fraction_sigma(p: float, nbins: int, rho: np.ndarray | None = None) -> float:
    """Standard deviation of the fraction of ``nbins`` bins inside an interval of coverage ``p``.

    Independent bins: binomial.  Correlated (nearly Gaussian) bins: the correlation of any
    function of two jointly Gaussian variables is at most ``|rho|`` (Lancaster), so
    ``1 + 2 Σ |rho_k|`` bounds the inflation of the variance.
    """
    inflation = 1.0 if rho is None else 1 + 2 * np.abs(rho[1:]).sum()
    return math.sqrt(p * (1 - p) * inflation / nbins)



def independent_lpsd_bins(s, candidates=None, lobe: float = 4.0) -> np.ndarray:
    """Indices of LPSD bins (among ``candidates``) whose spectral windows do not overlap.

    A bin's window spans ``± lobe`` resolution bins ``r_j`` (BH92's main lobe; its sidelobes are
    at −92 dB): bins ``lobe (r_j + r_l)`` apart share no frequency and are independent for white
    Gaussian noise.  Picked greedily from the lowest frequency up.
    """
    f, r = s.f, s.procinfo["r"]
    idx = np.arange(len(f)) if candidates is None else np.asarray(candidates)
    keep = [int(idx[0])]
    for j in idx[1:]:
        if f[j] - f[keep[-1]] >= lobe * (r[j] + r[keep[-1]]):
            keep.append(int(j))
    return np.array(keep)


def chi2_ratio_band(nu, nbins: int) -> tuple[np.ndarray, np.ndarray]:
    """Bounds of ``estimate / expectation`` for every one of ``nbins`` bins of ``nu`` dof.

    Each bin's ratio is ``χ²_ν / ν`` (the equivalent-dof approximation of a Welch or LPSD
    average); the bounds are its quantiles at the two-sided probability of a ``K_SIGMA`` Gaussian
    deviation shared among the bins (Bonferroni): the chance that any bin falls outside is at
    most ``2 Φ(−K_SIGMA)``.
    """
    from scipy import stats

    p = 2 * stats.norm.sf(K_SIGMA) / nbins
    nu = np.asarray(nu, dtype=float)
    return stats.chi2.ppf(p / 2, nu) / nu, stats.chi2.isf(p / 2, nu) / nu


def lpsd_linear_sigma(s, idx, coeffs, sig, lobe: float = 4.0) -> float:
    """Bound on the standard deviation of ``Σ c_j X_j`` over the LPSD bins ``idx``.

    ``X_j`` has standard deviation ``sig_j``; bins whose spectral windows overlap (``lobe``
    resolution bins each side, see :func:`independent_lpsd_bins`) are bounded by
    Cauchy–Schwarz, ``|cov| ≤ σ_j σ_l``, the others are uncorrelated.  For a mean,
    ``coeffs = 1/m``.
    """
    idx = np.asarray(idx)
    f, r = s.f[idx], s.procinfo["r"][idx]
    a = np.abs(np.broadcast_to(np.asarray(coeffs, dtype=float), idx.shape)) * np.asarray(sig)
    near = np.abs(f[:, None] - f[None, :]) < lobe * (r[:, None] + r[None, :])
    return float(np.sqrt(np.sum(near * np.outer(a, a))))


def f_ratio_band(nu, nbins: int) -> tuple[np.ndarray, np.ndarray]:
    """Bounds of the ratio of two independent estimates of ``nu`` dof each, for every bin.

    The ratio is F(ν, ν) distributed; quantiles at a family-wise ``K_SIGMA`` probability as in
    :func:`chi2_ratio_band`.
    """
    from scipy import stats

    p = 2 * stats.norm.sf(K_SIGMA) / nbins
    nu = np.asarray(nu, dtype=float)
    return stats.f.ppf(p / 2, nu, nu), stats.f.isf(p / 2, nu, nu)
