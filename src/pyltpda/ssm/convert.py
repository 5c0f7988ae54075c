"""Conversions between state-space models and transfer-function models.

* :func:`from_model` — ``SSM.from_model(PZModel | Rational | ParFrac | MIIR)``: a
  one-input, one-output realisation (continuous for s-domain models, discrete
  for MIIR filters).
* :func:`to_pzmodel` / :func:`to_rational` — the transfer function of one
  input → output path of a continuous model, from its poles (eigenvalues of
  the structurally minimal A), its invariant zeros (finite generalised
  eigenvalues of the Rosenbrock matrix) and its gain (matched at a test
  frequency); pole/zero pairs closer than ``tol`` cancel.
"""

from __future__ import annotations

import re
from typing import Any

import numpy as np
from scipy import linalg, signal

from pyltpda._docs import fill_doc, parameter_entries
from pyltpda.errors import ParameterError, ParameterTypeError
from pyltpda.history.registry import operation
from pyltpda.ssm import _core
from pyltpda.ssm.blocks import Block, port_list, resolve
from pyltpda.ssm.model import SSM, as_ssm
from pyltpda.validation import as_bool, as_float, as_int, as_str

__all__ = ["from_model", "to_miir", "to_pzmodel", "to_rational"]


def pade_delay_zpk(tau: float, order: int) -> tuple[np.ndarray, np.ndarray, float]:
    """(zeros, poles, k) of the [n/n] Padé approximant of exp(−s τ)."""
    from math import factorial

    if isinstance(order, bool) or order < 1 or order > 20:
        raise ParameterError(f"pade_order={order!r} must be an integer from 1 to 20")
    if not np.isfinite(tau) or tau <= 0:
        raise ParameterError(f"delay={tau!r} must be positive for a Padé approximant")
    n = order
    c = np.array([factorial(2 * n - j) * factorial(n) / (factorial(2 * n) * factorial(j) * factorial(n - j))
                  for j in range(n + 1)])
    powers = tau ** np.arange(n + 1)
    den = (c * powers)[::-1]                                  # descending powers of s
    num = (c * powers * (-1.0) ** np.arange(n + 1))[::-1]
    return np.roots(num).astype(complex), np.roots(den).astype(complex), float(num[0] / den[0])


def _split_address(address: str, what: str) -> tuple[str, str]:
    if not isinstance(address, str) or address.count(".") != 1:
        raise ParameterError(f"{what}={address!r} must be 'BLOCK.port'")
    block, port = address.split(".")
    return block, port


