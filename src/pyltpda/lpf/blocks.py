"""The LISA Pathfinder subsystem blocks (1-D along x) and the assembled LTP / LPF models.

Every block is a registered builder model (like ``HARMONIC_OSC_1D``), so
``lt.ssm_model("EOM", continuous=True)`` builds one and ``set_parameters`` re-evaluates
it; ``lt.ssm_model("LTP")`` and ``lt.ssm_model("LPF")`` assemble them by block names.

Channels: x1 (TM1 relative to the spacecraft) and x12 (TM2 relative to TM1).  Forces in N,
displacements in m.  Conventions (pinned by tests):

* stiffness: ``EOM_TMi_STIFF_XX = k_i`` > 0 is a destabilising spring: the force on TM i is
  +m_i k_i x_i (and −m_i k_i x_i on the spacecraft), i.e. ω_i² = −k_i in the equations of
  docs/references.md, *LISA Pathfinder: equations of motion along x* and in ``ifo2acc``;
* guidance: the controllers act on ``DELAY_IFO + GUIDANCE``, so at high loop gain the
  readout follows −GUIDANCE;
* commanded forces: ``DFACS.sc_x = Hdf (o1 + g1)`` is the force on the spacecraft,
  ``DFACS.tm2_x = Hsus (o12 + g12)`` the force on TM2 (its reaction acts on the
  spacecraft), both in their physical direction; the stand-in Hsus is negative (restoring).

Delays: continuous models realise them by [8/8] (readout) and [4/4] (thrusters) Padé
approximants (phase error < 1e-10 below 1 Hz for delays ≤ 0.4 s), discrete 10 Hz models by
exact unit delays plus a first-order Thiran all-pass for a fractional remainder.  Discrete
models are built from discrete blocks: the continuous blocks (EOM, IFO, CAPACT, DFACS, noise
shapes) discretised at 0.1 s with LTPDA's default ``"internal"`` method, DELAY and FEEPS
natively discrete; the plant (EOM) with a first-order hold.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pyltpda.errors import ParameterError
from pyltpda.lpf import _realise as R
from pyltpda.lpf._params import LPF_FS, NOISE_CONFIGURATIONS, defaults
from pyltpda.ssm.blocks import Block
from pyltpda.ssm.builtin import builder_recipe, register_ssm_model, register_ssm_variants

__all__ = ["BLOCKS", "DT", "LPF_NOISE_BLOCKS", "LTP_BLOCKS", "PADE_ORDER_FEEPS", "PADE_ORDER_IFO",
           "hdf_sections", "hsus_sections", "noise_scale"]

#: Time step of the discrete models (s): the DFACS rate.
DT = 1.0 / LPF_FS
#: Padé orders of the continuous delays.
PADE_ORDER_IFO = 8
PADE_ORDER_FEEPS = 4


def noise_scale() -> float:
    """Gain turning unit-variance white noise at 10 Hz into unit one-sided ASD: √(fs/2)."""
    return float(np.sqrt(LPF_FS / 2.0))


def _check_positive(model: str, **values: float) -> None:
    for k, v in values.items():
        if not (np.isfinite(v) and v > 0):
            raise ParameterError(f"ssm model {model!r}: parameter {k}={v!r} must be positive")


# -- ports -----------------------------------------------------------------------------------------

def _x(name: str, ports: list[tuple[str, str, str]], description: str = "") -> Block:
    return Block(name, ports, description)


_F_SC = ("sc_x", "N", "force on the spacecraft along x")
_F_TM1 = ("tm1_x", "N", "force on TM1 along x")
_F_TM2 = ("tm2_x", "N", "force on TM2 along x")
_X_TM1 = ("tm1_x", "m", "TM1 position relative to the spacecraft")
_X_TM2 = ("tm2_x", "m", "TM2 position relative to the spacecraft")
_O1 = ("x1", "m", "x1 channel: TM1 relative to the spacecraft")
_O12 = ("x12", "m", "x12 channel: TM2 relative to TM1")

DFACS_OUT = _x("DFACS", [("sc_x", "N", "force commanded to the thrusters along x"),
                         ("tm1_x", "N", "force commanded to TM1 along x"),
                         ("tm2_x", "N", "force commanded to TM2 along x")], "commanded forces")


# -- EOM -------------------------------------------------------------------------------------------

_EOM_PARAMS = ["EOM_TM1_M", "EOM_TM2_M", "EOM_SC_M", "EOM_TM1_STIFF_XX", "EOM_TM2_STIFF_XX",
               "EOM_TM1_DRAG_XX", "EOM_TM2_DRAG_XX"]


def _eom(EOM_TM1_M: float, EOM_TM2_M: float, EOM_SC_M: float, EOM_TM1_STIFF_XX: float,
         EOM_TM2_STIFF_XX: float, EOM_TM1_DRAG_XX: float, EOM_TM2_DRAG_XX: float) -> tuple:
    m1, m2, msc = EOM_TM1_M, EOM_TM2_M, EOM_SC_M
    _check_positive("EOM", EOM_TM1_M=m1, EOM_TM2_M=m2, EOM_SC_M=msc)
    k1, k2, d1, d2 = EOM_TM1_STIFF_XX, EOM_TM2_STIFF_XX, EOM_TM1_DRAG_XX, EOM_TM2_DRAG_XX
    # states (x1, v1, x2, v2); internal force per unit mass on TM i: k_i x_i - d_i v_i,
    # its reaction on the spacecraft; a_sc = (F_sc - m1 phi1 - m2 phi2) / msc
    # x_i'' = F_i / m_i + phi_i - a_sc
    phi = np.array([[k1, -d1, 0.0, 0.0], [0.0, 0.0, k2, -d2]])
    asc = -(m1 * phi[0] + m2 * phi[1]) / msc
    A = np.zeros((4, 4))
    A[0, 1] = A[2, 3] = 1.0
    A[1] = phi[0] - asc
    A[3] = phi[1] - asc
    # inputs: FEEPS.sc_x | CAPACT.tm1_x, tm2_x | DIST_TM.tm1_x, tm2_x | SIGNAL_TM.tm1_x, tm2_x |
    #         SIGNAL_SC.sc_x ; force on TM1, TM2 and SC of each input:
    f1 = np.array([0, 1, 0, 1, 0, 1, 0, 0.0])
    f2 = np.array([0, 0, 1, 0, 1, 0, 1, 0.0])
    fsc = np.array([1, -1, -1, 0, 0, 0, 0, 1.0])
    B = np.zeros((4, 8))
    B[1] = f1 / m1 - fsc / msc
    B[3] = f2 / m2 - fsc / msc
    C = np.zeros((2, 4))
    C[0, 0] = C[1, 2] = 1.0
    # states (x1, v1, x12, v12): the differential coordinate is a state of its own, so that
    # x12 = x2 - x1 (small, under the suspension loop) is not a difference of large numbers
    P = np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0], [-1.0, 0, 1.0, 0], [0, -1.0, 0, 1.0]])
    Pi = np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0], [1.0, 0, 1.0, 0], [0, 1.0, 0, 1.0]])
    return P @ A @ Pi, P @ B, C @ Pi, np.zeros((2, 8))


register_ssm_model(
    "EOM", _eom,
    inputs=[_x("FEEPS", [("sc_x", "N", "thruster force on the spacecraft")], "actuated thrust"),
            _x("CAPACT", [("tm1_x", "N", "electrostatic force on TM1 (reaction on the SC)"),
                          ("tm2_x", "N", "electrostatic force on TM2 (reaction on the SC)")],
               "actuated electrostatic forces"),
            _x("DIST_TM", [_F_TM1, _F_TM2], "force noise on the test masses"),
            _x("SIGNAL_TM", [_F_TM1, _F_TM2], "injected forces on the test masses"),
            _x("SIGNAL_SC", [_F_SC], "injected force on the spacecraft")],
    states=[_x("EOM", [("x1", "m", "TM1 relative to the spacecraft"),
                       ("v1", "m s^-1", "dx1/dt"), ("x12", "m", "TM2 relative to TM1"),
                       ("v12", "m s^-1", "dx12/dt")],
               "TM positions and velocities")],
    outputs=[_x("EOM", [_X_TM1, _X_TM2], "TM positions relative to the spacecraft")],
    parameters=defaults(_EOM_PARAMS),
    description="three-body dynamics along x (TM1, TM2, spacecraft), docs/references.md, *LISA Pathfinder: equations of motion along x*",
    variants=lambda **o: _block_variant("EOM", **o), hidden=False)


# -- IFO -------------------------------------------------------------------------------------------

_IFO_PARAMS = ["IFO_X1X1", "IFO_X1X12", "IFO_X12X1", "IFO_X12X12"]


def sensing_matrix(IFO_X1X1: float = 0.0, IFO_X1X12: float = 0.0, IFO_X12X1: float = 0.0,
                   IFO_X12X12: float = 0.0) -> np.ndarray:
    """S mapping (x1, x12) to (o1, o12): [[1 + X1X1, X1X12], [X12X1, 1 + X12X12]]."""
    return np.array([[1.0 + IFO_X1X1, IFO_X1X12], [IFO_X12X1, 1.0 + IFO_X12X12]])


#: (x1, x2) → (x1, x12)
T_DIFF = np.array([[1.0, 0.0], [-1.0, 1.0]])


def _ifo(IFO_X1X1: float, IFO_X1X12: float, IFO_X12X1: float, IFO_X12X12: float) -> tuple:
    ST = sensing_matrix(IFO_X1X1, IFO_X1X12, IFO_X12X1, IFO_X12X12) @ T_DIFF
    D = np.hstack([ST, np.eye(2), ST, np.eye(2)])
    return np.zeros((0, 0)), np.zeros((0, 8)), np.zeros((2, 0)), D


register_ssm_model(
    "IFO", _ifo,
    inputs=[_x("EOM", [_X_TM1, _X_TM2], "TM positions (D11)"),
            _x("DIST_IFO_READOUT", [_O1, _O12], "readout noise, added after S (D12)"),
            _x("DIST_IFO_POSITION", [("tm1_x", "m", "TM1 position noise"),
                                     ("tm2_x", "m", "TM2 position noise")],
               "position noise, added before S (D13)"),
            _x("SIGNAL_IFO", [_O1, _O12], "injected readout signals (D14)")],
    states=[],
    outputs=[_x("IFO", [_O1, _O12], "interferometer readout")],
    parameters=defaults(_IFO_PARAMS),
    description="interferometer as a sensor: o = S T (x + nP) + nR + s (the seed's perfect "
                "interferometer when S = I)",
    variants=lambda **o: _block_variant("IFO", **o))


# -- DELAY -----------------------------------------------------------------------------------------

_DELAY_IN = [_x("IFO", [_O1, _O12], "interferometer readout")]
_DELAY_OUT = [_x("DELAY_IFO", [_O1, _O12], "delayed (telemetered) interferometer readout")]


def _delay_states(n1: int, n12: int) -> list[Block]:
    return [_x("DELAY", [(f"x1_{i + 1}", "m", "") for i in range(n1)]
               + [(f"x12_{i + 1}", "m", "") for i in range(n12)], "delay states")]


def _delay_c(DELAY_X1: float, DELAY_X12: float) -> tuple:
    return R.stack([R.pade(DELAY_X1, PADE_ORDER_IFO, "DELAY_X1"),
                    R.pade(DELAY_X12, PADE_ORDER_IFO, "DELAY_X12")])


register_ssm_model(
    "DELAY", _delay_c, inputs=_DELAY_IN,
    states=_delay_states(PADE_ORDER_IFO, PADE_ORDER_IFO), outputs=_DELAY_OUT,
    parameters=defaults(["DELAY_X1", "DELAY_X12"]),
    description=f"readout/processing delays ([{PADE_ORDER_IFO}/{PADE_ORDER_IFO}] Padé in "
                "continuous models; unit delays + Thiran all-pass at 10 Hz)",
    variants=lambda **o: _block_variant("DELAY", **o))


def _delay_d(DELAY_X1: float, DELAY_X12: float) -> tuple:
    d1, d12 = R.thiran(DELAY_X1, DT, "DELAY_X1"), R.thiran(DELAY_X12, DT, "DELAY_X12")
    return (*R.stack([d1, d12]), _delay_states(d1[0].shape[0], d12[0].shape[0]))


# -- DFACS (stand-in controllers) --------------------------------------------------------------------

_HDF = ["DFACS_HDF_GAIN", "DFACS_HDF_FI", "DFACS_HDF_FZ", "DFACS_HDF_FP"]
_HSUS = ["DFACS_HSUS_GAIN", "DFACS_HSUS_FI", "DFACS_HSUS_FZ", "DFACS_HSUS_FP"]


def _pid_sections(what: str, gain: float, fi: float, fz: float, fp: float) -> list:
    """K (1 + wi/s)(1 + s/wz)²/(1 + s/wp)² as first-order sections."""
    for k, v in (("GAIN", abs(gain)), ("FI", fi), ("FZ", fz), ("FP", fp)):
        if not (np.isfinite(v) and v > 0):
            raise ParameterError(f"ssm model 'DFACS': parameter DFACS_{what}_{k}={v!r} must be positive")
    wi, wz, wp = 2 * np.pi * fi, 2 * np.pi * fz, 2 * np.pi * fp
    g = wp / wz
    return [(0.0, 1.0, wi * gain, gain),            # K (s + wi)/s
            (-wp, 1.0, g * (wz - wp), g),          # (1 + s/wz)/(1 + s/wp)
            (-wp, 1.0, g * (wz - wp), g)]


def hdf_sections(DFACS_HDF_GAIN: float, DFACS_HDF_FI: float, DFACS_HDF_FZ: float,
                 DFACS_HDF_FP: float) -> list:
    """Stand-in drag-free controller Hdf (o1 → force on the SC), as first-order sections."""
    return _pid_sections("HDF", DFACS_HDF_GAIN, DFACS_HDF_FI, DFACS_HDF_FZ, DFACS_HDF_FP)


def hsus_sections(DFACS_HSUS_GAIN: float, DFACS_HSUS_FI: float, DFACS_HSUS_FZ: float,
                  DFACS_HSUS_FP: float) -> list:
    """Stand-in suspension controller Hsus (o12 → force on TM2, negative: restoring)."""
    return _pid_sections("HSUS", -DFACS_HSUS_GAIN, DFACS_HSUS_FI, DFACS_HSUS_FZ, DFACS_HSUS_FP)


def dfacs_matrices(hdf: tuple, hsus: tuple) -> tuple:
    """DFACS (A, B, C, D) from the two controllers' SISO (A, B, C, D)."""
    Ah, Bh, Ch, Dh = hdf
    As, Bs, Cs, Ds = hsus
    nh, ns = Ah.shape[0], As.shape[0]
    n = nh + ns
    A = np.zeros((n, n))
    A[:nh, :nh] = Ah
    A[nh:, nh:] = As
    # inputs: DELAY_IFO.x1, x12 | GUIDANCE.ifo_x1, ifo_x12 | TESTSIGNAL.sc_x, tm1_x, tm2_x
    B = np.zeros((n, 7))
    B[:nh, 0] = B[:nh, 2] = Bh[:, 0]
    B[nh:, 1] = B[nh:, 3] = Bs[:, 0]
    C = np.zeros((3, n))
    C[0, :nh] = Ch[0]
    C[2, nh:] = Cs[0]
    D = np.zeros((3, 7))
    D[0, 0] = D[0, 2] = Dh[0, 0]
    D[2, 1] = D[2, 3] = Ds[0, 0]
    D[0, 4] = D[1, 5] = D[2, 6] = 1.0
    return A, B, C, D


