"""LISA Pathfinder model benchmarks, ratios against baselines measured in the same run.

1. Simulate 10⁷ samples (10⁶ s at 10 Hz) of the assembled 1-D LPF model with all seven noise
   inputs, returning the four outputs a system-identification run keeps: ``SSM.simulate`` vs a
   plain numpy state-space loop on the same matrices and the same noise, timed on 10⁵ samples and
   scaled by 100; goal ≥ 20× faster.
2. ``set_parameters`` (the five parameters a fit changes) + ``bode`` at 2000 frequencies for the
   exercise's 2 × 2 injection → readout paths on the continuous LTP model, vs re-assembling the
   model from its blocks (``ssm_model`` per block + ``assemble``) + the same ``bode``; goal ≥ 20×.
"""

from __future__ import annotations

import os

# Single-threaded BLAS for every measurement (pyltpda and the baseline alike): on the shared,
# loaded 2-core machine OpenBLAS threads on the small matrices of the LPF model (19-30
# states) — in the simulation and in the numpy loop — spin for cores that are busy and
# cost 3-100x, whichever side happens to call them.  Set before numpy is imported.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

from _util import interleaved, median_cpu_time, median_time, report

import pyltpda as lt
from pyltpda.lpf.blocks import LTP_BLOCKS
from pyltpda.ssm._simkernel import simulate_loop
from pyltpda.ssm.builtin import get_model_spec

OUTS = ["DELAY_IFO.x1", "DELAY_IFO.x12", "DFACS.sc_x", "DFACS.tm2_x"]
NOISE = ["DIST_IFO_READOUT_NOISE", "DIST_TM_NOISE", "DIST_FEEPS_NOISE", "DIST_CAPACT_NOISE"]
FIT = {"FEEPS_XX": 0.82, "CAPACT_TM2_XX": 1.08, "IFO_X12X1": 4e-4, "EOM_TM1_STIFF_XX": 1.3e-6,
       "EOM_TM2_STIFF_XX": 1.9e-6}


def bench_simulate() -> None:
    m = lt.ssm_model("LPF")
    noise = dict.fromkeys(NOISE, 1.0)
    n_ours, n_loop = 10**7, 10**5
    cols = [i for i, name in enumerate(m.input_names) if "_NOISE." in name]
    rows = [m.output_names.index(o) for o in OUTS]
    A, B, C, D = m.A, m.B[:, cols], m.C[rows], m.D[np.ix_(rows, cols)]

    def ours():
        return m.simulate(noise=noise, nsamples=n_ours, outputs=OUTS, seed=1)

    def loop():
        U = np.random.default_rng(1).standard_normal((n_loop, len(cols)))
        return simulate_loop(A, B, C, D, U, np.zeros(m.nstates))

    # CPU time: both sides are single-threaded (BLAS limited above, numba kernels serial), and on
    # the shared machine wall time of one 10^7 run also counts the other users' time slices
    m.simulate(noise=noise, nsamples=1000, outputs=OUTS, seed=1)  # warm-up: loads the kernels
    t_ours = median_cpu_time(ours, repeat=1, warmup=0)
    t_loop = median_cpu_time(loop, repeat=3, warmup=1) * (n_ours / n_loop)
    # the two agree on the same noise (first 10^5 samples)
    short = m.simulate(noise=noise, nsamples=n_loop, outputs=OUTS, seed=1)
    U = np.random.default_rng(1).standard_normal((n_loop, len(cols)))
    Yr, _ = simulate_loop(A, B, C, D, U, np.zeros(m.nstates))
    Y = np.column_stack([short[o].y for o in OUTS])
    rel = float(np.max(np.abs(Y - Yr).max(axis=0) / np.abs(Yr).max(axis=0)))
    report("lpf_simulate_1e7_speedup_vs_numpy_loop", t_loop / t_ours, ">= 20",
           f"{m.nstates} states, {len(cols)} noise inputs; pyltpda {t_ours:.2f} s CPU for 1e7 samples, "
           f"numpy loop {t_loop:.1f} s CPU (1e5 samples x 100); max rel diff {rel:.1e}")


def bench_set_parameters_bode() -> None:
    m = lt.ssm_model("LTP", continuous=True)
    f = np.logspace(-4, 0, 2000)
    ins, outs = ["GUIDANCE.ifo_x1", "GUIDANCE.ifo_x12"], ["DELAY_IFO.x1", "DELAY_IFO.x12"]

    step = iter(range(10**9))

    def values() -> dict[str, float]:
        # a fit never asks twice for the same point: every call moves all five parameters
        k = next(step)
        return {name: v * (1 + 1e-6 * k) for name, v in FIT.items()}

    def ours():
        return m.set_parameters(**values()).bode(ins, outs, f=f)

    def reassemble():
        vals = values()
        blocks = []
        for b in LTP_BLOCKS:
            params = get_model_spec(b).parameters
            blocks.append(lt.ssm_model(b, continuous=True, **{k: v for k, v in vals.items() if k in params}))
        return lt.assemble(*blocks).bode(ins, outs, f=f)

    a = m.set_parameters(**FIT).bode(ins, outs, f=f)
    blocks = [lt.ssm_model(b, continuous=True, **{k: v for k, v in FIT.items()
                                                  if k in get_model_spec(b).parameters})
              for b in LTP_BLOCKS]
    b = lt.assemble(*blocks).bode(ins, outs, f=f)
    rel = max(float(np.max(np.abs(a[k].y - b[k].y) / np.abs(b[k].y))) for k in a)
    times = interleaved({"ours": ours, "reassemble": reassemble}, repeat=7, warmup=1)
    t_set = median_time(lambda: m.set_parameters(**values()), repeat=7, warmup=1)
    report("lpf_set_parameters_bode_speedup_vs_reassembly", times["reassemble"] / times["ours"],
           ">= 20", f"set_parameters + bode {times['ours'] * 1e3:.1f} ms, re-assembly + bode "
           f"{times['reassemble'] * 1e3:.1f} ms (set_parameters alone {t_set * 1e3:.1f} ms), "
           f"2000 frequencies, rel diff {rel:.1e}")


if __name__ == "__main__":
    bench_simulate()
    bench_set_parameters_bode()
