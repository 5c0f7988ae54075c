"""Reference models for the fitting tests, benchmarks and demo (built from the built-in models).

:func:`closed_loop` is a two-input, two-output closed loop: a 1-D harmonic
oscillator (``HARMONIC_OSC_1D``: parameters K, VBETA, M) and a
spring-mass-damper (``SMD``: SMD_W, SMD_C, SMD_B, ...) each held by a
lead/low-pass controller with a cross term from the first loop into the
second.  The controllers are fixed state-space models (not fitted); the plant
parameters stay settable, so ``model.matrices(K=...)`` re-evaluates the loop.
Guidance inputs ``GUIDANCE.x1`` and ``GUIDANCE.x2`` take the injections;
``HARMONIC_OSC_1D.position`` and ``SMD.OBS`` are the measured outputs.
"""

from __future__ import annotations

import numpy as np
from scipy import signal

__all__ = ["CLOSED_LOOP_TRUTH", "closed_loop"]

#: Parameter values of the reference closed loop (the "truth" of the tests).
CLOSED_LOOP_TRUTH = {"K": 0.01, "VBETA": 0.02, "SMD_W": 0.05, "SMD_C": 0.3, "SMD_B": 0.8}


def _controller_tf(wc: float, lowpass: int, wf: float) -> tuple[np.ndarray, np.ndarray]:
    """Lead (zero at wc/3, pole at 3 wc) times ``lowpass`` poles at ``wf``; gain 1/3·wc² at wc."""
    num = np.array([1.0 / (wc / 3.0), 1.0]) * (wc ** 2 / 3.0)
    den = np.array([1.0 / (3.0 * wc), 1.0])
    for _ in range(lowpass):
        den = np.polymul(den, [1.0 / wf, 1.0])
    return num, den


def closed_loop(*, lowpass: int = 7, dt: float | None = 0.1, cross: float = 0.3, **values: float):
    """The reference closed loop (``2 + 2 + 2·(1 + lowpass)`` states; 20 with the default).

    Parameters
    ----------
    lowpass : int
        Low-pass order of each controller.
    dt : float or None
        Discretise with this time step (s, zero-order hold); None: continuous.
    cross : float
        Gain of the cross term (loop 1 error into controller 2).
    **values : float
        Plant parameter values (default :data:`CLOSED_LOOP_TRUTH`).
    """
    import pyltpda as lt

    v = dict(CLOSED_LOOP_TRUTH)
    v.update(values)
    osc = lt.ssm_model("HARMONIC_OSC_1D", K=v["K"], VBETA=v["VBETA"])
    smd = lt.ssm_model("SMD", SMD_W=v["SMD_W"], SMD_C=v["SMD_C"], SMD_B=v["SMD_B"])
    wc1, wc2, wf = 2 * np.pi * 0.03, 2 * np.pi * 0.02, 2 * np.pi * 1.0
    a1, b1, c1, d1 = signal.tf2ss(*_controller_tf(wc1, lowpass, wf))
    a2, b2, c2, d2 = signal.tf2ss(*_controller_tf(wc2, lowpass, wf))
    n1, n2 = a1.shape[0], a2.shape[0]
    A = np.zeros((n1 + n2, n1 + n2))
    A[:n1, :n1], A[n1:, n1:] = a1, a2
    # inputs: position, OBS, guidance x1, guidance x2; controllers act on e = g - y
    B = np.zeros((n1 + n2, 4))
    B[:n1, 0], B[:n1, 2] = -b1[:, 0], b1[:, 0]
    B[n1:, 1], B[n1:, 3] = -b2[:, 0], b2[:, 0]
    B[n1:, 0], B[n1:, 2] = -cross * b2[:, 0], cross * b2[:, 0]
    C = np.zeros((2, n1 + n2))
    C[0, :n1], C[1, n1:] = c1[0], c2[0]
    D = np.zeros((2, 4))
    D[0, 0], D[0, 2] = -d1[0, 0], d1[0, 0]
    D[1, 1], D[1, 3] = -d2[0, 0], d2[0, 0]
    D[1, 0], D[1, 2] = -cross * d2[0, 0], cross * d2[0, 0]
    states = [lt.Block("CTRL1", [f"s{i}" for i in range(n1)]),
              lt.Block("CTRL2", [f"s{i}" for i in range(n2)])]
    ctrl = lt.SSM(A=A, B=B, C=C, D=D,
                  inputs=[lt.Block("HARMONIC_OSC_1D", [lt.Port("position", "m")]),
                          lt.Block("SMD", [lt.Port("OBS", "m")]),
                          lt.Block("GUIDANCE", [lt.Port("x1", "m"), lt.Port("x2", "m")])],
                  states=states,
                  outputs=[lt.Block("COMMAND", [lt.Port("Force", "N")]),
                           lt.Block("CMD", [lt.Port("F", "N")])],
                  name="controllers")
    loop = lt.assemble(osc, smd, ctrl, name="closed_loop")
    if dt is not None:
        loop = loop.discretize(dt, method="zoh")
    return loop
