"""Noise generation speed against rng.standard_normal + scipy.signal.sosfilt (same run, medians).

* noisegen1d of 10⁷ samples with a 10-pole filter vs standard_normal(10⁷) + sosfilt with the same
  filter (goal <= 2);
* Franklin (lt.TimeSeries.from_pzmodel) of 10⁷ samples of a 6-pole model vs the same baseline (goal <= 3);
* designing the filter of the LPF-like displacement noise (seconds, goal < 2).
"""

from __future__ import annotations

import time

import numpy as np
from _util import interleaved, report
from scipy import signal

import pyltpda as lt
from pyltpda.noise import _models

FS = 10.0
N = 10**7


def main() -> None:
    # a 10-pole PSD model: |H|^2 of five resonances
    poles = [(0.01, 3.0), (0.05, 2.0), (0.2, 5.0), (0.8, 2.0), (2.0, 1.5)]
    model = lt.PZModel(gain=1e-6, poles=poles, zeros=[0.1, 0.5, 1.5, 3.0], ounits="m")
    flt = lt.noisegen1d_filter(model, fs=FS, min_order=10, max_order=10)
    sos = np.array(flt.procinfo["sos"])  # a writable copy: scipy's sosfilt refuses a read-only one
    spec = _models.spectrum(model)
    d = _models.design([[spec]], FS, f_low=spec.f_low(FS), min_order=10, max_order=10)
    rng = np.random.default_rng(1)

    def baseline():
        return signal.sosfilt(sos, rng.standard_normal(N))

    def noisegen():
        return d["system"].generate(1, N)

    franklin_model = lt.PZModel(gain=1e-9, poles=[(0.01, 2.0), (0.1, 3.0), (1.0, 1.0)], zeros=[0.05],
                                ounits="m")
    z, p, k = franklin_model.zpk()
    from pyltpda.noise import _franklin

    fr = _franklin.design(z, p, k, FS)["system"]

    def franklin():
        return fr.generate(1, N)

    t = interleaved({"baseline": baseline, "noisegen1d": noisegen, "franklin": franklin}, repeat=5)
    report("noisegen1d_1e7_10pole", t["noisegen1d"] / t["baseline"], "<= 2",
           f"{t['noisegen1d']:.3f} s vs {t['baseline']:.3f} s")
    report("franklin_1e7_6pole", t["franklin"] / t["baseline"], "<= 3",
           f"{t['franklin']:.3f} s vs {t['baseline']:.3f} s")

    fc = 1e-4
    f = np.concatenate([[0.0], np.logspace(-6, np.log10(5.0), 3000)])
    f2 = f**2 + fc**2
    S = (6e-12) ** 2 + (3e-15) ** 2 * (1 + (3e-3) ** 2 / f2) / ((2 * np.pi) ** 4 * f2**2)
    case2 = lt.FrequencySeries(S, f=f, yunits="m^2 Hz^-1")
    times = []
    for _ in range(3):
        _models._design_cached.cache_clear()
        t0 = time.perf_counter()
        lt.noisegen1d_filter(case2, fs=FS)
        times.append(time.perf_counter() - t0)
    tm = float(np.median(times))
    print(f"design of the LPF-like displacement-noise filter: {tm:.3f} s (goal < 2 s)", flush=True)
    report("design_case2_seconds", tm / 2.0, "<= 1", f"{tm:.3f} s / 2 s")


if __name__ == "__main__":
    main()
