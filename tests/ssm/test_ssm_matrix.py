"""Matrices over the SSM parameter space: built-in models vs closed forms, discretisation vs scipy and
LTPDA's formula, simulation vs scipy.signal.dlsim, continuation, chains/loops, errors, round trips."""

import itertools

import numpy as np
import pytest
from scipy import linalg, signal
from scipy.signal import cont2discrete

import pyltpda as lt
from pyltpda.errors import ParameterError
from pyltpda.testing import assert_rebuilds, assert_script_replays

G = 9.8
F = np.logspace(-3, 0.5, 40)
S = 2j * np.pi * F


def _h(model, inp, out, f=F):
    return model.bode(inp, out, f=f)[f"{inp}->{out}"].y


# -- built-in models against their closed-form transfer functions ----------------------------------

HO_CASES = list(itertools.product([0.5, 1.0, 3.0], [0.2, 1.0, 5.0], [0.1, 1.0, 2.5]))


@pytest.mark.parametrize(("M", "K", "VBETA"), HO_CASES)
def test_harmonic_osc_transfer_functions(M, K, VBETA):
    m = lt.ssm_model("HARMONIC_OSC_1D", M=M, K=K, VBETA=VBETA)
    np.testing.assert_allclose(_h(m, "COMMAND.Force", "HARMONIC_OSC_1D.position"),
                               1 / (M * S**2 + VBETA * S + K), rtol=1e-11, atol=0)
    np.testing.assert_allclose(_h(m, "NOISE.readout", "HARMONIC_OSC_1D.position"), np.ones_like(S),
                               rtol=0, atol=1e-15)
    np.testing.assert_allclose(np.sort_complex(m.poles()), np.sort_complex(np.roots([M, VBETA, K])),
                               rtol=1e-12, atol=1e-14)


SMD_DEFAULTS = {"SMD_W": 0.2, "SMD_C": 0.5, "SMD_S1": 0.0, "SMD_S2": 0.0, "SMD_B": 1.0, "SMD_D1": 0.0}
SMD_OVERRIDES = [{}, {"SMD_W": 0.05}, {"SMD_W": 1.7}, {"SMD_C": 0.01}, {"SMD_C": 2.0}, {"SMD_S1": 0.3},
                 {"SMD_S1": -0.9}, {"SMD_S2": 0.4}, {"SMD_S2": -2.0}, {"SMD_B": 3.5}, {"SMD_B": -0.2},
                 {"SMD_D1": 0.7}, {"SMD_D1": -1.1},
                 {"SMD_W": 0.9, "SMD_C": 0.1, "SMD_S1": 0.2, "SMD_S2": 0.5, "SMD_B": 2.0, "SMD_D1": 0.3}]


@pytest.mark.parametrize("over", SMD_OVERRIDES, ids=lambda d: ",".join(f"{k}={v}" for k, v in d.items()) or "defaults")
def test_smd_transfer_functions(over):
    p = {**SMD_DEFAULTS, **over}
    m = lt.ssm_model("SMD", **over)
    W, C, S1, S2, B, D1 = (p[k] for k in ("SMD_W", "SMD_C", "SMD_S1", "SMD_S2", "SMD_B", "SMD_D1"))
    den = S**2 + 2 * C * W * S + W**2
    sens = (1 + S1) + S2 * S
    np.testing.assert_allclose(_h(m, "CMD.F", "SMD.OBS"), sens * B / den + D1, rtol=1e-10, atol=1e-13)
    np.testing.assert_allclose(_h(m, "DIST_SMD.F", "SMD.OBS"), sens / den, rtol=1e-10, atol=1e-13)
    np.testing.assert_allclose(_h(m, "DIST_SMD.S", "SMD.OBS"), np.ones_like(S), rtol=0, atol=1e-14)
    np.testing.assert_allclose(np.sort_complex(m.poles()),
                               np.sort_complex(np.roots([1, 2 * C * W, W**2])), rtol=1e-10, atol=1e-14)
    for k, v in p.items():
        assert m.parameters[k].value == v


PEND_CASES = list(itertools.product([1.0, 5.6, 20.0], [0.25, 1.0, 4.0], [0.7, 10.0, 1e3]))


