"""Fitting benchmarks, ratios against baselines measured in the same run.

1. One log-likelihood evaluation of the 2×2 closed-loop state-space model with 20 states
   (``pyltpda.fitting._testmodels.closed_loop``) at 2000 frequencies — model re-evaluation from
   its recipe, stability check, Hessenberg reduction, the compiled kernel and the whitened
   residuals — against evaluating the same responses with python-control's
   ``frequency_response``; goal ≥ 20× faster.  The responses agree to rounding.
2. MCMC of 10⁴ samples on reference case 4 (LTPDA's harmonic-oscillator example); goal under
   30 s, printed with the time per likelihood evaluation.
3. For context: ``SSM.bode``'s kernel against the previous batched dense solve.
"""

from __future__ import annotations

import os

# Single-threaded BLAS for every measurement (pyltpda and the baseline alike): on the shared,
# loaded 2-core machine OpenBLAS threads on the small matrices of a likelihood evaluation
# (20 × 20) and on python-control's per-frequency solves spin for cores that are busy and
# cost 3-100x, whichever side happens to call them.  Set before numpy is imported.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

from _util import report

import pyltpda as lt
from pyltpda.fitting._setup import build_problem
from pyltpda.fitting._testmodels import CLOSED_LOOP_TRUTH, closed_loop
from pyltpda.ssm import _freqresp, _linalg

FS = 10.0


def interleaved(funcs, *, repeat=7, warmup=1, inner=5):
    """Median CPU time per call (``time.process_time``) of functions run interleaved.

    CPU time rather than wall time: the machine is shared, and a few-millisecond call is
    otherwise timed with whatever else ran in its time slice.  Both sides are single-threaded.
    """
    import statistics

    for f in funcs.values():
        for _ in range(warmup):
            f()
    samples = {k: [] for k in funcs}
    for _ in range(repeat):
        for k, f in funcs.items():
            t = time.process_time()
            for _ in range(inner):
                f()
            samples[k].append((time.process_time() - t) / inner)
    return {k: statistics.median(v) for k, v in samples.items()}


def bench_loglik() -> None:
    import control

    m = closed_loop()
    names = list(CLOSED_LOOP_TRUTH)
    theta = np.array([CLOSED_LOOP_TRUTH[n] for n in names])
    N = 40000                                   # 4000 s: 2000 bins up to 0.5 Hz
    rng = np.random.default_rng(1)
    ins = {p: lt.TimeSeries(rng.normal(0, 1e-2, N), fs=FS, yunits="m") for p in ("GUIDANCE.x1", "GUIDANCE.x2")}
    outs = ["HARMONIC_OSC_1D.position", "SMD.OBS"]
    sim = m.simulate(ins, noise={"NOISE.readout": 1e-6, "DIST_SMD.S": 1e-6}, outputs=outs, seed=2)
    exp = {"inputs": ins, "outputs": dict(sim)}
    noise = {outs[0]: 1e-6, outs[1]: 2e-6}
    problem, summary = build_problem(m, exp, noise, names, theta, f=(1e-4, 0.5))
    nf = summary["experiments"][0]["nfreq"]
    f = np.arange(1, nf + 1) * FS / N
    A, B, C, D = m.matrices(**CLOSED_LOOP_TRUTH)
    iin = [m.input_names.index(p) for p in ins]
    iout = [m.output_names.index(o) for o in outs]
    Bs, Cs, Ds = B[:, iin], C[iout], D[np.ix_(iout, iin)]
    ctl = control.ss(A, Bs, Cs, Ds, 1 / FS)
    omega = 2 * np.pi * f

    def ours():
        return problem.loglik(theta)

    def theirs():
        return ctl.frequency_response(omega)

    times = interleaved({"pyltpda": ours, "control": theirs}, repeat=9, warmup=2, inner=3)
    H = _freqresp.freqresp(A, Bs, Cs, Ds, f, 1 / FS)
    Hc = np.moveaxis(theirs().frdata, 2, 0)
    rel = float(np.max(np.abs(H - Hc)) / np.max(np.abs(Hc)))
    report("loglik_closed_loop_20_states_2000_freqs_vs_control", times["control"] / times["pyltpda"],
           ">= 20", f"{nf} frequencies, {m.nstates} states; pyltpda {times['pyltpda'] * 1e3:.2f} ms per "
           f"log-likelihood, control {times['control'] * 1e3:.1f} ms per response; max rel diff {rel:.1e}")


def bench_mcmc() -> None:
    m = lt.ssm_model("HARMONIC_OSC_1D", K=0.1, VBETA=0.1).discretize(1 / FS)
    inj = lt.TimeSeries.sine(fs=FS, nsecs=400, f=0.2, amplitude=1.0, yunits="N")
    sim = m.simulate({"COMMAND.Force": inj}, noise={"NOISE.readout": 0.01}, seed=4)
    out = "HARMONIC_OSC_1D.position"
    exp = {"inputs": {"COMMAND.Force": lt.split(inj, times=[100, 400])[0]},
           "outputs": {out: lt.split(sim[out], times=[100, 400])[0]}}
    t = time.perf_counter()
    c = time.process_time()
    p = lt.mcmc(m, exp, {out: 2 * 0.01 / FS}, ["K", "VBETA"], [0.1, 0.1], f=(0.01, 1.0),
                nsamples=10000, chains=1, seed=1, workers=1)
    elapsed = time.perf_counter() - t
    cpu = time.process_time() - c
    n = p.procinfo["evaluations"]
    report("mcmc_case4_1e4_samples_seconds", elapsed, "<= 30",
           f"wall {elapsed:.1f} s, CPU {cpu:.1f} s; {p.procinfo['seconds_per_evaluation'] * 1e3:.3f} ms "
           f"(wall) / {cpu / n * 1e3:.3f} ms (CPU) per likelihood evaluation ({n} evaluations, "
           f"CRB proposal and step search included), acceptance {p.acceptance[0]:.2f}")


def bench_bode_kernel() -> None:
    m = closed_loop()
    f = np.linspace(1e-4, 5.0, 2000)
    A, B, C, D = m.A, m.B, m.C, m.D

    def new():
        return _freqresp.freqresp(A, B, C, D, f, m.timestep)

    def old():
        return _linalg.freqresp(A, B, C, D, f, m.timestep)

    times = interleaved({"new": new, "old": old}, repeat=5, warmup=1)
    report("bode_kernel_vs_batched_dense_solve", times["old"] / times["new"], "> 1 (context)",
           f"{m.nstates} states, {B.shape[1]} inputs, {C.shape[0]} outputs, 2000 frequencies")


if __name__ == "__main__":
    bench_loglik()
    bench_mcmc()
    bench_bode_kernel()
