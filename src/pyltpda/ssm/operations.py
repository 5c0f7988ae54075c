"""Recorded operations that make and transform state-space models.

Thin wrappers: the structure work is in :mod:`pyltpda.ssm._core`, the
matrix algebra in :mod:`pyltpda.ssm._linalg`.
"""

from __future__ import annotations

from typing import Any

import astropy.units as u
import numpy as np

from pyltpda.errors import ParameterError, ParameterTypeError
from pyltpda.history.registry import operation
from pyltpda.objects.base import readonly
from pyltpda.ssm import _core
from pyltpda.ssm.blocks import Block, as_blocks, as_parameters, blocks_json
from pyltpda.ssm.builtin import (
    DEFAULT_SSM_MODEL,
    build_core,
    get_model_spec,
    ssm_model_specs,
    variant_recipe,
)
from pyltpda.ssm.model import SSM, as_ssm, compose, recipe_parameters, replay
from pyltpda.validation import as_bool, as_float, as_int, in_units

__all__ = ["append", "assemble", "ssm_model", "ssm_models"]


# -- construction ------------------------------------------------------------------------------------

def _shape_of(value: Any) -> tuple[int, ...] | None:
    if value is None:
        return None
    arr = np.asarray(value)
    if arr.ndim == 0:
        return (1, 1)
    if arr.ndim == 1:
        return (1, arr.shape[0]) if arr.size else (0, 0)
    return arr.shape


def _default_block(name: str, prefix: str, n: int) -> list[dict[str, Any]]:
    if n == 0:
        return []
    return [Block(name, [f"{prefix}{i + 1}" for i in range(n)]).to_json()]


def _blocks_arg(value: Any, kind: str) -> Any:
    if value is None:
        return None
    return blocks_json(as_blocks(value, kind))


def _matrix_arg(value: Any, name: str) -> Any:
    if value is None:
        return None
    arr = np.asarray(value)
    if arr.dtype.kind not in "biuf":
        raise ParameterTypeError(f"{name} must be a real numeric matrix, got dtype {arr.dtype}")
    if arr.ndim > 2:
        raise ParameterError(f"{name} must be a 2-D matrix, got shape {arr.shape}")
    return readonly(np.atleast_2d(arr.astype(np.float64)) if arr.ndim < 2 and arr.size else
                    arr.astype(np.float64))


def ssm_from_matrices(A: Any = None, B: Any = None, C: Any = None, D: Any = None, *,
                      timestep: float = 0.0, inputs: Any = None, states: Any = None,
                      outputs: Any = None, parameters: Any = None, name: str = "",
                      description: str = "") -> SSM:
    """Normalise the public constructor's arguments into recordable values, then record."""
    params = [p.to_json() for p in as_parameters(parameters).values()] or None
    return _ssm_op(_matrix_arg(A, "A"), _matrix_arg(B, "B"), _matrix_arg(C, "C"), _matrix_arg(D, "D"),
                   timestep=timestep, inputs=_blocks_arg(inputs, "input"),
                   states=_blocks_arg(states, "state"), outputs=_blocks_arg(outputs, "output"),
                   parameters=params, name=name, description=description)


@operation("SSM", category="ssm", script="function:lt.SSM")
def _ssm_op(A: Any = None, B: Any = None, C: Any = None, D: Any = None, *,
            timestep: float = 0.0, inputs: Any = None, states: Any = None, outputs: Any = None,
            parameters: Any = None, name: str = "", description: str = "") -> SSM:
    """Make a state-space model from matrices and blocks (see :class:`pyltpda.SSM`).

    Parameters
    ----------
    A, B, C, D : array_like, optional
        The state (n×n), input (n×m), output (p×n) and feed-through (p×m) matrices,
        real and finite; missing ones are zero, with sizes taken from the others or
        from the blocks.
    timestep : float
        0 (default) for a continuous model, else the sampling interval in seconds
        (> 0, finite).
    inputs, states, outputs : sequence of Block, optional
        The block structure, whose port counts must match the matrices; by default one
        block ``"INPUT"`` (ports ``u1…``), ``"STATE"`` (``x1…``), ``"OUTPUT"``
        (``y1…``).  Block names are unique within a kind.
    parameters : dict, optional
        ``{name: value}`` or ``{name: (value, units, description)}``: documentation of
        the values the matrices were made from (``set_parameters`` needs a builder
        model).
    name, description : str
        Free text kept with the model (default ``""``).
    """
    sa, sb, sc, sd = (_shape_of(x) for x in (A, B, C, D))
    n = sa[0] if sa else (sb[0] if sb else (sc[1] if sc else None))
    m = sb[1] if sb else (sd[1] if sd else None)
    p = sc[0] if sc else (sd[0] if sd else None)
    ins = as_blocks(inputs, "input") if inputs is not None else None
    sts = as_blocks(states, "state") if states is not None else None
    outs = as_blocks(outputs, "output") if outputs is not None else None
    if ins is None:
        ins = as_blocks(_default_block("INPUT", "u", m or 0), "input")
    if sts is None:
        sts = as_blocks(_default_block("STATE", "x", n or 0), "state")
    if outs is None:
        outs = as_blocks(_default_block("OUTPUT", "y", p or 0), "output")
    core = _core.make_core(A, B, C, D, timestep=timestep, inputs=ins, states=sts, outputs=outs,
                           params=as_parameters(parameters))
    return SSM._from_core(core, name=name, description=description)


