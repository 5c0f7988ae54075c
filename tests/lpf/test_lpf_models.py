"""LPF blocks and closed loops: reference cases 1-3, conventions, parameters."""

import numpy as np
import pytest

import pyltpda as lt
from pyltpda.errors import ParameterError
from pyltpda.lpf import tf as T
from pyltpda.lpf._params import TRUE_VALUES
from pyltpda.ssm._linalg import freqresp

F = np.logspace(-4, 0, 240)          # 0.1 mHz .. 1 Hz


@pytest.fixture(scope="module")
def ltp_c():
    return lt.ssm_model("LTP", continuous=True)


# -- case 1: the perfect interferometer ------------------------------------------------------------

def test_perfect_interferometer_is_the_seed_block():
    ifo = lt.ssm_model("IFO", continuous=True, IFO_X12X1=0.0)
    assert ifo.nstates == 0 and not ifo.A.size and not ifo.B.size and not ifo.C.size
    d11 = np.array([[1.0, 0.0], [-1.0, 1.0]])
    np.testing.assert_array_equal(ifo.D, np.hstack([d11, np.eye(2), d11, np.eye(2)]))
    assert [b.name for b in ifo.inputs] == ["EOM", "DIST_IFO_READOUT", "DIST_IFO_POSITION", "SIGNAL_IFO"]
    assert ifo.output_names == ("IFO.x1", "IFO.x12")


def test_interferometer_cross_talk_changes_d11_and_d13_only():
    s21 = 4e-4
    ifo = lt.ssm_model("IFO", continuous=True, IFO_X12X1=s21)
    d = np.array([[1.0, 0.0], [-1.0 + s21, 1.0]])
    np.testing.assert_allclose(ifo.D, np.hstack([d, np.eye(2), d, np.eye(2)]), rtol=0, atol=1e-16)
    # general sensing matrix S = [[1 + X1X1, X1X12], [X12X1, 1 + X12X12]] times (x1, x2) -> (x1, x12)
    g = lt.ssm_model("IFO", continuous=True, IFO_X1X1=0.01, IFO_X1X12=0.02, IFO_X12X1=0.03,
                     IFO_X12X12=0.04)
    S = np.array([[1.01, 0.02], [0.03, 1.04]])
    np.testing.assert_allclose(g.D[:, :2], S @ np.array([[1, 0], [-1, 1]]), rtol=1e-15)


# -- case 2: assembled continuous LTP == transfer-function form ------------------------------------

def _tolerance_ratio(H, ref):
    """max |H - ref| / max(1e-9 |ref|, 1e-7 peak|ref|) over all paths (pass: <= 1)."""
    peak = np.abs(ref).max(axis=0)
    tol = np.maximum(np.maximum(1e-9 * np.abs(ref), 1e-7 * peak), 1e-300)
    return float((np.abs(H - ref) / tol).max())


@pytest.mark.parametrize("params", [{}, TRUE_VALUES], ids=["nominal", "true"])
def test_assembled_continuous_ltp_equals_tf_form(params):
    m = lt.ssm_model("LTP", continuous=True, **params)
    Hs = freqresp(m.A, m.B, m.C, m.D, F)
    tf = lt.lpf.tf_model(**params)
    assert tf.input_names == m.input_names and tf.output_names == m.output_names
    Ht = tf.response(F)
    # every injection/noise -> output pair (19 x 12), exact delays against the Padé realisation
    assert _tolerance_ratio(Hs, Ht) <= 1.0
    # the tf form itself against its own extended-precision evaluation
    Hl = T.response(F, T._check_params(params), dtype=np.clongdouble)[0].astype(complex)
    assert _tolerance_ratio(Ht, Hl) <= 1.0


def test_bode_structure_matches_ssm_bode(ltp_c):
    f = [1e-3, 1e-2]
    a = ltp_c.bode(["GUIDANCE.ifo_x1", "DIST_TM"], "DELAY_IFO", f=f)
    b = lt.lpf.tf_model().bode(["GUIDANCE.ifo_x1", "DIST_TM"], "DELAY_IFO", f=f)
    assert list(a) == list(b)
    for k in a:
        assert a[k].yunits == b[k].yunits
        np.testing.assert_allclose(a[k].y, b[k].y, rtol=1e-8)
    assert lt.rebuild(b["DIST_TM.tm2_x->DELAY_IFO.x12"]).equals(b["DIST_TM.tm2_x->DELAY_IFO.x12"])


