"""More SSM matrices: conversions to/from pole-zero models, predicted PSDs, select over every input
subset, tustin frequency warping, zoh/foh simulation vs scipy.signal.lsim, properties."""

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import signal

import pyltpda as lt
from pyltpda.errors import ParameterError
from pyltpda.testing import assert_rebuilds

G = 9.8
F = np.logspace(-3, 0.3, 25)
S = 2j * np.pi * F


def _h(model, inp, out, f=F):
    return model.bode(inp, out, f=f)[f"{inp}->{out}"].y


def _smd_tf(s, W=0.2, C=0.5, S1=0.0, S2=0.0, B=1.0, D1=0.0):
    return ((1 + S1) + S2 * s) * B / (s**2 + 2 * C * W * s + W**2) + D1


# (model, params, input, output, closed form H(s), DC gain)
PATHS = [
    ("HARMONIC_OSC_1D", {}, "COMMAND.Force", "HARMONIC_OSC_1D.position", lambda s: 1 / (s**2 + s + 1)),
    ("HARMONIC_OSC_1D", {"M": 2.0, "K": 0.5, "VBETA": 0.3}, "COMMAND.Force", "HARMONIC_OSC_1D.position",
     lambda s: 1 / (2 * s**2 + 0.3 * s + 0.5)),
    ("HARMONIC_OSC_1D", {"M": 0.5, "K": 4.0, "VBETA": 5.0}, "COMMAND.Force", "HARMONIC_OSC_1D.position",
     lambda s: 1 / (0.5 * s**2 + 5 * s + 4)),  # over-damped: two real poles
    ("SMD", {}, "CMD.F", "SMD.OBS", lambda s: _smd_tf(s)),
    ("SMD", {"SMD_S2": 0.3}, "CMD.F", "SMD.OBS", lambda s: _smd_tf(s, S2=0.3)),
    ("SMD", {"SMD_S1": 0.5, "SMD_S2": -0.4, "SMD_B": 2.0}, "CMD.F", "SMD.OBS",
     lambda s: _smd_tf(s, S1=0.5, S2=-0.4, B=2.0)),
    ("SMD", {"SMD_W": 0.7, "SMD_C": 0.05}, "DIST_SMD.F", "SMD.OBS", lambda s: _smd_tf(s, W=0.7, C=0.05)),
    ("SMD", {"SMD_D1": 0.3}, "CMD.F", "SMD.OBS", lambda s: _smd_tf(s, D1=0.3)),
    ("SIMPLE_PENDULUM", {}, "COMMAND.F_x", "PENDULUM.x", lambda s: (1 / 5.6) / (s**2 + np.sqrt(G) / 10 * s + G)),
    ("SIMPLE_PENDULUM", {"L": 0.5, "Q": 100.0, "M": 1.0}, "COMMAND.F_x", "PENDULUM.x",
     lambda s: 1 / (s**2 + np.sqrt(G / 0.5) / 100 * s + G / 0.5)),
]
PATH_IDS = [f"{p[0]}-{i}" for i, p in enumerate(PATHS)]


@pytest.mark.parametrize(("name", "params", "inp", "out", "H"), PATHS, ids=PATH_IDS)
def test_to_pzmodel_and_rational_match_closed_form(name, params, inp, out, H):
    m = lt.ssm_model(name, **params)
    want = H(S)
    pz = m.to_pzmodel(inp, out)
    np.testing.assert_allclose(pz.resp(F).y, want, rtol=1e-8)
    np.testing.assert_allclose(pz.gain, H(0.0), rtol=1e-10)  # LTPDA's gain is the DC gain
    rat = m.to_rational(inp, out)
    np.testing.assert_allclose(rat.resp(F).y, want, rtol=1e-8)
    assert pz.iunits == m.inputs[0].ports[0].units or inp.startswith(("DIST", "NOISE"))
    # and back: the SSM of the PZModel has the same response
    back = lt.SSM.from_model(pz)
    np.testing.assert_allclose(_h(back, "INPUT.in", "OUTPUT.out"), want, rtol=1e-8)
    assert_rebuilds(pz)


