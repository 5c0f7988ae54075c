"""SSM objects: construction, blocks and ports, built-in models, parameters, files, history."""

import numpy as np
import pytest

import pyltpda as lt
from pyltpda.errors import InvalidObjectError, ParameterError
from pyltpda.testing import assert_rebuilds, assert_script_replays

TWO_PI = 2 * np.pi


def osc_tf(f, M=1.0, K=1.0, VBETA=1.0):
    s = 2j * np.pi * np.asarray(f)
    return 1.0 / (M * s**2 + VBETA * s + K)


# -- built-in models: reference cases ------------------------------------------------------------

def test_harmonic_osc_reference_values():
    m = lt.ssm_model("HARMONIC_OSC_1D")
    h = m.bode("COMMAND.Force", "HARMONIC_OSC_1D.position", f=[0.0, 1 / TWO_PI])
    r = h["COMMAND.Force->HARMONIC_OSC_1D.position"]
    # |H(0)| = 1/K = 1; at ω = 1 rad/s, H = 1/(1 - 1 + i) → |H| = 1.
    np.testing.assert_allclose(np.abs(r.y), [1.0, 1.0], rtol=0, atol=1e-12)
    assert r.yunits == lt.parse_unit("m N^-1")


def test_harmonic_osc_matrices_and_ports():
    m = lt.ssm_model("harmonic_osc_1d", M=2.0, K=3.0, VBETA=0.5)
    np.testing.assert_array_equal(m.A, [[0, 1], [-1.5, -0.25]])
    np.testing.assert_array_equal(m.B, [[0, 0], [0.5, 0]])
    np.testing.assert_array_equal(m.C, [[1, 0]])
    np.testing.assert_array_equal(m.D, [[0, 1]])
    assert m.input_names == ("COMMAND.Force", "NOISE.readout")
    assert m.state_names == ("HARMONIC_OSC_1D.x", "HARMONIC_OSC_1D.xdot")
    assert m.output_names == ("HARMONIC_OSC_1D.position",)
    assert m.inputs[0].ports[0].units == lt.parse_unit("N")
    assert m.parameters["M"].value == 2.0 and m.parameters["M"].units == lt.parse_unit("kg")
    f = np.logspace(-3, 1, 50)
    r = m.bode("COMMAND", "HARMONIC_OSC_1D", f=f)["COMMAND.Force->HARMONIC_OSC_1D.position"]
    np.testing.assert_allclose(r.y, osc_tf(f, 2.0, 3.0, 0.5), rtol=1e-12)


def test_smd_poles():
    p = lt.ssm_model("SMD").poles()
    np.testing.assert_allclose(p, [-0.1 + 0.1j * np.sqrt(3), -0.1 - 0.1j * np.sqrt(3)], atol=1e-15)
    np.testing.assert_allclose(p.imag[0], 0.1732, atol=1e-4)


def test_smd_structure():
    m = lt.ssm_model("SMD", SMD_S1=0.1, SMD_S2=0.2, SMD_B=3.0, SMD_D1=0.5)
    np.testing.assert_allclose(m.B, [[0, 0, 0], [3.0, 1, 0]])
    np.testing.assert_allclose(m.C, [[1.1, 0.2]])
    np.testing.assert_allclose(m.D, [[0.5, 0, 1]])
    assert m.input_names == ("CMD.F", "DIST_SMD.F", "DIST_SMD.S")
    assert m.output_names == ("SMD.OBS",)


def test_simple_pendulum():
    m = lt.ssm_model("SIMPLE_PENDULUM")
    g, L, Q, M = 9.8, 1.0, 10.0, 5.6
    np.testing.assert_allclose(m.A, [[0, 1], [-g / L, -np.sqrt(g / L) / Q]], rtol=1e-15)
    np.testing.assert_allclose(m.B, [[0], [1 / M]], rtol=1e-15)
    assert m.input_names == ("COMMAND.F_x",)
    assert m.state_names == ("PENDULUM_1D.x", "PENDULUM_1D.xdot")
    assert m.output_names == ("PENDULUM.x",)
    # DC response x/F = 1/(M g/L)
    h = m.bode(f=[0.0])["COMMAND.F_x->PENDULUM.x"]
    np.testing.assert_allclose(h.y.real, [L / (M * g)], rtol=1e-12)


