"""SSM <-> transfer-function models (PZModel, Rational, MIIR)."""

import numpy as np
import pytest

import pyltpda as lt
from pyltpda.errors import ParameterError, ParameterTypeError
from pyltpda.testing import assert_rebuilds, assert_script_replays

F = np.logspace(-2, 1, 100)


def test_from_pzmodel_matches_its_response():
    pz = lt.PZModel(gain=2.0, poles=[(1.0, 5.0), 3.0], zeros=[0.5], iunits="V", ounits="m", name="act")
    m = lt.SSM.from_model(pz, inputs="DRIVE.v", outputs="POS.x")
    assert m.is_continuous and m.nstates == 3 and m.state_names[0] == "ACT.x1"
    h = m.bode(f=F)["DRIVE.v->POS.x"]
    np.testing.assert_allclose(h.y, pz.resp(F).y, rtol=1e-10)
    assert h.yunits == pz.resp(F).yunits
    assert_rebuilds(m)
    assert_script_replays(m)


def test_from_rational_with_feedthrough():
    r = lt.Rational([1.0, 2.0, 3.0], [1.0, 0.5, 4.0])  # proper, with D = 1
    m = lt.SSM.from_model(r)
    assert m.D[0, 0] == pytest.approx(1.0, rel=1e-14)
    np.testing.assert_allclose(m.bode(f=F)["INPUT.in->OUTPUT.out"].y, r.resp(F).y, rtol=1e-10)


def test_from_miir_is_discrete_and_matches():
    lp = lt.MIIR.lowpass(order=4, fc=1.0, fs=10.0)
    m = lt.SSM.from_model(lp)
    assert m.timestep == pytest.approx(0.1)
    f = np.linspace(0.0, 5.0, 101)
    np.testing.assert_allclose(m.bode(f=f)["INPUT.in->OUTPUT.out"].y, lp.resp(f).y, rtol=1e-9, atol=1e-12)
    # simulating the realisation equals filtering with the MIIR
    x = lt.TimeSeries.randn(fs=10.0, nsecs=100, seed=1)
    y_ssm = m.simulate({"INPUT.in": x})["OUTPUT.out"].y
    y_filt = x.filter(lp).y
    np.testing.assert_allclose(y_ssm, y_filt, rtol=0, atol=1e-10 * np.max(np.abs(y_filt)))


def test_closed_loop_to_pzmodel_and_rational():
    from test_ssm_assemble import C_of, P_of, controller, plant

    loop = lt.assemble(plant(), controller())
    s = 2j * np.pi * F
    ref = P_of(s) / (1 + P_of(s) * C_of(s))
    pz = loop.to_pzmodel("DIST.f", "SENS.x")
    np.testing.assert_allclose(pz.resp(F).y, ref, rtol=1e-9)
    assert pz.iunits == lt.parse_unit("N") and pz.ounits == lt.parse_unit("m")
    rat = loop.to_rational("DIST.f", "SENS.x")
    np.testing.assert_allclose(rat.resp(F).y, ref, rtol=1e-9)
    assert rat.order == 3
    assert_rebuilds(pz)


def test_roundtrip_cancels_uncontrollable_modes():
    pz = lt.PZModel(gain=0.5, poles=[(0.2, 2.0)], zeros=[], iunits="N", ounits="m")
    m = lt.SSM.from_model(pz, inputs="F.f", outputs="X.x")
    # add an unobservable state: it must not appear in the transfer function
    extra = lt.SSM(A=[[-7.0]], B=[[1.0]], C=[[0.0]], inputs=[lt.Block("F", [("f", "N")])],
                   states=[lt.Block("E", ["e"])], outputs=[lt.Block("EOUT", [("e", "m")])])
    both = lt.assemble(m, extra)
    back = both.to_pzmodel("F.f", "X.x")
    assert back.order == 2
    np.testing.assert_allclose(np.sort_complex(back.poles_s), np.sort_complex(pz.poles_s), rtol=1e-12)
    assert back.gain == pytest.approx(0.5, rel=1e-12)


def test_conversion_errors():
    with pytest.raises(ParameterError, match="delay"):
        lt.SSM.from_model(lt.PZModel(poles=[1.0], delay=0.1))
    m = lt.SSM.from_model(lt.PZModel(poles=[1.0], delay=0.1), ignore_delay=True)
    assert m.nstates == 1
    with pytest.raises(ParameterError, match="improper"):
        lt.SSM.from_model(lt.PZModel(zeros=[1.0, 2.0], poles=[1.0]))
    with pytest.raises(ParameterTypeError):
        lt.SSM.from_model(lt.TimeSeries([1.0], fs=1.0))
    with pytest.raises(ParameterError, match="continuous model"):
        lt.ssm_model("SMD").discretize(0.1).to_pzmodel("CMD.F", "SMD.OBS")
    with pytest.raises(ParameterError, match="one input and one output"):
        lt.ssm_model("SMD").to_pzmodel("DIST_SMD", "SMD.OBS")


def test_discrete_path_to_miir_filters_like_the_simulation():
    from test_ssm_assemble import controller, plant

    d = lt.assemble(plant(), controller()).discretize(0.1, method="zoh")
    filt = d.to_miir("DIST.f", "SENS.x")
    assert filt.fs == pytest.approx(10.0) and filt.iunits == lt.parse_unit("N")
    f = np.linspace(0.001, 5.0, 50)
    np.testing.assert_allclose(filt.resp(f).y, d.bode("DIST.f", "SENS.x", f=f)["DIST.f->SENS.x"].y,
                               rtol=1e-8)
    x = lt.TimeSeries.randn(fs=10.0, nsecs=50, seed=3, yunits="N")
    sim = d.simulate({"DIST.f": x})["SENS.x"].y
    np.testing.assert_allclose(x.filter(filt).y, sim, rtol=0, atol=1e-9 * np.max(np.abs(sim)))
    with pytest.raises(ParameterError, match="discretize it first"):
        plant().to_miir("ACT.f", "SENS.x")


def test_pade_delay_realisation():
    tau = 0.066762  # LPF thruster delay
    pz = lt.PZModel(gain=1.0, poles=[0.5], delay=tau, iunits="N", ounits="N")
    m = lt.SSM.from_model(pz, pade_order=4)
    assert m.nstates == 5
    f = np.logspace(-3, 0, 50)
    h = m.bode(f=f)["INPUT.in->OUTPUT.out"].y
    exact = pz.resp(f).y
    # [4/4] Padé error ~ (ωτ)^9 / (4!²·8!·9!·...) ≪ 1e-8 for ωτ ≤ 0.42
    np.testing.assert_allclose(h, exact, rtol=1e-8)
    with pytest.raises(ParameterError, match="pade_order=0"):
        lt.SSM.from_model(pz, pade_order=0)
