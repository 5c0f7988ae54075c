"""The registry of built-in state-space models and their builders.

A builder is a plain function ``f(**parameters) -> (A, B, C, D)`` registered
with a fixed block structure and parameter defaults (values, units,
descriptions).  ``ssm_model(name, **params)`` builds one; models built this
way can be re-evaluated with other parameter values (``set_parameters``),
which is what fitting needs.  The LPF models of a later issue register here
with :func:`register_ssm_model`.

Definitions follow LTPDA (see REFERENCES.md).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np

from pyltpda.errors import ParameterError
from pyltpda.ssm import _core
from pyltpda.ssm.blocks import Block, Parameter, addresses, as_blocks, as_parameters
from pyltpda.units import format_unit

__all__ = ["DEFAULT_SSM_MODEL", "ModelSpec", "build_core", "get_model_spec", "register_ssm_model",
           "ssm_model_specs"]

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

    def info(self) -> dict[str, Any]:
        """Ports and parameters, as plain values."""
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
                       timestep: float = 0.0) -> ModelSpec:
    """Register a model builder under ``name`` (upper-cased; unique).

    ``builder(**values)`` receives every parameter as a float and returns
    ``(A, B, C, D)`` for the given blocks.  ``parameters`` maps names to
    ``(default, units, description)``.
    """
    key = name.upper()
    if key in _MODELS:
        raise ValueError(f"ssm model {key!r} is already registered")
    spec = ModelSpec(key, builder, as_blocks(inputs, "input"), as_blocks(states, "state"),
                     as_blocks(outputs, "output"), MappingProxyType(as_parameters(parameters)),
                     description, float(timestep))
    build_core(key, {}, spec=spec)  # validate the defaults now
    _MODELS[key] = spec
    return spec


def get_model_spec(name: str) -> ModelSpec:
    if not isinstance(name, str):
        raise ParameterError(f"model name {name!r} must be a string")
    spec = _MODELS.get(name.upper())
    if spec is None:
        import difflib

        close = difflib.get_close_matches(name.upper(), list(_MODELS), n=3, cutoff=0.3)
        hint = f"; closest: {', '.join(close)}" if close else ""
        raise ParameterError(f"unknown ssm model {name!r}{hint} (known: {', '.join(sorted(_MODELS))})")
    return spec


def ssm_model_specs() -> Mapping[str, ModelSpec]:
    return MappingProxyType(_MODELS)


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
    A, B, C, D = spec.builder(**{k: p.value for k, p in params.items()})
    return _core.make_core(A, B, C, D, timestep=spec.timestep, inputs=spec.inputs, states=spec.states,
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