@operation("ssm_model", category="ssm", script="function:lt.ssm_model")
def ssm_model(name: str = DEFAULT_SSM_MODEL, *, dim: int | None = None, continuous: bool | None = None,
              version: str | None = None, **params: float) -> SSM:
    """A built-in state-space model, with parameters overridable by keyword.

    ``ssm_models()`` lists the names with their ports and parameters.
    Models made here can be re-evaluated with :meth:`SSM.set_parameters`.

    Parameters
    ----------
    name : str
        The registered model (case-insensitive), e.g. ``"HARMONIC_OSC_1D"``,
        ``"SMD"``, ``"SIMPLE_PENDULUM"``, or the LISA Pathfinder models
        ``"LTP"``, ``"LPF"`` and their blocks (see :mod:`pyltpda.lpf`).
    dim : int, optional
        Number of dimensions, for models that offer several (the LPF models:
        only 1).  None: the model's default.
    continuous : bool, optional
        Continuous (True) or discrete (False) form, for models that offer both
        (the LPF models: default False, 10 Hz).  None: the model's default;
        a plain continuous model refuses ``False``.
    version : str, optional
        A named variant (the LPF noise configurations ``"2016"``, ``"2018"``).
    **params : float
        Parameter values overriding the defaults (names as listed by
        ``ssm_models()[name]["parameters"]``).

    Returns
    -------
    SSM

    Examples
    --------
    >>> import pyltpda as lt
    >>> m = lt.ssm_model("HARMONIC_OSC_1D", K=4.0)
    >>> m.parameters["K"].value, m.input_names
    (4.0, ('COMMAND.Force', 'NOISE.readout'))
    >>> lt.ssm_model("SMD").poles().round(4)
    array([-0.1+0.1732j, -0.1-0.1732j])
    """
    if dim is not None:
        dim = as_int(dim, "dim", minimum=1, opname="ssm_model")
    if continuous is not None:
        continuous = as_bool(continuous, "continuous", opname="ssm_model")
    spec = get_model_spec(name)
    if spec.variants is None and dim is None and continuous is None and version is None:
        core = build_core(spec.name, params)
        recipe = {"op": "builder", "name": spec.name,
                  "params": {k: p.value for k, p in core.params.items()}}
        return SSM._from_core(core, name=spec.name, description=spec.description, recipe=recipe)
    recipe = variant_recipe(spec, dim=dim, continuous=continuous, version=version)
    known = recipe_parameters(recipe)
    for k in params:
        if k not in known:
            raise ParameterError(f"ssm model {spec.name!r} has no parameter {k!r} "
                                 f"(parameters: {', '.join(sorted(known)) or 'none'})")
    values = {k: known[k].with_value(v).value for k, v in params.items()}
    core = replay(recipe, (), values)
    model = SSM._from_core(core, name=spec.name, description=spec.description, recipe=recipe)
    return SSM._from_core(core, name=spec.name, description=spec.description,
                          recipe=model._set_recipe_values(values))