def _dfacs(DFACS_HDF_GAIN: float, DFACS_HDF_FI: float, DFACS_HDF_FZ: float, DFACS_HDF_FP: float,
           DFACS_HSUS_GAIN: float, DFACS_HSUS_FI: float, DFACS_HSUS_FZ: float,
           DFACS_HSUS_FP: float) -> tuple:
    hdf = R.cascade(hdf_sections(DFACS_HDF_GAIN, DFACS_HDF_FI, DFACS_HDF_FZ, DFACS_HDF_FP))
    hsus = R.cascade(hsus_sections(DFACS_HSUS_GAIN, DFACS_HSUS_FI, DFACS_HSUS_FZ, DFACS_HSUS_FP))
    return dfacs_matrices(hdf, hsus)


DFACS_INPUTS = [_x("DELAY_IFO", [_O1, _O12], "delayed readout"),
                _x("GUIDANCE", [("ifo_x1", "m", "guidance of x1 (added to the readout)"),
                                ("ifo_x12", "m", "guidance of x12 (added to the readout)")],
                   "guidance: set-point with a negative sign, summed before the controllers"),
                _x("TESTSIGNAL", [("sc_x", "N", "test force added to the SC command"),
                                  ("tm1_x", "N", "test force added to the TM1 command"),
                                  ("tm2_x", "N", "test force added to the TM2 command")],
                   "test forces summed after the controllers")]

