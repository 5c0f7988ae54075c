"""Preprocessing speed goals (issue 3), as ratios against baselines measured in this run.

- detrend(order=2) on 1e7 samples vs numpy's polyfit + polyval (goal <= 1.5)
- resample 10 -> 1 Hz on 1e7 samples vs scipy.signal.resample_poly with the same filter (goal <= 1.5)
- split into 1e4 pieces: time per piece at N = 1e4 over time per piece at N = 1e3 (goal <= 1.5: linear)
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from scipy import signal

sys.path.insert(0, str(Path(__file__).parent))
from _util import interleaved, report

import pyltpda as lt
from pyltpda.preprocessing._kernels import antialias_taps

N = 10_000_000
FS = 10.0


def main() -> None:
    rng = np.random.default_rng(1)
    y = rng.standard_normal(N) + 1e-3 * (np.arange(N) / FS) - 1e-11 * (np.arange(N) / FS) ** 2
    ts = lt.TimeSeries(y, fs=FS, yunits="m", t0="2016-03-01T12:00:00")
    x = ts.x

    def numpy_detrend():
        p = np.polyfit(x, y, 2)
        return y - np.polyval(p, x)

    t = interleaved({"pyltpda": lambda: lt.detrend(ts, order=2), "numpy": numpy_detrend},
                    repeat=5, warmup=1)
    assert np.allclose(lt.detrend(ts, order=2).y, numpy_detrend(), atol=1e-8)
    report("detrend_order2_1e7_vs_numpy_polyfit", t["pyltpda"] / t["numpy"], "<= 1.5",
           f"pyltpda {t['pyltpda']:.3f} s, numpy {t['numpy']:.3f} s")

    taps = antialias_taps(1, 10)
    t = interleaved({
        "pyltpda": lambda: lt.resample(ts, 1.0),
        "scipy": lambda: signal.resample_poly(y, 1, 10, window=taps, padtype="line"),
        "scipy_default": lambda: signal.resample_poly(y, 1, 10),
    }, repeat=5, warmup=1)
    assert np.array_equal(lt.resample(ts, 1.0).y, signal.resample_poly(y, 1, 10, window=taps,
                                                                         padtype="line"))
    report("resample_10to1_1e7_vs_scipy_resample_poly", t["pyltpda"] / t["scipy"], "<= 1.5",
           f"pyltpda {t['pyltpda']:.3f} s, scipy same filter {t['scipy']:.3f} s; scipy's default "
           f"(Kaiser beta 5, 201 taps, ~-54 dB side lobes) {t['scipy_default']:.3f} s; ours "
           f"{taps.size} taps, -100 dB")

    small = lt.TimeSeries(rng.standard_normal(1_000_000), fs=FS, yunits="m")
    t = interleaved({"n1e3": lambda: lt.split(small, chunks=1000),
                     "n1e4": lambda: lt.split(small, chunks=10000)}, repeat=5, warmup=1)
    per_piece = (t["n1e4"] / 1e4) / (t["n1e3"] / 1e3)
    report("split_per_piece_N1e4_over_N1e3", per_piece, "<= 1.5 (linear in N)",
           f"N=1e3 {t['n1e3']:.3f} s, N=1e4 {t['n1e4']:.3f} s "
           f"({t['n1e4'] / 1e4 * 1e6:.1f} us per piece)")


if __name__ == "__main__":
    main()
