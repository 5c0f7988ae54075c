"""The registry of built-in state-space models and their builders.

A builder is a plain function ``f(**parameters) -> (A, B, C, D)`` registered
with a fixed block structure and parameter defaults (values, units,
descriptions).  ``ssm_model(name, **params)`` builds one; models built this
way can be re-evaluated with other parameter values (``set_parameters``),
which is what fitting needs.  The LISA Pathfinder blocks and closed loops
(:mod:`pyltpda.lpf`) register here with :func:`register_ssm_model` and
:func:`register_ssm_variants`.

Definitions follow LTPDA (docs/references.md, *Built-in state-space models*).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np

from pyltpda.errors import ParameterError, ParameterTypeError
from pyltpda.ssm import _core
from pyltpda.ssm.blocks import Block, Parameter, addresses, as_blocks, as_parameters
from pyltpda.units import format_unit

__all__ = ["DEFAULT_SSM_MODEL", "ModelSpec", "build_core", "builder_recipe", "get_model_spec",
           "register_ssm_model", "register_ssm_variants", "ssm_model_specs", "variant_recipe"]

#: The model ``ssm_model()`` builds when no name is given.
DEFAULT_SSM_MODEL = "HARMONIC_OSC_1D"


@dataclass(frozen=True)
class ModelSpec:
    """A registered model: builder, block structure and parameter defaults."""

    name: str
    builder: Callable[..., tuple[Any, Any, Any, Any]]
    inputs: tuple[Block, ...]
    states: tuple[Block, ...]
    outputs: tuple[Block, ...]
    parameters: Mapping[str, Parameter]
    description: str = ""
    timestep: float = 0.0
    #: ``variants(dim=, continuous=, version=) -> recipe`` for models built from several
    #: builders (assembled) or offered in several forms; None for a plain builder model.
    variants: Callable[..., dict[str, Any]] | None = None
    #: Hidden models are building blocks of variants: not listed by ``ssm_models()``.
    hidden: bool = False

    def info(self) -> dict[str, Any]:
        """Ports and parameters, as plain values."""
        if self.builder is None and self.variants is not None:
            return _variant_info(self)
        return {
            "description": self.description,
            "timestep": self.timestep,
            "inputs": addresses(self.inputs),
            "states": addresses(self.states),
            "outputs": addresses(self.outputs),
            "units": {f"{b.name}.{p.name}": format_unit(p.units)
                      for blocks in (self.inputs, self.states, self.outputs) for b in blocks
                      for p in b.ports},
            "parameters": {k: {"value": p.value, "units": format_unit(p.units), "description": p.description}
                           for k, p in self.parameters.items()},
        }


_MODELS: dict[str, ModelSpec] = {}


def register_ssm_model(name: str, builder: Callable[..., tuple[Any, Any, Any, Any]], *,
                       inputs: Sequence[Any], states: Sequence[Any], outputs: Sequence[Any],
                       parameters: Mapping[str, Any], description: str = "",
                       timestep: float = 0.0, variants: Callable[..., dict[str, Any]] | None = None,
                       hidden: bool = False) -> ModelSpec:
    """Register a model builder under ``name`` (upper-cased; unique).

    ``builder(**values)`` receives every parameter as a float and returns
    ``(A, B, C, D)`` for the given blocks (or ``(A, B, C, D, states)`` when the
    state blocks depend on the parameters).  ``parameters`` maps names to
    ``(default, units, description)``.  ``variants``, when given, is called by
    ``ssm_model(name, dim=, continuous=, version=)`` with those options (None
    when not given) and returns the recipe to build (e.g. the builder model
    discretised, or another builder); ``hidden`` models are not listed.
    """
    key = name.upper()
    if key in _MODELS:
        raise ValueError(f"ssm model {key!r} is already registered")
    spec = ModelSpec(key, builder, as_blocks(inputs, "input"), as_blocks(states, "state"),
                     as_blocks(outputs, "output"), MappingProxyType(as_parameters(parameters)),
                     description, float(timestep), variants, bool(hidden))
    build_core(key, {}, spec=spec)  # validate the defaults now
    _MODELS[key] = spec
    return spec


def register_ssm_variants(name: str, variants: Callable[..., dict[str, Any]], *,
                          description: str = "") -> ModelSpec:
    """Register a model made only of other registered models (e.g. an assembled closed loop).

    ``variants(dim=, continuous=, version=)`` returns the recipe (a tree of
    ``{"op": "builder", ...}``, ``"assemble"``, ``"discretize"``, ... steps, see
    :mod:`pyltpda.ssm.model`); its parameters are those of the builders in it.
    """
    key = name.upper()
    if key in _MODELS:
        raise ValueError(f"ssm model {key!r} is already registered")
    spec = ModelSpec(key, None, (), (), (), MappingProxyType({}), description, 0.0,  # type: ignore[arg-type]
                     variants, False)
    _MODELS[key] = spec
    return spec


def builder_recipe(name: str, **values: float) -> dict[str, Any]:
    """The recipe step of builder model ``name`` with its defaults (``values`` override them)."""
    spec = get_model_spec(name)
    params = {k: float(p.value) for k, p in spec.parameters.items()}
    for k, v in values.items():
        if k not in params:
            raise ParameterError(f"ssm model {spec.name!r} has no parameter {k!r}")
        params[k] = float(v)
    return {"op": "builder", "name": spec.name, "params": params}


def variant_recipe(spec: ModelSpec, dim: Any = None, continuous: Any = None,
                   version: Any = None) -> dict[str, Any]:
    """The recipe ``ssm_model(spec.name, dim=, continuous=, version=)`` builds."""
    if spec.variants is not None:
        return spec.variants(dim=dim, continuous=continuous, version=version)
    if dim is not None and dim != 1:
        raise ParameterError(f"ssm model {spec.name!r} has no dim option (got dim={dim!r})")
    if continuous is not None and bool(continuous) != (spec.timestep == 0):
        kind = "continuous" if spec.timestep == 0 else "discrete"
        raise ParameterError(f"ssm model {spec.name!r} is {kind} only (got continuous={continuous!r}); "
                             "use model.discretize(dt) for a discrete model")
    if version is not None:
        raise ParameterError(f"ssm model {spec.name!r} has no versions (got version={version!r})")
    return builder_recipe(spec.name)


def _variant_info(spec: ModelSpec) -> dict[str, Any]:
    from pyltpda.ssm.model import recipe_parameters, replay

    recipe = variant_recipe(spec)
    core = replay(recipe, (), {})
    params = recipe_parameters(recipe)
    return {
        "description": spec.description,
        "timestep": core.timestep,
        "inputs": addresses(core.inputs),
        "states": addresses(core.states),
        "outputs": addresses(core.outputs),
        "units": {f"{b.name}.{p.name}": format_unit(p.units)
                  for blocks in (core.inputs, core.states, core.outputs) for b in blocks
                  for p in b.ports},
        "parameters": {k: {"value": p.value, "units": format_unit(p.units), "description": p.description}
                       for k, p in params.items()},
    }


def get_model_spec(name: str) -> ModelSpec:
    if not isinstance(name, str):
        raise ParameterTypeError(f"name={name!r}: the model name must be a string")
    spec = _MODELS.get(name.upper())
    if spec is None:
        import difflib

        shown = [k for k, v in _MODELS.items() if not v.hidden]
        close = difflib.get_close_matches(name.upper(), shown, n=3, cutoff=0.3)
        hint = f"; closest: {', '.join(close)}" if close else ""
        raise ParameterError(f"name={name!r}: unknown ssm model{hint} (known: {', '.join(sorted(shown))})")
    return spec


def ssm_model_specs(hidden: bool = False) -> Mapping[str, ModelSpec]:
    if hidden:
        return MappingProxyType(_MODELS)
    return MappingProxyType({k: v for k, v in _MODELS.items() if not v.hidden})


def build_core(name: str, values: Mapping[str, Any], *, spec: ModelSpec | None = None) -> _core.Core:
    """Evaluate builder ``name`` with ``values`` overriding its defaults."""
    spec = spec or get_model_spec(name)
    params = dict(spec.parameters)
    for k, v in values.items():
        p = params.get(k)
        if p is None:
            raise ParameterError(f"ssm model {spec.name!r} has no parameter {k!r} "
                                 f"(parameters: {', '.join(params) or 'none'})")
        params[k] = p.with_value(v)
    out = spec.builder(**{k: p.value for k, p in params.items()})
    # a builder whose state count depends on its parameters (e.g. a delay of n samples)
    # returns its state blocks as a fifth element
    states = spec.states if len(out) == 4 else as_blocks(out[4], "state")
    A, B, C, D = out[:4]
    return _core.make_core(A, B, C, D, timestep=spec.timestep, inputs=spec.inputs, states=states,
                           outputs=spec.outputs, params=params)


# -- LTPDA's built-in models ---------------------------------------------------------------------

def _require(model: str, name: str, value: float, ok: bool, what: str) -> None:
    # the builders divide by these: without the check M=0 raised a bare ZeroDivisionError and
    # L<0 a 'non-finite value nan in A' that did not name the parameter
    if not ok:
        raise ParameterError(f"ssm model {model!r}: parameter {name}={value!r} must be {what}")


def _harmonic_osc_1d(M: float, K: float, VBETA: float) -> tuple:
    _require("HARMONIC_OSC_1D", "M", M, M != 0, "non-zero")
    A = [[0.0, 1.0], [-K / M, -VBETA / M]]
    B = [[0.0, 0.0], [1.0 / M, 0.0]]
    C = [[1.0, 0.0]]
    D = [[0.0, 1.0]]
    return A, B, C, D


register_ssm_model(
    "HARMONIC_OSC_1D", _harmonic_osc_1d,
    inputs=[Block("COMMAND", [("Force", "N", "force applied to the mass")], "commanded force"),
            Block("NOISE", [("readout", "m", "position readout noise")], "readout noise")],
    states=[Block("HARMONIC_OSC_1D", [("x", "m", "position"), ("xdot", "m s^-1", "velocity")],
                  "oscillator states")],
    outputs=[Block("HARMONIC_OSC_1D", [("position", "m", "measured position")],
                   "oscillator readout")],
    parameters={"M": (1.0, "kg", "mass"), "K": (1.0, "kg s^-2", "spring constant"),
                "VBETA": (1.0, "kg s^-1", "viscous damping coefficient")},
    description="1-D damped harmonic oscillator M x'' + VBETA x' + K x = F, readout x + noise",
)


def _smd(SMD_W: float, SMD_C: float, SMD_S1: float, SMD_S2: float, SMD_B: float,
         SMD_D1: float) -> tuple:
    A = [[0.0, 1.0], [-SMD_W ** 2, -2.0 * SMD_C * SMD_W]]
    B = [[0.0, 0.0, 0.0], [SMD_B, 1.0, 0.0]]
    C = [[1.0 + SMD_S1, SMD_S2]]
    D = [[SMD_D1, 0.0, 1.0]]
    return A, B, C, D


register_ssm_model(
    "SMD", _smd,
    inputs=[Block("CMD", [("F", "N", "commanded force")], "command"),
            Block("DIST_SMD", [("F", "m s^-2", "force disturbance per unit mass"),
                              ("S", "m", "sensing disturbance")],
                  "disturbances")],
    states=[Block("SMD", [("x", "m", "position"), ("xdot", "m s^-1", "velocity")],
                  "spring-mass-damper states")],
    outputs=[Block("SMD", [("OBS", "m", "observed position")], "observation")],
    parameters={"SMD_W": (0.2, "s^-1", "natural angular frequency"),
                "SMD_C": (0.5, "", "damping ratio"),
                "SMD_S1": (0.0, "", "readout gain error on position"),
                "SMD_S2": (0.0, "s", "readout coupling of velocity"),
                "SMD_B": (1.0, "kg^-1", "actuation gain"),
                "SMD_D1": (0.0, "s^2 kg^-1", "direct force feed-through")},
    description="spring-mass-damper x'' + 2 C W x' + W^2 x = B F + F_dist, observed (1+S1) x + S2 x' + S",
)

_G = 9.8


def _simple_pendulum(M: float, L: float, Q: float) -> tuple:
    _require("SIMPLE_PENDULUM", "M", M, M != 0, "non-zero")
    _require("SIMPLE_PENDULUM", "L", L, L > 0, "positive")
    _require("SIMPLE_PENDULUM", "Q", Q, Q != 0, "non-zero")
    w2 = _G / L
    A = [[0.0, 1.0], [-w2, -np.sqrt(w2) / Q]]
    B = [[0.0], [1.0 / M]]
    C = [[1.0, 0.0]]
    D = [[0.0]]
    return A, B, C, D


register_ssm_model(
    "SIMPLE_PENDULUM", _simple_pendulum,
    inputs=[Block("COMMAND", [("F_x", "N", "horizontal force on the bob")], "command")],
    states=[Block("PENDULUM_1D", [("x", "m", "bob position"), ("xdot", "m s^-1", "bob velocity")],
                  "pendulum states")],
    outputs=[Block("PENDULUM", [("x", "m", "bob position")], "pendulum readout")],
    parameters={"M": (5.6, "kg", "bob mass"), "L": (1.0, "m", "length"),
                "Q": (10.0, "", "quality factor")},
    description="small-angle pendulum x'' + sqrt(g/L)/Q x' + (g/L) x = F/M, g = 9.8 m s^-2",
)