register_ssm_model(
    "DFACS", _dfacs, inputs=DFACS_INPUTS,
    states=[_x("DFACS", [("hdf_1", "", ""), ("hdf_2", "", ""), ("hdf_3", "", ""),
                         ("hsus_1", "", ""), ("hsus_2", "", ""), ("hsus_3", "", "")],
               "stand-in controller states")],
    outputs=[DFACS_OUT], parameters=defaults(_HDF + _HSUS),
    description="drag-free and suspension control with STAND-IN controllers Hdf, Hsus "
                "(the flight controllers are not public)",
    variants=lambda **o: _block_variant("DFACS", **o))


# -- actuators -------------------------------------------------------------------------------------

def _feeps_matrices(delay: tuple, gain: float) -> tuple:
    Ad, Bd, Cd, Dd = delay
    n = Ad.shape[0]
    B = np.zeros((n, 4))
    B[:, 0] = Bd[:, 0] * gain
    D = np.zeros((1, 4))
    D[0, 0] = Dd[0, 0] * gain
    D[0, 3] = 1.0
    return Ad, B, Cd, D


def _feeps_c(FEEPS_XX: float, FEEPS_TAU_X: float) -> tuple:
    return _feeps_matrices(R.pade(FEEPS_TAU_X, PADE_ORDER_FEEPS, "FEEPS_TAU_X"), FEEPS_XX)