def test_seed_form_differs_by_the_suspension_reaction():
    f = np.logspace(-4, -1, 30)
    i, o = lt.ssm_model("LTP").input_names.index("GUIDANCE.ifo_x12"), 10  # -> DELAY_IFO.x1
    exact = lt.lpf.tf_model().response(f)
    seed = lt.lpf.tf_model(form="seed").response(f)
    # x12 loop paths are nearly the same; the reaction term m2/msc ~ 4.6e-3 appears in x1
    j12 = lt.ssm_model("LTP").output_names.index("DELAY_IFO.x12")
    np.testing.assert_allclose(seed[:, j12, i], exact[:, j12, i], rtol=1e-2)
    assert np.max(np.abs(seed[:, o, i] - exact[:, o, i])) > 1e-6 * np.max(np.abs(exact[:, o, i]))


def test_discrete_ltp_agrees_with_continuous_within_discretisation_error():
    f = np.logspace(-4, np.log10(0.5), 200)
    md = lt.ssm_model("LTP")
    assert md.timestep == 0.1
    Hd = freqresp(md.A, md.B, md.C, md.D, f, 0.1)
    Hc = lt.lpf.tf_model().response(f)
    peak = np.abs(Hc).max(axis=0)
    rel = np.abs(Hd - Hc) / np.maximum(np.maximum(np.abs(Hc), 1e-3 * peak), 1e-300)
    # stated discretisation error (docs/lpf.md): <= 4 % below 0.5 Hz, largest near the
    # drag-free crossover (controller poles at 0.3 Hz discretised at 10 Hz); x12 loop <= 1e-3
    assert rel.max() < 0.04
    j = md.output_names.index("DELAY_IFO.x12")
    i = md.input_names.index("GUIDANCE.ifo_x12")
    assert rel[:, j, i].max() < 1e-3


# -- case 3: stability ----------------------------------------------------------------------------

@pytest.mark.parametrize("params", [{}, TRUE_VALUES], ids=["nominal", "true"])
@pytest.mark.parametrize("name", ["LTP", "LPF"])
def test_closed_loops_are_stable(name, params):
    c = lt.ssm_model(name, continuous=True, **params).poles()
    assert c.real.max() < 0
    d = lt.ssm_model(name, **params).poles()
    assert np.abs(d).max() < 1


def _margins(m, port):
    """Phase margins (deg) at the gain crossovers of the loop broken at DFACS.<port>."""
    f = np.logspace(-5, np.log10(4.9), 6000)
    S = m.bode(f"TESTSIGNAL.{port}", f"DFACS.{port}", f=f)[f"TESTSIGNAL.{port}->DFACS.{port}"].y
    L = 1 / S - 1
    idx = np.flatnonzero(np.diff(np.sign(np.abs(L) - 1)))
    return f[idx], 180 - np.abs(np.degrees(np.angle(L[idx])))


@pytest.mark.parametrize("continuous", [True, False])
def test_stand_in_controller_margins(continuous):
    m = lt.ssm_model("LTP", continuous=continuous)
    fc, pm = _margins(m, "sc_x")
    assert len(fc) == 1 and 0.05 <= fc[0] <= 0.5 and pm[0] >= 30
    fc, pm = _margins(m, "tm2_x")
    assert len(fc) == 1 and 0.5e-3 <= fc[0] <= 2e-3 and pm[0] >= 30


# -- conventions ----------------------------------------------------------------------------------

def test_stiffness_sign_positive_is_destabilising():
    # open loop, one TM: EOM_TM1_STIFF_XX = k > 0 gives a real pole at +sqrt(k (1 + m1/msc)) rad/s
    eom = lt.ssm_model("EOM", continuous=True, EOM_TM2_STIFF_XX=0.0)
    p = eom.poles()
    k, m1, msc = 1.935e-6, 1.96, 422.7
    assert np.isclose(p.real.max(), np.sqrt(k * (1 + m1 / msc)), rtol=1e-9)
    # and the force per unit mass on TM i is +k_i x_i: the static response solves M(0) x = G F
    # with omega_i^2 = -k_i (LPF.md §1.1 with the sign of ltp_ifo2acc)
    eom = lt.ssm_model("EOM", continuous=True)
    h = eom.bode("SIGNAL_TM.tm1_x", "EOM", f=[0.0])
    k1, k2, m2 = 1.935e-6, 2.0e-6, 1.96
    w1, w2 = -k1, -k2
    M0 = np.array([[w1 * (1 + m1 / msc) + w2 * m2 / msc, w2 * m2 / msc], [w2 - w1, w2]])
    x1, x12 = np.linalg.solve(M0, [1 / m1, -1 / m1])
    assert np.isclose(h["SIGNAL_TM.tm1_x->EOM.tm1_x"].y[0].real, x1, rtol=1e-9)
    assert np.isclose(h["SIGNAL_TM.tm1_x->EOM.tm2_x"].y[0].real, x1 + x12, rtol=1e-9)
    assert x1 < 0    # a push on TM1 is resisted by nothing: the anti-spring makes x1 go the other way


