"""Models/filters/fitting speed goals (issue 5), as ratios against baselines measured in this run.

- filter with a 10th-order MIIR on 1e7 samples vs scipy.signal.sosfilt (goal <= 1.3)
- resp of a 50-pole PZModel at 1e5 frequencies vs scipy.signal.freqs_zpk (goal <= 2)
- zdomain_fit: time per frequency at N = 16000 over time per frequency at N = 2000 (goal <= 1.5: linear)
"""

from __future__ import annotations

import os

# Single-threaded BLAS for every measurement (pyltpda and baselines alike): on a shared, loaded
# machine OpenBLAS threads on the tall least-squares problems of vector fitting cost 10-40x and
# hide the algorithm's scaling.  Must be set before numpy is imported.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import sys
from pathlib import Path

import numpy as np
from scipy import signal

sys.path.insert(0, str(Path(__file__).parent))
from _util import interleaved, median_time, report

import pyltpda as lt

N = 10_000_000
FS = 10.0


def bench_filter() -> None:
    rng = np.random.default_rng(1)
    y = rng.standard_normal(N)
    ts = lt.TimeSeries(y, fs=FS, yunits="m")
    flt = lt.MIIR.lowpass(order=10, fc=1.0, fs=FS)
    sos = np.array(flt.sos)
    t = interleaved({"pyltpda": lambda: ts.filter(flt), "scipy": lambda: signal.sosfilt(sos, y)},
                    repeat=5, warmup=1)
    assert np.array_equal(ts.filter(flt).y, signal.sosfilt(sos, y))
    report("filter_miir10_1e7_vs_sosfilt", t["pyltpda"] / t["scipy"], "<= 1.3",
           f"pyltpda {t['pyltpda']:.3f} s, scipy {t['scipy']:.3f} s")


def bench_resp() -> None:
    rng = np.random.default_rng(2)
    poles = [(10 ** rng.uniform(-3, 2), rng.uniform(0.7, 50)) for _ in range(25)]
    m = lt.PZModel(gain=1.0, poles=poles, zeros=[10 ** rng.uniform(-3, 2) for _ in range(10)])
    assert m.order == 50
    f = np.logspace(-4, 3, 100_000)
    z, p, k = m.zpk()
    w = 2 * np.pi * f
    t = interleaved({"pyltpda": lambda: m.resp(f), "scipy": lambda: signal.freqs_zpk(z, p, k, worN=w)},
                    repeat=7, warmup=1)
    ours = m.resp(f).y
    ref = signal.freqs_zpk(z, p, k, worN=w)[1]
    assert np.allclose(ours, ref, rtol=1e-8)
    report("resp_50poles_1e5_vs_freqs_zpk", t["pyltpda"] / t["scipy"], "<= 2",
           f"pyltpda {t['pyltpda'] * 1e3:.1f} ms, scipy {t['scipy'] * 1e3:.1f} ms")


def bench_zdomain_fit() -> None:
    target = lt.MIIR.from_model(lt.PZModel(gain=1.0, poles=[(0.5, 5.0), (2.0, 3.0), 0.1, 1.0],
                                           zeros=[0.3, (1.5, 2.0)]), fs=FS)
    times = {}
    for n in (2000, 16000):
        clean = target.resp(np.linspace(0.001, 0.45 * FS, n))
        # noise keeps the poles moving, so every run does all n_iter relocations at both sizes
        rng = np.random.default_rng(n)
        noise = 1e-3 * np.abs(clean.y) * (rng.standard_normal(n) + 1j * rng.standard_normal(n))
        meas = lt.FrequencySeries(clean.y + noise, f=clean.f)
        times[n] = median_time(lambda meas=meas: lt.zdomain_fit(meas, fs=FS, min_order=6, max_order=6,
                                                               n_iter=20), repeat=5)
    ratio = (times[16000] / 16000) / (times[2000] / 2000)
    report("zdomain_fit_time_per_frequency_16000_vs_2000", ratio, "<= 1.5 (linear)",
           f"N=2000 {times[2000] * 1e3:.1f} ms, N=16000 {times[16000] * 1e3:.1f} ms")


def main() -> None:
    bench_filter()
    bench_resp()
    bench_zdomain_fit()


if __name__ == "__main__":
    main()
