"""assemble, series, parallel, append, select, minreal: against closed-form transfer functions."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import pyltpda as lt
from pyltpda.errors import ParameterError, UnitsError
from pyltpda.testing import assert_rebuilds, assert_script_replays

F = np.logspace(-3, 1, 100)
S = 2j * np.pi * F


def tf(model, inp, out, f=F):
    return model.bode(inp, out, f=f)[f"{inp}->{out}"].y


def plant(D=0.0):
    """P(s) = 1/(s² + 0.2 s + 1) + D : force [N] → position [m]."""
    return lt.SSM(A=[[0, 1], [-1, -0.2]], B=[[0], [1]], C=[[1, 0]], D=[[D]],
                  inputs=[lt.Block("ACT", [("f", "N")])], states=[lt.Block("PLANT", ["x", "v"])],
                  outputs=[lt.Block("SENS", [("x", "m")])], name="plant")


def controller(k=3.0, a=0.5, b=5.0, units_in="m"):
    """u = -C(s) y + d, C(s) = k (s + a)/(s + b)."""
    return lt.SSM(A=[[-b]], B=[[1.0, 0.0]], C=[[-k * (a - b)]], D=[[-k, 1.0]],
                  inputs=[lt.Block("SENS", [("x", units_in)]), lt.Block("DIST", [("f", "N")])],
                  states=[lt.Block("CTRL", ["z"])], outputs=[lt.Block("ACT", [("f", "N")])],
                  name="ctrl")


def P_of(s, D=0.0):
    return 1 / (s**2 + 0.2 * s + 1) + D


def C_of(s, k=3.0, a=0.5, b=5.0):
    return k * (s + a) / (s + b)


def test_closed_loop_equals_feedback_formula():
    loop = lt.assemble(plant(), controller())
    assert loop.input_names == ("DIST.f",)
    assert loop.state_names == ("PLANT.x", "PLANT.v", "CTRL.z")
    assert loop.output_names == ("SENS.x", "ACT.f")
    P, C = P_of(S), C_of(S)
    np.testing.assert_allclose(tf(loop, "DIST.f", "SENS.x"), P / (1 + P * C), rtol=1e-10, atol=0)
    np.testing.assert_allclose(tf(loop, "DIST.f", "ACT.f"), 1 / (1 + P * C), rtol=1e-10, atol=0)
    # order of the models does not matter for the response
    loop2 = lt.assemble(controller(), plant())
    np.testing.assert_allclose(tf(loop2, "DIST.f", "SENS.x"), P / (1 + P * C), rtol=1e-10)
    assert_rebuilds(loop)
    assert_script_replays(loop)


def test_algebraic_loop_closed_through_feedthrough():
    loop = lt.assemble(plant(D=0.5), controller())
    P, C = P_of(S, 0.5), C_of(S)
    np.testing.assert_allclose(tf(loop, "DIST.f", "SENS.x"), P / (1 + P * C), rtol=1e-10)


def test_singular_algebraic_loop_is_an_error():
    a = lt.SSM(D=[[1.0]], inputs=[lt.Block("U", ["u"])], outputs=[lt.Block("Y", ["y"])])
    b = lt.SSM(D=[[1.0]], inputs=[lt.Block("Y", ["y"])], outputs=[lt.Block("U", ["u"])])
    with pytest.raises(ParameterError, match="algebraic loop is singular"):
        lt.assemble(a, b)


def test_assemble_bad_inputs():
    with pytest.raises(UnitsError, match=r"SENS.x \[m\].*SENS.x \[V\]"):
        lt.assemble(plant(), controller(units_in="V"))
    three = lt.SSM(D=np.ones((1, 2)), inputs=[lt.Block("SENS", ["x", "y"])],
                   outputs=[lt.Block("OUT3", ["o"])])
    with pytest.raises(ParameterError, match="has 2 ports.*has 1 ports"):
        lt.assemble(plant(), three)
    other_name = lt.SSM(D=[[1.0]], inputs=[lt.Block("SENS", [("pos", "m")])],
                        outputs=[lt.Block("O", ["o"])])
    with pytest.raises(ParameterError, match="no output port of the same name"):
        lt.assemble(plant(), other_name)
    with pytest.raises(ParameterError, match="different timesteps"):
        lt.assemble(plant().discretize(0.1), controller().discretize(0.2))
    with pytest.raises(ParameterError, match="duplicate state block 'PLANT'"):
        lt.assemble(plant(), plant().select(inputs=[]).set_name("p2"))
    with pytest.raises(ParameterError, match="unknown output"):
        lt.assemble(plant(), controller(), connect=[("NOPE.x", "DIST.f")])


def test_explicit_connection():
    # Feed the controller's command into DIST as well: u = -C y + u  → only via explicit connect.
    gain = lt.SSM(D=[[0.5]], inputs=[lt.Block("G_IN", [("x", "m")])],
                  outputs=[lt.Block("G_OUT", [("f", "N")])], name="gain")
    loop = lt.assemble(plant(), controller(), gain, connect=[("SENS.x", "G_IN.x"), ("G_OUT.f", "DIST.f")])
    assert loop.input_names == ()
    # closed loop with u = -(C + 0.5) y: poles of 1 + P (C + 0.5) = 0
    P = P_of(S)
    loop2 = lt.assemble(plant(), controller(), gain, connect=[("SENS.x", "G_IN.x")])
    h = tf(loop2, "DIST.f", "SENS.x")
    np.testing.assert_allclose(h, P / (1 + P * C_of(S)), rtol=1e-10)
    # u = -C y + 0.5 y: closed-loop poles are the roots of (s² + 0.2 s + 1)(s + 5) + 3 (s + 0.5) - 0.5 (s + 5)
    char = np.polyadd(np.polymul([1, 0.2, 1], [1, 5.0]), np.polysub([3.0, 1.5], [0.5, 2.5]))
    expected = np.sort_complex(np.roots(char))
    np.testing.assert_allclose(np.sort_complex(loop.poles()), expected, rtol=1e-10)


def test_shared_unconnected_inputs_merge():
    a = lt.SSM(A=[[-1.0]], B=[[1.0]], C=[[1.0]], inputs=[lt.Block("CMD", [("u", "N")])],
               states=[lt.Block("SA", ["x"])], outputs=[lt.Block("YA", ["y"])])
    b = lt.SSM(A=[[-2.0]], B=[[1.0]], C=[[1.0]], inputs=[lt.Block("CMD", [("u", "N")])],
               states=[lt.Block("SB", ["x"])], outputs=[lt.Block("YB", ["y"])])
    m = lt.assemble(a, b)
    assert m.input_names == ("CMD.u",)
    np.testing.assert_allclose(m.B, [[1.0], [1.0]])
    c = lt.SSM(D=[[1.0]], inputs=[lt.Block("CMD", [("u", "V")])], outputs=[lt.Block("YC", ["y"])])
    with pytest.raises(ParameterError, match=r"share the unconnected input block 'CMD' with different ports.*\[V\]"):
        lt.assemble(a, c)


def test_series_parallel_append():
    p, c = plant(), controller().select(inputs="SENS")
    # series: plant output SENS.x [m] → controller input SENS.x [m]
    ser = p.series(c)
    np.testing.assert_allclose(tf(ser, "ACT.f", "ACT.f"), -C_of(S) * P_of(S), rtol=1e-10)
    q = lt.SSM(A=[[-3.0]], B=[[1.0]], C=[[2.0]], inputs=[lt.Block("ACT", [("f", "N")])],
               states=[lt.Block("Q", ["q"])], outputs=[lt.Block("SENS", [("x", "m")])])
    par = p.parallel(q)
    np.testing.assert_allclose(tf(par, "ACT.f", "SENS.x"), P_of(S) + 2 / (S + 3), rtol=1e-10)
    app = lt.ssm.append(p, c.set_name("c"))
    assert app.nstates == 3 and app.ninputs == 2 and app.noutputs == 2
    assert lt.rebuild(app).equals(app) and lt.rebuild(par).equals(par)
    with pytest.raises(UnitsError):
        p.series(lt.SSM(D=[[1.0]], inputs=[lt.Block("I", [("x", "s")])]))


def test_select_and_minreal():
    loop = lt.assemble(lt.ssm_model("HARMONIC_OSC_1D"),
                       lt.SSM(D=[[-2.0]], inputs=[lt.Block("HARMONIC_OSC_1D", [("position", "m")])],
                              outputs=[lt.Block("COMMAND", [("Force", "N")])]))
    sel = loop.select(inputs="NOISE.readout", outputs="harmonic_osc_1d.position")
    assert sel.input_names == ("NOISE.readout",) and sel.output_names == ("HARMONIC_OSC_1D.position",)
    # readout noise n: y = x + n, F = -2y, x = P F → y = n / (1 + 2P)
    P = 1 / (S**2 + S + 1)
    np.testing.assert_allclose(tf(sel, "NOISE.readout", "HARMONIC_OSC_1D.position"), 1 / (1 + 2 * P),
                               rtol=1e-10)
    # an unobservable extra state is removed by minreal, the response is unchanged
    extra = lt.ssm.append(sel, lt.SSM(A=[[-1.0]], B=[[0.0]], C=[[0.0]],
                                      inputs=[lt.Block("X_IN", ["u"])], states=[lt.Block("X", ["x"])],
                                      outputs=[lt.Block("X_OUT", ["y"])]))
    red = extra.minreal()
    assert red.state_names == ("HARMONIC_OSC_1D.x", "HARMONIC_OSC_1D.xdot")
    np.testing.assert_allclose(tf(red, "NOISE.readout", "HARMONIC_OSC_1D.position"),
                               tf(extra, "NOISE.readout", "HARMONIC_OSC_1D.position"), rtol=1e-13)
    with pytest.raises(ParameterError, match="closest"):
        loop.select(outputs="HARMONIC_OSC_1D.positon")


def test_set_parameters_through_assembled_loop():
    ctrl = lt.SSM(D=[[-2.0]], inputs=[lt.Block("HARMONIC_OSC_1D", [("position", "m")])],
                  outputs=[lt.Block("COMMAND", [("Force", "N")])])
    loop = lt.assemble(lt.ssm_model("HARMONIC_OSC_1D"), ctrl).select(inputs="NOISE").discretize(0.05)
    changed = loop.set_parameters(K=3.0)
    direct = lt.assemble(lt.ssm_model("HARMONIC_OSC_1D", K=3.0), ctrl).select(inputs="NOISE").discretize(0.05)
    np.testing.assert_array_equal(changed.A, direct.A)
    np.testing.assert_array_equal(changed.C, direct.C)
    assert changed.parameters["K"].value == 3.0 and loop.parameters["K"].value == 1.0
    assert changed.set_parameters(K=1.0).equals(loop.set_parameters(K=1.0))
    assert_rebuilds(changed)


def test_chain_against_python_control():
    import control
    blocks = []
    for k in range(6):
        a = -0.3 - 0.1 * k
        blocks.append(lt.SSM(A=[[0, 1], [-1 - k, a]], B=[[0], [1]], C=[[1, 0.1]],
                             inputs=[lt.Block(f"S{k}", ["u"])], states=[lt.Block(f"X{k}", ["p", "v"])],
                             outputs=[lt.Block(f"S{k + 1}", ["u"])]))
    chain = lt.assemble(*blocks).select(outputs="S6.u")
    f = np.logspace(-3, -0.5, 60)
    s = 2j * np.pi * f
    systems = [control.ss(b.A, b.B, b.C, b.D, inputs=f"s{k}", outputs=f"s{k + 1}")
               for k, b in enumerate(blocks)]
    ref = control.interconnect(systems, inplist="s0", outlist="s6")
    h = tf(chain, "S0.u", "S6.u", f=f)
    np.testing.assert_allclose(h, np.squeeze(ref(s)), rtol=1e-9)
    analytic = np.prod([(1 + 0.1 * s) / (s**2 + (0.3 + 0.1 * k) * s + 1 + k) for k in range(6)], axis=0)
    np.testing.assert_allclose(h, analytic, rtol=1e-10)


@given(st.floats(0.1, 10), st.floats(0.01, 2), st.floats(0.1, 10))
def test_feedback_property(k, a, b):
    loop = lt.assemble(plant(), controller(k=k, a=a, b=b))
    f = np.logspace(-2, 1, 7)
    s = 2j * np.pi * f
    P, C = P_of(s), C_of(s, k, a, b)
    np.testing.assert_allclose(tf(loop, "DIST.f", "SENS.x", f=f), P / (1 + P * C), rtol=1e-8)


def _random_network(seed, nmodels=12):
    """A dozen random subsystems with feed-through, wired in a ring plus cross links by block names."""
    rng = np.random.default_rng(seed)
    models = []
    for k in range(nmodels):
        n = int(rng.integers(1, 4))
        A = rng.standard_normal((n, n)) - 3 * np.eye(n)
        ins = [lt.Block(f"L{k}", [("s", "m")])]
        if k % 3 == 0:
            ins.append(lt.Block(f"EXT{k}", [("u", "m")]))
        m = sum(len(b) for b in ins)
        models.append(lt.SSM(A=A, B=rng.standard_normal((n, m)), C=rng.standard_normal((2, n)),
                             D=0.3 * rng.standard_normal((2, m)), inputs=ins,
                             states=[lt.Block(f"X{k}", [f"x{i}" for i in range(n)])],
                             outputs=[lt.Block(f"L{(k + 1) % nmodels}", [("s", "m")]),
                                      lt.Block(f"OUT{k}", [("y", "m")])]))
    return models


def _network_reference(models, f):
    """Frequency-domain solution of the same network: y = H u, u = P y + R v  ⇒  (I − H P) y = H R v."""
    from pyltpda.ssm._linalg import freqresp

    hs = [freqresp(m.A, m.B, m.C, m.D, f) for m in models]
    p_tot = sum(m.noutputs for m in models)
    m_tot = sum(m.ninputs for m in models)
    out_names = [n for m in models for n in m.output_names]
    in_names = [n for m in models for n in m.input_names]
    ext = [i for i, n in enumerate(in_names) if n.split(".")[0] not in {o.split(".")[0] for o in out_names}]
    P = np.zeros((m_tot, p_tot))
    for i, n in enumerate(in_names):
        if n in out_names:
            P[i, out_names.index(n)] = 1
    R = np.zeros((m_tot, len(ext)))
    R[ext, range(len(ext))] = 1
    res = []
    for k in range(len(f)):
        Hk = np.zeros((p_tot, m_tot), dtype=complex)
        r = c = 0
        for h in hs:
            Hk[r:r + h.shape[1], c:c + h.shape[2]] = h[k]
            r += h.shape[1]
            c += h.shape[2]
        res.append(np.linalg.solve(np.eye(p_tot) - Hk @ P, Hk @ R))
    return np.array(res), out_names, [in_names[i] for i in ext]


@pytest.mark.parametrize("dense_limit", [0, 10_000])
def test_dozen_subsystem_network_with_algebraic_loops(monkeypatch, dense_limit):
    from pyltpda.ssm import _core

    monkeypatch.setattr(_core, "_DENSE_LIMIT", dense_limit)  # exercise the sparse and the dense path
    models = _random_network(7)
    net = lt.assemble(*models)
    f = np.logspace(-2, 1, 20)
    ref, outs, ins = _network_reference(models, f)
    assert list(net.input_names) == ins and list(net.output_names) == outs
    H = np.stack([np.stack([net.bode(i, o, f=f)[f"{i}->{o}"].y for i in ins], axis=-1) for o in outs],
                 axis=1)
    np.testing.assert_allclose(H, ref, rtol=1e-9, atol=1e-12 * np.max(np.abs(ref)))


def test_numerical_minreal_removes_a_duplicated_subsystem():
    p = plant()
    q = lt.SSM(A=p.A, B=p.B, C=p.C, inputs=p.inputs, states=[lt.Block("COPY", ["x", "v"])],
               outputs=p.outputs)
    twice = p.parallel(q)                      # H = 2 P, four states but only two are needed
    assert twice.minreal().nstates == 4        # structurally everything is connected
    red = twice.minreal(method="numerical")
    assert red.nstates == 2 and red.state_names == ("MINREAL.x1", "MINREAL.x2")
    np.testing.assert_allclose(tf(red, "ACT.f", "SENS.x"), 2 * P_of(S), rtol=1e-10)
    np.testing.assert_allclose(np.sort_complex(red.poles()), np.sort_complex(p.poles()), rtol=1e-10)
    with pytest.raises(ParameterError, match="method='kalman'"):
        twice.minreal(method="kalman")
    assert_rebuilds(red)
