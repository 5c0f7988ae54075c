"""Worker of tests/test_reproducibility.py, run in separate processes.

``python _repro_worker.py produce DIR``  computes one object per compiled-kernel code path and
saves each to DIR/<case>.lt;
``python _repro_worker.py check DIR [--rtol R]``  rebuilds every file and prints a JSON report
``{case: {"identical": bool, "max_rel": float}}``.

The environment (NUMBA_CACHE_DIR, NUMBA_NUM_THREADS, NUMBA_CPU_NAME, BLAS threads) is set by the
test, so that producer and checker differ in cache state, thread count or compile target.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path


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
    # simulation kernels: dense (2 states), modal (4 states, diagonalisable), csr (defective, sparse)
    osc = lt.ssm_model("HARMONIC_OSC_1D", K=0.3, VBETA=0.05).discretize(0.1)
    force = lt.TimeSeries.randn(fs=10.0, nsecs=2000.0, seed=14, yunits="N")
    out["simulate_dense"] = osc.simulate(inputs={"COMMAND.Force": force},
                                         outputs=["HARMONIC_OSC_1D.position"])["HARMONIC_OSC_1D.position"]
    two = lt.SSM.from_model(lt.PZModel(gain=1.0, poles=[(0.05, 3.0), (0.3, 2.0)])).discretize(0.1)
    drive = lt.TimeSeries.randn(fs=10.0, nsecs=2000.0, seed=15)
    port_in, port_out = two.input_names[0], two.output_names[0]
    out["simulate_modal"] = two.simulate(inputs={port_in: drive}, outputs=[port_out])[port_out]
    chain = lt.SSM.from_model(lt.PZModel(gain=1.0, poles=[0.2] * 18)).discretize(0.1)
    cin, cout = chain.input_names[0], chain.output_names[0]
    out["simulate_csr"] = chain.simulate(inputs={cin: drive}, outputs=[cout])[cout]
    return out


def produce(folder: Path) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    for name, obj in cases().items():
        obj.save(folder / f"{name}.lt")


def check(folder: Path) -> dict:
    import pyltpda as lt

    report = {}
    for path in sorted(folder.glob("*.lt")):
        obj = lt.load(path)
        v = lt.verify(obj)
        report[path.stem] = {"identical": v.identical, "max_rel": v.max_rel, "max_abs": v.max_abs}
    return report


if __name__ == "__main__":
    mode, folder = sys.argv[1], Path(sys.argv[2])
    if mode == "produce":
        produce(folder)
    else:
        print(json.dumps(check(folder)))