def _feeps_d(FEEPS_XX: float, FEEPS_TAU_X: float) -> tuple:
    m = _feeps_matrices(R.thiran(FEEPS_TAU_X, DT, "FEEPS_TAU_X"), FEEPS_XX)
    return (*m, [_x("FEEPS", [(f"d{i + 1}", "", "") for i in range(m[0].shape[0])], "delay states")])


_FEEPS_IN = [DFACS_OUT, _x("DIST_FEEPS", [("sc_x", "N", "thruster force noise")], "thruster noise")]
_FEEPS_OUT = [_x("FEEPS", [("sc_x", "N", "thrust on the spacecraft along x")], "actuated thrust")]

register_ssm_model(
    "FEEPS", _feeps_c, inputs=_FEEPS_IN,
    states=[_x("FEEPS", [(f"d{i + 1}", "", "") for i in range(PADE_ORDER_FEEPS)], "delay states")],
    outputs=_FEEPS_OUT, parameters=defaults(["FEEPS_XX", "FEEPS_TAU_X"]),
    description="micro-thrusters: FEEPS_XX x DFACS.sc_x delayed by FEEPS_TAU_X, plus noise",
    variants=lambda **o: _block_variant("FEEPS", **o))


def _capact(CAPACT_TM1_XX: float, CAPACT_TM2_XX: float) -> tuple:
    D = np.zeros((2, 5))
    D[0, 1] = CAPACT_TM1_XX
    D[1, 2] = CAPACT_TM2_XX
    D[0, 3] = D[1, 4] = 1.0
    return np.zeros((0, 0)), np.zeros((0, 5)), np.zeros((2, 0)), D