def ssm_models() -> dict[str, dict[str, Any]]:
    """The registered built-in models: description, ports and parameters of each.

    Examples
    --------
    >>> import pyltpda as lt
    >>> info = lt.ssm_models()["SMD"]
    >>> info["outputs"], info["parameters"]["SMD_W"]["value"]
    (['SMD.OBS'], 0.2)
    """
    return {name: spec.info() for name, spec in sorted(ssm_model_specs().items())}


@operation("ssm_set_parameters", category="ssm", methods=(SSM,), method_name="set_parameters")
def set_parameters(model: SSM, **values: float) -> SSM:
    """The model re-evaluated with other parameter values (builder models only).

    Works through assemble, select, discretize, series, parallel, append and
    minreal: every builder model in the model's recipe that has a parameter
    of that name is rebuilt with the new value.  For many evaluations
    without history (fitting) use :meth:`SSM.matrices`.

    Parameters
    ----------
    model : SSM
        A model made by :func:`ssm_model` builders (possibly assembled, selected,
        discretised, ...).
    **values : float
        New parameter values by name (case as the builder declares them), finite
        numbers or Quantities in the parameter's units.

    Examples
    --------
    >>> import pyltpda as lt
    >>> m = lt.ssm_model("HARMONIC_OSC_1D").set_parameters(K=4.0, M=2.0)
    >>> m.A
    array([[ 0. ,  1. ],
           [-2. , -0.5]])
    """
    as_ssm(model, "set_parameters")
    core = model._reevaluate(values)
    recipe = model._set_recipe_values({k: float(v) for k, v in values.items()})
    return SSM._from_core(core, name=model.name, description=model.description, recipe=recipe,
                          fixed=model._fixed)


# -- structure ------------------------------------------------------------------------------------

def _models(models: Any, what: str) -> list[SSM]:
    out = list(models)
    if len(out) == 1 and isinstance(out[0], list | tuple):
        out = list(out[0])
    for i, m in enumerate(out):
        if not isinstance(m, SSM):
            raise ParameterTypeError(f"{what}: models[{i}] is a {type(m).__name__}, not an SSM")
    if not out:
        raise ParameterError(f"{what}: give at least one model")
    return out


def _connect_arg(connect: Any) -> list[list[str]] | None:
    if connect is None:
        return None
    if isinstance(connect, tuple) and len(connect) == 2 and all(isinstance(c, str) for c in connect):
        connect = [connect]
    if isinstance(connect, str) or not isinstance(connect, list | tuple):
        raise ParameterTypeError(f"connect={connect!r} must be a list of pairs ('OUT.port', 'IN.port')")
    out = []
    for pair in connect:
        if not isinstance(pair, list | tuple) or len(pair) != 2 or not all(isinstance(c, str) for c in pair):
            raise ParameterError(f"connect: entry {pair!r} must be a pair ('OUT.port', 'IN.port')")
        out.append([pair[0], pair[1]])
    return out


@operation("ssm_assemble", category="ssm", script="function:lt.assemble")
def assemble(*models: SSM, connect: Any = None, name: str = "") -> SSM:
    """Connect models by block names into one model (LTPDA's ``assemble``).

    Every input block whose name equals an output block of *another* model is
    connected to it port by port: the port counts and the port names must
    match (case-insensitively) and the units must be equal, else the error
    names both sides.  Algebraic loops (feed-through around a loop) are
    closed through (I − D_loop)⁻¹; a singular loop is an error.  Unmatched
    inputs stay external inputs; unmatched input blocks of the same name in
    several models become one shared input (their ports must be identical).
    All states and outputs are kept, with their blocks.  ``connect`` adds
    explicit connections ``[("CTRL.u", "PLANT.f"), ...]`` (output, input);
    whole blocks may be given.  All models must have the same timestep.

    Parameters
    ----------
    *models : SSM
        The models, at least one, with distinct state block names.
    connect : list of (str, str), optional
        Explicit connections ``(output, input)`` of ports or whole blocks, added to
        those made by name; default None.
    name : str
        Name of the result (default: made from the models' names).

    Examples
    --------
    >>> import pyltpda as lt
    >>> plant = lt.SSM(A=[[-1.0]], B=[[1.0]], C=[[1.0]],
    ...                inputs=[lt.Block("U", ["u"])], states=[lt.Block("P", ["x"])],
    ...                outputs=[lt.Block("Y", ["y"])])
    >>> gain = lt.SSM(D=[[-2.0]], inputs=[lt.Block("Y", ["y"])], outputs=[lt.Block("U", ["u"])])
    >>> loop = lt.assemble(plant, gain)
    >>> loop.A, loop.input_names, loop.output_names
    (array([[-3.]]), (), ('Y.y', 'U.u'))
    """
    ms = _models(models, "assemble")
    conn = _connect_arg(connect)
    core = _core.assemble([m._core() for m in ms], conn)
    recipe, fixed = compose("assemble", ms, connect=conn)
    return SSM._from_core(core, name=name or "+".join(m.name or "?" for m in ms), recipe=recipe,
                          fixed=fixed, description="assembled from " + ", ".join(
                              repr(m.name) for m in ms))


