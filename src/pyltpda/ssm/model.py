"""The :class:`SSM` object: a block-structured linear time-invariant state-space model.

Continuous (``timestep == 0``)::

    dx/dt = A x + B u,    y = C x + D u

or discrete (``timestep == dt``)::

    x[k+1] = A x[k] + B u[k],    y[k] = C x[k] + D u[k]

Inputs ``u``, states ``x`` and outputs ``y`` are grouped into named blocks of
named ports with units.  A model also carries named parameters.  Models made
by a registered builder (``ssm_model("SMD")``) — and every model derived from
them by assemble/select/discretize/... — remember a *recipe*, so that
:meth:`SSM.set_parameters` re-evaluates them with other parameter values
without replaying any history.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from types import MappingProxyType
from typing import Any

import numpy as np

from pyltpda._methods import SSMMethods
from pyltpda.errors import InvalidObjectError, ParameterError, ParameterTypeError
from pyltpda.objects.base import LTPDAObject, as_subclass
from pyltpda.ssm import _core
from pyltpda.ssm._core import Core
from pyltpda.ssm.blocks import (
    Block,
    Parameter,
    addresses,
    blocks_from_json,
    blocks_json,
)
from pyltpda.units import display_unit

__all__ = ["SSM"]

# -- recipes: how a model was made from builder models (JSON trees) -------------------------------
#   {"op": "builder", "name": NAME, "params": {name: value}}
#   {"op": "fixed", "index": i}                      (a stored core, see SSM._fixed)
#   {"op": "assemble", "models": [...], "connect": [...] | None}
#   {"op": "append" | "series" | "parallel", "models": [...]}
#   {"op": "select", "model": r, "inputs": .., "outputs": .., "states": ..}
#   {"op": "discretize", "model": r, "dt": .., "method": .., "antialias": ..}
#   {"op": "minreal", "model": r, "tol": ..}


def as_ssm(value: Any, opname: str, name: str = "model") -> SSM:
    """``value`` if it is an :class:`SSM`, else a ParameterTypeError naming ``name``."""
    if not isinstance(value, SSM):
        raise ParameterTypeError(f"{opname}: {name}= needs an SSM, got {type(value).__name__}")
    return value


def _has_builder(recipe: Any) -> bool:
    if not isinstance(recipe, dict):
        return False
    if recipe.get("op") == "builder":
        return True
    return any(_has_builder(r) for r in recipe.get("models", ())) or _has_builder(recipe.get("model"))


def _reindex(recipe: dict[str, Any], offset: int) -> dict[str, Any]:
    op = recipe["op"]
    if op == "fixed":
        return {"op": "fixed", "index": recipe["index"] + offset}
    out = dict(recipe)
    if "models" in recipe:
        out["models"] = [_reindex(r, offset) for r in recipe["models"]]
    if "model" in recipe:
        out["model"] = _reindex(recipe["model"], offset)
    return out


def compose(op: str, models: Sequence[SSM], **kw: Any) -> tuple[dict[str, Any] | None, tuple]:
    """The recipe and fixed cores of a model made by ``op`` from ``models`` (None if no builders)."""
    if not any(m._recipe is not None for m in models):
        return None, ()
    children: list[Any] = []
    fixed: list[Any] = []
    for m in models:
        if m._recipe is None:
            children.append({"op": "fixed", "index": len(fixed)})
            fixed.append(m._core())
        else:
            children.append(_reindex(m._recipe, len(fixed)))
            fixed.extend(m._fixed)
    recipe: dict[str, Any] = {"op": op}
    if op in ("assemble", "append", "series", "parallel"):
        recipe["models"] = children
    else:
        recipe["model"] = children[0]
    recipe.update(kw)
    return recipe, tuple(fixed)


# Re-evaluating a model (set_parameters, matrices) rebuilds only the builder models whose
# parameters changed: built cores (immutable values) are kept by (builder, parameter values), and
# discretised cores by the identity of the core they were made from (which the entry keeps alive).
_CACHE_SIZE = 256
_BUILT: dict[Any, _core.Core] = {}
_DISCRETISED: dict[Any, tuple[_core.Core, _core.Core]] = {}


def _remember(cache: dict[Any, Any], key: Any, value: Any) -> None:
    if len(cache) >= _CACHE_SIZE:
        cache.pop(next(iter(cache)))
    cache[key] = value


def replay(recipe: Mapping[str, Any], fixed: Sequence[_core.Core], values: Mapping[str, float]) -> _core.Core:
    """Evaluate a recipe with parameter ``values`` overriding the recorded ones."""
    from pyltpda.ssm.builtin import build_core

    op = recipe["op"]
    if op == "builder":
        params = dict(recipe["params"])
        params.update({k: v for k, v in values.items() if k in params})
        key = (recipe["name"], tuple(params.items()))
        core = _BUILT.get(key)
        if core is None:
            core = build_core(recipe["name"], params)
            _remember(_BUILT, key, core)
        return core
    if op == "fixed":
        return fixed[recipe["index"]]
    if op in ("assemble", "append", "series", "parallel"):
        cores = [replay(r, fixed, values) for r in recipe["models"]]
        if op == "assemble":
            return _core.assemble(cores, recipe.get("connect"))
        if op == "append":
            return _core.append(cores)
        if op == "series":
            return _core.series(*cores)
        return _core.parallel(*cores)
    child = replay(recipe["model"], fixed, values)
    if op == "select":
        return _core.select(child, recipe.get("inputs"), recipe.get("outputs"), recipe.get("states"))
    if op == "discretize":
        dkey = (id(child), recipe["dt"], recipe["method"], recipe["antialias"])
        hit = _DISCRETISED.get(dkey)
        if hit is not None and hit[0] is child:
            return hit[1]
        out = _core.discretize_core(child, recipe["dt"], recipe["method"], recipe["antialias"])
        _remember(_DISCRETISED, dkey, (child, out))
        return out
    if op == "minreal":
        return _core.minreal(child, recipe.get("tol", 0.0), recipe.get("method", "structural"))
    raise InvalidObjectError(f"unknown recipe step {op!r}")


def _builder_params(recipe: Any, out: dict[str, list[str]]) -> None:
    if not isinstance(recipe, dict):
        return
    if recipe.get("op") == "builder":
        for k in recipe["params"]:
            out.setdefault(k, []).append(recipe["name"])
    for r in recipe.get("models", ()):
        _builder_params(r, out)
    _builder_params(recipe.get("model"), out)


def recipe_parameters(recipe: Any) -> dict[str, Parameter]:
    """Every builder parameter in ``recipe`` with its recorded value (first occurrence wins)."""
    from pyltpda.ssm.builtin import get_model_spec

    out: dict[str, Parameter] = {}

    def walk(r: Any) -> None:
        if not isinstance(r, dict):
            return
        if r.get("op") == "builder":
            spec = get_model_spec(r["name"])
            for k, v in r["params"].items():
                if k not in out:
                    out[k] = spec.parameters[k].with_value(v)
        for c in r.get("models", ()):
            walk(c)
        walk(r.get("model"))

    walk(recipe)
    return out


def _core_json(core: _core.Core) -> dict[str, Any]:
    return {"timestep": core.timestep, "inputs": blocks_json(core.inputs),
            "states": blocks_json(core.states), "outputs": blocks_json(core.outputs),
            "parameters": [p.to_json() for p in core.params.values()]}


def _core_from_json(meta: Mapping[str, Any], A: Any, B: Any, C: Any, D: Any) -> _core.Core:
    params = {p["name"]: Parameter.from_json(p) for p in meta.get("parameters", [])}
    return _core.make_core(A, B, C, D, timestep=float(meta.get("timestep", 0.0)),
                           inputs=blocks_from_json(meta.get("inputs", [])),
                           states=blocks_from_json(meta.get("states", [])),
                           outputs=blocks_from_json(meta.get("outputs", [])), params=params)


class SSM(LTPDAObject, SSMMethods):
    """A block-structured state-space model (immutable, with history).

    Parameters
    ----------
    A, B, C, D : array_like, optional
        The state, input, output and feed-through matrices (missing ones are
        zero, with sizes taken from the others or from the blocks).
    timestep : float
        0 for a continuous model, else the sampling interval in s.
    inputs, states, outputs : sequence of Block, optional
        The block structure; by default one block ``"INPUT"`` (ports
        ``u1…``), ``"STATE"`` (``x1…``), ``"OUTPUT"`` (``y1…``).
    parameters : dict, optional
        ``{name: value}`` or ``{name: (value, units, description)}``.
    name, description : str

    Examples
    --------
    >>> import pyltpda as lt
    >>> m = lt.SSM(A=[[0, 1], [-1, -1]], B=[[0], [1]], C=[[1, 0]],
    ...            inputs=[lt.Block("F", [lt.Port("f", "N")])],
    ...            states=[lt.Block("TM", [("x", "m"), ("v", "m s^-1")])],
    ...            outputs=[lt.Block("POS", [("x", "m")])], name="oscillator")
    >>> m.nstates, m.input_names, m.output_names
    (2, ('F.f',), ('POS.x',))
    >>> m.is_continuous
    True
    """

    __slots__ = ("_A", "_B", "_C", "_D", "_fixed", "_inputs", "_outputs", "_params", "_recipe",
                 "_states", "_timestep")
    _A: np.ndarray
    _B: np.ndarray
    _C: np.ndarray
    _D: np.ndarray
    _fixed: tuple[Any, ...]
    _inputs: Any
    _outputs: Any
    _params: Any
    _recipe: Any
    _states: Any
    _timestep: float

    def __new__(cls, A: Any = None, B: Any = None, C: Any = None, D: Any = None, *,
                timestep: float = 0.0, inputs: Any = None, states: Any = None, outputs: Any = None,
                parameters: Any = None, name: str = "", description: str = "") -> SSM:
        from pyltpda.ssm.operations import ssm_from_matrices

        return as_subclass(ssm_from_matrices(A, B, C, D, timestep=timestep, inputs=inputs, states=states,
                                 outputs=outputs, parameters=parameters, name=name,
                                 description=description), cls)

    @classmethod
    def _from_core(cls, core: _core.Core, *, name: str = "", description: str = "",
                   recipe: dict[str, Any] | None = None, fixed: tuple = (),
                   procinfo: Mapping[str, Any] | None = None) -> SSM:
        return cls._make(A=core.A, B=core.B, C=core.C, D=core.D, timestep=core.timestep,
                         inputs=core.inputs, states=core.states, outputs=core.outputs,
                         params=MappingProxyType(dict(core.params)), recipe=recipe, fixed=tuple(fixed),
                         name=name, description=description, procinfo=procinfo)

    def _core(self) -> _core.Core:
        return _core.Core(self._A, self._B, self._C, self._D, self._timestep, self._inputs,
                          self._states, self._outputs, self._params)

    # -- matrices and structure ----------------------------------------------------------------
    @property
    def A(self) -> np.ndarray:
        """State matrix (read-only)."""
        return self._A

    @property
    def B(self) -> np.ndarray:
        """Input matrix (read-only)."""
        return self._B

    @property
    def C(self) -> np.ndarray:
        """Output matrix (read-only)."""
        return self._C

    @property
    def D(self) -> np.ndarray:
        """Feed-through matrix (read-only)."""
        return self._D

    @property
    def timestep(self) -> float:
        """0 for continuous models, else the sampling interval (s)."""
        return self._timestep

    @property
    def fs(self) -> float | None:
        """Sampling frequency 1/timestep (Hz) of a discrete model, else None."""
        return 1.0 / self._timestep if self._timestep else None

    @property
    def is_continuous(self) -> bool:
        return self._timestep == 0.0

    @property
    def is_discrete(self) -> bool:
        return self._timestep > 0.0

    @property
    def inputs(self) -> tuple[Block, ...]:
        return self._inputs

    @property
    def states(self) -> tuple[Block, ...]:
        return self._states

    @property
    def outputs(self) -> tuple[Block, ...]:
        return self._outputs

    @property
    def input_names(self) -> tuple[str, ...]:
        """``"BLOCK.port"`` of every input, in order."""
        return tuple(addresses(self._inputs))

    @property
    def state_names(self) -> tuple[str, ...]:
        return tuple(addresses(self._states))

    @property
    def output_names(self) -> tuple[str, ...]:
        return tuple(addresses(self._outputs))

    @property
    def nstates(self) -> int:
        return int(self._A.shape[0])

    @property
    def ninputs(self) -> int:
        return int(self._B.shape[1])

    @property
    def noutputs(self) -> int:
        return int(self._C.shape[0])

    @property
    def parameters(self) -> Mapping[str, Parameter]:
        """The model's named parameters (read-only mapping name → :class:`Parameter`)."""
        return self._params

    @property
    def settable_parameters(self) -> tuple[str, ...]:
        """Names accepted by :meth:`set_parameters` (those of builder models in the recipe)."""
        out: dict[str, list[str]] = {}
        _builder_params(self._recipe, out)
        return tuple(sorted(out))

    def poles(self) -> np.ndarray:
        """Eigenvalues of A: s-plane roots (rad/s) if continuous, z-plane if discrete.

        Examples
        --------
        >>> import pyltpda as lt
        >>> lt.ssm_model("SMD").poles().round(4)
        array([-0.1+0.1732j, -0.1-0.1732j])
        """
        if self.nstates == 0:
            return np.zeros(0, dtype=complex)
        p = np.linalg.eigvals(self._A).astype(complex)
        return p[np.lexsort((-p.imag, p.real))]

    def matrices(self, **values: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(A, B, C, D) re-evaluated with other parameter values, without making an object.

        The fastest path for fitting; :meth:`set_parameters` returns the model.

        Examples
        --------
        >>> import pyltpda as lt
        >>> A, B, C, D = lt.ssm_model("HARMONIC_OSC_1D").matrices(K=4.0)
        >>> A
        array([[ 0.,  1.],
               [-4., -1.]])
        """
        core = self._reevaluate(values)
        return core.A, core.B, core.C, core.D

    def _reevaluate(self, values: Mapping[str, Any]) -> Core:
        if not values:
            return self._core()
        known: dict[str, list[str]] = {}
        _builder_params(self._recipe, known)
        for k, v in values.items():
            if k not in known:
                from pyltpda._suggest import did_you_mean

                listing = ", ".join(sorted(known)) or "none: this model was not made by a builder"
                raise ParameterError(f"set_parameters: unknown parameter {k!r}{did_you_mean(k, known)} "
                                     f"(settable: {listing})")
            try:
                fv = float(v)
            except (TypeError, ValueError):
                raise ParameterError(f"set_parameters: {k}={v!r} must be a real number") from None
            if not np.isfinite(fv):
                raise ParameterError(f"set_parameters: {k}={v!r} must be finite")
        return replay(self._recipe, self._fixed, {k: float(v) for k, v in values.items()})

    def _set_recipe_values(self, values: Mapping[str, float]) -> dict[str, Any] | None:
        def walk(r: Any) -> Any:
            if not isinstance(r, dict):
                return r
            out = dict(r)
            if r.get("op") == "builder":
                out["params"] = {k: float(values.get(k, v)) for k, v in r["params"].items()}
            if "models" in r:
                out["models"] = [walk(c) for c in r["models"]]
            if "model" in r:
                out["model"] = walk(r["model"])
            return out

        return walk(self._recipe)

    # -- state ---------------------------------------------------------------------------------
    def _state(self) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        meta = {"name": self.name, "description": self.description, **_core_json(self._core()),
                "recipe": self._recipe, "fixed": [_core_json(c) for c in self._fixed]}
        arrays = {"A": self._A, "B": self._B, "C": self._C, "D": self._D}
        for i, c in enumerate(self._fixed):
            arrays.update({f"fixed{i}_A": c.A, f"fixed{i}_B": c.B, f"fixed{i}_C": c.C,
                           f"fixed{i}_D": c.D})
        return meta, arrays

    @classmethod
    def _from_state(cls, meta: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> SSM:
        try:
            core = _core_from_json(meta, arrays["A"], arrays["B"], arrays["C"], arrays["D"])
            fixed = tuple(_core_from_json(fm, arrays[f"fixed{i}_A"], arrays[f"fixed{i}_B"],
                                          arrays[f"fixed{i}_C"], arrays[f"fixed{i}_D"])
                          for i, fm in enumerate(meta.get("fixed", [])))
        except (KeyError, TypeError, ValueError) as exc:
            raise InvalidObjectError(f"bad SSM state: {exc}") from None
        recipe = meta.get("recipe")
        if recipe is not None and not isinstance(recipe, dict):
            raise InvalidObjectError("bad SSM state: recipe must be a dict or null")
        return cls._from_core(core, name=str(meta.get("name", "")),
                              description=str(meta.get("description", "")), recipe=recipe, fixed=fixed)

    # -- display -------------------------------------------------------------------------------
    def _summary(self) -> dict[str, Any]:
        s = super()._summary()
        s["timestep"] = "continuous" if self.is_continuous else f"{self._timestep:g} s"
        s["inputs"] = ", ".join(f"{b.name}[{len(b)}]" for b in self._inputs) or "none"
        s["states"] = ", ".join(f"{b.name}[{len(b)}]" for b in self._states) or "none"
        s["outputs"] = ", ".join(f"{b.name}[{len(b)}]" for b in self._outputs) or "none"
        s["parameters"] = ", ".join(f"{p.name}={p.value:g} {display_unit(p.units)}".strip()
                                    for p in self._params.values()) or "none"
        return s

    def __repr__(self) -> str:
        kind = "continuous" if self.is_continuous else f"dt={self._timestep:g} s"
        ins = ", ".join(b.name for b in self._inputs)
        outs = ", ".join(b.name for b in self._outputs)
        return (f"<SSM {self.name!r}: {self.nstates} states, {self.ninputs} inputs [{ins}], "
                f"{self.noutputs} outputs [{outs}], {kind}>")

    def describe_ports(self) -> str:
        """A table of every input, state and output port with units and description."""
        lines = []
        for kind, blocks in (("inputs", self._inputs), ("states", self._states),
                             ("outputs", self._outputs)):
            lines.append(f"{kind}:")
            for b in blocks:
                lines.append(f"  {b.name}" + (f"  — {b.description}" if b.description else ""))
                for p in b.ports:
                    units = display_unit(p.units) or "-"
                    lines.append(f"    {b.name}.{p.name} [{units}]"
                                 + (f"  {p.description}" if p.description else ""))
        return "\n".join(lines)