register_ssm_model(
    "CAPACT", _capact,
    inputs=[DFACS_OUT, _x("DIST_CAPACT", [_F_TM1, _F_TM2], "actuation force noise")],
    states=[], outputs=[_x("CAPACT", [_F_TM1, _F_TM2], "actuated electrostatic forces")],
    parameters=defaults(["CAPACT_TM1_XX", "CAPACT_TM2_XX"]),
    description="electrostatic actuators: gains CAPACT_TM1_XX, CAPACT_TM2_XX, plus noise",
    variants=lambda **o: _block_variant("CAPACT", **o))


# -- noise-shaping models ------------------------------------------------------------------------------

def _white(levels: list[float]) -> tuple:
    g = noise_scale()
    n = len(levels)
    return np.zeros((0, 0)), np.zeros((0, n)), np.zeros((n, 0)), np.diag([g * v for v in levels])


def _dist_ifo_readout(DIST_IFO_READOUT_X1: float, DIST_IFO_READOUT_X12: float) -> tuple:
    return _white([DIST_IFO_READOUT_X1, DIST_IFO_READOUT_X12])


def _dist_tm(DIST_TM1_X: float, DIST_TM2_X: float, DIST_TM_FZ: float, DIST_TM_FP: float,
             EOM_TM1_M: float, EOM_TM2_M: float) -> tuple:
    _check_positive("DIST_TM", DIST_TM_FZ=DIST_TM_FZ, DIST_TM_FP=DIST_TM_FP)
    wz, wp = 2 * np.pi * DIST_TM_FZ, 2 * np.pi * DIST_TM_FP
    g = noise_scale()
    parts = []
    for level, m in ((DIST_TM1_X, EOM_TM1_M), (DIST_TM2_X, EOM_TM2_M)):
        k = g * level * m
        parts.append((np.array([[-wp]]), np.array([[1.0]]), np.array([[k * (wz - wp)]]),
                      np.array([[k]])))
    return R.stack(parts)


