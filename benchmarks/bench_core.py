"""Core benchmarks (issue 2), ratios against baselines measured in the same run.

- elementwise operation on a 1e7-sample series vs the bare numpy operation (goal <= 1.1)
- to_script and rebuild per step: 1e4-step chain vs 1e3-step chain (goal <= 1.5)
- save+load of a 1e8-sample series vs numpy.save+numpy.load (goal <= 2), peak memory / data size (goal < 2.5)
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _util import interleaved, report

import pyltpda as lt


def elementwise() -> None:
    y = np.abs(np.random.default_rng(0).standard_normal(10**7))
    ts = lt.TimeSeries(y, fs=10.0, yunits="m")
    t = interleaved({"numpy": lambda: y * 2.0, "pyltpda": lambda: ts * 2.0}, repeat=15, warmup=2)
    report("elementwise_mul_1e7 (pyltpda/numpy)", t["pyltpda"] / t["numpy"], "<= 1.1",
           f"numpy {t['numpy'] * 1e3:.1f} ms")
    t = interleaved({"numpy": lambda: np.sqrt(y), "pyltpda": lambda: ts.sqrt()}, repeat=15, warmup=2)
    report("elementwise_sqrt_1e7 (pyltpda/numpy)", t["pyltpda"] / t["numpy"], "<= 1.1",
           f"numpy {t['numpy'] * 1e3:.1f} ms")


def _chain(n: int) -> lt.TimeSeries:
    a = lt.TimeSeries.zeros(fs=1.0, nsecs=16)
    for i in range(n):
        a = a + float(i % 7) if i % 2 else a * 1.0000001
    return a


def chains() -> None:
    small, large = _chain(1000), _chain(10000)
    per = {}
    for name, obj, n in (("1e3", small, 1000), ("1e4", large, 10000)):
        t = interleaved({"script": lambda o=obj: o.history.to_script(),
                         "rebuild": lambda o=obj: lt.rebuild(o, progress=False)}, repeat=5, warmup=1)
        per[name] = {k: v / n for k, v in t.items()}
    for what in ("script", "rebuild"):
        report(f"{what}_per_step 1e4/1e3", per["1e4"][what] / per["1e3"][what], "<= 1.5",
               f"{per['1e3'][what] * 1e6:.1f} us/step at 1e3")


_CHILD = r"""
import sys, time, resource, numpy as np
import pyltpda as lt
mode, path, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
y = np.random.default_rng(1).standard_normal(n)
if mode == "numpy":
    t = time.perf_counter(); np.save(path, y); del y; z = np.load(path); dt = time.perf_counter() - t
else:
    y.flags.writeable = False  # handed over without a copy: we measure save+load, not construction
    ts = lt.TimeSeries(y, fs=10.0, yunits="m"); del y
    t = time.perf_counter(); ts.save(path); del ts; z = lt.load(path); dt = time.perf_counter() - t
print(dt, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024)
"""


def save_load() -> None:
    n = 10**8
    nbytes = 8 * n
    with tempfile.TemporaryDirectory(dir=os.environ.get("PYLTPDA_BENCH_TMP")) as d:
        times: dict[str, list[float]] = {"numpy": [], "pyltpda": []}
        peaks: dict[str, list[float]] = {"numpy": [], "pyltpda": []}
        for _ in range(3):
            for mode in ("numpy", "pyltpda"):
                path = str(Path(d) / f"x_{mode}.{'npy' if mode == 'numpy' else 'lt'}")
                out = subprocess.run([sys.executable, "-c", _CHILD, mode, path, str(n)], check=True,
                                     capture_output=True, text=True).stdout.split()
                times[mode].append(float(out[0]))
                peaks[mode].append(float(out[1]))
                os.unlink(path)
        tn, tp = np.median(times["numpy"]), np.median(times["pyltpda"])
        report("save+load_1e8 (pyltpda/numpy)", tp / tn, "<= 2", f"numpy {tn:.2f} s, pyltpda {tp:.2f} s")
        report("save+load_1e8 peak memory / data size", np.median(peaks["pyltpda"]) / nbytes, "< 2.5",
               f"numpy's own peak {np.median(peaks['numpy']) / nbytes:.2f}x")


def main() -> None:
    t = time.perf_counter()
    elementwise()
    chains()
    save_load()
    print(f"(bench_core took {time.perf_counter() - t:.0f} s; max RSS "
          f"{resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB)")


if __name__ == "__main__":
    main()