@pytest.mark.parametrize(("name", "params", "inp", "out", "H"), PATHS, ids=PATH_IDS)
@pytest.mark.parametrize("method", ["zoh", "tustin"])
def test_to_miir_matches_discrete_bode(name, params, inp, out, H, method):
    d = lt.ssm_model(name, **params).discretize(0.1, method=method)
    f = np.linspace(0.01, 4.9, 20)
    np.testing.assert_allclose(d.to_miir(inp, out).resp(f).y, _h(d, inp, out, f=f), rtol=1e-8)


PZ_CASES = [
    {"gain": 2.0, "poles": [1.0]},
    {"gain": 1e-3, "poles": [(20.0, 0.7)], "zeros": [3.0]},
    {"gain": 5.0, "poles": [(0.1, 10.0), 2.0], "zeros": [(1.0, 2.0)]},
    {"gain": -1.0, "poles": [0.5, 0.7, (3.0, 0.6)], "zeros": [0.2]},
]


def _pz_ref(f, gain, poles, zeros=()):
    h = np.full(np.shape(f), complex(gain))
    for p in poles:
        if isinstance(p, tuple):
            f0, q = p
            h = h / (1 - f**2 / f0**2 + 1j * f / (f0 * q))
        else:
            h = h / (1 + 1j * f / p)
    for z in zeros:
        if isinstance(z, tuple):
            f0, q = z
            h = h * (1 - f**2 / f0**2 + 1j * f / (f0 * q))
        else:
            h = h * (1 + 1j * f / z)
    return h


@pytest.mark.parametrize("case", PZ_CASES, ids=range(len(PZ_CASES)))
def test_from_pzmodel_matches_ltpda_convention(case):
    pz = lt.PZModel(**case, iunits="N", ounits="m")
    m = lt.SSM.from_model(pz, inputs="ACT.f", outputs="SENS.x")
    assert m.input_names == ("ACT.f",) and m.output_names == ("SENS.x",)
    assert m.inputs[0].ports[0].units == lt.parse_unit("N")
    np.testing.assert_allclose(_h(m, "ACT.f", "SENS.x"), _pz_ref(F, **case), rtol=1e-9)
    npoles = sum(2 if isinstance(p, tuple) else 1 for p in case["poles"])
    assert m.nstates == npoles
    assert_rebuilds(m)


# -- predicted PSDs ----------------------------------------------------------------------------------

@pytest.mark.parametrize(("name", "params", "inp", "out", "H"), PATHS, ids=PATH_IDS)
@pytest.mark.parametrize("level", [1e-4, 3.0])
def test_continuous_psd_is_h_squared_times_level(name, params, inp, out, H, level):
    m = lt.ssm_model(name, **params)
    p = m.psd(noise_psd={inp: level}, outputs=out, f=F)[out]
    np.testing.assert_allclose(p.y, level * np.abs(H(S)) ** 2, rtol=1e-9)
    assert p.yunits == m.outputs[0].ports[0].units ** 2 / lt.parse_unit("Hz")


@pytest.mark.parametrize("name", ["HARMONIC_OSC_1D", "SMD", "SIMPLE_PENDULUM"])
@pytest.mark.parametrize("dt", [0.05, 0.4])
@pytest.mark.parametrize("var", [0.5, 2.0])
def test_discrete_psd_is_two_sigma2_dt_h_squared(name, dt, var):
    d = lt.ssm_model(name).discretize(dt)
    inp, out = d.input_names[0], d.output_names[0]
    f = np.linspace(0.0, 0.45 / dt, 15)
    p = d.psd(noise={inp: var}, f=f)[out]
    np.testing.assert_allclose(p.y, 2 * var * dt * np.abs(_h(d, inp, out, f=f)) ** 2, rtol=1e-10)


def test_psd_of_two_independent_inputs_adds():
    m = lt.ssm_model("SMD", SMD_S2=0.2)
    a, b = 0.7, 2.5
    both = m.psd(noise_psd={"CMD.F": a, "DIST_SMD.S": b}, f=F)["SMD.OBS"].y
    want = a * np.abs(_h(m, "CMD.F", "SMD.OBS")) ** 2 + b * np.abs(_h(m, "DIST_SMD.S", "SMD.OBS")) ** 2
    np.testing.assert_allclose(both, want, rtol=1e-10)