def _dist_feeps(DIST_FEEPS_X: float) -> tuple:
    return _white([DIST_FEEPS_X])


def _dist_capact(DIST_CAPACT_TM1_X: float, DIST_CAPACT_TM2_X: float) -> tuple:
    return _white([DIST_CAPACT_TM1_X, DIST_CAPACT_TM2_X])


def _noise_in(name: str, ports: list[str]) -> Block:
    return _x(name, [(p, "", "unit-variance white noise at 10 Hz") for p in ports],
              "unit-variance white noise inputs of a noise-shaping model")


_NOISE_SPECS: dict[str, tuple[Any, list[str], str, list[str], int, str]] = {
    "DIST_IFO_READOUT": (_dist_ifo_readout, ["x1", "x12"], "m",
                         ["DIST_IFO_READOUT_X1", "DIST_IFO_READOUT_X12"], 0,
                         "white readout noise (shot and electronics)"),
    "DIST_TM": (_dist_tm, ["tm1_x", "tm2_x"], "N",
                ["DIST_TM1_X", "DIST_TM2_X", "DIST_TM_FZ", "DIST_TM_FP", "EOM_TM1_M", "EOM_TM2_M"],
                2, "TM force noise: flat with a 1/f tail below DIST_TM_FZ"),
    "DIST_FEEPS": (_dist_feeps, ["sc_x"], "N", ["DIST_FEEPS_X"], 0, "white thruster noise"),
    "DIST_CAPACT": (_dist_capact, ["tm1_x", "tm2_x"], "N", ["DIST_CAPACT_TM1_X", "DIST_CAPACT_TM2_X"],
                    0, "white actuation noise"),
}

for _name, (_b, _ports, _unit, _pnames, _ns, _desc) in _NOISE_SPECS.items():
    register_ssm_model(
        _name, _b, inputs=[_noise_in(f"{_name}_NOISE", _ports)],
        states=[_x(_name, [(f"s{i + 1}", "", "") for i in range(_ns)], "shaping filter states")]
        if _ns else [],
        outputs=[_x(_name, [(p, _unit, "") for p in _ports], _desc)],
        parameters=defaults(_pnames),
        description=f"noise-shaping model: unit-variance white noise at 10 Hz -> {_desc}",
        variants=lambda _n=_name, **o: _block_variant(_n, **o))

# discrete-native builders (hidden: reached through the variants of DELAY and FEEPS); their state
# count depends on the delays, so the blocks here only give the default structure
register_ssm_model(
    "LPF_DELAY_10HZ", _delay_d, inputs=_DELAY_IN,
    states=_delay_states(3, 3), outputs=_DELAY_OUT,
    parameters=defaults(["DELAY_X1", "DELAY_X12"]), timestep=DT, hidden=True,
    description="readout delays at 10 Hz: unit delays + first-order Thiran all-pass")
