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


if __name__ == "__main__":
    main()
