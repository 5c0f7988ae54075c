"""System identification (recorded): :func:`sysid`, :func:`crb` (Fisher matrix) and :func:`mcmc`.

The experiments inject known signals on named input ports of a state-space
model and measure named output ports; the parameters θ are estimated from
the frequency-domain likelihood of the residuals o − H(θ)·s (see
:mod:`pyltpda.fitting._fdomain` for the exact formulas and conventions).
"""

from __future__ import annotations

import os
import time
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from scipy import optimize

from pyltpda._progress import progress as _progress_bar
from pyltpda._threads import one_blas_thread
from pyltpda.errors import ConvergenceError, ParameterError, ParameterTypeError
from pyltpda.fitting import _mcmc
from pyltpda.fitting import _nonlinear as nl
from pyltpda.fitting._fdomain import Problem
from pyltpda.fitting._models import suggest
from pyltpda.fitting._setup import build_problem, check_params, start_values
from pyltpda.fitting.pest import Pest
from pyltpda.history.registry import operation
from pyltpda.units import format_unit
from pyltpda.validation import as_bool, as_float, as_int, check_size, one_of

__all__ = ["auto_steps", "crb", "fisher", "mcmc", "sysid"]

_METHODS = ("linear", "lsq", "mcmc")
_SAMPLERS = ("mh", "emcee")
_PRIORS = ("normal", "uniform", "lognormal")


# -- derivatives and the Fisher matrix ------------------------------------------------------------

