"""Spectral benchmarks (issue 4): ratios against scipy.signal.welch measured in the same run.

Goals:
* ``psd`` on 2²³ samples within 1.2× of ``scipy.signal.welch`` with equivalent settings
  (same BH92 window, segment length, overlap and mean removal);
* ``lpsd`` with 1000 bins on 2²⁰ samples (fs = 10 Hz, kdes = 100) at most 30× a
  ``scipy.signal.welch`` PSD of the same series (BH92, 2¹⁶-sample segments, ROV overlap);
* ``lpsd`` peak memory below 3× the data size (child process, peak RSS reset before the call);
* ``lcpsd`` at most 2× ``lpsd``.

The GPL ``lpsd`` package is not imported (pyltpda must not depend on it).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import scipy.signal as ss

sys.path.insert(0, str(Path(__file__).parent))
from _util import interleaved, report

import pyltpda as lt
from pyltpda.spectral import Window

FS = 10.0


def bench_psd() -> None:
    n, nfft = 2**23, 2**16
    rng = np.random.default_rng(1)
    ts = lt.TimeSeries(rng.standard_normal(n), fs=FS, yunits="m")
    w = Window("BH92", nfft)
    nov = round(w.rov / 100 * nfft)
    ours = ts.psd(nfft=nfft)
    assert ours.procinfo["noverlap"] == nov
    _, ref = ss.welch(ts.y, fs=FS, window=w.values, nperseg=nfft, noverlap=nov, detrend="constant")
    assert np.allclose(ours.y, ref, rtol=1e-12, atol=1e-12 * ref.max())
    t = interleaved({
        "pyltpda": lambda: ts.psd(nfft=nfft),
        "scipy": lambda: ss.welch(ts.y, fs=FS, window=w.values, nperseg=nfft, noverlap=nov,
                                  detrend="constant"),
    }, repeat=5)
    report("psd_2^23_vs_scipy_welch", t["pyltpda"] / t["scipy"], "<= 1.2",
           f"pyltpda {t['pyltpda'] * 1e3:.0f} ms, scipy {t['scipy'] * 1e3:.0f} ms, nfft 2^16, BH92")


def bench_lpsd() -> None:
    n = 2**20
    rng = np.random.default_rng(2)
    a = lt.TimeSeries(rng.standard_normal(n), fs=FS, yunits="m")
    b = lt.TimeSeries(rng.standard_normal(n), fs=FS, yunits="V")
    w = Window("BH92", 2**16)
    nov = round(w.rov / 100 * 2**16)
    a.lpsd(jdes=50, progress=False)  # load the compiled kernel
    a.lcpsd(b, jdes=50, progress=False)
    t = interleaved({
        "lpsd": lambda: a.lpsd(jdes=1000, kdes=100, progress=False),
        "lcpsd": lambda: a.lcpsd(b, jdes=1000, kdes=100, progress=False),
        "welch": lambda: ss.welch(a.y, fs=FS, window=w.values, nperseg=2**16, noverlap=nov),
    }, repeat=3)
    report("lpsd_1000bins_2^20_vs_scipy_welch", t["lpsd"] / t["welch"], "<= 30",
           f"lpsd {t['lpsd']:.2f} s, welch {t['welch'] * 1e3:.0f} ms")
    report("lcpsd_vs_lpsd", t["lcpsd"] / t["lpsd"], "<= 2",
           f"lcpsd {t['lcpsd']:.2f} s, lpsd {t['lpsd']:.2f} s")


def _numpy_lpsd(x: np.ndarray, plan, w_coeffs) -> np.ndarray:
    """The same estimate with vectorised numpy (strided segments times the window-phasor vector)."""
    out = np.empty(len(plan))
    for j in range(len(plan)):
        L, K, D, m = int(plan.L[j]), int(plan.K[j]), int(plan.shift[j]), plan.m[j]
        n = np.arange(L)
        w = sum(c * np.cos(k * 2 * np.pi * n / L) for k, c in enumerate(w_coeffs))
        c = w * np.exp(-2j * np.pi * m * n / L)
        segs = np.lib.stride_tricks.sliding_window_view(x, L)[::D][:K]
        y = segs @ c - segs.mean(axis=1) * c.sum()
        out[j] = np.mean(np.abs(y) ** 2)
    return out


def bench_kernel_choices() -> None:
    """Measured alternatives for the hot loop: compiled kernel (1 and all threads) vs numpy."""
    import numba

    from pyltpda.spectral._lpsd import lpsd_sums, plan_paper

    n = 2**20
    x = np.random.default_rng(4).standard_normal(n)
    w = Window("BH92", 8)
    full = plan_paper(n, FS, kdes=100, jdes=1000, kmin=2, lmin=0, olap=w.rov)
    sel = np.arange(0, len(full), 10)  # every tenth bin: 100 bins over the whole band
    from pyltpda.spectral._lpsd import Plan

    plan = Plan(full.f[sel], full.L[sel], full.K[sel], full.shift[sel], FS)
    args = {"kind": "cosine", "coeffs": w.coefficients, "alpha": 0.0, "order": 0}
    ref = lpsd_sums(x, None, plan, **args)[:, 0]
    assert np.allclose(_numpy_lpsd(x, plan, w.coefficients), ref, rtol=1e-8)
    nthreads = numba.get_num_threads()

    def one_thread() -> None:
        numba.set_num_threads(1)
        try:
            lpsd_sums(x, None, plan, **args)
        finally:
            numba.set_num_threads(nthreads)

    t = interleaved({"kernel": lambda: lpsd_sums(x, None, plan, **args), "kernel_1thread": one_thread,
                     "numpy": lambda: _numpy_lpsd(x, plan, w.coefficients)}, repeat=3)
    report("lpsd_kernel_vs_numpy_vectorised", t["kernel"] / t["numpy"], "< 1 (informative)",
           f"100 bins of 2^20: kernel {t['kernel']:.2f} s, numpy {t['numpy']:.2f} s")
    report("lpsd_kernel_threads_speedup", t["kernel_1thread"] / t["kernel"], f"> 1 with {nthreads} threads "
           "(informative)", f"1 thread {t['kernel_1thread']:.2f} s, {nthreads} threads {t['kernel']:.2f} s")


_CHILD = r"""
import json, sys
import numpy as np
import pyltpda as lt