@pytest.mark.parametrize(("bad", "msg"), [("CMD.Q", "closest: CMD.F"), ("DIST_SMD.G", "closest: DIST_SMD"),
                                          ("NOPE", r"available: CMD, DIST_SMD")])
def test_psd_unknown_noise_port(bad, msg):
    with pytest.raises(ParameterError, match=rf"unknown noise_psd input '{bad}'.*{msg}"):
        lt.ssm_model("SMD").psd(noise_psd={bad: 1.0}, f=F)


def test_psd_needs_noise():
    with pytest.raises(ParameterError, match="noise"):
        lt.ssm_model("SMD").psd(f=F)


# -- select over every subset of the inputs -----------------------------------------------------------

SMD_IN = ("CMD.F", "DIST_SMD.F", "DIST_SMD.S")
SUBSETS = [list(c) for r in (1, 2, 3) for c in itertools.combinations(SMD_IN, r)]


@pytest.mark.parametrize("subset", SUBSETS, ids=["+".join(s) for s in SUBSETS])
@pytest.mark.parametrize("method", [None, "internal", "tustin"])
def test_select_inputs_keeps_responses(subset, method):
    m = lt.ssm_model("SMD", SMD_S1=0.2, SMD_S2=0.3, SMD_D1=0.1)
    if method:
        m = m.discretize(0.2, method=method)
    f = np.linspace(0.01, 2.0, 9)
    sel = m.select(inputs=subset)
    assert sel.input_names == tuple(n for n in SMD_IN if n in subset)
    for inp in subset:
        np.testing.assert_array_equal(_h(sel, inp, "SMD.OBS", f=f), _h(m, inp, "SMD.OBS", f=f))
    assert sel.nstates == 2 and sel.timestep == m.timestep
    np.testing.assert_array_equal(sel.B, m.B[:, [SMD_IN.index(n) for n in sel.input_names]])


@pytest.mark.parametrize("states", [["SMD.x"], ["SMD.xdot"], ["SMD"]])
def test_select_states_keeps_rows(states):
    m = lt.ssm_model("SMD")
    sel = m.select(states=states)
    keep = [i for i, n in enumerate(m.state_names) if any(n == s or n.startswith(s + ".") for s in states)]
    np.testing.assert_array_equal(sel.A, m.A[np.ix_(keep, keep)])


# -- tustin is exactly the warped continuous response -------------------------------------------------

@pytest.mark.parametrize(("name", "params", "inp", "out", "H"), PATHS, ids=PATH_IDS)
@pytest.mark.parametrize("dt", [0.05, 0.5, 2.0])
def test_tustin_equals_frequency_warped_continuous(name, params, inp, out, H, dt):
    d = lt.ssm_model(name, **params).discretize(dt, method="tustin")
    f = np.linspace(0.0, 0.49 / dt, 21)
    s_warped = 1j * (2 / dt) * np.tan(np.pi * f * dt)
    want = H(s_warped)
    np.testing.assert_allclose(_h(d, inp, out, f=f), want, rtol=1e-9, atol=1e-12 * np.max(np.abs(want)))


# -- zoh / foh simulation equals the continuous response to held / interpolated inputs ----------------

@pytest.mark.parametrize("name", ["HARMONIC_OSC_1D", "SMD", "SIMPLE_PENDULUM"])
@pytest.mark.parametrize(("method", "interp"), [("zoh", False), ("foh", True)])
@pytest.mark.parametrize("dt", [0.05, 0.3])
def test_simulation_equals_lsim(name, method, interp, dt):
    m = lt.ssm_model(name)
    d = m.discretize(dt, method=method)
    N = 300
    rng = np.random.default_rng(int(dt * 100) + len(name))
    U = rng.standard_normal((N, m.ninputs))
    # foh's discrete state is x − Γ₂u: a zero discrete initial state is the continuous zero state only
    # when u[0] = 0
    U[0] = 0.0
    t = np.arange(N) * dt
    _, y_ref, _ = signal.lsim((m.A, m.B, m.C, m.D), U, t, interp=interp)
    units = [p.units for b in d.inputs for p in b.ports]
    ins = {n: lt.TimeSeries(U[:, k], fs=1 / dt, yunits=units[k]) for k, n in enumerate(d.input_names)}
    y = d.simulate(ins)[d.output_names[0]].y
    y_ref = np.asarray(y_ref).reshape(N, -1)[:, 0]
    np.testing.assert_allclose(y, y_ref, rtol=0, atol=1e-9 * np.max(np.abs(y_ref)))