def _balance(A: np.ndarray, B: np.ndarray, C: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Diagonal similarity scaling of A (LAPACK gebal), for better conditioned responses."""
    if A.shape[0] == 0:
        return A, B, C
    _, (s, _perm) = linalg.matrix_balance(A, permute=False, separate=True)
    return (A * s[None, :]) / s[:, None], B / s[:, None], C * s[None, :]


@operation("ssm_from_model", category="ssm", constructor_of=SSM, method_name="from_model")
def from_model(model: Any, *, inputs: str = "INPUT.in", outputs: str = "OUTPUT.out",
               states: str | None = None, ignore_delay: bool = False, pade_order: int | None = None,
               name: str = "") -> SSM:
    """A state-space realisation of a transfer-function model or IIR filter.

    ``PZModel``, ``Rational`` and ``ParFrac`` give a continuous model, ``MIIR`` a
    discrete one with ``timestep = 1/fs``.  The model gets one input port
    (``inputs``, ``"BLOCK.port"``, in the model's input units), one output
    port (``outputs``, output units) and a state block named ``states``
    (default: the model's name, or ``"STATE"``).  A pure delay cannot be
    realised exactly: give ``pade_order=n`` to replace it by its [n/n] Padé
    approximant (n extra states; all-pass, phase exact to O((ωτ)^(2n+1))),
    or ``ignore_delay=True`` to drop it; otherwise it is an error.

    Parameters
    ----------
    model : PZModel, Rational, ParFrac or MIIR
        A proper model (no more zeros than poles).
    inputs : str
        The input port ``"BLOCK.port"`` (default ``"INPUT.in"``).
    outputs : str
        The output port ``"BLOCK.port"`` (default ``"OUTPUT.out"``).
    states : str, optional
        Name of the state block (default: the model's name, or ``"STATE"``).
    ignore_delay : bool
        Drop the model's delay (default False).
    pade_order : int, optional
        Order n (an integer in [1, 20]) of the Padé approximant that replaces a delay;
        default None: a delay is an error unless ``ignore_delay``.
    name : str
        Name of the SSM (default: the model's name).

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> pz = lt.PZModel(gain=2.0, poles=[(1.0, 5.0)], iunits="V", ounits="m")
    >>> m = lt.SSM.from_model(pz, inputs="DRIVE.v", outputs="POS.x")
    >>> m.input_names, m.output_names, m.nstates
    (('DRIVE.v',), ('POS.x',), 2)
    >>> h = m.bode(f=[0.0])["DRIVE.v->POS.x"]
    >>> np.round(h.y.real, 12), h.yunits
    (array([2.]), Unit("m / V"))
    """
    from pyltpda.filters.miir import MIIR
    from pyltpda.models.base import TransferModel

    ignore_delay = as_bool(ignore_delay, "ignore_delay", opname="SSM.from_model")
    if pade_order is not None:
        pade_order = as_int(pade_order, "pade_order", minimum=1, maximum=20, opname="SSM.from_model")
    if isinstance(model, MIIR):
        z, p, k = model.zpk()
        timestep = 1.0 / model.fs
    elif isinstance(model, TransferModel):
        z, p, k = model.zpk()
        if model.delay and pade_order is not None:
            zd, pd, kd = pade_delay_zpk(model.delay, int(pade_order))
            z, p, k = np.concatenate([z, zd]), np.concatenate([p, pd]), k * kd
        elif model.delay and not ignore_delay:
            raise ParameterError(f"the model has a delay of {model.delay!r} s, which a finite "
                                 "state-space model cannot represent; pass pade_order=n for a "
                                 "Padé approximant or ignore_delay=True")
        timestep = 0.0
    else:
        raise ParameterTypeError(f"from_model: model= is a {type(model).__name__}, not a PZModel, "
                                 "Rational, ParFrac or MIIR")
    if len(z) > len(p):
        raise ParameterError(f"the model has {len(z)} zeros and {len(p)} poles: an improper transfer "
                             "function has no state-space realisation")
    if states is not None:
        as_str(states, "states", opname="SSM.from_model")
        try:
            Block(states)
        except ParameterError as exc:
            raise ParameterError(f"SSM.from_model: states={states!r} must be a block name: {exc}") from None
    ib, ip = _split_address(inputs, "inputs")
    ob, op = _split_address(outputs, "outputs")
    if timestep and len(p) == 0:
        A, B, C, D = np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.array([[float(k)]])
    else:
        A, B, C, D = signal.zpk2ss(np.asarray(z), np.asarray(p), float(k))
        A, B, C = _balance(np.real(A), np.real(B), np.real(C))
        D = np.real(D)
    n = A.shape[0]
    sblock = states if states is not None else (re.sub(r"[^A-Za-z0-9_]+", "_", model.name).strip("_")
                                                or "STATE")
    core = _core.make_core(
        A, B, C, D, timestep=timestep,
        inputs=(Block(ib, [(ip, model.iunits)]),),
        states=(Block(sblock, [f"x{i + 1}" for i in range(n)]),) if n else (),
        outputs=(Block(ob, [(op, model.ounits)]),))
    return SSM._from_core(core, name=name or model.name, description=model.description)


def _path_zpk(model: SSM, inputs: Any, outputs: Any, tol: float, what: str, *, discrete: bool = False
              ) -> tuple[np.ndarray, np.ndarray, float, Any, Any]:
    as_ssm(model, what)
    if not discrete and not model.is_continuous:
        raise ParameterError("to_pzmodel/to_rational need a continuous model (timestep 0); this one "
                             f"is discrete (timestep={model.timestep!r} s): use to_miir")
    if discrete and not model.is_discrete:
        raise ParameterError("to_miir needs a discrete model: discretize it first")
    i_idx = resolve(inputs, model.inputs, "input", "inputs")
    o_idx = resolve(outputs, model.outputs, "output", "outputs")
    if len(i_idx) != 1 or len(o_idx) != 1:
        raise ParameterError(f"name one input and one output port (got {len(i_idx)} inputs, "
                             f"{len(o_idx)} outputs)")
    core = _core.select(model._core(), [model.input_names[i_idx[0]]], [model.output_names[o_idx[0]]])
    core = _core.minreal(core)
    A, B, C, D = core.A, core.B, core.C, core.D
    n = A.shape[0]
    iunit = port_list(model.inputs)[i_idx[0]].units
    ounit = port_list(model.outputs)[o_idx[0]].units
    if n == 0:
        return np.zeros(0, complex), np.zeros(0, complex), float(D[0, 0]), iunit, ounit
    A, B, C = _balance(A, B, C)
    poles = np.linalg.eigvals(A).astype(complex)
    M = np.block([[A, B], [C, D]])
    N = np.zeros_like(M)
    N[:n, :n] = np.eye(n)
    gz = linalg.eigvals(M, N)
    zeros = gz[np.isfinite(gz)].astype(complex)
    zeros = zeros[np.abs(zeros) < 1e12]
    poles, zeros = _cancel(poles, zeros, tol)
    # gain: match the response at a test frequency away from every root
    roots = np.concatenate([poles, zeros])
    scale = max(float(np.max(np.abs(roots))) if roots.size else 1.0, 1.0)
    s0 = complex(0.37 * scale, 1.13 * scale)
    h0 = complex((C @ np.linalg.solve(s0 * np.eye(n) - A, B) + D)[0, 0])
    if h0 == 0:
        return np.zeros(0, complex), np.zeros(0, complex), 0.0, iunit, ounit
    k = h0 * np.prod(s0 - poles) / np.prod(s0 - zeros)
    return _conj_clean(zeros), _conj_clean(poles), float(k.real), iunit, ounit


def _cancel(poles_in: np.ndarray, zeros: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
    poles = list(poles_in)
    keep: list[complex] = []
    for zz in zeros:
        if poles:
            d = np.abs(np.asarray(poles) - zz) / np.maximum(np.maximum(np.abs(poles), abs(zz)), 1e-300)
            i = int(np.argmin(d))
            if d[i] <= tol:
                poles.pop(i)
                continue
        keep.append(zz)
    return np.asarray(poles, dtype=complex), np.asarray(keep, dtype=complex)


def _conj_clean(r: np.ndarray) -> np.ndarray:
    """Roots of a real polynomial: exact conjugate pairs, tiny imaginary parts removed."""
    r = np.asarray(r, dtype=complex)
    scale = np.maximum(np.abs(r), 1e-300)
    r = np.where(np.abs(r.imag) <= 1e-10 * scale, r.real + 0j, r)
    upper = r[r.imag > 0]
    real = r[r.imag == 0]
    lower = r[r.imag < 0]
    if upper.size != lower.size:
        return r
    return np.concatenate([real, np.ravel(np.column_stack([upper, upper.conj()]))]) if upper.size \
        else real


def _check_tol(tol: float) -> float:
    return as_float(tol, "tol", minimum=0)


@operation("ssm_to_pzmodel", category="ssm", methods=(SSM,), method_name="to_pzmodel")
def to_pzmodel(model: SSM, inputs: Any = None, outputs: Any = None, *, tol: float = 1e-8) -> Any:
    """The transfer function of one input → output path of a continuous model, as a PZModel.

    Parameters
    ----------
    model : SSM
        A continuous model.
    inputs : str, optional
        The input port (``"BLOCK.port"``, or a block with one port), case-insensitive;
        default None: the model's only input.
    outputs : str, optional
        The output port, as ``inputs``; default None: the model's only output.
    tol : float
        Poles and zeros closer than ``tol`` (relative to their magnitude; ≥ 0, finite)
        cancel (default 1e-8).

    Examples
    --------
    >>> import pyltpda as lt
    >>> pz = lt.ssm_model("HARMONIC_OSC_1D").to_pzmodel("COMMAND.Force", "HARMONIC_OSC_1D.position")
    >>> round(pz.gain, 12), pz.iunits, pz.ounits
    (1.0, Unit("N"), Unit("m"))
    """
    from pyltpda.models import _tf
    from pyltpda.models.pzmodel import PZModel

    z, p, k, iu, ou = _path_zpk(model, inputs, outputs, _check_tol(tol), "to_pzmodel")
    return PZModel._build(gain=_tf.k_to_gain(k, p, z), poles_s=p, zeros_s=z, delay=0.0, iunits=iu,
                          ounits=ou, name=model.name)


@operation("ssm_to_rational", category="ssm", methods=(SSM,), method_name="to_rational")
@fill_doc(path=parameter_entries(to_pzmodel))
def to_rational(model: SSM, inputs: Any = None, outputs: Any = None, *, tol: float = 1e-8) -> Any:
    """The transfer function of one input → output path of a continuous model, as a Rational.

    Parameters
    ----------
    %(path)s

    Examples
    --------
    >>> import pyltpda as lt
    >>> r = lt.ssm_model("HARMONIC_OSC_1D").to_rational("COMMAND.Force", "HARMONIC_OSC_1D.position")
    >>> r.num.round(12), r.den.round(12)
    (array([1.]), array([1., 1., 1.]))
    """
    from pyltpda.models import _tf
    from pyltpda.models.rational import Rational

    z, p, k, iu, ou = _path_zpk(model, inputs, outputs, _check_tol(tol), "to_rational")
    num, den = _tf.zpk_to_rational(z, p, k)
    return Rational._build(num=num, den=den, delay=0.0, iunits=iu, ounits=ou, name=model.name)


@operation("ssm_to_miir", category="ssm", methods=(SSM,), method_name="to_miir")
@fill_doc(path=parameter_entries(to_pzmodel, ["inputs", "outputs", "tol"]))
def to_miir(model: SSM, inputs: Any = None, outputs: Any = None, *, tol: float = 1e-8) -> Any:
    """One input → output path of a discrete model as an MIIR filter (second-order sections).

    Parameters
    ----------
    model : SSM
        A discrete model.
    %(path)s

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> d = lt.ssm_model("SMD").discretize(0.5, method="zoh")
    >>> filt = d.to_miir("CMD.F", "SMD.OBS")
    >>> f = [0.01, 0.1]
    >>> bool(np.allclose(filt.resp(f).y, d.bode("CMD.F", "SMD.OBS", f=f)["CMD.F->SMD.OBS"].y))
    True
    """
    from pyltpda.filters.miir import MIIR

    z, p, k, iu, ou = _path_zpk(model, inputs, outputs, _check_tol(tol), "to_miir", discrete=True)
    d = len(p) - len(z)  # relative degree: H(z) = k Π(z − z_i)/Π(z − p_i) has d samples of delay
    if len(p) == 0:
        sos = np.array([[k, 0.0, 0.0, 1.0, 0.0, 0.0]])
    else:
        # zeros at the origin make the sections biquads in z⁻¹; z⁻ᵈ sections restore the delay
        z_full = np.concatenate([z, np.zeros(d, dtype=complex)])
        sos = signal.zpk2sos(z_full, p, k)
        delays = [[0.0, 0.0, 1.0, 1.0, 0.0, 0.0]] * (d // 2) + [[0.0, 1.0, 0.0, 1.0, 0.0, 0.0]] * (d % 2)
        if delays:
            sos = np.vstack([sos, np.array(delays)])
    assert model.fs is not None  # checked above: the model is discrete
    return MIIR._build(sos=sos, fs=model.fs, iunits=iu, ounits=ou, name=model.name)
