"""Worker of tests/test_reproducibility.py, run in separate processes.

``python _repro_worker.py produce DIR``  computes one object per compiled-kernel code path and
saves each to DIR/<case>.lt, the raw outputs of the kernels no public operation reaches in
DIR/raw.npz, and prints a JSON report ``{"kernels": {...}}`` of what numba compiled;
``python _repro_worker.py check DIR``  rebuilds every file and recomputes the raw outputs, and
prints ``{"cases": {case: {"identical": bool, "max_rel": float, "max_abs": float}},
"kernels": {...}}``.

``kernels`` maps every compiled kernel of the package (``module.name``) to its signature count
and numba's cache hits and misses in this process: a cold cache compiles (misses), a warm one
loads (hits).  The environment (NUMBA_CACHE_DIR, NUMBA_NUM_THREADS, NUMBA_CPU_NAME, BLAS threads)
is set by the test, so that producer and checker differ in cache state, thread count or compile
target.
"""

from __future__ import annotations

import importlib
import json
import sys
from pathlib import Path

import numpy as np

#: Every module of the package holding numba kernels (the test checks the list is complete).
KERNEL_MODULES = ("pyltpda.noise._kernels", "pyltpda.ssm._simkernel", "pyltpda.ssm._freqresp",
                  "pyltpda.spectral._lpsd")


def dispatchers() -> dict:
    from numba.core.registry import CPUDispatcher

    out = {}
    for name in KERNEL_MODULES:
        module = importlib.import_module(name)
        for attr, value in vars(module).items():
            if isinstance(value, CPUDispatcher):
                out[f"{name}.{attr}"] = value
    return out


def kernel_report() -> dict:
    return {name: {"signatures": len(d.signatures), "hits": sum(d.stats.cache_hits.values()),
                   "misses": sum(d.stats.cache_misses.values()),
                   "inline": d.targetoptions.get("inline") == "always"}
            for name, d in dispatchers().items()}


def _psd():
    import pyltpda as lt

    f = np.logspace(-4, np.log10(5.0), 120)
    return lt.FrequencySeries(1e-20 * (1 + (1e-2 / f) ** 2), f=f, yunits="m^2 Hz^-1")


def cases():
    import pyltpda as lt

    x = lt.TimeSeries.randn(fs=10.0, nsecs=13107.2, seed=11, yunits="m", name="x")  # 2**17 samples
    y = (x * 0.5 + lt.TimeSeries.randn(fs=10.0, nsecs=13107.2, seed=12, yunits="m")).set_name("y")
    short = lt.TimeSeries.randn(fs=10.0, nsecs=2000.0, seed=13, yunits="V", name="s")
    out = {
        # LPSD: segments longer than the kernel's whole-table limit (block path) and shorter ones
        "lpsd_bh92_order0": x.lpsd(jdes=60),
        "lpsd_order_minus1": short.lpsd(order=-1, jdes=40),
        "lpsd_order1": short.lpsd(order=1, jdes=40),
        "lpsd_order2_hanning": short.lpsd(order=2, win="Hanning", jdes=40),
        "lpsd_welch_window": short.lpsd(win="Welch", jdes=40),
        "lpsd_bartlett_window": short.lpsd(win="Bartlett", jdes=40),
        "lpsd_kaiser_window": short.lpsd(win={"name": "Kaiser", "psll": 150}, jdes=40),
        "lcpsd": x.lcpsd(y, jdes=60),
        "lcpsd_order1": x.lcpsd(y, order=1, jdes=30),
        "ltfe": x.ltfe(y, jdes=40),
        "lcohere": x.lcohere(y, jdes=40),
    }
    # simulation kernels: dense (2 states), modal (4 states, diagonalisable), csr (below)
    osc = lt.ssm_model("HARMONIC_OSC_1D", K=0.3, VBETA=0.05).discretize(0.1)
    force = lt.TimeSeries.randn(fs=10.0, nsecs=2000.0, seed=14, yunits="N")
    out["simulate_dense"] = osc.simulate(inputs={"COMMAND.Force": force},
                                         outputs=["HARMONIC_OSC_1D.position"])["HARMONIC_OSC_1D.position"]
    two = lt.SSM.from_model(lt.PZModel(gain=1.0, poles=[(0.05, 3.0), (0.3, 2.0)])).discretize(0.1)
    drive = lt.TimeSeries.randn(fs=10.0, nsecs=2000.0, seed=15)
    port_in, port_out = two.input_names[0], two.output_names[0]
    out["simulate_modal"] = two.simulate(inputs={port_in: drive}, outputs=[port_out])[port_out]
    # nine defective (double-pole) blocks side by side: 18 states, A 11 % filled, no
    # well-conditioned modal basis, so the sparse kernel runs
    blocks = [lt.SSM.from_model(lt.PZModel(gain=1.0, poles=[0.2, 0.2]), inputs=f"IN{i}.u",
                                outputs=f"OUT{i}.y", states=f"S{i}") for i in range(9)]
    chain = lt.ssm.append(*blocks).discretize(0.1)
    out["simulate_csr"] = chain.simulate(inputs={"IN4.u": drive}, outputs=["OUT4.y"])["OUT4.y"]
    # noise kernels: Franklin's generator (dense recursion), the fitted modal generator
    # (tridiagonal recursion), the Kalman whitener (kalman_whiten, then the dense steady state)
    pz = lt.PZModel(gain=1e-12, poles=[1e-3, (0.1, 2.0)], zeros=[1e-2], ounits="m")
    out["noise_franklin"] = lt.TimeSeries.from_pzmodel(pz, fs=10.0, nsecs=2000.0, seed=16)
    coloured = lt.noisegen1d(_psd(), fs=10.0, nsecs=2000.0, seed=17)
    out["noisegen1d"] = coloured
    out["whiten1d"] = coloured.whiten1d(_psd())
    # frequency-response kernels: the dense LU one (bode), the Hessenberg and the real-Schur ones
    # (CRBs with kernel="hessenberg" and "schur")
    out["bode_lu"] = next(iter(osc.bode("COMMAND.Force", "HARMONIC_OSC_1D.position",
                                        f=np.linspace(0.01, 1.0, 200)).values()))
    sine = lt.TimeSeries.sine(fs=10.0, nsecs=300.0, f=0.2, amplitude=1.0, yunits="N", name="force")
    sim = osc.simulate({"COMMAND.Force": sine}, noise={"NOISE.readout": 0.01}, seed=18)
    exp = {"inputs": {"COMMAND.Force": sine}, "outputs": {"HARMONIC_OSC_1D.position":
                                                          sim["HARMONIC_OSC_1D.position"]}}
    out["crb_hessenberg"] = lt.crb(osc, exp, {"HARMONIC_OSC_1D.position": 0.002}, ["K", "VBETA"],
                                   [0.3, 0.05], f=(0.01, 1.0), kernel="hessenberg")
    out["crb_schur"] = lt.crb(osc, exp, {"HARMONIC_OSC_1D.position": 0.002}, ["K", "VBETA"],
                              [0.3, 0.05], f=(0.01, 1.0), kernel="schur")
    return out