def _scales(x: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    width = hi - lo
    return np.where(x != 0, np.abs(x), np.where(np.isfinite(width), width, 1.0))


def auto_steps(problem: Problem, x: np.ndarray, lo: np.ndarray, hi: np.ndarray,
               ngrid: int = 8) -> np.ndarray:
    """Derivative steps chosen per parameter where central differences are most stable.

    For relative steps 10⁻¹ … 10⁻ⁿᵍʳⁱᵈ of each parameter's scale, the central
    difference of the whitened residuals is computed; the step is the
    smaller one of the consecutive pair that agrees best (truncation error
    falls and rounding error grows with smaller steps; the best agreement
    sits between them).  This is the idea of LTPDA's ``diffStepFish``.
    """
    scale = _scales(x, lo, hi)
    steps = np.empty(x.size)
    for i in range(x.size):
        ds = []
        hs = scale[i] * 10.0 ** -np.arange(1, ngrid + 1)
        for h in hs:
            tp, tm = x.copy(), x.copy()
            tp[i] += h
            tm[i] -= h
            ds.append((problem.residual_vector(tp) - problem.residual_vector(tm)) / (2 * h))
        best, bj = float("inf"), len(hs) - 1
        for j in range(len(hs) - 1):
            den = np.linalg.norm(ds[j + 1])
            if not den > 0 or not np.isfinite(den):
                continue
            d = float(np.linalg.norm(ds[j] - ds[j + 1]) / den)
            if d < best:
                best, bj = d, j + 1
        steps[i] = hs[bj]
    return steps


def _steps_arg(steps: Any, names: Sequence[str]) -> np.ndarray | None:
    if steps is None:
        return None
    if isinstance(steps, Mapping):
        for k in steps:
            if k not in names:
                raise ParameterError(f"steps[{k!r}]: {k!r} is not in params{suggest(str(k), names)}")
        missing = [n for n in names if n not in steps]
        if missing:
            raise ParameterError(f"steps has no value for {', '.join(missing)}")
        arr = np.array([float(steps[n]) for n in names])
    else:
        arr = np.asarray(steps, dtype=np.float64).reshape(-1)
        if arr.size != len(names):
            raise ParameterError(f"steps has {arr.size} values for {len(names)} parameters")
    if np.any(~(arr > 0)) or not np.all(np.isfinite(arr)):
        raise ParameterError("steps must be positive and finite")
    return arr


def fisher(problem: Problem, x: np.ndarray, steps: np.ndarray) -> np.ndarray:
    """F = JᵀJ, J the central-difference Jacobian of the whitened residuals (F = Re Σ uᴴ Σ⁻¹ u)."""
    J = nl.central_jacobian(problem.residual_vector, x, steps)
    return J.T @ J


def _hessian(fun: Any, x: np.ndarray, steps: np.ndarray) -> np.ndarray:
    """Central second differences of a scalar function."""
    p = x.size
    Hm = np.empty((p, p))
    f0 = fun(x)
    for i in range(p):
        for j in range(i, p):
            if i == j:
                e = np.zeros(p)
                e[i] = steps[i]
                Hm[i, i] = (fun(x + e) - 2 * f0 + fun(x - e)) / steps[i] ** 2
            else:
                ei, ej = np.zeros(p), np.zeros(p)
                ei[i], ej[j] = steps[i], steps[j]
                Hm[i, j] = Hm[j, i] = (fun(x + ei + ej) - fun(x + ei - ej) - fun(x - ei + ej)
                                      + fun(x - ei - ej)) / (4 * steps[i] * steps[j])
    return Hm


def _information(problem: Problem, x: np.ndarray, steps: np.ndarray, names: Sequence[str]) -> np.ndarray:
    if problem.likelihood == "whittle":
        return fisher(problem, x, steps)
    H = _hessian(lambda t: -problem.loglik(t), x, steps)
    if not np.all(np.isfinite(H)):
        raise ParameterError("the marginal likelihood is not finite around x0 (the model is unstable "
                             "within the derivative steps?)")
    return H


# -- argument handling ------------------------------------------------------------------------------

def _prior_arg(prior: Any, names: Sequence[str], lo: np.ndarray, hi: np.ndarray) -> tuple:
    if prior is None:
        return ()
    if not isinstance(prior, Mapping):
        raise ParameterTypeError("prior must be a dict {parameter: ('normal', mean, sigma) | "
                                 "('uniform', low, high) | ('lognormal', mu, sigma)}")
    out: list[tuple | None] = [None] * len(names)
    for k, spec in prior.items():
        if k not in names:
            raise ParameterError(f"prior[{k!r}]: {k!r} is not in params{suggest(str(k), names)}")
        if not isinstance(spec, Sequence) or isinstance(spec, str) or len(spec) != 3 or \
                spec[0] not in _PRIORS:
            raise ParameterError(f"prior[{k!r}]={spec!r} must be (kind, a, b) with kind one of "
                                 f"{', '.join(_PRIORS)}")
        a, b = float(spec[1]), float(spec[2])
        if spec[0] in ("normal", "lognormal") and not b > 0:
            raise ParameterError(f"prior[{k!r}]: the width {b!r} must be positive")
        if spec[0] == "uniform" and not a < b:
            raise ParameterError(f"prior[{k!r}]: need low < high")
        out[list(names).index(k)] = (str(spec[0]), a, b)
    return tuple(out)


def _setup(model: Any, experiments: Any, noise: Any, params: Any, x0: Any, f: Any, bounds: Any,
           likelihood: str, win: Any, navs: int, noise_navs: int, noise_win: Any,
           noise_olap: Any, noise_order: int, kernel: str = "auto") -> tuple[Problem, list[str], np.ndarray, np.ndarray,
                                                       np.ndarray, dict[str, Any]]:
    names = check_params(model, params)
    x = start_values(x0, names)
    lo, hi = nl.bounds_arrays(bounds, names)
    nl.check_start(x, names, lo, hi, what="x0")
    if isinstance(navs, bool) or not isinstance(navs, int | np.integer) or navs < 1:
        raise ParameterError(f"navs={navs!r} must be a positive integer")
    problem, summary = build_problem(
        model, experiments, noise, names, x, f=f, likelihood=likelihood, win=win, navs=int(navs),
        noise_settings={"navs": noise_navs, "win": noise_win, "olap": noise_olap,
                        "order": noise_order}, kernel=kernel)
    return problem, names, x, lo, hi, summary


def _units(model: Any, names: Sequence[str]) -> list[str]:
    return [format_unit(model.parameters[n].units) if n in model.parameters else "" for n in names]


def _pest(model: Any, names: list[str], values: np.ndarray, cov: np.ndarray | None, problem: Problem,
          method: str, info: dict[str, Any], **extra: Any) -> Pest:
    chi2 = dof = None
    if problem.likelihood == "whittle":
        ll = problem.loglik(values)
        dof = 2 * problem.nres - len(names)
        if np.isfinite(ll) and dof > 0:
            chi2 = -2.0 * ll / dof
        info["loglik"] = float(ll) if np.isfinite(ll) else None
    else:
        ll = problem.loglik(values)
        info["loglik"] = float(ll) if np.isfinite(ll) else None
    return Pest._build(names=names, values=values, units=_units(model, names), cov=cov, chi2=chi2,
                       dof=dof, method=method,
                       model={"kind": "ssm", "name": model.name,
                              "inputs": sorted({i for e in info["experiments"] for i in e["inputs"]}),
                              "outputs": sorted({o for e in info["experiments"] for o in e["outputs"]})},
                       modelobj=model, info=info, name=f"{method}({model.name})", **extra)


# -- estimators -----------------------------------------------------------------------------------

def _linear(problem: Problem, x: np.ndarray, lo: np.ndarray, hi: np.ndarray, names: list[str],
            steps: np.ndarray, tol: float, nloops: int) -> tuple[np.ndarray, np.ndarray, dict]:
    """Linearised fit iterated (LTPDA ``linfitsvd`` in the frequency domain)."""
    theta = x.copy()
    history = []
    converged = False
    for it in range(int(nloops)):
        r = problem.residual_vector(theta, check_stable=True)
        if not np.all(np.abs(r) < 1e149):
            raise ConvergenceError(f"linear: the model is unstable at iteration {it} "
                                   f"({dict(zip(names, theta.tolist(), strict=True))!r})")
        J = nl.central_jacobian(problem.residual_vector, theta, steps)
        msg = nl.degenerate(J.T @ J, names)
        if msg is not None:
            raise ParameterError(msg)
        d = np.sqrt(np.sum(J * J, axis=0))
        U, s, Vt = np.linalg.svd(J / d, full_matrices=False)
        delta = -(Vt.T @ ((U.T @ r) / s)) / d
        var = np.sum((Vt.T / s) ** 2, axis=1) / d ** 2
        theta = np.clip(theta + delta, lo, hi)
        step = float(np.max(delta ** 2 / var))
        history.append(step)
        if step < tol:
            converged = True
            break
    J = nl.central_jacobian(problem.residual_vector, theta, steps)
    cov = nl.covariance(J.T @ J, names)
    return theta, cov, {"iterations": len(history), "converged": converged,
                        "max_step_over_sigma2": history}


def _lsq(problem: Problem, x: np.ndarray, lo: np.ndarray, hi: np.ndarray, names: list[str],
         steps: np.ndarray, max_nfev: int | None) -> tuple[np.ndarray, np.ndarray, dict]:
    if problem.likelihood == "whittle":
        res = nl.least_squares(problem.residual_vector, x, lo, hi, max_nfev=max_nfev)
        theta = res.x
        info = {"nfev": int(res.nfev), "status": int(res.status), "message": str(res.message),
                "converged": bool(res.status > 0)}
    else:
        def nll(t: np.ndarray) -> float:
            v = problem.loglik(t)
            return -v if np.isfinite(v) else 1e300

        scale = _scales(x, lo, hi)
        bnds = [(None if not np.isfinite(a) else a / s, None if not np.isfinite(b) else b / s)
                for a, b, s in zip(lo, hi, scale, strict=True)]
        res = optimize.minimize(lambda u: nll(u * scale), x / scale, method="Nelder-Mead",
                                bounds=bnds, options={"maxiter": max_nfev or 4000, "xatol": 1e-10,
                                                      "fatol": 1e-10})
        theta = res.x * scale
        info = {"nfev": int(res.nfev), "status": int(res.status), "message": str(res.message),
                "converged": bool(res.success)}
    if not np.isfinite(problem.loglik(theta)):
        raise ConvergenceError("lsq: the model is unstable at the optimum")
    cov = nl.covariance(_information(problem, theta, steps, names), names)
    return theta, cov, info


def _seeds(seed: int, n: int) -> list[int]:
    ss = np.random.SeedSequence(int(seed))
    return [int(c.generate_state(1, dtype=np.uint64)[0] >> np.uint64(1)) for c in ss.spawn(n)]


def _mcmc_run(problem: Problem, names: list[str], x: np.ndarray, lo: np.ndarray, hi: np.ndarray,
              steps: np.ndarray, *, nsamples: int, chains: int, seed: int, burnin: int | None,
              Tc: Any, heat: float, jumps: Any, search: bool, adaptive: bool, cov_update: int,
              adapt_epsilon: float, simplex: bool, simplex_maxiter: int, proposal_cov: Any,
              proposal_scale: float, spread: float, prior: tuple, sampler: str, walkers: int | None,
              workers: int | None, progress: bool | None) -> dict[str, Any]:
    if isinstance(nsamples, bool) or not isinstance(nsamples, int | np.integer) or nsamples < 10:
        raise ParameterError(f"nsamples={nsamples!r} must be an integer ≥ 10")
    if isinstance(chains, bool) or not isinstance(chains, int | np.integer) or chains < 1:
        raise ParameterError(f"chains={chains!r} must be a positive integer")
    if sampler not in _SAMPLERS:
        raise ParameterError(f"sampler={sampler!r} must be one of {', '.join(_SAMPLERS)}")
    Tc_t = None
    if Tc is not None:
        try:
            Tc_t = tuple(float(v) for v in Tc)
        except (TypeError, ValueError):
            raise ParameterError(f"Tc={Tc!r} must be (Tc1, Tc2) sample counts") from None
        if len(Tc_t) not in (2, 3) or not 0 <= Tc_t[0] <= Tc_t[1] or Tc_t[1] <= 0 or \
                Tc_t[-1] >= nsamples:
            raise ParameterError(f"Tc={Tc!r} must be 0 ≤ Tc1 ≤ Tc2 (< nsamples={nsamples})")
    jumps_t = tuple(float(v) for v in jumps)
    if len(jumps_t) != 4 or any(not j > 0 for j in jumps_t):
        raise ParameterError(f"jumps={jumps!r} must be four positive factors")
    if search and Tc_t is None:
        raise ParameterError("search=True needs the annealing times Tc=(Tc1, Tc2)")
    if burnin is None:
        burnin = int(Tc_t[-1]) if Tc_t else nsamples // 5
    if isinstance(burnin, bool) or not isinstance(burnin, int | np.integer) or not 0 <= burnin < nsamples - 1:
        raise ParameterError(f"burnin={burnin!r} must be an integer 0 … nsamples-2")
    burnin = int(burnin)
    info: dict[str, Any] = {"sampler": sampler, "nsamples": int(nsamples), "chains": int(chains),
                            "seed": int(seed), "burnin": burnin, "Tc": list(Tc_t) if Tc_t else None,
                            "heat": float(heat), "jumps": list(jumps_t), "search": bool(search),
                            "adaptive": bool(adaptive), "simplex": bool(simplex)}

    def neg_logpost(t: np.ndarray) -> float:
        if np.any(t < lo) or np.any(t > hi):
            return 1e300
        v = problem.loglik(t) + _mcmc.log_prior(t, prior or (None,) * t.size)
        return -v if np.isfinite(v) else 1e300

    start = x.copy()
    if simplex:
        scale = _scales(x, lo, hi)
        res = optimize.minimize(lambda u: neg_logpost(u * scale), x / scale, method="Nelder-Mead",
                                options={"maxiter": int(simplex_maxiter), "xatol": 1e-10, "fatol": 1e-10})
        start = res.x * scale
        info["simplex_start"] = start.tolist()
    if proposal_cov is None:
        cov = nl.covariance(_information(problem, start, steps, names), names)
    else:
        cov = np.asarray(proposal_cov, dtype=np.float64)
        if cov.shape != (x.size, x.size) or not np.all(np.isfinite(cov)):
            raise ParameterError(f"proposal_cov must be a finite {x.size}×{x.size} matrix")
    cov = cov * float(proposal_scale)
    info["proposal_std"] = np.sqrt(np.diag(cov)).tolist()
    seeds = _seeds(seed, chains + 1)
    rng0 = np.random.default_rng(seeds[-1])
    chol = _mcmc._chol(cov)
    starts = []
    for c in range(chains):
        pt = start.copy()
        if spread > 0 and c > 0:
            for _ in range(100):
                cand = start + spread * (chol @ rng0.standard_normal(x.size))
                if np.all(cand >= lo) and np.all(cand <= hi) and np.isfinite(problem.loglik(cand)):
                    pt = cand
                    break
        starts.append(pt)
    t_start = time.perf_counter()
    if sampler == "mh":
        settings = [_mcmc.ChainSettings(problem, starts[c], cov, int(nsamples), lo, hi, prior, Tc_t,
                                        float(heat), jumps_t, bool(search), bool(adaptive),
                                        int(cov_update), float(adapt_epsilon),
                                        int(Tc_t[2]) if Tc_t and len(Tc_t) == 3 else None)
                    for c in range(chains)]
        results = _run_chains(seeds[:chains], settings, workers, progress, int(nsamples) * chains)
        samples = np.stack([r.samples for r in results])
        loglik = np.stack([r.loglik for r in results])
        logpost = np.stack([r.logpost for r in results])
        accepted = np.stack([r.accepted for r in results])
        neval = sum(r.neval for r in results)
        acceptance = accepted[:, burnin:].mean(axis=1)
    else:
        samples, loglik, logpost, acceptance, neval = _emcee(
            problem, start, cov, lo, hi, prior, int(nsamples), walkers or max(2 * x.size + 2, chains),
            seeds[0], progress)
        info["walkers"] = int(samples.shape[0])
    elapsed = time.perf_counter() - t_start
    post = samples[:, burnin:, :]
    flat = post.reshape(-1, x.size)
    mean = flat.mean(axis=0)
    covm = np.atleast_2d(np.cov(flat, rowvar=False))
    rh = _mcmc.rhat(post) if post.shape[0] > 1 else np.full(x.size, np.nan)
    es = _mcmc.ess(post)
    info["acceptance_mean"] = float(np.mean(acceptance))
    return {"values": mean, "cov": covm, "chains": samples, "loglik": loglik, "logpost": logpost,
            "acceptance": acceptance, "burnin": burnin, "rhat": rh, "ess": es, "info": info,
            "procinfo": {"seconds": elapsed, "evaluations": int(neval),
                         "seconds_per_evaluation": elapsed / max(neval, 1)}}


def _run_chains(seeds: list[int], settings: list[_mcmc.ChainSettings], workers: int | None,
                progress: bool | None, total: int) -> list[_mcmc.ChainResult]:
    n = len(settings)
    if workers is None:
        workers = min(n, os.cpu_count() or 1)
    if isinstance(workers, bool) or not isinstance(workers, int | np.integer) or workers < 1:
        raise ParameterError(f"workers={workers!r} must be a positive integer")
    bar = _progress_bar(total=total, desc="mcmc", enabled=progress)
    try:
        if workers == 1 or n == 1:
            return [_mcmc._run_chain(s, st, bar.update) for s, st in zip(seeds, settings, strict=True)]
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        ctx = multiprocessing.get_context("fork") if "fork" in multiprocessing.get_all_start_methods() \
            else None
        with ProcessPoolExecutor(max_workers=int(workers), mp_context=ctx) as pool:
            futures = [pool.submit(_mcmc.run_chain, s, st) for s, st in zip(seeds, settings, strict=True)]
            out = []
            for fut, st in zip(futures, settings, strict=True):
                out.append(fut.result())
                bar.update(st.nsamples)
            return out
    finally:
        bar.close()


def _emcee(problem: Problem, start: np.ndarray, cov: np.ndarray, lo: np.ndarray, hi: np.ndarray,
           prior: tuple, nsteps: int, walkers: int, seed: int, progress: bool | None) -> tuple:
    try:
        import emcee
    except ImportError:  # pragma: no cover - emcee is in the test extra
        raise ParameterError("sampler='emcee' needs the emcee package (pip install 'pyltpda[mcmc]')") \
            from None
    p = start.size
    walkers = int(walkers)
    if walkers < 2 * p:
        raise ParameterError(f"walkers={walkers} must be at least twice the number of parameters ({p})")
    pri = prior or (None,) * p

    def logpost(t: np.ndarray) -> tuple[float, float]:
        if np.any(t < lo) or np.any(t > hi):
            return -np.inf, -np.inf
        ll = problem.loglik(t)
        return ll + _mcmc.log_prior(t, pri), ll

    rs = np.random.RandomState(seed % (2 ** 32))
    chol = _mcmc._chol(cov)
    p0 = np.array([start + 0.1 * (chol @ rs.standard_normal(p)) for _ in range(walkers)])
    p0 = np.clip(p0, lo, hi)
    sampler = emcee.EnsembleSampler(walkers, p, logpost, blobs_dtype=float)
    sampler.random_state = rs.get_state()
    enabled = progress if progress is not None else False
    sampler.run_mcmc(p0, nsteps, progress=bool(enabled))
    chain = np.swapaxes(sampler.get_chain(), 0, 1)
    lps = np.swapaxes(sampler.get_log_prob(), 0, 1)
    lls = np.swapaxes(sampler.get_blobs(), 0, 1)
    return chain, lls, lps, np.asarray(sampler.acceptance_fraction), walkers * nsteps


# -- the registered operations ---------------------------------------------------------------------

_COMMON_DOC = """    model : SSM
        A state-space model with settable parameters (made by ``ssm_model``
        builders, assembled and discretised as needed); discrete models must
        have the data's sampling rate.
    experiments : dict or list of dict
        ``{"inputs": {port: TimeSeries}, "outputs": {port: TimeSeries}}``
        per experiment: the injected signals and the measured outputs
        (simultaneous series, same rate and length).  Log-likelihoods of the
        experiments add.
    noise : dict or list of dict
        The noise of the outputs: noise-only series ``{output: TimeSeries}``
        (the cross-spectral matrix is estimated with ``noise_navs``,
        ``noise_win``, ``noise_olap``, ``noise_order`` and interpolated
        linearly onto the fit frequencies), or a model ``{output: one-sided
        PSD level or FrequencySeries, "OUT1,OUT2": cross-spectrum}``; a list
        gives one per experiment.  None with ``likelihood="marginal"``.
    params : list of str
        Names of the parameters to estimate (settable parameters of ``model``).
    x0 : list, dict or Pest
        Start values (the model's other parameters keep their values).
    f : (f1, f2), optional
        Frequency band in Hz (default: every DFT bin above 0).
    bounds : dict or pair, optional
        ``{name: (lower, upper)}``; proposals outside are rejected.
    likelihood : {"whittle", "marginal"}
        Whittle (noise known) or noise-marginalised (Vitale et al. 2014).
    win : str, optional
        Window applied to the data before the DFT (default none).
    navs : int
        Segments of the marginal likelihood.
    noise_navs, noise_win, noise_olap, noise_order
        Welch settings of the noise estimate (averages, window, overlap %,
        detrending order).
    steps : dict or list, optional
        Numerical-derivative steps per parameter (default: chosen automatically).
    kernel : {"auto", "schur", "hessenberg", "lu"}
        Frequency-response kernel: the fast real-Schur or Hessenberg one, or a
        dense LU per frequency; ``"auto"`` uses the first of Schur and Hessenberg
        that agrees with LU to 1e-10 of each output's peak response at x0, else LU
        (``info["kernel"]``)."""

#: The common parameters without those the Fisher matrix does not use (it is the Whittle
#: likelihood's, with one segment).
_CRB_DOC = _COMMON_DOC.replace("""    likelihood : {"whittle", "marginal"}
        Whittle (noise known) or noise-marginalised (Vitale et al. 2014).
""", "").replace("""    navs : int
        Segments of the marginal likelihood.
""", "")


@one_blas_thread
def _crb(model: Any, experiments: Any, noise: Any, params: Any, x0: Any, *, f: Any = None,
        bounds: Any = None, win: Any = None, noise_navs: int = 10, noise_win: Any = "BH92",
        noise_olap: Any = None, noise_order: int = 0, steps: Any = None, kernel: str = "auto") -> Pest:
    opts = {"noise_navs": noise_navs, "noise_order": noise_order}
    _check_noise_options(opts, "crb")
    noise_navs, noise_order = opts["noise_navs"], opts["noise_order"]
    problem, names, x, lo, hi, summary = _setup(model, experiments, noise, params, x0, f, bounds,
                                                "whittle", win, 1, noise_navs, noise_win, noise_olap,
                                                noise_order, kernel)
    st = _steps_arg(steps, names)
    st = auto_steps(problem, x, lo, hi) if st is None else st
    F = fisher(problem, x, st)
    cov = nl.covariance(F, names)
    summary.update({"fisher": F.tolist(), "steps": st.tolist()})
    return _pest(model, names, x, cov, problem, "crb", summary)


_crb.__doc__ = (
    """Fisher matrix and Cramér–Rao bound of the parameters at ``x0``.

    F_ij = Re Σ_f u_iᴴ Σ⁻¹ u_j with u_i = (∂H/∂θ_i)·s the response of the
    injections to a parameter change and Σ the (scaled) noise cross-spectral
    matrix of the outputs (LTPDA ``fisher_2x2`` / ``crb``); the bound is
    cov ≥ F⁻¹.  Derivatives are central differences with steps chosen
    automatically (see :func:`~pyltpda.fitting.sysid.auto_steps`) or given.
    A singular F names the degenerate parameters.

    Parameters
    ----------
""" + _CRB_DOC + """

    Returns
    -------
    Pest
        values = x0, cov = F⁻¹; ``info["fisher"]`` is F, ``info["steps"]`` the steps.

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> m = lt.ssm_model("HARMONIC_OSC_1D", K=0.1, VBETA=0.1).discretize(0.1)
    >>> inj = lt.TimeSeries.sine(fs=10, nsecs=300, f=0.2, amplitude=1.0, yunits="N")
    >>> out = m.simulate({"COMMAND.Force": inj})["HARMONIC_OSC_1D.position"]
    >>> exp = {"inputs": {"COMMAND.Force": inj}, "outputs": {"HARMONIC_OSC_1D.position": out}}
    >>> c = lt.crb(m, exp, {"HARMONIC_OSC_1D.position": 2 * 0.1 ** 2 / 10}, ["K", "VBETA"], [0.1, 0.1])
    >>> c.std.round(4)
    array([0.0057, 0.0045])
    """)



def _check_noise_options(kw: dict[str, Any], opname: str) -> None:
    """Check the noise-estimate options in place (used only when noise is given as series, but
    a wrong value is refused whatever the noise is, so that a call never carries a meaningless one)."""
    kw["noise_navs"] = as_int(kw["noise_navs"], "noise_navs", minimum=1, maximum=10**6, opname=opname)
    kw["noise_order"] = as_int(kw["noise_order"], "noise_order", minimum=-1, maximum=10, opname=opname)


def _check_options(method: str, kw: dict[str, Any], opname: str) -> None:
    """Check every option of a system identification in place, whichever method uses it.

    The methods share one signature; an option a method does not use is still checked, so a
    mistyped value is never recorded in a history as if it had meant something.
    """
    _check_noise_options(kw, opname)
    kw["navs"] = as_int(kw["navs"], "navs", minimum=1, maximum=10**6, opname=opname)
    if "tol" in kw:
        kw["tol"] = as_float(kw["tol"], "tol", minimum=0.0, opname=opname)
        kw["nloops"] = as_int(kw["nloops"], "nloops", minimum=0, maximum=10**6, opname=opname)
    if kw.get("max_nfev") is not None:
        kw["max_nfev"] = as_int(kw["max_nfev"], "max_nfev", minimum=1, maximum=10**9, opname=opname)
    kw["nsamples"] = as_int(kw["nsamples"], "nsamples", minimum=10, opname=opname)
    kw["chains"] = as_int(kw["chains"], "chains", minimum=1, maximum=1024, opname=opname)
    # samples kept by an MCMC run: chains × nsamples rows (refused for every method, as above)
    check_size(kw["nsamples"] * kw["chains"], f"nsamples={kw['nsamples']} × chains={kw['chains']}",
               opname=opname)
    if kw.get("seed") is not None:
        kw["seed"] = as_int(kw["seed"], "seed", minimum=0, opname=opname)
    if kw.get("burnin") is not None:
        kw["burnin"] = as_int(kw["burnin"], "burnin", minimum=0, opname=opname)
    kw["heat"] = as_float(kw["heat"], "heat", minimum=0.0, opname=opname)
    for name in ("search", "adaptive", "simplex"):
        kw[name] = as_bool(kw[name], name, opname=opname)
    kw["cov_update"] = as_int(kw["cov_update"], "cov_update", minimum=1, opname=opname)
    kw["adapt_epsilon"] = as_float(kw["adapt_epsilon"], "adapt_epsilon", minimum=0.0, opname=opname)
    kw["simplex_maxiter"] = as_int(kw["simplex_maxiter"], "simplex_maxiter", minimum=1, maximum=10**7,
                                   opname=opname)
    kw["proposal_scale"] = as_float(kw["proposal_scale"], "proposal_scale", minimum=0.0, low="exclusive",
                                    opname=opname)
    kw["spread"] = as_float(kw["spread"], "spread", minimum=1.0, low="exclusive", opname=opname)
    kw["sampler"] = one_of(kw["sampler"], "sampler", _SAMPLERS, opname=opname)
    if kw.get("walkers") is not None:
        kw["walkers"] = as_int(kw["walkers"], "walkers", minimum=2, maximum=10**5, opname=opname)
    if kw.get("workers") is not None:
        kw["workers"] = as_int(kw["workers"], "workers", minimum=1, maximum=1024, opname=opname)
    if kw.get("progress") is not None:
        kw["progress"] = as_bool(kw["progress"], "progress", opname=opname)


#: The data arguments of sysid and mcmc (and sysid's method): every other parameter is an option.
_NOT_OPTIONS = frozenset({"model", "experiments", "noise", "params", "x0", "method"})


def _options(arguments: dict[str, Any]) -> dict[str, Any]:
    """The options of a sysid or mcmc call, from its arguments (``locals()`` on entry), so that
    the operation's signature is the only list of them (mcmc has no tol, nloops or max_nfev)."""
    return {k: v for k, v in arguments.items() if k not in _NOT_OPTIONS}


@one_blas_thread
def _sysid_impl(method: str, model: Any, experiments: Any, noise: Any, params: Any, x0: Any,
                kw: dict[str, Any], opname: str = "sysid") -> Pest:
    if method not in _METHODS:
        raise ParameterError(f"method={method!r} must be one of {', '.join(_METHODS)}")
    _check_options(method, kw, opname)
    problem, names, x, lo, hi, summary = _setup(
        model, experiments, noise, params, x0, kw["f"], kw["bounds"], kw["likelihood"], kw["win"],
        kw["navs"], kw["noise_navs"], kw["noise_win"], kw["noise_olap"], kw["noise_order"],
        kw["kernel"])
    st = _steps_arg(kw["steps"], names)
    st = auto_steps(problem, x, lo, hi) if st is None else st
    summary["steps"] = st.tolist()
    summary["method"] = method
    prior = _prior_arg(kw["prior"], names, lo, hi)
    t0 = time.perf_counter()
    if method == "linear":
        if problem.likelihood != "whittle":
            raise ParameterError("method='linear' needs the Whittle likelihood (noise given)")
        theta, cov, info = _linear(problem, x, lo, hi, names, st, kw["tol"], kw["nloops"])
        summary.update(info)
        return _pest(model, names, theta, cov, problem, "linear", summary,
                     procinfo={"seconds": time.perf_counter() - t0})
    if method == "lsq":
        theta, cov, info = _lsq(problem, x, lo, hi, names, st, kw["max_nfev"])
        summary.update(info)
        return _pest(model, names, theta, cov, problem, "lsq", summary,
                     procinfo={"seconds": time.perf_counter() - t0})
    out = _mcmc_run(problem, names, x, lo, hi, st, nsamples=kw["nsamples"], chains=kw["chains"],
                    seed=kw["seed"], burnin=kw["burnin"], Tc=kw["Tc"], heat=kw["heat"],
                    jumps=kw["jumps"], search=kw["search"], adaptive=kw["adaptive"],
                    cov_update=kw["cov_update"], adapt_epsilon=kw["adapt_epsilon"],
                    simplex=kw["simplex"], simplex_maxiter=kw["simplex_maxiter"],
                    proposal_cov=kw["proposal_cov"], proposal_scale=kw["proposal_scale"],
                    spread=kw["spread"], prior=prior, sampler=kw["sampler"], walkers=kw["walkers"],
                    workers=kw["workers"], progress=kw["progress"])
    summary.update(out.pop("info"))
    procinfo = out.pop("procinfo")
    values = out.pop("values")
    cov = out.pop("cov")
    return _pest(model, names, values, cov, problem, "mcmc", summary, procinfo=procinfo, **out)


_MCMC_DOC = """    nsamples : int
        Samples per chain, burn-in included.
    chains : int
        Number of chains (run in parallel processes, see ``workers``).
    seed : int, optional
        Seed (drawn and recorded when None); chain k uses the k-th child of
        ``numpy.random.SeedSequence(seed)``.
    burnin : int, optional
        Leading samples left out (default Tc2 with annealing, else nsamples/5).
    Tc : (Tc1, Tc2) or (Tc1, Tc2, Tc3), optional
        Annealing: heat factor β = 10^(−heat(1 − Tc1/Tc2)) up to sample Tc1,
        cooling to 1 at Tc2 (LTPDA's schedule); Tc3 ends the adaptive phase.
    heat : float
        ξ of the annealing schedule.
    jumps : 4 floats
        Search-phase proposal scales (LTPDA's 'jumps'; used with ``search``).
    search : bool
        LTPDA's search phase (larger jumps up to Tc1, 2Σ up to Tc2).
    adaptive : bool
        Re-estimate the proposal from the last ``cov_update`` samples between
        Tc1 + cov_update and Tc3 (or Tc2): Σ = 2.38²/p · cov + ε I.
    cov_update : int
        Samples between adaptive updates.
    adapt_epsilon : float
        ε of the adaptive proposal.
    simplex : bool
        Start from a Nelder–Mead maximum of the posterior.
    simplex_maxiter : int
        Iterations of the Nelder–Mead start.
    proposal_cov : array, optional
        Proposal covariance Σ (default F⁻¹ at the start point).
    proposal_scale : float
        Factor on Σ.
    spread : float
        Chains other than the first start at x0 + spread·N(0, Σ).
    prior : dict, optional
        ``{name: ("normal", mean, sigma) | ("uniform", low, high) |
        ("lognormal", mu, sigma)}``; flat within the bounds otherwise.
    sampler : {"mh", "emcee"}
        LTPDA's Metropolis–Hastings, or emcee's affine-invariant ensemble
        (``walkers`` walkers are the chains; annealing options do not apply).
    walkers : int, optional
        Walkers of emcee (default max(2p + 2, chains)).
    workers : int, optional
        Processes for the chains (default min(chains, CPUs); 1: in this process).
        The results do not depend on it.
    progress : bool, optional
        Show a progress bar (default: when stderr is a terminal); display only."""


def _sysid(model: Any, experiments: Any, noise: Any, params: Any, x0: Any, *, f: Any = None,
          method: str = "linear", bounds: Any = None, likelihood: str = "whittle", win: Any = None,
          navs: int = 4, noise_navs: int = 10, noise_win: Any = "BH92", noise_olap: Any = None,
          noise_order: int = 0, steps: Any = None, kernel: str = "auto", tol: float = 1e-6,
          nloops: int = 20,
          max_nfev: int | None = None, nsamples: int = 10000, chains: int = 4, seed: int | None = None,
          burnin: int | None = None, Tc: Any = None, heat: float = 1.0,
          jumps: Any = (1.0, 10.0, 100.0, 1000.0), search: bool = False, adaptive: bool = False,
          cov_update: int = 1000, adapt_epsilon: float = 0.0, simplex: bool = False,
          simplex_maxiter: int = 1000, proposal_cov: Any = None, proposal_scale: float = 1.0,
          spread: float = 2.0, prior: Any = None, sampler: str = "mh", walkers: int | None = None,
          workers: int | None = None, progress: bool | None = None) -> Pest:
    return _sysid_impl(method, model, experiments, noise, params, x0, _options(locals()))


_sysid.__doc__ = (
    """Estimate model parameters from system-identification experiments.

    ``method="linear"`` linearises the whitened residuals around the current
    values and solves the linear problem by SVD, iterating until every step
    is below ``tol`` standard deviations squared (LTPDA ``linfitsvd``, here in
    the frequency domain); ``"lsq"`` minimises −log L (``least_squares`` on
    the whitened residuals; Nelder–Mead for the marginal likelihood);
    ``"mcmc"`` samples the posterior (see :func:`mcmc`).  The covariance of
    linear/lsq is the inverse Fisher matrix at the estimate.

    Parameters
    ----------
""" + _COMMON_DOC + """
    method : {"linear", "lsq", "mcmc"}
        The estimator.
    tol : float
        Convergence of ``linear``: max (Δθ/σ)².
    nloops : int
        Iterations of ``linear`` at most.
    max_nfev : int, optional
        Likelihood evaluations of ``lsq`` at most.
""" + _MCMC_DOC + """

    Returns
    -------
    Pest
        Estimates, covariance, χ²/dof (Whittle), the model (``to_model()``
        sets the estimates) and, for MCMC, the chains and diagnostics.

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> m = lt.ssm_model("HARMONIC_OSC_1D", K=0.1, VBETA=0.1).discretize(0.1)
    >>> inj = lt.TimeSeries.sine(fs=10, nsecs=300, f=0.2, amplitude=1.0, yunits="N")
    >>> sim = m.simulate({"COMMAND.Force": inj}, noise={"NOISE.readout": 0.01}, seed=1)
    >>> exp = {"inputs": {"COMMAND.Force": inj}, "outputs": sim}
    >>> p = lt.sysid(m, exp, {"HARMONIC_OSC_1D.position": 2 * 0.01 / 10}, ["K", "VBETA"],
    ...              [0.12, 0.08], f=(0.01, 1.0))
    >>> bool(np.all(np.abs(p.values - [0.1, 0.1]) < 4 * p.std))
    True
    """)



def _mcmc_op(model: Any, experiments: Any, noise: Any, params: Any, x0: Any, *, f: Any = None,
         bounds: Any = None, likelihood: str = "whittle", win: Any = None, navs: int = 4,
         noise_navs: int = 10, noise_win: Any = "BH92", noise_olap: Any = None, noise_order: int = 0,
         steps: Any = None, kernel: str = "auto", nsamples: int = 10000, chains: int = 4,
         seed: int | None = None,
         burnin: int | None = None, Tc: Any = None, heat: float = 1.0,
         jumps: Any = (1.0, 10.0, 100.0, 1000.0), search: bool = False, adaptive: bool = False,
         cov_update: int = 1000, adapt_epsilon: float = 0.0, simplex: bool = False,
         simplex_maxiter: int = 1000, proposal_cov: Any = None, proposal_scale: float = 1.0,
         spread: float = 2.0, prior: Any = None, sampler: str = "mh", walkers: int | None = None,
         workers: int | None = None, progress: bool | None = None) -> Pest:
    return _sysid_impl("mcmc", model, experiments, noise, params, x0, _options(locals()), opname="mcmc")



_mcmc_op.__doc__ = (
    """Sample the posterior of the parameters with Metropolis–Hastings (LTPDA ``mcmc``).

    Gaussian proposals centred on the current point with covariance Σ = F⁻¹
    (the Cramér–Rao bound at the start point, or ``proposal_cov``);
    acceptance with probability min(1, exp(β·Δlog posterior)), β the
    annealing heat factor; proposals outside the bounds or where the model
    is unstable are rejected.  Several chains run in parallel processes;
    the estimates are the mean and covariance of the samples after burn-in,
    with the Gelman–Rubin R̂ (``pest.rhat``) and the effective sample size
    (``pest.ess``).  The chain runner
    :func:`pyltpda.fitting._mcmc.run_chain` is a plain picklable function of
    ``(seed, settings)``.

    Parameters
    ----------
""" + _COMMON_DOC + """
""" + _MCMC_DOC + """

    Returns
    -------
    Pest
        Posterior mean and covariance, ``chains`` (chains × samples ×
        parameters), ``loglik``, ``logpost``, ``acceptance``, ``rhat``, ``ess``.

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> m = lt.ssm_model("HARMONIC_OSC_1D", K=0.1, VBETA=0.1).discretize(0.1)
    >>> inj = lt.TimeSeries.sine(fs=10, nsecs=300, f=0.2, amplitude=1.0, yunits="N")
    >>> sim = m.simulate({"COMMAND.Force": inj}, noise={"NOISE.readout": 0.01}, seed=1)
    >>> exp = {"inputs": {"COMMAND.Force": inj}, "outputs": sim}
    >>> p = lt.mcmc(m, exp, {"HARMONIC_OSC_1D.position": 2 * 0.01 / 10}, ["K", "VBETA"],
    ...             [0.1, 0.1], f=(0.01, 1.0), nsamples=1000, chains=2, seed=3, workers=1)
    >>> p.chains.shape, bool(np.all(p.rhat < 1.2))
    ((2, 1000, 2), True)
    """)


for _f, _n in ((_crb, "crb"), (_sysid, "sysid"), (_mcmc_op, "mcmc")):
    _f.__name__ = _f.__qualname__ = _n

crb = operation("crb", category="fitting", script="function:lt.crb")(_crb)
sysid = operation("sysid", category="fitting", script="function:lt.sysid", random=True)(_sysid)
mcmc = operation("mcmc", category="fitting", script="function:lt.mcmc", random=True)(_mcmc_op)
del _crb, _sysid, _mcmc_op, _f, _n  # one public name each (docstring examples run once)