@operation("ssm_append", category="ssm", script="function:lt.ssm.append")
def append(*models: SSM, name: str = "") -> SSM:
    """Models side by side, nothing connected (block-diagonal); block names must differ.

    Parameters
    ----------
    *models : SSM
        The models, at least one, all with the same timestep.
    name : str
        Name of the result (default: made from the models' names).

    Examples
    --------
    >>> import pyltpda as lt
    >>> a = lt.ssm_model("SMD")
    >>> b = lt.ssm_model("SIMPLE_PENDULUM")
    >>> lt.ssm.append(a, b).nstates
    4
    """
    ms = _models(models, "append")
    core = _core.append([m._core() for m in ms])
    recipe, fixed = compose("append", ms)
    return SSM._from_core(core, name=name or "|".join(m.name or "?" for m in ms), recipe=recipe,
                          fixed=fixed)


@operation("ssm_series", category="ssm", methods=(SSM,), method_name="series")
def series(model: SSM, other: SSM) -> SSM:
    """``model`` feeding ``other``: output k of ``model`` drives input k of ``other``.

    Port counts and units must match; the result has the inputs of ``model``
    and the outputs of ``other`` (for connections by name use :func:`assemble`).

    Parameters
    ----------
    model : SSM
        The first model.
    other : SSM
        The second model, with as many inputs as ``model`` has outputs (same units)
        and the same timestep.
    """
    for x, what in ((model, "model"), (other, "other")):
        if not isinstance(x, SSM):
            raise ParameterTypeError(f"series: {what} is a {type(x).__name__}, not an SSM")
    core = _core.series(model._core(), other._core())
    recipe, fixed = compose("series", [model, other])
    return SSM._from_core(core, name=f"{other.name}*{model.name}", recipe=recipe, fixed=fixed)


@operation("ssm_parallel", category="ssm", methods=(SSM,), method_name="parallel")
def parallel(model: SSM, other: SSM) -> SSM:
    """The sum of two models with the same inputs and outputs (matched by position).

    Parameters
    ----------
    model, other : SSM
        Models with the same numbers and units of inputs and outputs and the same
        timestep."""
    for x, what in ((model, "model"), (other, "other")):
        if not isinstance(x, SSM):
            raise ParameterTypeError(f"parallel: {what} is a {type(x).__name__}, not an SSM")
    core = _core.parallel(model._core(), other._core())
    recipe, fixed = compose("parallel", [model, other])
    return SSM._from_core(core, name=f"{model.name}+{other.name}", recipe=recipe, fixed=fixed)


def _names_arg(value: Any) -> Any:
    if value is None or isinstance(value, str) or not isinstance(value, list | tuple):
        return value  # resolve() refuses what is not a name or a list of names
    return [str(v) if isinstance(v, str) else v for v in value]


@operation("ssm_select", category="ssm", methods=(SSM,), method_name="select")
def select(model: SSM, inputs: Any = None, outputs: Any = None, states: Any = None) -> SSM:
    """Keep the named inputs, outputs and states (``"BLOCK.port"`` or whole ``"BLOCK"``).

    ``None`` keeps all of that kind.  Names are case-insensitive; an unknown
    name is an error listing the closest names.  Kept ports stay in their
    blocks, in block order.  Dropping states truncates the model (their
    coupling is removed); use :meth:`minreal` to drop only states that do not
    matter.

    Parameters
    ----------
    model : SSM
        The model.
    inputs : str or list of str, optional
        Input ports (``"BLOCK.port"``) or whole blocks (``"BLOCK"``), case-insensitive;
        default None: all.
    outputs : str or list of str, optional
        Output ports or blocks, case-insensitive; default None: all.
    states : str or list of str, optional
        State ports or blocks, case-insensitive; default None: all.

    Examples
    --------
    >>> import pyltpda as lt
    >>> m = lt.ssm_model("HARMONIC_OSC_1D").select(inputs="COMMAND")
    >>> m.input_names
    ('COMMAND.Force',)
    """
    as_ssm(model, "select")
    core = _core.select(model._core(), _names_arg(inputs), _names_arg(outputs), _names_arg(states))
    recipe, fixed = compose("select", [model], inputs=_names_arg(inputs), outputs=_names_arg(outputs),
                            states=_names_arg(states))
    return SSM._from_core(core, name=model.name, description=model.description, recipe=recipe,
                          fixed=fixed)