def raw_cases() -> dict[str, np.ndarray]:
    """Outputs of kernel code paths that no public operation takes (plain arrays, no history)."""
    from pyltpda.spectral import _lpsd
    from pyltpda.ssm import _freqresp

    rng = np.random.default_rng(19)
    x = rng.standard_normal(20000)
    y = rng.standard_normal(20000)
    plan = _lpsd.plan_ltpda(x.size, 10.0, kdes=100, jdes=40, lmin=1, olap=0.5)
    A = np.array([[0.0, 1.0, 0.0], [-0.3, -0.05, 0.2], [0.0, 0.0, -0.4]])
    B = np.array([[0.0], [1.0], [0.5]])
    C = np.array([[1.0, 0.0, 0.3]])
    f = np.linspace(0.01, 1.0, 300)
    return {
        # the static thread assignment of the LPSD kernel (dynamic=False gives the same bits)
        "lpsd_static": _lpsd.lpsd_sums(x, y, plan, kind="cosine", coeffs=(0.5, 0.5), alpha=0.0, order=1,
                                       dynamic=False),
        "freqresp_hessenberg": _freqresp.freqresp(A, B, C, np.zeros((1, 1)), f, method="hessenberg"),
        "freqresp_lu": _freqresp.freqresp(A, B, C, np.zeros((1, 1)), f, method="lu"),
        "freqresp_schur": _freqresp.freqresp(A, B, C, np.zeros((1, 1)), f, method="schur"),
    }


def produce(folder: Path) -> dict:
    folder.mkdir(parents=True, exist_ok=True)
    for name, obj in cases().items():
        obj.save(folder / f"{name}.lt")
    np.savez(folder / "raw.npz", **raw_cases())
    return {"kernels": kernel_report()}


def check(folder: Path) -> dict:
    import pyltpda as lt

    report = {}
    for path in sorted(folder.glob("*.lt")):
        obj = lt.load(path)
        v = lt.verify(obj)
        report[path.stem] = {"identical": v.identical, "max_rel": v.max_rel, "max_abs": v.max_abs}
    with np.load(folder / "raw.npz") as saved:
        for name, value in raw_cases().items():
            before = saved[name]
            identical = before.shape == value.shape and before.tobytes() == value.tobytes()
            diff = float(np.max(np.abs(value - before))) if before.shape == value.shape else np.inf
            peak = float(np.max(np.abs(before))) or 1.0
            report[f"raw:{name}"] = {"identical": identical, "max_rel": diff / peak, "max_abs": diff}
    return {"cases": report, "kernels": kernel_report()}


if __name__ == "__main__":
    mode, folder = sys.argv[1], Path(sys.argv[2])
    print(json.dumps(produce(folder) if mode == "produce" else check(folder)))
