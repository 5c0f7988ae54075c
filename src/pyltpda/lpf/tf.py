"""The transfer-function form of the 1-D LTP closed loop (docs/references.md, *LISA Pathfinder: equations of motion along x* and *closed-loop transfer function*).

Per frequency, with x = (x1, x12), o = (o1, o12) and generalised ω_i² → w_i(s) = −k_i + d_i s:

    M(s) x = G F,   o = S (x + T nP) + nR + s_ifo,   od = E(s) o,
    F = forces on (TM1, TM2, SC) = F_o o + F_u u    (controllers, actuators, injections, noise)

so that, eliminating x = S⁻¹(o − nR − s_ifo) − T nP,

    (M S⁻¹ − G F_o) o = G F_u u + M S⁻¹ (nR + s_ifo) + M T nP,

the seed paper's o = (M S⁻¹ + C)⁻¹(−C oᵢ + gₙ + M S⁻¹ oₙ) with the full C = −G F_o of §1.1
(including the reaction of TM2's suspension force on the spacecraft) and the delays
E(s) = diag(e^{−sτ1}, e^{−sτ12}), e^{−sτ_FEEPS}.  ``form="seed"`` keeps the seed's diagonal C
(that reaction, m2/msc ≈ 4.6e-3, dropped).  Every other port of the state-space model follows
from o (commanded forces, actuator outputs, TM positions).
"""

from __future__ import annotations

import functools
from typing import Any

import astropy.units as u
import numpy as np

from pyltpda.errors import ParameterError
from pyltpda.history.registry import operation
from pyltpda.lpf import blocks as _b
from pyltpda.lpf._params import PARAMETERS
from pyltpda.objects.frequencyseries import FrequencySeries
from pyltpda.ssm.blocks import port_list, resolve
from pyltpda.validation import as_float_array, one_of

__all__ = ["TFModel", "tf_bode", "tf_model"]

_FORMS = ("exact", "seed")
_DELAYS = ("exact", "pade")


@functools.lru_cache(maxsize=1)
def _structure() -> Any:
    import pyltpda as lt

    return lt.ssm_model("LTP", continuous=True)


def _ltp_parameter_names() -> tuple[str, ...]:
    return tuple(sorted(_structure().parameters))


def _check_params(params: dict[str, Any]) -> dict[str, float]:
    known = _ltp_parameter_names()
    values = {k: PARAMETERS[k].value for k in known}
    for k, v in params.items():
        if k not in values:
            raise ParameterError(f"tf_model: unknown parameter {k!r} (parameters: {', '.join(known)})")
        try:
            fv = float(v)
        except (TypeError, ValueError):
            raise ParameterError(f"tf_model: {k}={v!r} must be a real number") from None
        if not np.isfinite(fv):
            raise ParameterError(f"tf_model: {k}={v!r} must be finite")
        values[k] = fv
    return values


def _sections_response(sections: list, s: np.ndarray) -> np.ndarray:
    h = np.ones_like(s)
    real = s.real.dtype.type
    for a, b, c, d in sections:
        h = h * (real(d) + real(c) * real(b) / (s - real(a)))
    return h


def _delay_response(tau: float, s: np.ndarray, order: int, how: str, what: str) -> np.ndarray:
    if how == "exact":
        if not (np.isfinite(tau) and tau >= 0):
            raise ParameterError(f"{what}={tau!r} must be a non-negative delay in s")
        return np.exp(-s * s.real.dtype.type(tau))
    from pyltpda.ssm.convert import pade_delay_zpk

    if not (np.isfinite(tau) and tau > 0):
        raise ParameterError(f"{what}={tau!r} must be a positive delay for a Padé approximant")
    z, p, k = (np.asarray(x, dtype=s.dtype) for x in pade_delay_zpk(tau, order))
    return k * np.prod(s[:, None] - z[None, :], axis=1) / np.prod(s[:, None] - p[None, :], axis=1)