# -- properties -------------------------------------------------------------------------------------------

@settings(max_examples=20, deadline=None)
@given(st.floats(0.2, 5.0), st.floats(0.2, 5.0), st.floats(0.05, 3.0), st.floats(0.01, 1.0),
       st.sampled_from(["internal", "zoh", "foh", "tustin"]))
def test_discrete_poles_are_mapped_continuous_poles(M, K, VBETA, dt, method):
    m = lt.ssm_model("HARMONIC_OSC_1D", M=M, K=K, VBETA=VBETA)
    p = np.sort_complex(np.roots([M, VBETA, K]))
    z = np.exp(p * dt) if method != "tustin" else (1 + p * dt / 2) / (1 - p * dt / 2)
    got = np.sort_complex(m.discretize(dt, method=method).poles())
    np.testing.assert_allclose(got, np.sort_complex(z), rtol=1e-9, atol=1e-12)


@settings(max_examples=20, deadline=None)
@given(st.floats(0.1, 3.0), st.floats(0.1, 3.0), st.floats(0.01, 0.5), st.floats(0.01, 0.5))
def test_series_is_product_and_parallel_is_sum(w1, w2, z1, z2):
    def sec(inp, out, w, z, blk):
        return lt.SSM(A=[[0, 1], [-w**2, -2 * z * w]], B=[[0], [w**2]], C=[[1, 0]],
                      inputs=[lt.Block(inp, [("u", "m")])], states=[lt.Block(blk, ["p", "v"])],
                      outputs=[lt.Block(out, [("u", "m")])])
    h1 = w1**2 / (S**2 + 2 * z1 * w1 * S + w1**2)
    h2 = w2**2 / (S**2 + 2 * z2 * w2 * S + w2**2)
    ser = sec("A", "B", w1, z1, "X1").series(sec("B", "C", w2, z2, "X2"))
    np.testing.assert_allclose(_h(ser, "A.u", "C.u"), h1 * h2, rtol=1e-8, atol=1e-12 * np.max(np.abs(h1 * h2)))
    par = sec("A", "B", w1, z1, "X1").parallel(sec("A", "B", w2, z2, "X2"))
    np.testing.assert_allclose(_h(par, "A.u", "B.u"), h1 + h2, rtol=1e-8, atol=1e-12 * np.max(np.abs(h1 + h2)))


@settings(max_examples=15, deadline=None)
@given(st.integers(1, 199), st.sampled_from(["internal", "zoh", "foh", "tustin"]),
       st.sampled_from(["HARMONIC_OSC_1D", "SMD", "SIMPLE_PENDULUM"]), st.integers(0, 2**31))
def test_continuation_from_any_cut_and_initial_state(cut, method, name, seed):
    d = lt.ssm_model(name).discretize(0.1, method=method)
    rng = np.random.default_rng(seed)
    U = rng.standard_normal((200, d.ninputs))
    x0 = rng.standard_normal(d.nstates)
    units = [p.units for b in d.inputs for p in b.ports]

    def run(sl, start):
        ins = {n: lt.TimeSeries(U[sl, k], fs=10.0, yunits=units[k]) for k, n in enumerate(d.input_names)}
        return d.simulate(ins, x0=start)[d.output_names[0]]

    full = run(slice(0, 200), x0)
    first = run(slice(0, cut), x0)
    second = run(slice(cut, 200), first.procinfo["final_state"])
    scale = np.max(np.abs(full.y))
    np.testing.assert_allclose(np.concatenate([first.y, second.y]), full.y, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(second.procinfo["final_state"], full.procinfo["final_state"], rtol=1e-11,
                               atol=1e-13)