def status(key):
    for line in open("/proc/self/status"):
        if line.startswith(key + ":"):
            return int(line.split()[1])  # kB


n = 2**20
ts = lt.TimeSeries(np.random.default_rng(3).standard_normal(n), fs=10.0)
lt.TimeSeries(np.ones(4096), fs=10.0).lpsd(jdes=20, progress=False)  # load the compiled kernel
with open("/proc/self/clear_refs", "w") as fh:        # reset the peak-RSS mark (VmHWM)
    fh.write("5")
before = status("VmRSS")
ts.lpsd(jdes=1000, kdes=100, progress=False)
peak = status("VmHWM")
print(json.dumps({"before_kib": before, "peak_kib": peak, "data_bytes": ts.y.nbytes}))
"""


def bench_memory() -> None:
    out = subprocess.run([sys.executable, "-c", _CHILD], capture_output=True, text=True, check=True)
    r = json.loads(out.stdout.strip().splitlines()[-1])
    extra = (r["peak_kib"] - r["before_kib"]) * 1024
    report("lpsd_peak_memory_vs_data", extra / r["data_bytes"], "< 3",
           f"peak RSS during lpsd {extra / 2**20:.1f} MiB above the {r['before_kib'] / 1024:.0f} MiB "
           f"before, for {r['data_bytes'] / 2**20:.0f} MiB of data (VmHWM, Linux)")


def main() -> None:
    bench_psd()
    bench_lpsd()
    bench_memory()
    bench_kernel_choices()


if __name__ == "__main__":
    main()