@pytest.mark.parametrize(("M", "L", "Q"), PEND_CASES)
def test_simple_pendulum_transfer_function(M, L, Q):
    m = lt.ssm_model("SIMPLE_PENDULUM", M=M, L=L, Q=Q)
    w0 = np.sqrt(G / L)
    want = (1 / M) / (S**2 + w0 / Q * S + w0**2)
    np.testing.assert_allclose(_h(m, "COMMAND.F_x", "PENDULUM.x"), want, rtol=1e-9, atol=0)
    # resonance at f0 = sqrt(g/L)/(2π): |H| = Q/(M ω0²)
    f0 = w0 / (2 * np.pi)
    np.testing.assert_allclose(np.abs(_h(m, "COMMAND.F_x", "PENDULUM.x", f=[f0])), [Q / (M * w0**2)],
                               rtol=1e-10)


@pytest.mark.parametrize(("name", "inp", "out", "units"), [
    ("HARMONIC_OSC_1D", "COMMAND.Force", "HARMONIC_OSC_1D.position", "m N^-1"),
    ("HARMONIC_OSC_1D", "NOISE.readout", "HARMONIC_OSC_1D.position", ""),
    ("SMD", "DIST_SMD.S", "SMD.OBS", ""),
    ("SIMPLE_PENDULUM", "COMMAND.F_x", "PENDULUM.x", "m N^-1")])
def test_bode_units_are_output_over_input(name, inp, out, units):
    r = lt.ssm_model(name).bode(inp, out, f=[0.1])[f"{inp}->{out}"]
    assert r.yunits == lt.parse_unit(units)
    assert r.xunits == lt.parse_unit("Hz")


# -- set_parameters on every model × every parameter equals building with that parameter -----------

SET_CASES = [("HARMONIC_OSC_1D", k, v) for k, v in (("M", 2.5), ("K", 0.3), ("VBETA", 0.05))] + \
            [("SMD", k, v) for k, v in (("SMD_W", 0.6), ("SMD_C", 0.2), ("SMD_S1", 0.1), ("SMD_S2", 0.3),
                                        ("SMD_B", 4.0), ("SMD_D1", 0.25))] + \
            [("SIMPLE_PENDULUM", k, v) for k, v in (("M", 2.0), ("L", 0.5), ("Q", 30.0))]


@pytest.mark.parametrize(("name", "param", "value"), SET_CASES)
@pytest.mark.parametrize("dt", [None, 0.2])
def test_set_parameters_equals_direct_build(name, param, value, dt):
    base = lt.ssm_model(name)
    direct = lt.ssm_model(name, **{param: value})
    if dt is not None:
        base, direct = base.discretize(dt), direct.discretize(dt)
    changed = base.set_parameters(**{param: value})
    for got, want in zip((changed.A, changed.B, changed.C, changed.D),
                         (direct.A, direct.B, direct.C, direct.D), strict=True):
        np.testing.assert_array_equal(got, want)
    assert changed.parameters[param].value == value
    assert base.parameters[param].value != value  # original untouched
    assert_rebuilds(changed)


@pytest.mark.parametrize(("name", "settable"), [("HARMONIC_OSC_1D", "K, M, VBETA"),
                                                ("SIMPLE_PENDULUM", "L, M, Q")])
@pytest.mark.parametrize("bad", ["X", "KK", "mass", "SMD_W"])
def test_set_parameters_unknown_name_lists_settable(name, settable, bad):
    with pytest.raises(ParameterError, match=f"unknown parameter '{bad}'.*settable: {settable}"):
        lt.ssm_model(name).set_parameters(**{bad: 1.0})


@pytest.mark.parametrize("name", ["HARMONIC_OSC_1D", "SMD", "SIMPLE_PENDULUM"])
@pytest.mark.parametrize("bad", ["x", None, [1.0, 2.0]])
def test_builtin_parameter_must_be_real(name, bad):
    param = next(iter(lt.ssm_models()[name]["parameters"]))
    with pytest.raises(ParameterError, match=param):
        lt.ssm_model(name, **{param: bad})


# -- discretisation: every method × dt × model -------------------------------------------------------

MODELS = {"HARMONIC_OSC_1D": {"M": 2.0, "K": 0.5, "VBETA": 0.3},
          "SMD": {"SMD_S1": 0.1, "SMD_S2": 0.3, "SMD_D1": 0.2, "SMD_W": 0.4},
          "SIMPLE_PENDULUM": {"L": 2.0}}
DTS = [0.01, 0.1, 0.37, 1.3]


