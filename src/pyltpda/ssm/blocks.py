"""Ports, blocks and parameters of block-structured state-space models.

A state-space model groups its inputs, states and outputs into named
:class:`Block` s of named :class:`Port` s.  A port is addressed as
``"BLOCK.port"`` and a whole block as ``"BLOCK"``; names are matched
case-insensitively, as in LTPDA.  Block names are stored upper-case (LTPDA's
convention); port names keep the case they were given.

These are plain immutable values, not history-carrying objects: a model
records them in its own state.
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import astropy.units as u
import numpy as np

from pyltpda.errors import ParameterError, ParameterTypeError
from pyltpda.units import format_unit, parse_unit

__all__ = ["Block", "Parameter", "Port", "as_block", "as_blocks", "as_parameters", "resolve"]

_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_\-+:<>\[\]]*$")


def _check_name(name: Any, what: str) -> str:
    if not isinstance(name, str):
        raise ParameterTypeError(f"{what} name {name!r} must be a string")
    if not _NAME.match(name):
        raise ParameterError(f"{what} name {name!r} is not valid: use letters, digits, '_' "
                             "(no spaces, no '.')")
    return name


@dataclass(frozen=True, slots=True)
class Port:
    """One input, state or output variable: a name, units and a description.

    Examples
    --------
    >>> import pyltpda as lt
    >>> p = lt.Port("Force", "N", "force on the test mass")
    >>> p.name, p.units
    ('Force', Unit("N"))
    """

    name: str
    units: Any = ""
    description: str = ""

    def __post_init__(self) -> None:
        _check_name(self.name, "port")
        object.__setattr__(self, "units", parse_unit(self.units))
        object.__setattr__(self, "description", str(self.description))

    def to_json(self) -> dict[str, str]:
        return {"name": self.name, "units": format_unit(self.units), "description": self.description}

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> Port:
        return cls(str(d["name"]), str(d.get("units", "")), str(d.get("description", "")))

    def __repr__(self) -> str:
        units = format_unit(self.units)
        return f"Port({self.name!r}, {units!r})" if units else f"Port({self.name!r})"


def _as_port(value: Any) -> Port:
    if isinstance(value, Port):
        return value
    if isinstance(value, str):
        return Port(value)
    if isinstance(value, Mapping):
        try:
            return Port.from_json(value)
        except KeyError:
            raise ParameterError(f"port {dict(value)!r} needs a 'name'") from None
    if isinstance(value, tuple | list) and 1 <= len(value) <= 3:
        return Port(*value)
    raise ParameterTypeError(f"port {value!r} must be a Port, a name, (name, units[, description]) "
                             "or a dict")


@dataclass(frozen=True, slots=True, init=False)
class Block:
    """A named group of ports (``Block("COMMAND", [Port("Force", "N")])``).

    Ports may be given as :class:`Port`, names, ``(name, units[, description])``
    tuples or dicts.  The block name is stored upper-case.

    Examples
    --------
    >>> import pyltpda as lt
    >>> b = lt.Block("command", [("Force", "N"), ("Torque", "N m")])
    >>> b.name, b.port_names
    ('COMMAND', ('Force', 'Torque'))
    >>> len(b)
    2
    """

    name: str
    ports: tuple[Port, ...]
    description: str

    def __init__(self, name: str, ports: Iterable[Any] = (), description: str = "") -> None:
        _check_name(name, "block")
        plist = tuple(_as_port(p) for p in ports)
        seen: dict[str, str] = {}
        for p in plist:
            key = p.name.lower()
            if key in seen:
                raise ParameterError(f"block {name!r}: duplicate port name {p.name!r} "
                                     f"(port names are case-insensitive)")
            seen[key] = p.name
        object.__setattr__(self, "name", name.upper())
        object.__setattr__(self, "ports", plist)
        object.__setattr__(self, "description", str(description))

    def __len__(self) -> int:
        return len(self.ports)

    @property
    def port_names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.ports)

    @property
    def addresses(self) -> tuple[str, ...]:
        """``"BLOCK.port"`` for every port."""
        return tuple(f"{self.name}.{p.name}" for p in self.ports)

    def to_json(self) -> dict[str, Any]:
        return {"name": self.name, "description": self.description,
                "ports": [p.to_json() for p in self.ports]}

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> Block:
        return cls(str(d["name"]), [Port.from_json(p) for p in d.get("ports", [])],
                   str(d.get("description", "")))

    def __repr__(self) -> str:
        return f"Block({self.name!r}, {list(self.ports)!r})"


def as_block(value: Any) -> Block:
    """A :class:`Block` from a Block, a dict (``to_json`` form) or ``(name, ports[, description])``."""
    if isinstance(value, Block):
        return value
    if isinstance(value, Mapping):
        try:
            return Block(str(value["name"]), value.get("ports", ()), str(value.get("description", "")))
        except KeyError:
            raise ParameterError(f"block {dict(value)!r} needs a 'name'") from None
    if isinstance(value, tuple | list) and 2 <= len(value) <= 3 and isinstance(value[0], str):
        return Block(*value)
    raise ParameterTypeError(f"block {value!r} must be a Block, a dict or (name, ports[, description])")


def as_blocks(values: Any, kind: str) -> tuple[Block, ...]:
    """Blocks of one kind (inputs, states or outputs) with unique names.

    Errors name the parameter (``inputs``, ``states`` or ``outputs``) and,
    for one bad block, its position.
    """
    param = f"{kind}s"
    if values is None:
        return ()
    if isinstance(values, Block | Mapping):
        values = [values]
    if isinstance(values, str | bytes) or not isinstance(values, Iterable):
        raise ParameterTypeError(f"{param}={values!r} must be a list of Blocks, e.g. "
                                 f"[lt.Block('NAME', ['port1', 'port2'])]")
    blocks = []
    for i, v in enumerate(values):
        try:
            blocks.append(as_block(v))
        except ParameterError as exc:  # and ParameterTypeError: the same class, the position added
            raise type(exc)(f"{param}[{i}]: {exc}") from None
    names: set[str] = set()
    for b in blocks:
        if b.name in names:
            raise ParameterError(f"{param}: duplicate {kind} block name {b.name!r}")
        names.add(b.name)
    return tuple(blocks)


def blocks_json(blocks: Sequence[Block]) -> list[dict[str, Any]]:
    return [b.to_json() for b in blocks]


def blocks_from_json(items: Any) -> tuple[Block, ...]:
    return tuple(Block.from_json(b) for b in items)


def block_sizes(blocks: Sequence[Block]) -> int:
    return sum(len(b) for b in blocks)


def addresses(blocks: Sequence[Block]) -> list[str]:
    return [a for b in blocks for a in b.addresses]


def port_list(blocks: Sequence[Block]) -> list[Port]:
    return [p for b in blocks for p in b.ports]


def resolve(names: Any, blocks: Sequence[Block], kind: str, param: str | None = None) -> list[int]:
    """Indices (into the flattened port list) of ``names``: ``"BLOCK.port"`` or ``"BLOCK"``.

    ``names`` may be one string or a sequence; ``None`` means every port.
    Matching is case-insensitive; an unknown name raises
    :class:`~pyltpda.errors.ParameterError` listing the closest names.
    Order follows ``names``; duplicates are an error.  ``param`` is the
    parameter the names were given as (e.g. ``"outputs"``): the errors start
    with it.
    """
    where = f"{param}: " if param else ""
    nports = block_sizes(blocks)
    if names is None:
        return list(range(nports))
    if isinstance(names, str):
        names = [names]
    elif not isinstance(names, Iterable) or isinstance(names, bytes | Mapping):
        raise ParameterTypeError(f"{param or kind + ' names'}={names!r} must name {kind} ports: "
                                 "'BLOCK.port', a whole block 'BLOCK', or a list of them")
    index: dict[str, list[int]] = {}
    offset = 0
    for b in blocks:
        index[b.name.lower()] = list(range(offset, offset + len(b)))
        for i, p in enumerate(b.ports):
            index[f"{b.name}.{p.name}".lower()] = [offset + i]
        offset += len(b)
    out: list[int] = []
    for name in names:
        if not isinstance(name, str):
            raise ParameterTypeError(f"{where}{kind} name {name!r} must be a string 'BLOCK.port' or "
                                     "'BLOCK'")
        idx = index.get(name.strip().lower())
        if idx is None:
            candidates = [b.name for b in blocks] + addresses(blocks)
            close = difflib.get_close_matches(name, candidates, n=5, cutoff=0.3)
            if not close:
                lowered = {c.lower(): c for c in candidates}
                close = [lowered[c] for c in difflib.get_close_matches(name.lower(), list(lowered),
                                                                         n=5, cutoff=0.3)]
            hint = f"; closest: {', '.join(close)}" if close else ""
            listing = ", ".join(candidates[:40]) + (" ..." if len(candidates) > 40 else "")
            raise ParameterError(f"{where}unknown {kind} {name!r}{hint} (available: {listing or 'none'})")
        for i in idx:
            if i in out:
                raise ParameterError(f"{where}{kind} {name!r} is given twice")
            out.append(i)
    return out


def subset_blocks(blocks: Sequence[Block], keep: Sequence[int]) -> tuple[Block, ...]:
    """The blocks restricted to the flattened port indices ``keep`` (in block order)."""
    keep_set = set(keep)
    out = []
    offset = 0
    for b in blocks:
        ports = [p for i, p in enumerate(b.ports) if offset + i in keep_set]
        if ports:
            out.append(Block(b.name, ports, b.description))
        offset += len(b)
    return tuple(out)


@dataclass(frozen=True, slots=True)
class Parameter:
    """A named numeric model parameter with units and a description."""

    name: str
    value: float
    units: Any = ""
    description: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.isidentifier():
            raise ParameterError(f"parameter name {self.name!r} must be a Python identifier")
        try:
            value = float(self.value)
        except (TypeError, ValueError):
            raise ParameterError(f"parameter {self.name}={self.value!r} must be a real number") from None
        if not np.isfinite(value):
            raise ParameterError(f"parameter {self.name}={value!r} must be finite")
        object.__setattr__(self, "value", value)
        object.__setattr__(self, "units", parse_unit(self.units))
        object.__setattr__(self, "description", str(self.description))

    @property
    def quantity(self) -> u.Quantity:
        return self.value * self.units

    def with_value(self, value: Any) -> Parameter:
        return Parameter(self.name, value, self.units, self.description)

    def to_json(self) -> dict[str, Any]:
        return {"name": self.name, "value": self.value, "units": format_unit(self.units),
                "description": self.description}

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> Parameter:
        return cls(str(d["name"]), float(d["value"]), str(d.get("units", "")),
                   str(d.get("description", "")))

    def __repr__(self) -> str:
        units = format_unit(self.units)
        return f"Parameter({self.name!r}, {self.value!r}" + (f", {units!r})" if units else ")")


def as_parameters(values: Any) -> dict[str, Parameter]:
    """``{name: Parameter}`` from a dict of numbers, ``(value, units[, description])`` or dicts."""
    if values is None:
        return {}
    if isinstance(values, Mapping):
        items = list(values.items())
    else:
        items = [(p.name, p) if isinstance(p, Parameter) else (None, p) for p in values]
    out: dict[str, Parameter] = {}
    for key, v in items:
        if isinstance(v, Parameter):
            p = v
        elif isinstance(v, Mapping):
            p = Parameter(str(v.get("name", key)), v.get("value"),  # type: ignore[arg-type]
                          v.get("units", ""),
                          v.get("description", ""))
        elif isinstance(v, tuple | list):
            p = Parameter(str(key), *v)
        else:
            p = Parameter(str(key), v)
        if p.name in out:
            raise ParameterError(f"duplicate parameter name {p.name!r}")
        out[p.name] = p
    return out