def test_guidance_sign_readout_follows_minus_guidance():
    m = lt.ssm_model("LTP")
    r = m.bode(["GUIDANCE.ifo_x1", "GUIDANCE.ifo_x12"], "DELAY_IFO", f=[1e-6, 1e-4])
    assert abs(r["GUIDANCE.ifo_x1->DELAY_IFO.x1"].y[1] + 1) < 1e-4
    assert abs(r["GUIDANCE.ifo_x12->DELAY_IFO.x12"].y[0] + 1) < 1e-2   # the 1 mHz loop: lower f


def test_commanded_force_signs():
    # drag-free: a positive o1 commands a positive force on the SC (it moves towards TM1);
    # suspension: a positive o12 commands a negative (restoring) force on TM2
    m = lt.ssm_model("DFACS", continuous=True)
    r = m.bode("DELAY_IFO", ["DFACS.sc_x", "DFACS.tm2_x"], f=[10.0])  # above the lead: real
    assert r["DELAY_IFO.x1->DFACS.sc_x"].y[0].real > 0
    assert r["DELAY_IFO.x12->DFACS.tm2_x"].y[0].real < 0


# -- structure, parameters, errors ----------------------------------------------------------------

def test_ports_of_the_assembled_models():
    m = lt.ssm_model("LTP")
    for p in ("GUIDANCE.ifo_x1", "GUIDANCE.ifo_x12", "TESTSIGNAL.tm1_x", "DIST_IFO_READOUT.x1"):
        assert p in m.input_names
    for p in ("DELAY_IFO.x1", "DELAY_IFO.x12", "IFO.x1", "IFO.x12", "DFACS.sc_x", "DFACS.tm2_x"):
        assert p in m.output_names
    lpf = lt.ssm_model("LPF")
    assert "DIST_IFO_READOUT_NOISE.x12" in lpf.input_names
    assert "DIST_IFO_READOUT.x1" not in lpf.input_names and "DIST_IFO_READOUT.x1" in lpf.output_names


def test_discrete_delays_are_exact_sample_delays():
    d = lt.ssm_model("DELAY")
    assert d.timestep == 0.1 and d.nstates == 6
    f = np.array([0.01, 0.3, 1.0])
    h = d.bode("IFO.x1", "DELAY_IFO.x1", f=f)["IFO.x1->DELAY_IFO.x1"].y
    np.testing.assert_allclose(h, np.exp(-2j * np.pi * f * 0.3), rtol=1e-13)
    fe = lt.ssm_model("FEEPS")
    g = fe.bode("DFACS.sc_x", "FEEPS.sc_x", f=[1e-3])["DFACS.sc_x->FEEPS.sc_x"].y[0]
    assert abs(abs(g) - 1) < 1e-12                       # all-pass
    assert abs(-np.angle(g) / (2 * np.pi * 1e-3) - 0.066762) < 1e-6   # Thiran: exact at DC


def test_parameters_listing_and_set_parameters():
    table = lt.lpf.parameters()
    assert table["EOM_SC_M"].value == 422.7 and table["FEEPS_TAU_X"].value == 0.066762
    assert table["EOM_TM2_STIFF_XX"].units == "s^-2" and "stand-in" in table["DFACS_HDF_GAIN"].source
    m = lt.ssm_model("LTP", continuous=True)
    assert set(m.settable_parameters) >= {"FEEPS_XX", "CAPACT_TM2_XX", "IFO_X12X1",
                                          "EOM_TM1_STIFF_XX", "EOM_TM2_STIFF_XX"}
    a = m.set_parameters(**TRUE_VALUES)
    b = lt.ssm_model("LTP", continuous=True, **TRUE_VALUES)
    np.testing.assert_array_equal(a.A, b.A)
    np.testing.assert_array_equal(a.B, b.B)


def test_bad_options_name_the_value():
    with pytest.raises(ParameterError, match="dim=2"):
        lt.ssm_model("LTP", dim=2)
    with pytest.raises(ParameterError, match="version='1999'"):
        lt.ssm_model("LPF", version="1999")
    with pytest.raises(ParameterError, match="EOM_SC_M"):
        lt.ssm_model("LTP", EOM_SC_M=0.0)
    with pytest.raises(ParameterError, match="DELAY_X1"):
        lt.ssm_model("LTP", continuous=True, DELAY_X1=0.0)
    with pytest.raises(ParameterError, match="continuous only"):
        lt.ssm_model("SMD", continuous=False)
    with pytest.raises(ParameterError, match="NOPE"):
        lt.ssm_model("LTP", NOPE=1.0)
