"""Metropolis–Hastings with LTPDA's annealing and search-phase jumps; diagnostics (pure, picklable).

The chain runner :func:`run_chain` is a plain module-level function of
``(seed, settings)`` returning plain arrays, so chains can run in separate
processes (``concurrent.futures``) or on any other executor that pickles
functions and arguments.

LTPDA's schedules (``MCMC.computeBeta``, ``MCMC.jump``), for the sample
counter n (1 for the start point, incremented for every proposal, accepted
or rejected):

* heat β(n) = 10^(−ξ(1 − Tc1/Tc2)) for n ≤ Tc1, 10^(−ξ(1 − n/Tc2)) for
  Tc1 < n ≤ Tc2, 1 afterwards (ξ = ``heat``);
* proposal covariance during the search phase (n ≤ Tc1): jumps[1]²Σ when
  n mod 10 = 0 and n mod 25 ≠ 0 and n mod 100 ≠ 0, else jumps[2]²Σ when
  n mod 20 = 0 and n mod 100 ≠ 0, else jumps[3]²Σ when n mod 50 = 0, each
  only if the previous proposal was not such a jump, else jumps[0]²Σ;
  2Σ for Tc1 < n ≤ Tc2; Σ afterwards (0-based jumps here; LTPDA's
  jumps(1…4)).  As written, the second branch never fires (a multiple of 20
  not caught by the first branch is a multiple of 100).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["ChainResult", "ChainSettings", "compute_beta", "ess", "jump_factor", "log_prior",
           "rhat", "run_chain"]


def compute_beta(n: int, Tc: Sequence[float] | None, heat: float) -> float:
    """LTPDA's annealing heat factor β(n) (``MCMC.computeBeta``)."""
    if not Tc:
        return 1.0
    tc1, tc2 = float(Tc[0]), float(Tc[1])
    if n <= tc1:
        return float(10.0 ** (-heat * (1.0 - tc1 / tc2)))
    if n <= tc2:
        return float(10.0 ** (-heat * (1.0 - n / tc2)))
    return 1.0


def jump_factor(n: int, hjump: int, jumps: Sequence[float], search: bool,
                Tc: Sequence[float] | None) -> tuple[float, int]:
    """(covariance multiplier, new hjump) of LTPDA's ``MCMC.jump`` for sample counter n."""
    if not search or not Tc:
        return 1.0, hjump
    if n <= Tc[0]:
        if n % 10 == 0 and n % 25 != 0 and n % 100 != 0 and hjump != 1:
            return float(jumps[1]) ** 2, 1
        if n % 20 == 0 and n % 100 != 0 and hjump != 1:
            return float(jumps[2]) ** 2, 1
        if n % 50 == 0 and hjump != 1:
            return float(jumps[3]) ** 2, 1
        return float(jumps[0]) ** 2, 0
    if n <= Tc[1]:
        return 2.0, hjump
    return 1.0, hjump


def log_prior(theta: np.ndarray, prior: Sequence[tuple[Any, ...] | None]) -> float:
    """Σ log p_i(θ_i) for declarative priors ("normal", μ, σ) / ("uniform", a, b) / ("lognormal", μ, σ)."""
    total = 0.0
    for x, spec in zip(theta, prior, strict=True):
        if spec is None:
            continue
        kind = spec[0]
        if kind == "normal":
            mu, sd = spec[1], spec[2]
            total += -0.5 * ((x - mu) / sd) ** 2 - np.log(sd * np.sqrt(2 * np.pi))
        elif kind == "uniform":
            a, b = spec[1], spec[2]
            if not a <= x <= b:
                return -np.inf
            total += -np.log(b - a)
        elif kind == "lognormal":
            if x <= 0:
                return -np.inf
            mu, sd = spec[1], spec[2]
            total += -0.5 * ((np.log(x) - mu) / sd) ** 2 - np.log(x * sd * np.sqrt(2 * np.pi))
        else:  # pragma: no cover - validated before
            raise ValueError(kind)
    return float(total)


@dataclass
class ChainSettings:
    """The inputs of one chain (all picklable)."""

    loglik: Any                      # an object with .loglik(theta) -> float (e.g. a Problem)
    x0: np.ndarray
    cov: np.ndarray                  # proposal covariance Σ
    nsamples: int
    lo: np.ndarray
    hi: np.ndarray
    prior: tuple = ()
    Tc: tuple[float, ...] | None = None
    heat: float = 1.0
    jumps: tuple[float, ...] = (1.0, 10.0, 100.0, 1000.0)
    search: bool = False
    adaptive: bool = False
    cov_update: int = 1000
    adapt_epsilon: float = 0.0
    adapt_until: int | None = None
    extra: dict[str, Any] = field(default_factory=dict)


@dataclass
class ChainResult:
    samples: np.ndarray   # (n, p)
    loglik: np.ndarray    # (n,)
    logpost: np.ndarray   # (n,)
    accepted: np.ndarray  # (n,) bool (the first sample counts as accepted)
    neval: int


def _draw(rng: np.random.Generator, x: np.ndarray, chol: np.ndarray) -> np.ndarray:
    return x + chol @ rng.standard_normal(x.size)


def _chol(cov: np.ndarray) -> np.ndarray:
    try:
        return np.linalg.cholesky(cov)
    except np.linalg.LinAlgError:
        w, v = np.linalg.eigh((cov + cov.T) / 2)
        return v * np.sqrt(np.clip(w, 0.0, None))


