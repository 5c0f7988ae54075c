"""State-space benchmarks (issue 6), ratios against baselines measured in the same run.

1. Simulate a random stable 20-state discrete model (3 inputs, 3 outputs) over 10⁶ samples:
   pyltpda's ``SSM.simulate`` (compiled kernel) vs a plain numpy loop; goal ≥ 20× faster,
   agreeing to 1e-9 relative.  python-control's ``forced_response`` is timed once for context.
2. Assemble a chain of 200 two-state blocks: ``lt.assemble`` vs python-control's
   ``interconnect``; goal ≥ 10× faster, and linear growth with the number of blocks
   (log-log slope of t(N) over N = 100 … 800 ≤ 1.2).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

from _util import interleaved, median_time, report

import pyltpda as lt
from pyltpda.ssm._simkernel import simulate_loop


def random_stable(n: int, m: int, p: int, seed: int = 1):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    A *= 0.95 / np.max(np.abs(np.linalg.eigvals(A)))
    return A, rng.standard_normal((n, m)), rng.standard_normal((p, n)), rng.standard_normal((p, m))


def bench_simulate() -> None:
    n, m, p, N = 20, 3, 3, 10**6
    fs = 10.0
    A, B, C, D = random_stable(n, m, p)
    model = lt.SSM(A, B, C, D, timestep=1 / fs)
    rng = np.random.default_rng(2)
    U = rng.standard_normal((N, m))
    inputs = {f"INPUT.u{i + 1}": lt.TimeSeries(U[:, i], fs=fs) for i in range(m)}
    x0 = np.zeros(n)

    def ours():
        return model.simulate(inputs)

    def loop():
        return simulate_loop(A, B, C, D, U, x0)

    times = interleaved({"pyltpda": ours, "numpy loop": loop}, repeat=3, warmup=1)
    out = ours()
    Y = np.column_stack([out[f"OUTPUT.y{i + 1}"].y for i in range(p)])
    Yr, _ = loop()
    rel = float(np.max(np.abs(Y - Yr)) / np.max(np.abs(Yr)))
    detail = (f"pyltpda {times['pyltpda']:.3f} s, numpy loop {times['numpy loop']:.3f} s, "
              f"max rel diff {rel:.2e} (goal <= 1e-9)")
    try:
        import control

        sys_c = control.ss(A, B, C, D, 1 / fs)
        t = time.perf_counter()
        control.forced_response(sys_c, T=np.arange(N) / fs, U=U.T)
        detail += f", control.forced_response {time.perf_counter() - t:.2f} s (one run)"
    except ImportError:  # pragma: no cover
        pass
    report("ssm_simulate_speedup_vs_numpy_loop", times["numpy loop"] / times["pyltpda"], ">= 20",
           detail)
    if rel > 1e-9:
        print(f"  WARNING: simulate disagrees with the numpy loop: {rel:.2e}", flush=True)


def chain_models(nblocks: int) -> list:
    models = []
    for k in range(nblocks):
        w2 = 1.0 + 0.01 * k
        models.append(lt.SSM(A=[[0.0, 1.0], [-w2, -0.2]], B=[[0.0], [1.0]], C=[[1.0, 0.0]],
                             inputs=[lt.Block(f"S{k}", [("u", "m")])],
                             states=[lt.Block(f"X{k}", [("p", "m"), ("v", "m s^-1")])],
                             outputs=[lt.Block(f"S{k + 1}", [("u", "m")])], name=f"b{k}"))
    return models


def bench_assemble() -> None:
    import control

    ours_t = {}
    for nb in (100, 200, 400, 800):
        models = chain_models(nb)
        ours_t[nb] = median_time(lambda models=models: lt.assemble(*models), repeat=9, warmup=2)
    models = chain_models(200)
    systems = [control.ss(mm.A, mm.B, mm.C, mm.D, inputs=f"s{k}", outputs=f"s{k + 1}")
               for k, mm in enumerate(models)]
    t_control = median_time(lambda: control.interconnect(systems, inplist="s0", outlist="s200"),
                            repeat=3, warmup=1)
    # the two agree on the end-to-end response
    ours = lt.assemble(*models)
    f = np.array([0.05, 0.1])
    h = ours.bode("S0.u", "S200.u", f=f)["S0.u->S200.u"].y
    ref = control.interconnect(systems, inplist="s0", outlist="s200")
    h_ref = np.squeeze(ref(2j * np.pi * f))
    rel = float(np.max(np.abs(h - h_ref) / np.abs(h_ref)))
    report("ssm_assemble_200_speedup_vs_control_interconnect", t_control / ours_t[200], ">= 10",
           f"pyltpda {ours_t[200] * 1e3:.1f} ms, control.interconnect {t_control:.3f} s, "
           f"response rel diff {rel:.1e}")
    ns = np.array(sorted(ours_t), dtype=float)
    exponent = float(np.polyfit(np.log(ns), np.log([ours_t[int(k)] for k in ns]), 1)[0])
    report("ssm_assemble_growth_exponent", exponent, "<= 1.2",
           "log-log slope of t(N); " + ", ".join(f"N={k}: {v * 1e3:.1f} ms" for k, v in ours_t.items()))


if __name__ == "__main__":
    bench_simulate()
    bench_assemble()
