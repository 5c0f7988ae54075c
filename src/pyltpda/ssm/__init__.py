"""Block-structured state-space models.

:class:`SSM` models with named blocks of named ports, :func:`assemble` by
block names, discretisation, simulation, frequency responses and output
PSDs, and a registry of built-in models (:func:`ssm_model`,
:func:`ssm_models`, :func:`register_ssm_model`).
"""

from pyltpda.ssm import analysis as _analysis  # noqa: F401 - registers simulate/bode/psd
from pyltpda.ssm import convert as _convert  # noqa: F401 - registers from_model/to_pzmodel/to_rational
from pyltpda.ssm.blocks import Block, Parameter, Port
from pyltpda.ssm.builtin import register_ssm_model
from pyltpda.ssm.model import SSM
from pyltpda.ssm.operations import (
    append,
    assemble,
    discretize,
    minreal,
    parallel,
    select,
    series,
    set_parameters,
    ssm_model,
    ssm_models,
)

__all__ = [
    "SSM",
    "Block",
    "Parameter",
    "Port",
    "append",
    "assemble",
    "discretize",
    "minreal",
    "parallel",
    "register_ssm_model",
    "select",
    "series",
    "set_parameters",
    "ssm_model",
    "ssm_models",
]