def _solve2(K: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Solve the 2×2 systems K[k] X[k] = rhs[k] (Cramer's rule; works in any precision)."""
    a, b, c, d = K[:, 0, 0], K[:, 0, 1], K[:, 1, 0], K[:, 1, 1]
    det = a * d - b * c
    x0 = (d[:, None] * rhs[:, 0] - b[:, None] * rhs[:, 1]) / det[:, None]
    x1 = (a[:, None] * rhs[:, 1] - c[:, None] * rhs[:, 0]) / det[:, None]
    return np.stack([x0, x1], axis=1)


def response(f: np.ndarray, values: dict[str, float], *, form: str = "exact",
             delay: str = "exact", dtype: Any = np.complex128
             ) -> tuple[np.ndarray, tuple[str, ...], tuple[str, ...]]:
    """H[k, out, in] of every LTP input → output at frequencies ``f`` (Hz); pure arrays.

    ``dtype=np.clongdouble`` evaluates in extended precision (a reference for tests).
    """
    if form not in _FORMS:
        raise ParameterError(f"form={form!r} must be one of {_FORMS}")
    if delay not in _DELAYS:
        raise ParameterError(f"delay={delay!r} must be one of {_DELAYS}")
    v = values
    model = _structure()
    ins, outs = model.input_names, model.output_names
    nin = len(ins)
    real = np.longdouble if dtype == np.clongdouble else np.float64
    s = 1j * (2 * np.asarray(np.pi, dtype=real) * np.asarray(f, dtype=real)).astype(dtype)
    nf = s.size
    m1, m2, msc = v["EOM_TM1_M"], v["EOM_TM2_M"], v["EOM_SC_M"]
    w1 = -v["EOM_TM1_STIFF_XX"] + v["EOM_TM1_DRAG_XX"] * s
    w2 = -v["EOM_TM2_STIFF_XX"] + v["EOM_TM2_DRAG_XX"] * s
    M = np.empty((nf, 2, 2), dtype=dtype)
    M[:, 0, 0] = s**2 + w1 * (1 + m1 / msc) + w2 * m2 / msc
    M[:, 0, 1] = w2 * m2 / msc
    M[:, 1, 0] = w2 - w1
    M[:, 1, 1] = s**2 + w2
    G: Any = np.array([[1 / m1, 0.0, -1 / msc], [-1 / m1, 1 / m2, 0.0]], dtype=real)
    S: Any = _b.sensing_matrix(v["IFO_X1X1"], v["IFO_X1X12"], v["IFO_X12X1"],
                               v["IFO_X12X12"]).astype(real)
    Si: Any = np.array([[S[1, 1], -S[0, 1]], [-S[1, 0], S[0, 0]]], dtype=real) / (
        S[0, 0] * S[1, 1] - S[0, 1] * S[1, 0])
    T: Any = _b.T_DIFF.astype(real)
    hdf = _sections_response(_b.hdf_sections(*(v[k] for k in _b._HDF)), s)
    hsus = _sections_response(_b.hsus_sections(*(v[k] for k in _b._HSUS)), s)
    e1 = _delay_response(v["DELAY_X1"], s, _b.PADE_ORDER_IFO, delay, "DELAY_X1")
    e12 = _delay_response(v["DELAY_X12"], s, _b.PADE_ORDER_IFO, delay, "DELAY_X12")
    ef = _delay_response(v["FEEPS_TAU_X"], s, _b.PADE_ORDER_FEEPS, delay, "FEEPS_TAU_X")
    gf, g1, g2 = v["FEEPS_XX"], v["CAPACT_TM1_XX"], v["CAPACT_TM2_XX"]
    react2 = 0.0 if form == "seed" else 1.0

    eye = np.eye(nin, dtype=real)
    U = {name: eye[i] for i, name in enumerate(ins)}
    zero = np.zeros(nin, dtype=real)

    def u(name: str) -> np.ndarray:
        return U.get(name, zero)[None, :]

    col = np.ones((nf, 1), dtype=real)
    # commanded forces without the readout dependence (nf, nin)
    fc_sc_u = hdf[:, None] * u("GUIDANCE.ifo_x1") + u("TESTSIGNAL.sc_x") * col
    fc_tm1_u = u("TESTSIGNAL.tm1_x") * col
    fc_tm2_u = hsus[:, None] * u("GUIDANCE.ifo_x12") + u("TESTSIGNAL.tm2_x") * col
    a_sc_u = gf * ef[:, None] * fc_sc_u + u("DIST_FEEPS.sc_x")
    a_tm1_u = g1 * fc_tm1_u + u("DIST_CAPACT.tm1_x")
    a_tm2_u = g2 * fc_tm2_u + u("DIST_CAPACT.tm2_x")
    f1_u = a_tm1_u + u("DIST_TM.tm1_x") + u("SIGNAL_TM.tm1_x")
    f2_u = a_tm2_u + u("DIST_TM.tm2_x") + u("SIGNAL_TM.tm2_x")
    fsc_u = a_sc_u + u("SIGNAL_SC.sc_x") - a_tm1_u - react2 * a_tm2_u
    Fu = np.stack([f1_u, f2_u, fsc_u], axis=1)                       # (nf, 3, nin)
    readout = np.stack([u("DIST_IFO_READOUT.x1") + u("SIGNAL_IFO.x1"),
                        u("DIST_IFO_READOUT.x12") + u("SIGNAL_IFO.x12")], axis=1) * col[:, :, None]
    position = np.stack([u("DIST_IFO_POSITION.tm1_x"), u("DIST_IFO_POSITION.tm2_x")],
                        axis=1) * col[:, :, None]                     # (nf, 2, nin)
    MSi = M @ Si
    rhs = np.einsum("ij,kjn->kin", G, Fu) + MSi @ readout + (M @ T) @ position
    # forces' dependence on o: F_o (nf, 3, 2)
    Fo = np.zeros((nf, 3, 2), dtype=dtype)
    Fo[:, 1, 1] = g2 * hsus * e12
    Fo[:, 2, 0] = gf * ef * hdf * e1
    Fo[:, 2, 1] = -react2 * g2 * hsus * e12
    K = MSi - np.einsum("ij,kjl->kil", G, Fo)
    o = _solve2(K, rhs)                                              # (nf, 2, nin)
    od = np.stack([e1[:, None] * o[:, 0], e12[:, None] * o[:, 1]], axis=1)
    fc_sc = hdf[:, None] * od[:, 0] + fc_sc_u
    fc_tm2 = hsus[:, None] * od[:, 1] + fc_tm2_u
    x = np.einsum("ij,kjn->kin", Si, o - readout) - np.einsum("ij,kjn->kin", T, position)
    signals = {
        "DFACS.sc_x": fc_sc, "DFACS.tm1_x": fc_tm1_u, "DFACS.tm2_x": fc_tm2,
        "FEEPS.sc_x": gf * ef[:, None] * fc_sc + u("DIST_FEEPS.sc_x"),
        "CAPACT.tm1_x": a_tm1_u, "CAPACT.tm2_x": g2 * fc_tm2 + u("DIST_CAPACT.tm2_x"),
        "EOM.tm1_x": x[:, 0], "EOM.tm2_x": x[:, 0] + x[:, 1],
        "IFO.x1": o[:, 0], "IFO.x12": o[:, 1], "DELAY_IFO.x1": od[:, 0], "DELAY_IFO.x12": od[:, 1],
    }
    H = np.stack([signals[name] * col for name in outs], axis=1)     # (nf, nout, nin)
    return H, ins, outs


class TFModel:
    """The LTP closed loop in transfer-function form (see :func:`tf_model`).

    Not a pyltpda object: it holds the parameter values; :meth:`bode` is the
    recorded operation ``lt.lpf.tf_bode``.
    """

    __slots__ = ("_delay", "_form", "_values")

    def __init__(self, values: dict[str, float], form: str, delay: str) -> None:
        self._values = dict(values)
        self._form = form
        self._delay = delay

    @property
    def parameters(self) -> dict[str, float]:
        """The parameter values (LTPDA names)."""
        return dict(self._values)

    @property
    def input_names(self) -> tuple[str, ...]:
        """The inputs, as in ``lt.ssm_model("LTP")``."""
        return _structure().input_names

    @property
    def output_names(self) -> tuple[str, ...]:
        """The outputs, as in ``lt.ssm_model("LTP")``."""
        return _structure().output_names

    def response(self, f: Any) -> np.ndarray:
        """H[k, out, in] for all ports at ``f`` (Hz), without history (fast path)."""
        return response(np.asarray(f, dtype=float), self._values, form=self._form,
                        delay=self._delay)[0]

    def bode(self, inputs: Any = None, outputs: Any = None, f: Any = None) -> dict[str, FrequencySeries]:
        """Complex responses ``{"IN.port->OUT.port": FrequencySeries}`` like :meth:`SSM.bode`."""
        defaults = {k: PARAMETERS[k].value for k in _ltp_parameter_names()}
        changed = {k: v for k, v in self._values.items() if v != defaults[k]}
        return tf_bode(inputs, outputs, f, form=self._form, delay=self._delay, **changed)

    def __repr__(self) -> str:
        return f"<TFModel LTP form={self._form!r} delay={self._delay!r}>"


def tf_model(*, form: str = "exact", delay: str = "exact", **params: float) -> TFModel:
    """The LTP closed loop in transfer-function form, for the same blocks and parameters.

    Parameters
    ----------
    form : {"exact", "seed"}
        ``"exact"``: the equations of motion of docs/references.md, *LISA Pathfinder: equations of motion along x*, with the full
        control matrix; ``"seed"``: the seed paper's simplified form with a
        diagonal C (the reaction of TM2's actuation on the spacecraft dropped).
    delay : {"exact", "pade"}
        Delays as e^{−sτ} (default) or as the Padé approximants the continuous
        state-space model uses.
    **params : float
        Parameter values (LTPDA names, see :func:`pyltpda.lpf.parameters`);
        the others keep their defaults.

    Returns
    -------
    TFModel
        With ``input_names``, ``output_names``, ``bode(inputs=, outputs=, f=)``
        (the same keys and units as ``lt.ssm_model("LTP").bode``) and
        ``response(f)`` (arrays, no history).

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> tf = lt.lpf.tf_model(FEEPS_XX=0.82)
    >>> h = tf.bode("GUIDANCE.ifo_x1", "DELAY_IFO.x1", f=[1e-3])["GUIDANCE.ifo_x1->DELAY_IFO.x1"]
    >>> bool(abs(h.y[0] + 1) < 1e-3)           # at high loop gain the readout follows -guidance
    True
    """
    form = one_of(form, "form", _FORMS, opname="tf_model")
    delay = one_of(delay, "delay", _DELAYS, opname="tf_model")
    return TFModel(_check_params(params), form, delay)


def _freqs(f: Any) -> np.ndarray:
    if f is None:
        return np.logspace(-5, 0, 500)
    if isinstance(f, FrequencySeries):
        f = f.f
    arr = as_float_array(f, "f", unit=u.Hz, ndim=None, finite=False).reshape(-1)
    if arr.size == 0 or not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise ParameterError("f must be finite, positive frequencies in Hz (the drag-free "
                             "controller has an integrator: no response at f = 0)")
    if np.any(np.diff(arr) <= 0):
        raise ParameterError("f must be strictly increasing")
    return arr


@operation("lpf_tf_bode", category="lpf", script="function:lt.lpf.tf_bode")
def tf_bode(inputs: Any = None, outputs: Any = None, f: Any = None, *, form: str = "exact",
            delay: str = "exact", **params: float) -> dict[str, FrequencySeries]:
    """Responses of the transfer-function form of the LTP loop (``tf_model(...).bode``).

    Parameters
    ----------
    inputs, outputs : str or list of str, optional
        Ports or blocks of the LTP model (default: all).
    f : array_like or FrequencySeries, optional
        Frequencies (Hz, positive, increasing); default 500 log-spaced points
        from 10 µHz to 1 Hz.
    form : {"exact", "seed"}
        See :func:`tf_model`.
    delay : {"exact", "pade"}
        See :func:`tf_model`.
    **params : float
        Parameter values (LTPDA names).

    Returns
    -------
    dict of FrequencySeries
        ``{"IN.port->OUT.port": H}`` with units output/input.

    Examples
    --------
    >>> import pyltpda as lt
    >>> r = lt.lpf.tf_bode("GUIDANCE.ifo_x12", "DELAY_IFO.x12", f=[1e-2, 1e-1])
    >>> list(r)
    ['GUIDANCE.ifo_x12->DELAY_IFO.x12']
    """
    model = _structure()
    values = _check_params(params)
    freqs = _freqs(f)
    in_idx = resolve(inputs, model.inputs, "input", "inputs")
    out_idx = resolve(outputs, model.outputs, "output", "outputs")
    H, ins, outs = response(freqs, values, form=form, delay=delay)
    iports, oports = port_list(model.inputs), port_list(model.outputs)
    result: dict[str, FrequencySeries] = {}
    for i in in_idx:
        for o in out_idx:
            key = f"{ins[i]}->{outs[o]}"
            result[key] = FrequencySeries._build(H[:, o, i], f=freqs,
                                                 yunits=oports[o].units / iports[i].units, name=key)
    return result