def run_chain(seed: int, settings: ChainSettings) -> ChainResult:
    """One Metropolis–Hastings chain (LTPDA's ``MCMC.mhsample`` loop); plain, picklable function."""
    return _run_chain(seed, settings, None)


def _run_chain(seed: int, st: ChainSettings, callback: Callable[[int], None] | None) -> ChainResult:
    rng = np.random.default_rng(seed)
    p = st.x0.size
    N = int(st.nsamples)
    samples = np.empty((N, p))
    ll = np.empty(N)
    lp = np.empty(N)
    acc = np.zeros(N, dtype=bool)
    x = np.array(st.x0, dtype=np.float64)
    prior = tuple(st.prior) if st.prior else (None,) * p
    l1 = float(st.loglik.loglik(x))
    p1 = log_prior(x, prior)
    samples[0], ll[0], lp[0], acc[0] = x, l1, l1 + p1, True
    cov = np.array(st.cov, dtype=np.float64)
    chol = _chol(cov)
    chol_cache: dict[float, np.ndarray] = {1.0: chol}
    hjump = 0
    neval = 1
    n = 1  # LTPDA's sample counter
    adapt_until = st.adapt_until if st.adapt_until is not None else (st.Tc[-1] if st.Tc else N)
    tc1 = st.Tc[0] if st.Tc else 0
    while n < N:
        factor, hjump = jump_factor(n, hjump, st.jumps, st.search, st.Tc)
        if st.adaptive and n > st.cov_update and n <= adapt_until and n > tc1 + st.cov_update \
                and n % st.cov_update == 0:
            recent = samples[n - st.cov_update:n]
            new = np.cov(recent, rowvar=False).reshape(p, p)
            cov = (2.38 ** 2 / p) * new + st.adapt_epsilon * np.eye(p)
            chol = _chol(cov)
            chol_cache = {1.0: chol}
            factor = 1.0
        c = chol_cache.get(factor)
        if c is None:
            c = chol * np.sqrt(factor)
            chol_cache[factor] = c
        xn = _draw(rng, x, c)
        if np.any(xn < st.lo) or np.any(xn > st.hi):
            l2, p2, beta = -np.inf, -np.inf, np.inf
        else:
            l2 = float(st.loglik.loglik(xn))
            neval += 1
            p2 = log_prior(xn, prior)
            beta = compute_beta(n, st.Tc, st.heat)
        with np.errstate(invalid="ignore"):
            logr = beta * ((l2 + p2) - (l1 + p1))
        accept = bool(np.isfinite(l2 + p2)) and (logr >= 0 or np.log(rng.random()) < logr)
        if accept:
            x, l1, p1 = xn, l2, p2
        samples[n], ll[n], lp[n], acc[n] = x, l1, l1 + p1, accept
        n += 1
        if callback is not None and n % 250 == 0:
            callback(250)
    if callback is not None:
        callback(N % 250)
    return ChainResult(samples, ll, lp, acc, neval)


# -- diagnostics ----------------------------------------------------------------------------------

def rhat(chains: np.ndarray) -> np.ndarray:
    """Gelman–Rubin R̂ of each parameter from split chains (chains × samples × parameters).

    Each chain is split in halves (BDA3 §11.4); R̂ = sqrt(((n−1)/n W + B/n) / W)
    with W the mean within-half variance and B/n the variance of the half means.
    """
    _m, n, p = chains.shape
    half = n // 2
    if half < 2:
        return np.full(p, np.nan)
    parts = np.concatenate([chains[:, :half], chains[:, n - half:]], axis=0)  # (2m, half, p)
    means = parts.mean(axis=1)
    W = parts.var(axis=1, ddof=1).mean(axis=0)
    B_n = means.var(axis=0, ddof=1)
    var = (half - 1) / half * W + B_n
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.sqrt(var / W)


def _autocov(x: np.ndarray) -> np.ndarray:
    n = x.size
    nfft = 1 << (2 * n - 1).bit_length()
    f = np.fft.rfft(x - x.mean(), nfft)
    return np.fft.irfft(f * np.conj(f), nfft)[:n] / n


def ess(chains: np.ndarray) -> np.ndarray:
    """Effective sample size of each parameter over all chains (Geyer's initial monotone sequence).

    ρ_t combines the chains as in Stan (1 − (W − mean autocovariance_t)/var⁺);
    ESS = m n / (−1 + 2 Σ_k P_k) with P_k = ρ_2k + ρ_2k+1 kept while positive and
    made monotone.
    """
    m, n, p = chains.shape
    out = np.empty(p)
    for j in range(p):
        x = chains[:, :, j]
        acov = np.array([_autocov(x[c]) for c in range(m)])  # (m, n)
        mean_var = acov[:, 0].mean() * n / (n - 1) if n > 1 else 0.0
        var_plus = mean_var * (n - 1) / n + (x.mean(axis=1).var(ddof=1) if m > 1 else 0.0)
        if not var_plus > 0:
            out[j] = float(m * n)
            continue
        rho = 1.0 - (mean_var - acov.mean(axis=0)) / var_plus
        rho[0] = 1.0
        total = 0.0
        prev = np.inf
        t = 0
        while t + 1 < n:
            pair = rho[t] + rho[t + 1]
            if pair < 0:
                break
            pair = min(pair, prev)
            total += pair
            prev = pair
            t += 2
        tau = -1.0 + 2.0 * total
        out[j] = m * n / max(tau, 1.0 / np.log10(max(m * n, 10)))
    return out
