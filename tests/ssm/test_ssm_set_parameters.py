"""set_parameters through every composition (append, series, parallel, minreal): the result equals
the composition built from the changed models, and its response is the analytic one."""

from __future__ import annotations

import numpy as np
import pytest

import pyltpda as lt
from pyltpda.errors import ParameterError
from pyltpda.testing import assert_equal, assert_replays

F = np.logspace(-2, 0.5, 25)
S = 2j * np.pi * F


def osc(**kw):
    """HARMONIC_OSC_1D driven by its force only: position/force = 1 / (M s² + VBETA s + K)."""
    return lt.ssm_model("HARMONIC_OSC_1D", **kw).select(inputs="COMMAND")


def osc_tf(M=1.0, K=1.0, VBETA=1.0):
    return 1 / (M * S**2 + VBETA * S + K)


def gain(k=-2.0):
    return lt.SSM(D=[[k]], inputs=[lt.Block("POS", [("x", "m")])], outputs=[lt.Block("CMD", [("f", "N")])])


def lag(a=3.0):
    """A first-order system with the oscillator's ports: 2 / (s + a)."""
    return lt.SSM(A=[[-a]], B=[[1.0]], C=[[2.0]], inputs=[lt.Block("COMMAND", [("Force", "N")])],
                  states=[lt.Block("LAG", ["q"])], outputs=[lt.Block("HARMONIC_OSC_1D", [("position", "m")])])


def dead_state():
    """A state that nothing observes: minreal removes it."""
    return lt.SSM(A=[[-1.0]], B=[[1.0]], C=[[0.0]], inputs=[lt.Block("X_IN", ["u"])],
                  states=[lt.Block("X", ["x"])], outputs=[lt.Block("X_OUT", ["y"])])


def response(model, inp, out):
    return model.bode(inp, out, f=F)[f"{inp}->{out}"].y


COMPOSITIONS = {
    "append": (lambda **kw: lt.ssm.append(osc(**kw), lt.ssm_model("SMD")),
               "COMMAND.Force", "HARMONIC_OSC_1D.position", lambda **kw: osc_tf(**kw)),
    "series": (lambda **kw: osc(**kw).series(gain()),
               "COMMAND.Force", "CMD.f", lambda **kw: -2.0 * osc_tf(**kw)),
    "parallel": (lambda **kw: osc(**kw).parallel(lag()),
                 "COMMAND.Force", "HARMONIC_OSC_1D.position", lambda **kw: osc_tf(**kw) + 2 / (S + 3.0)),
    "minreal": (lambda **kw: lt.ssm.append(osc(**kw), dead_state()).minreal(),
                "COMMAND.Force", "HARMONIC_OSC_1D.position", lambda **kw: osc_tf(**kw)),
    "minreal numerical": (lambda **kw: osc(**kw).parallel(lag()).minreal(method="numerical"),
                          "COMMAND.Force", "HARMONIC_OSC_1D.position",
                          lambda **kw: osc_tf(**kw) + 2 / (S + 3.0)),
    "discretized series": (lambda **kw: osc(**kw).series(gain()).discretize(0.05),
                           "COMMAND.Force", "CMD.f", None),
}


@pytest.mark.parametrize("how", list(COMPOSITIONS))
def test_set_parameters_equals_the_composition_of_changed_models(how, tmp_path):
    build, inp, out, analytic = COMPOSITIONS[how]
    base = build()
    changed = base.set_parameters(K=3.0, VBETA=0.4)
    direct = build(K=3.0, VBETA=0.4)
    for name in ("A", "B", "C", "D"):
        np.testing.assert_array_equal(getattr(changed, name), getattr(direct, name), err_msg=name)
    assert changed.state_names == direct.state_names and changed.input_names == direct.input_names
    assert changed.parameters["K"].value == 3.0 and base.parameters["K"].value == 1.0
    if analytic is not None:
        np.testing.assert_allclose(response(changed, inp, out), analytic(K=3.0, VBETA=0.4), rtol=1e-10)
        np.testing.assert_allclose(response(base, inp, out), analytic(), rtol=1e-10)
    # the change really changes the model, and replays (rebuild, file, repository)
    assert not np.array_equal(changed.A, base.A)
    assert_replays(changed, tmp_path, script="in-process", changes={"ssm_set_parameters": {"K": 5.0}})
    # a rebuild with another recorded value gives the composition built with it
    redone = lt.rebuild(changed, changes={"ssm_set_parameters": {"K": 5.0}})
    np.testing.assert_array_equal(redone.A, build(K=5.0, VBETA=0.4).A)
    # setting back gives the original matrices
    back = changed.set_parameters(K=1.0, VBETA=1.0)
    np.testing.assert_array_equal(back.A, base.A)


def test_set_parameters_reaches_every_part_of_an_append():
    both = lt.ssm.append(osc(), lt.ssm_model("SMD"))
    changed = both.set_parameters(K=2.0, SMD_W=0.3)
    assert_equal(changed, both.set_parameters(SMD_W=0.3).set_parameters(K=2.0))
    direct = lt.ssm.append(osc(K=2.0), lt.ssm_model("SMD", SMD_W=0.3))
    np.testing.assert_array_equal(changed.A, direct.A)


def test_set_parameters_errors_on_compositions():
    ser = osc().series(gain())
    from pyltpda.errors import HistoryError

    with pytest.raises(HistoryError, match="operation 'ssm_set_parameters' has no parameter 'values'"):
        lt.rebuild(ser.set_parameters(K=2.0), changes={"ssm_set_parameters": {"values": {"K": 1.0}}})
    with pytest.raises(ParameterError, match="unknown parameter 'SMD_W'.*settable: K, M, VBETA"):
        ser.set_parameters(SMD_W=1.0)
    with pytest.raises(ParameterError, match="K"):
        ser.set_parameters(K=float("nan"))
    plain = gain().series(lt.SSM(D=[[1.0]], inputs=[lt.Block("CMD", [("f", "N")])],
                                 outputs=[lt.Block("Y", ["y"])]))
    with pytest.raises(ParameterError, match="not made by a builder"):
        plain.set_parameters(K=1.0)