@pytest.mark.parametrize("name", list(MODELS))
@pytest.mark.parametrize("dt", DTS)
@pytest.mark.parametrize(("method", "scipy_method"), [("zoh", "zoh"), ("foh", "foh"), ("tustin", "bilinear")])
def test_discretize_matches_scipy(name, dt, method, scipy_method):
    m = lt.ssm_model(name, **MODELS[name])
    ref = cont2discrete((m.A, m.B, m.C, m.D), dt, method=scipy_method)
    d = m.discretize(dt, method=method)
    assert d.timestep == dt and d.is_discrete
    for got, want in zip((d.A, d.B, d.C, d.D), ref[:4], strict=True):
        np.testing.assert_allclose(got, want, rtol=1e-11, atol=1e-13)


@pytest.mark.parametrize("name", list(MODELS))
@pytest.mark.parametrize("dt", DTS)
@pytest.mark.parametrize("antialias", [True, False])
def test_internal_method_ltpda_formula(name, dt, antialias):
    m = lt.ssm_model(name, **MODELS[name])
    A, B, C, D = m.A, m.B, m.C, m.D
    n = A.shape[0]
    Ad = linalg.expm(A * dt)
    # ∫0^dt e^{Aτ} dτ = A⁻¹(e^{A dt} − I) (A is invertible for every model here)
    Bd = np.linalg.solve(A, Ad - np.eye(n)) @ B
    d = m.discretize(dt, antialias=antialias)
    np.testing.assert_allclose(d.A, Ad, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(d.B, Bd, rtol=1e-9, atol=1e-13)
    if antialias:
        np.testing.assert_allclose(d.C, C @ (np.eye(n) + Ad) / 2, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(d.D, D + C @ Bd / 2, rtol=1e-9, atol=1e-13)
    else:
        np.testing.assert_array_equal(d.C, C)
        np.testing.assert_array_equal(d.D, D)


@pytest.mark.parametrize("name", list(MODELS))
@pytest.mark.parametrize("method", ["internal", "zoh", "foh", "tustin"])
def test_discrete_bode_is_z_transform(name, method):
    """H(e^{iωT}) = C (zI − A)⁻¹ B + D evaluated independently, every input/output pair."""
    dt = 0.25
    d = lt.ssm_model(name, **MODELS[name]).discretize(dt, method=method)
    f = np.linspace(0.0, 0.5 / dt, 17)[:-1]
    z = np.exp(2j * np.pi * f * dt)
    n = d.nstates
    want = np.array([d.C @ np.linalg.solve(zk * np.eye(n) - d.A, d.B) + d.D for zk in z])
    for i, inp in enumerate(d.input_names):
        for o, out in enumerate(d.output_names):
            np.testing.assert_allclose(_h(d, inp, out, f=f), want[:, o, i], rtol=1e-10,
                                       atol=1e-13 * np.max(np.abs(want[:, o, i])) + 1e-300)


@pytest.mark.parametrize("method", ["internal", "zoh", "foh", "tustin"])
@pytest.mark.parametrize("dt", [0.01, 0.2])
def test_dc_gain_preserved_by_every_method(method, dt):
    """Every method maps s = 0 to z = 1, so the DC gain of the sampled model is the continuous one."""
    for name, params in MODELS.items():
        m = lt.ssm_model(name, **params)
        d = m.discretize(dt, method=method)
        for inp in m.input_names:
            out = m.output_names[0]
            np.testing.assert_allclose(_h(d, inp, out, f=[0.0]), _h(m, inp, out, f=[0.0]), rtol=1e-9,
                                       atol=1e-14)


@pytest.mark.parametrize("dt", [0, -0.1, float("nan"), float("inf"), float("-inf"), "fast", None, True])
def test_discretize_bad_dt_names_value(dt):
    with pytest.raises(ParameterError, match=r"dt=.*positive time step"):
        lt.ssm_model("SMD").discretize(dt)


@pytest.mark.parametrize("method", ["euler", "ZOH", "", "bilinear", "matched"])
def test_discretize_bad_method_lists_choices(method):
    with pytest.raises(ParameterError, match=rf"method={method!r} must be one of internal.*tustin"):
        lt.ssm_model("SMD").discretize(0.1, method=method)


# -- simulation vs scipy.signal.dlsim -----------------------------------------------------------------

@pytest.mark.parametrize("name", list(MODELS))
@pytest.mark.parametrize("method", ["internal", "zoh", "foh", "tustin"])
@pytest.mark.parametrize("with_x0", [False, True])
def test_simulate_matches_dlsim(name, method, with_x0):
    dt = 0.1
    d = lt.ssm_model(name, **MODELS[name]).discretize(dt, method=method)
    rng = np.random.default_rng(abs(hash((name, method, with_x0))) % 2**32)
    N = 400
    U = rng.standard_normal((N, d.ninputs))
    x0 = rng.standard_normal(d.nstates) if with_x0 else np.zeros(d.nstates)
    units = [p.units for b in d.inputs for p in b.ports]
    inputs = {nm: lt.TimeSeries(U[:, k], fs=1 / dt, yunits=units[k]) for k, nm in enumerate(d.input_names)}
    out = d.simulate(inputs, x0=x0 if with_x0 else None, states=list(d.state_names))
    _, y_ref, x_ref = signal.dlsim((d.A, d.B, d.C, d.D, dt), U, x0=x0)
    y = out[d.output_names[0]].y
    scale = np.max(np.abs(y_ref))
    np.testing.assert_allclose(y, y_ref[:, 0], rtol=0, atol=1e-11 * scale)
    for k, sn in enumerate(d.state_names):
        np.testing.assert_allclose(out[sn].y, x_ref[:, k], rtol=0, atol=1e-11 * np.max(np.abs(x_ref)))
    # final state: one step beyond the last stored state
    xf = d.A @ x_ref[-1] + d.B @ U[-1]
    np.testing.assert_allclose(out[d.output_names[0]].procinfo["final_state"], xf, rtol=1e-10,
                               atol=1e-12 * np.max(np.abs(x_ref)))
    np.testing.assert_allclose(out[d.output_names[0]].x, np.arange(N) * dt, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("name", list(MODELS))
@pytest.mark.parametrize("method", ["internal", "zoh", "foh", "tustin"])
@pytest.mark.parametrize("cuts", [(1,), (150, 151), (7, 250, 399)])
def test_continuation_equals_one_long_run(name, method, cuts):
    dt = 0.2
    d = lt.ssm_model(name, **MODELS[name]).discretize(dt, method=method)
    rng = np.random.default_rng(len(cuts) + 10 * len(name))
    N = 400
    U = rng.standard_normal((N, d.ninputs))
    units = [p.units for b in d.inputs for p in b.ports]

    def run(sl, x0):
        ins = {nm: lt.TimeSeries(U[sl, k], fs=1 / dt, yunits=units[k]) for k, nm in enumerate(d.input_names)}
        return d.simulate(ins, x0=x0)[d.output_names[0]]

    full = run(slice(0, N), None)
    parts, x0 = [], None
    for a, b in itertools.pairwise((0, *cuts, N)):
        r = run(slice(a, b), x0)
        x0 = r.procinfo["final_state"]
        parts.append(r.y)
    np.testing.assert_allclose(np.concatenate(parts), full.y, rtol=0, atol=1e-12 * np.max(np.abs(full.y)))
    np.testing.assert_allclose(x0, full.procinfo["final_state"], rtol=1e-11, atol=1e-14)


@pytest.mark.parametrize("dt", [0.05, 0.5])
@pytest.mark.parametrize("force", [1.0, -2.5])
def test_constant_force_settles_at_static_deflection(dt, force):
    for name, key, static in (("HARMONIC_OSC_1D", "COMMAND.Force", force / 0.5),
                              ("SIMPLE_PENDULUM", "COMMAND.F_x", force * 2.0 / (5.6 * G))):
        d = lt.ssm_model(name, **MODELS[name]).discretize(dt, method="zoh")
        nsec = 2000.0
        y = d.simulate(constants={key: force}, nsamples=int(nsec / dt))[d.output_names[0]].y
        np.testing.assert_allclose(y[-1], static, rtol=1e-6)


# -- assembling random chains and loops against closed forms ------------------------------------------

def _section(k, w, z, g, units=("m", "m")):
    """G_k(s) = g w² /(s² + 2 z w s + w²): input block S{k}, output block S{k+1}."""
    return lt.SSM(A=[[0, 1], [-w**2, -2 * z * w]], B=[[0], [g * w**2]], C=[[1, 0]],
                  inputs=[lt.Block(f"S{k}", [("u", units[0])])], states=[lt.Block(f"X{k}", ["p", "v"])],
                  outputs=[lt.Block(f"S{k + 1}", [("u", units[1])])], name=f"sec{k}")


@pytest.mark.parametrize("seed", range(12))
def test_random_chain_equals_product(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 6))
    params = [(rng.uniform(0.2, 3), rng.uniform(0.05, 1.5), rng.uniform(-2, 2)) for _ in range(n)]
    secs = [_section(k, *p) for k, p in enumerate(params)]
    order = rng.permutation(n)  # assembly is by name, not by position
    chain = lt.assemble(*[secs[i] for i in order]).select(inputs=["S0.u"], outputs=[f"S{n}.u"])
    want = np.prod([g * w**2 / (S**2 + 2 * z * w * S + w**2) for w, z, g in params], axis=0)
    # bode solves (sI − A) x = B for the whole chain: accurate relative to the peak, not per point
    np.testing.assert_allclose(_h(chain, "S0.u", f"S{n}.u"), want, rtol=1e-9, atol=1e-12 * np.max(np.abs(want)))
    assert chain.nstates == 2 * n


@pytest.mark.parametrize("seed", range(12))
def test_random_feedback_loop_equals_closed_form(seed):
    """y = P(u + d), u = −(k + D_c) y through a static controller with feed-through: y/d = P/(1 + kP)."""
    rng = np.random.default_rng(100 + seed)
    w, z, g = rng.uniform(0.3, 2), rng.uniform(0.1, 1), rng.uniform(0.5, 2)
    k = rng.uniform(0.05, 3)
    dplant = rng.uniform(-0.3, 0.3)
    plant = lt.SSM(A=[[0, 1], [-w**2, -2 * z * w]], B=[[0, 0], [1, 1]], C=[[g, 0]], D=[[dplant, dplant]],
                   inputs=[lt.Block("ACT", [("f", "N")]), lt.Block("DIST", [("f", "N")])],
                   states=[lt.Block("P", ["x", "v"])], outputs=[lt.Block("SENS", [("x", "m")])])
    ctrl = lt.SSM(D=[[-k]], inputs=[lt.Block("SENS", [("x", "m")])], outputs=[lt.Block("ACT", [("f", "N")])])
    models = [plant, ctrl] if seed % 2 else [ctrl, plant]
    loop = lt.assemble(*models)
    P = g / (S**2 + 2 * z * w * S + w**2) + dplant
    np.testing.assert_allclose(_h(loop, "DIST.f", "SENS.x"), P / (1 + k * P), rtol=1e-9)
    np.testing.assert_allclose(_h(loop, "DIST.f", "ACT.f"), -k * P / (1 + k * P), rtol=1e-9)


@pytest.mark.parametrize("method", ["internal", "zoh", "foh", "tustin"])
def test_assemble_then_discretize_equals_formula_on_assembled(method):
    secs = [_section(k, 0.5 + k, 0.3, 1.0) for k in range(3)]
    chain = lt.assemble(*secs)
    d = chain.discretize(0.1, method=method)
    if method == "internal":
        ref = cont2discrete((chain.A, chain.B, chain.C, chain.D), 0.1, method="zoh")
        np.testing.assert_allclose(d.A, ref[0], rtol=1e-11, atol=1e-13)
        np.testing.assert_allclose(d.C, chain.C @ (np.eye(6) + ref[0]) / 2, rtol=1e-11, atol=1e-13)
    else:
        ref = cont2discrete((chain.A, chain.B, chain.C, chain.D), 0.1,
                            method={"tustin": "bilinear"}.get(method, method))
        for got, want in zip((d.A, d.B, d.C, d.D), ref[:4], strict=True):
            np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-13)


@pytest.mark.parametrize(("units_out", "units_in"), [("m", "V"), ("N", "m"), ("m s^-1", "m")])
def test_assemble_unit_mismatch_names_both_ports(units_out, units_in):
    a = _section(0, 1.0, 0.5, 1.0, units=("m", units_out))
    b = _section(1, 1.0, 0.5, 1.0, units=(units_in, "m"))
    with pytest.raises(lt.errors.UnitsError, match=r"S1\.u"):
        lt.assemble(a, b)


# -- port-name errors carry the candidates ------------------------------------------------------------

@pytest.mark.parametrize(("name", "kind", "bad", "closest"), [
    ("HARMONIC_OSC_1D", "inputs", "COMMAND.Forc", "COMMAND.Force"),
    ("HARMONIC_OSC_1D", "inputs", "NOISE.readou", "NOISE.readout"),
    ("HARMONIC_OSC_1D", "outputs", "HARMONIC_OSC_1D.positon", "HARMONIC_OSC_1D.position"),
    ("SMD", "inputs", "CMD.G", "CMD.F"),
    ("SMD", "inputs", "DIST_SMD.X", "DIST_SMD"),
    ("SMD", "outputs", "SMD.OB", "SMD.OBS"),
    ("SIMPLE_PENDULUM", "inputs", "COMMAND.F_y", "COMMAND.F_x"),
    ("SIMPLE_PENDULUM", "outputs", "PENDULUM.y", "PENDULUM.x")])
@pytest.mark.parametrize("where", ["select", "bode", "simulate"])
def test_unknown_port_message_lists_closest(name, kind, bad, closest, where):
    m = lt.ssm_model(name)
    kind1 = kind[:-1]
    with pytest.raises(ParameterError, match=rf"unknown {kind1} '{bad}'; closest: .*{closest}") as exc:
        if where == "select":
            m.select(**{kind: bad})
        elif where == "bode":
            m.bode(**{kind: bad}, f=[0.1])
        elif kind == "inputs":
            m.discretize(0.1).simulate({bad: lt.TimeSeries(np.zeros(3), fs=10)})
        else:
            m.discretize(0.1).simulate(outputs=[bad], nsamples=3)
    assert "available:" in str(exc.value)


@pytest.mark.parametrize(("name", "state", "closest"), [("HARMONIC_OSC_1D", "HARMONIC_OSC_1D.v", "HARMONIC_OSC_1D.x"),
                                                         ("SMD", "SMD.q", "SMD.x"),
                                                         ("SIMPLE_PENDULUM", "PENDULUM_1D.xdt", "PENDULUM_1D.xdot")])
def test_unknown_state_message_lists_closest(name, state, closest):
    with pytest.raises(ParameterError, match=rf"unknown state '{state}'; closest: .*{closest}"):
        lt.ssm_model(name).discretize(0.1).simulate(states=[state], nsamples=3)


@pytest.mark.parametrize("name", ["HARMONIC_OSC_1D", "SMD", "SIMPLE_PENDULUM"])
def test_simulate_continuous_model_refused(name):
    with pytest.raises(ParameterError, match="continuous"):
        lt.ssm_model(name).simulate(nsamples=3)


# -- round trips of every SSM: save/load, rebuild, to_script -----------------------------------------

def _variants():
    out = []
    for name, params in MODELS.items():
        out.append((name, "cont", lambda name=name, params=params: lt.ssm_model(name, **params)))
        for method in ("internal", "zoh", "foh", "tustin"):
            out.append((name, method, lambda name=name, params=params, method=method:
                        lt.ssm_model(name, **params).discretize(0.1, method=method)))
    out.append(("chain", "cont", lambda: lt.assemble(*[_section(k, 1.0 + k, 0.2, 2.0) for k in range(3)])))
    out.append(("chain", "select-minreal", lambda: lt.assemble(*[_section(k, 1.0 + k, 0.2, 2.0)
                                                                  for k in range(3)]).select(outputs="S3").minreal()))
    out.append(("osc", "set_parameters", lambda: lt.ssm_model("HARMONIC_OSC_1D").discretize(0.3)
                .set_parameters(K=2.0, M=0.7)))
    return out


VARIANTS = _variants()


@pytest.mark.parametrize(("label", "kind", "make"), VARIANTS, ids=[f"{a}-{b}" for a, b, _ in VARIANTS])
def test_roundtrips(tmp_path, label, kind, make):
    m = make()
    path = tmp_path / "m.lt"
    m.save(path)
    back = lt.load(path)
    assert back.equals(m), back.differences(m)
    assert back.describe_ports() == m.describe_ports()
    assert_rebuilds(m)
    assert_script_replays(m)
    # a changed copy is not equal
    if m.settable_parameters:
        p = m.settable_parameters[0]
        other = m.set_parameters(**{p: m.parameters[p].value * 1.5 + 0.1})
        assert not other.equals(m)
        assert other.differences(m)


@pytest.mark.parametrize(("name", "param", "value", "what"), [
    ("HARMONIC_OSC_1D", "M", 0.0, "non-zero"), ("SIMPLE_PENDULUM", "M", 0.0, "non-zero"),
    ("SIMPLE_PENDULUM", "L", 0.0, "positive"), ("SIMPLE_PENDULUM", "L", -1.0, "positive"),
    ("SIMPLE_PENDULUM", "Q", 0.0, "non-zero")])
@pytest.mark.parametrize("how", ["build", "set_parameters", "matrices"])
def test_builtin_degenerate_parameter_names_it(name, param, value, what, how):
    with pytest.raises(ParameterError, match=rf"{name}.*{param}={value!r} must be {what}"):
        if how == "build":
            lt.ssm_model(name, **{param: value})
        elif how == "set_parameters":
            lt.ssm_model(name).set_parameters(**{param: value})
        else:
            lt.ssm_model(name).discretize(0.1).matrices(**{param: value})