@operation("ssm_minreal", category="ssm", methods=(SSM,), method_name="minreal")
def minreal(model: SSM, *, tol: float = 0.0, method: str = "structural") -> SSM:
    """Remove states that are uncontrollable from every input or unobservable at every output.

    ``method="structural"`` (default): a state is kept when a chain of
    non-zero coefficients (``|a| > tol``) links it to an input and to an
    output.  Kept states keep their names and the input/output response is
    unchanged exactly.

    ``method="numerical"``: orthogonal projection on the controllable, then
    the observable Krylov subspace (singular values above ``tol``, default
    √eps times the matrix scale): also removes states that are cancelled
    numerically (e.g. two identical subsystems in parallel).  The kept
    coordinates mix the original states and are named ``MINREAL.x1…``.

    Parameters
    ----------
    model : SSM
        The model.
    tol : float
        Threshold (≥ 0, finite): coefficients (structural) or singular values
        (numerical) at or below it count as zero.  Default 0 (for ``"numerical"``:
        √eps times the matrix scale).
    method : {"structural", "numerical"}
        The reduction (see above; default ``"structural"``).

    Examples
    --------
    >>> import pyltpda as lt
    >>> m = lt.ssm_model("HARMONIC_OSC_1D").select(inputs="NOISE").minreal()
    >>> m.nstates
    0
    """
    as_ssm(model, "minreal")
    tol = as_float(tol, "tol", minimum=0, opname="minreal")
    core = _core.minreal(model._core(), float(tol), method)
    recipe, fixed = compose("minreal", [model], tol=float(tol), method=method)
    return SSM._from_core(core, name=model.name, description=model.description, recipe=recipe,
                          fixed=fixed)


@operation("ssm_discretize", category="ssm", methods=(SSM,), method_name="discretize")
def discretize(model: SSM, dt: float, *, method: str = "internal", antialias: bool = True) -> SSM:
    """The model discretised at the time step ``dt`` (s).

    ``method``: ``"internal"`` (LTPDA's default: A_d = e^{A dt},
    B_d = ∫₀^dt e^{Aτ}dτ B and, with ``antialias`` (default), the output
    averaged over the step: C_d = C (I + A_d)/2, D_d = D + C B_d/2),
    ``"zoh"`` (zero-order hold, exact for piecewise-constant inputs),
    ``"foh"`` (first-order hold) or ``"tustin"`` (bilinear).
    ``antialias`` only affects ``"internal"``.

    Parameters
    ----------
    model : SSM
        A continuous model (timestep 0).
    dt : float or Quantity
        The time step in seconds, > 0 and finite.
    method : {"internal", "zoh", "foh", "tustin"}
        The discretisation (see above; default ``"internal"``).
    antialias : bool
        Average the output over the step with ``"internal"`` (default True).

    Examples
    --------
    >>> import pyltpda as lt
    >>> d = lt.ssm_model("HARMONIC_OSC_1D").discretize(0.1, method="zoh")
    >>> d.timestep, d.fs
    (0.1, 10.0)
    """
    as_ssm(model, "discretize")
    antialias = as_bool(antialias, "antialias", opname="discretize")
    dt = in_units(dt, "dt", u.s)
    core = _core.discretize_core(model._core(), dt, method, antialias)
    recipe, fixed = compose("discretize", [model], dt=float(dt), method=method,
                            antialias=bool(antialias))
    return SSM._from_core(core, name=model.name, description=model.description, recipe=recipe,
                          fixed=fixed)


__all__ += ["discretize", "minreal", "parallel", "select", "series", "set_parameters"]