register_ssm_model(
    "LPF_FEEPS_10HZ", _feeps_d, inputs=_FEEPS_IN,
    states=[_x("FEEPS", [("d1", "", "")], "delay state")], outputs=_FEEPS_OUT,
    parameters=defaults(["FEEPS_XX", "FEEPS_TAU_X"]), timestep=DT, hidden=True,
    description="micro-thrusters at 10 Hz: gain and a Thiran fractional delay")


# -- variants and assembled models ---------------------------------------------------------------------

_DISCRETE_NATIVE = {"DELAY": "LPF_DELAY_10HZ", "FEEPS": "LPF_FEEPS_10HZ"}
#: The plant is discretised with a first-order hold (forces linear between samples): its error
#: on the response is −(ωT)²/12 in amplitude and none in phase, half that of the "internal"
#: (averaged zero-order hold) method; the rest use LTPDA's default "internal".
_DISCRETISATION = {"EOM": "foh"}


def _options(model: str, dim: Any, continuous: Any, version: Any, versions: tuple = ()) -> bool:
    if dim is not None and (isinstance(dim, bool) or dim != 1):
        raise ParameterError(f"ssm model {model!r}: dim={dim!r}: only dim=1 (along x) is implemented")
    if version is not None and version not in versions:
        raise ParameterError(f"ssm model {model!r}: version={version!r} must be one of "
                             f"{list(versions) or 'none (no versions)'}")
    if continuous is None:
        return False
    if not isinstance(continuous, bool | np.bool_):
        raise ParameterError(f"ssm model {model!r}: continuous={continuous!r} must be True or False")
    return bool(continuous)


def block_recipe(name: str, continuous: bool, **values: float) -> dict[str, Any]:
    """The recipe of block ``name`` in continuous or discrete (10 Hz) form."""
    if not continuous and name in _DISCRETE_NATIVE:
        return builder_recipe(_DISCRETE_NATIVE[name], **values)
    r = builder_recipe(name, **values)
    if continuous:
        return r
    return {"op": "discretize", "model": r, "dt": DT, "method": _DISCRETISATION.get(name, "internal"),
            "antialias": True}


def _block_variant(name: str, dim: Any = None, continuous: Any = None, version: Any = None) -> dict:
    return block_recipe(name, _options(name, dim, continuous, version))


#: Blocks of the closed loop, in assembly order (inputs and outputs are listed in this order).
LTP_BLOCKS = ("DFACS", "FEEPS", "CAPACT", "EOM", "IFO", "DELAY")
#: Noise-shaping models added by the LPF model.
LPF_NOISE_BLOCKS = ("DIST_IFO_READOUT", "DIST_TM", "DIST_FEEPS", "DIST_CAPACT")
BLOCKS = LTP_BLOCKS + LPF_NOISE_BLOCKS


def _ltp_variant(dim: Any = None, continuous: Any = None, version: Any = None) -> dict:
    c = _options("LTP", dim, continuous, version)
    return {"op": "assemble", "models": [block_recipe(b, c) for b in LTP_BLOCKS], "connect": None}


def _lpf_variant(dim: Any = None, continuous: Any = None, version: Any = None) -> dict:
    c = _options("LPF", dim, continuous, version, tuple(NOISE_CONFIGURATIONS))
    config = NOISE_CONFIGURATIONS[version or "2016"]
    models = [block_recipe(b, c) for b in LTP_BLOCKS]
    for b in LPF_NOISE_BLOCKS:
        spec_params = _NOISE_SPECS[b][3]
        models.append(block_recipe(b, c, **{k: v for k, v in config.items() if k in spec_params}))
    return {"op": "assemble", "models": models, "connect": None}


register_ssm_variants(
    "LTP", _ltp_variant,
    description="LISA Pathfinder LTP closed loop along x (no noise models): DFACS (stand-in "
                "controllers), FEEPS, CAPACT, EOM, IFO, DELAY assembled by block names")
register_ssm_variants(
    "LPF", _lpf_variant,
    description="LISA Pathfinder closed loop along x with noise-shaping models (unit-variance "
                "white inputs DIST_*_NOISE at 10 Hz); version '2016' (default) or '2018'")