def test_ssm_models_registry_lists_ports_and_parameters():
    info = lt.ssm_models()
    assert {"HARMONIC_OSC_1D", "SMD", "SIMPLE_PENDULUM"} <= set(info)
    ho = info["HARMONIC_OSC_1D"]
    assert ho["inputs"] == ["COMMAND.Force", "NOISE.readout"]
    assert ho["units"]["HARMONIC_OSC_1D.xdot"] == "m s^-1"
    assert ho["parameters"]["VBETA"] == {"value": 1.0, "units": "kg s^-1",
                                         "description": "viscous damping coefficient"}
    with pytest.raises(ParameterError, match="closest: SMD"):
        lt.ssm_model("SMDD")
    with pytest.raises(ParameterError, match="no parameter 'X'"):
        lt.ssm_model("SMD", X=1.0)


def test_register_custom_model_and_duplicate_name():
    from pyltpda.ssm import register_ssm_model

    name = "TEST_GAIN_MODEL_SSM"
    register_ssm_model(name, lambda G: ([[-1.0]], [[G]], [[1.0]], [[0.0]]),
                       inputs=[lt.Block("IN", [("u", "V")])], states=[lt.Block("LP", [("x", "m")])],
                       outputs=[lt.Block("OUT", [("y", "m")])], parameters={"G": (2.0, "m V^-1", "gain")})
    m = lt.ssm_model(name)
    assert m.B[0, 0] == 2.0
    assert m.set_parameters(G=5.0).B[0, 0] == 5.0
    with pytest.raises(ValueError, match="already registered"):
        register_ssm_model(name, lambda G: None, inputs=[], states=[], outputs=[], parameters={})


# -- parameters -----------------------------------------------------------------------------------

def test_set_parameters_reevaluates_and_records():
    m = lt.ssm_model("HARMONIC_OSC_1D")
    m2 = m.set_parameters(K=4.0, M=2.0)
    np.testing.assert_array_equal(m2.A, [[0, 1], [-2, -0.5]])
    assert m2.parameters["K"].value == 4.0
    assert m.A[1, 0] == -1.0  # immutable original
    # chained set_parameters start from the new values
    m3 = m2.set_parameters(VBETA=4.0)
    np.testing.assert_array_equal(m3.A, [[0, 1], [-2, -2]])
    assert_rebuilds(m3)
    assert_script_replays(m3)


def test_set_parameters_errors():
    m = lt.ssm_model("HARMONIC_OSC_1D")
    with pytest.raises(ParameterError, match="unknown parameter 'Q'.*settable: K, M, VBETA"):
        m.set_parameters(Q=1.0)
    with pytest.raises(ParameterError, match="finite"):
        m.set_parameters(K=np.inf)
    plain = lt.SSM(A=[[-1.0]], B=[[1.0]], C=[[1.0]])
    with pytest.raises(ParameterError, match="not made by a builder"):
        plain.set_parameters(K=1.0)


def test_matrices_fast_path_equals_set_parameters():
    m = lt.ssm_model("SMD").discretize(0.5)
    A, B, C, D = m.matrices(SMD_W=0.3, SMD_C=0.2)
    m2 = m.set_parameters(SMD_W=0.3, SMD_C=0.2)
    for x, y in zip((A, B, C, D), (m2.A, m2.B, m2.C, m2.D), strict=True):
        np.testing.assert_array_equal(x, y)
    direct = lt.ssm_model("SMD", SMD_W=0.3, SMD_C=0.2).discretize(0.5)
    np.testing.assert_array_equal(m2.A, direct.A)
    assert m.settable_parameters == ("SMD_B", "SMD_C", "SMD_D1", "SMD_S1", "SMD_S2", "SMD_W")


# -- construction and bad input ----------------------------------------------------------------------

def test_default_blocks_and_shapes():
    m = lt.SSM(A=np.diag([-1.0, -2.0]), B=np.ones((2, 1)), C=np.eye(2))
    assert m.input_names == ("INPUT.u1",)
    assert m.state_names == ("STATE.x1", "STATE.x2")
    assert m.output_names == ("OUTPUT.y1", "OUTPUT.y2")
    np.testing.assert_array_equal(m.D, np.zeros((2, 1)))
    assert not m.A.flags.writeable
    with pytest.raises(AttributeError):
        m.A = None  # type: ignore[misc]
    static = lt.SSM(D=[[2.0, 3.0]])
    assert static.nstates == 0 and static.ninputs == 2 and static.noutputs == 1


