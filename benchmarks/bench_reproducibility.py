"""What the reproducibility guarantee costs: the compiled kernels with the stable fast-math
flags (``reassoc`` + ``contract``, pyltpda._numba) against the same kernels compiled as they were
before, with ``nsz`` as well (which made cold- and warm-cache processes disagree), in one run.

* LPSD, 1000 bins of 2²⁰ samples (fs = 10 Hz, kdes = 100), one thread (CPU time, so that the
  other processes on a shared machine weigh less): goal ratio ≤ 1.05 ("must not get slower").
* State-space simulation kernels (modal, dense), 10⁶ samples: goal ratio ≤ 1.05.

The previous kernels are the current source with the old flag set substituted, compiled into a
throw-away module (no disk cache), so both are measured on this machine in this run.
"""

from __future__ import annotations

import importlib.util
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np
from _util import report

import pyltpda

ROOT = Path(pyltpda.__file__).parent


def _variant(relpath: str, old_flags: str, name: str):
    src = (ROOT / relpath).read_text()
    marker = "_FAST = set(FASTMATH)"
    assert marker in src, relpath
    src = src.replace(marker, f"_FAST = {old_flags}  #", 1).replace("cache=True", "cache=False")
    folder = Path(tempfile.mkdtemp())
    path = folder / f"{name}.py"
    path.write_text(src)
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


def _cpu_times(funcs, repeat=7):
    for f in funcs.values():
        f()
    samples = {k: [] for k in funcs}
    for i in range(repeat):
        order = list(funcs.items()) if i % 2 else list(funcs.items())[::-1]
        for k, f in order:
            t = time.process_time()
            f()
            samples[k].append(time.process_time() - t)
    return {k: statistics.median(v) for k, v in samples.items()}


def bench_lpsd() -> None:
    from pyltpda.spectral import _lpsd as new
    from pyltpda.spectral.windows import Window

    old = _variant("spectral/_lpsd.py", '{"nsz", "contract", "reassoc"}', "_lpsd_previous_flags")
    x = np.random.default_rng(1).standard_normal(2**20)
    w = Window("BH92", 8)
    plan = new.plan_paper(x.size, 10.0, kdes=100, jdes=1000, kmin=2, lmin=0, olap=w.rov)
    args = {"kind": w.kind, "coeffs": w.coefficients, "alpha": 0.0, "order": 0}
    t = _cpu_times({"stable": lambda: new.lpsd_sums(x, None, plan, **args),
                    "previous": lambda: old.lpsd_sums(x, None, plan, **args)})
    report("lpsd_kernel_stable_flags_vs_previous", t["stable"] / t["previous"], "<= 1.05",
           f"CPU time, 1 thread: stable {t['stable']:.2f} s, previous {t['previous']:.2f} s")


def bench_simulation() -> None:
    from pyltpda.ssm import _simkernel as new

    old = _variant("ssm/_simkernel.py", '{"nsz", "arcp", "contract", "reassoc"}', "_sim_previous_flags")
    rng = np.random.default_rng(2)
    n, N = 8, 10**6
    A = np.diag(rng.uniform(0.5, 0.99, n)) + 0.01 * rng.standard_normal((n, n))
    B, C, D = rng.standard_normal((n, 1)), rng.standard_normal((1, n)), np.zeros((1, 1))
    U = rng.standard_normal((N, 1))
    for method in ("modal", "dense"):
        def run(mod, method=method):
            return mod.simulate_arrays(A, B, C, D, U, np.zeros(n), np.zeros(0, dtype=np.int64), method=method)

        t = _cpu_times({"stable": lambda: run(new), "previous": lambda: run(old)}, repeat=5)
        report(f"simulate_{method}_stable_flags_vs_previous", t["stable"] / t["previous"], "<= 1.05",
               f"CPU time: stable {t['stable']:.2f} s, previous {t['previous']:.2f} s")


if __name__ == "__main__":
    bench_lpsd()
    bench_simulation()
