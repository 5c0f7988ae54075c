"""LISA Pathfinder models: blocks, closed loops, transfer-function form, Δg, injections.

See docs/lpf.md.  ``lt.ssm_model("LTP")`` / ``lt.ssm_model("LPF")`` build the 1-D closed
loop from the blocks registered in :mod:`pyltpda.lpf.blocks`; the controllers are
stand-ins (the flight controllers are not public).
"""

from __future__ import annotations

from pyltpda.lpf import blocks as _blocks  # noqa: F401 - registers the blocks and LTP/LPF
from pyltpda.lpf._params import NOISE_CONFIGURATIONS, PARAMETERS, TRUE_VALUES, ParameterInfo
from pyltpda.lpf.o2a import dg_asd, ifo2acc
from pyltpda.lpf.signals import INJECTION_AMPLITUDES, injection, requirement
from pyltpda.lpf.tf import TFModel, tf_bode, tf_model

__all__ = ["INJECTION_AMPLITUDES", "NOISE_CONFIGURATIONS", "TRUE_VALUES", "ParameterInfo",
           "TFModel", "dg_asd", "ifo2acc", "injection", "parameters", "requirement", "tf_bode",
           "tf_model"]


def parameters() -> dict[str, ParameterInfo]:
    """The LPF model parameters: name → ParameterInfo(name, value, units, meaning, source).

    Returns
    -------
    dict of ParameterInfo
        LTPDA's names, values and units where public; the stand-in controller
        and noise parameters are pyltpda's, and their ``source`` says so.

    Examples
    --------
    >>> import pyltpda as lt
    >>> p = lt.lpf.parameters()["EOM_TM2_STIFF_XX"]
    >>> p.value, p.units
    (2e-06, 's^-2')
    """
    return dict(PARAMETERS)