def test_bad_input_errors():
    with pytest.raises(InvalidObjectError, match=r"non-finite value nan at \[0, 1\]"):
        lt.SSM(A=[[0.0, np.nan], [0, 0]])
    with pytest.raises(InvalidObjectError, match="B has shape"):
        lt.SSM(A=np.eye(2), B=np.ones((3, 1)), inputs=[lt.Block("U", ["u"])])
    with pytest.raises(ParameterError, match="duplicate port name 'X'"):
        lt.Block("B", ["x", "X"])
    with pytest.raises(ParameterError, match="duplicate state block name 'S'"):
        lt.SSM(A=np.eye(2), states=[lt.Block("S", ["a"]), lt.Block("s", ["b"])])
    with pytest.raises(ParameterError, match="not valid"):
        lt.Block("A.B", ["x"])
    with pytest.raises(ParameterError, match="timestep"):
        lt.SSM(D=[[1.0]], timestep=-1.0)


def test_unknown_port_lists_closest_names():
    m = lt.ssm_model("HARMONIC_OSC_1D")
    with pytest.raises(ParameterError, match="closest: COMMAND.Force") as exc:
        m.bode("COMMAND.Forc", "HARMONIC_OSC_1D.position", f=[1.0])
    assert "available:" in str(exc.value)
    # case-insensitive matching of blocks and ports
    h = m.bode("command.force", "harmonic_osc_1d.POSITION", f=[1.0])
    assert list(h) == ["COMMAND.Force->HARMONIC_OSC_1D.position"]
    # a FrequencySeries gives its grid; default grid spans the poles
    grid = lt.FrequencySeries(np.ones(3), f=[0.1, 0.2, 0.3])
    np.testing.assert_array_equal(m.bode(f=grid)["NOISE.readout->HARMONIC_OSC_1D.position"].f, grid.f)
    default = m.bode()["COMMAND.Force->HARMONIC_OSC_1D.position"]
    # poles at |s| = 1 rad/s: two decades either side of 1/(2π) Hz
    np.testing.assert_allclose([default.f[0], default.f[-1]], [0.01 / (2 * np.pi), 100 / (2 * np.pi)])
    assert len(default) == 1000


def test_save_load_and_rebuild_keep_everything(tmp_path):
    m = lt.assemble(lt.ssm_model("HARMONIC_OSC_1D"), _pd_controller()).discretize(0.1)
    path = tmp_path / "m.lt"
    m.save(path)
    back = lt.load(path)
    assert back.equals(m)
    assert back.describe_ports() == m.describe_ports()
    assert back.inputs[0].ports[0].description == m.inputs[0].ports[0].description
    assert back.parameters["K"].units == lt.parse_unit("kg s^-2")
    # the recipe survives: set_parameters works on the loaded model
    np.testing.assert_array_equal(back.set_parameters(K=2.0).A, m.set_parameters(K=2.0).A)
    assert_rebuilds(m)
    assert lt.rebuild(back).equals(m)


def test_constructor_rebuild_and_script():
    m = lt.SSM(A=[[0, 1], [-2, -0.3]], B=[[0], [1]], C=[[1, 0]], timestep=0.0,
               inputs=[lt.Block("F", [lt.Port("f", "N", "force")], "forces")],
               states=[lt.Block("TM", [("x", "m"), ("v", "m s^-1")])],
               outputs=[lt.Block("POS", [("x", "m")])], parameters={"k": (2.0, "N m^-1", "stiffness")},
               name="tm", description="a test mass")
    assert_rebuilds(m)
    assert_script_replays(m)
    assert m.parameters["k"].description == "stiffness"
    assert "TM[2]" in m._summary()["states"]
    assert "2 states" in repr(m)


def _pd_controller(kp=3.0, kd=2.0, tau=0.1):
    """u = -(kp + kd s/(1 + s tau)) y + d — a filtered PD controller with a disturbance input."""
    return lt.SSM(A=[[-1 / tau]], B=[[1.0, 0.0]], C=[[kd / tau**2]],
                  D=[[-(kp + kd / tau), 1.0]],
                  inputs=[lt.Block("HARMONIC_OSC_1D", [("position", "m")]),
                          lt.Block("DIST", [("f", "N")])],
                  states=[lt.Block("CTRL", [("z", "m")])],
                  outputs=[lt.Block("COMMAND", [("Force", "N")])], name="ctrl")
