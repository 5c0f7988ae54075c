"""Noise-shaping realisations: a PSD model as a state-space system driven by white noise.

* :func:`realise` (pure, unrecorded) — the matrices, for code that builds
  models (e.g. LPF noise blocks);
* :func:`shaping_ssm` (recorded) — the same as an :class:`~pyltpda.SSM`
  block to assemble with other models;
* :func:`coloured_inputs` — the hook :meth:`SSM.simulate` uses for coloured
  ``noise_psd`` entries.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pyltpda.errors import ParameterError, ParameterTypeError
from pyltpda.history.registry import operation
from pyltpda.models.base import TransferModel, TransferObject
from pyltpda.noise import _franklin, _models
from pyltpda.noise.generate import _check_order_args, _franklin_zpk
from pyltpda.objects.frequencyseries import FrequencySeries
from pyltpda.units import DIMENSIONLESS, format_unit
from pyltpda.validation import as_bool

__all__ = ["coloured_inputs", "is_coloured", "realise", "shaping_ssm"]


def realise(model: Any, *, fs: float | None = None, min_order: int = 1, max_order: int = 30,
            fittol: float = 1e-4, extrapolate: bool = False) -> dict[str, Any]:
    """State-space matrices whose output, driven by white noise, has the model's one-sided PSD.

    * ``fs`` given (discrete, timestep 1/fs): ``s[k+1] = A s[k] + B w[k]``,
      ``y[k] = C s[k] + D w[k]`` with w unit-variance white noise (one-sided
      PSD 2/fs): the minimum-phase filter of :func:`~pyltpda.noisegen1d_filter`
      in real modal form (1×1 and 2×2 blocks).  ``P`` is the stationary state
      covariance (start a simulation from N(0, P) to avoid the transient),
      ``max_error`` the PSD fit error.
    * ``fs=None`` (continuous; a PZModel/Rational/ParFrac with more poles than
      zeros): ``ṡ = A s + B w``, ``y = C s`` with w white noise of one-sided
      PSD 1 (per Hz): a cascade of real sections; ``P`` solves
      A P + P Aᵀ + ½BBᵀ = 0.

    Returns a dict ``A, B, C, D, P, timestep, units`` (the output's units;
    the input is dimensionless) and, when discrete, ``max_error``.

    Parameters
    ----------
    model : FrequencySeries or transfer-function model
        One-sided PSD, or a model whose |·|² is the PSD.
    fs : float, optional
        Sampling frequency of a discrete realisation.
    min_order, max_order, fittol, extrapolate
        Fit controls of the discrete realisation (see :func:`~pyltpda.noisegen1d_filter`).

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> r = lt.noise.realise(lt.PZModel(gain=1e-3, poles=[0.1], ounits="m"), fs=10.0)
    >>> r["A"].shape == r["P"].shape, r["units"]
    (True, Unit("m"))
    """
    spec = _models.spectrum(model, "model")
    if fs is None:
        if spec.f is not None:
            raise ParameterError("a continuous realisation (fs=None) needs a transfer-function model; "
                                 "give fs for a FrequencySeries PSD")
        z, p, k = _franklin_zpk(model, "realise")
        A, B, C = _franklin.continuous_realisation(z, p, k)
        import scipy.linalg as sla

        P = sla.solve_continuous_lyapunov(A, -0.5 * (B @ B.T))
        return {"A": A, "B": B, "C": C, "D": np.zeros((1, 1)), "P": (P + P.T) / 2, "timestep": 0.0,
                "units": _models.series_unit(spec.unit, psd=False)}
    fs_v = _models.check_fs(fs, "realise")
    lo, hi, tol = _check_order_args(min_order, max_order, fittol, "realise")
    _models.check_coverage(spec, fs_v, None, as_bool(extrapolate, "extrapolate", opname="realise"))
    d = _models.design([[spec]], fs_v, f_low=spec.f_low(fs_v), min_order=lo, max_order=hi, fittol=tol)
    s = d["system"]
    return {"A": s.A.copy(), "B": s.B.copy(), "C": s.C.copy(), "D": s.D.copy(), "P": s.P.copy(),
            "timestep": 1.0 / fs_v, "units": _models.series_unit(spec.unit, psd=spec.f is not None),
            "max_error": d["max_error"]}


@operation("shaping_ssm", category="noise", script="function:lt.noise.shaping_ssm")
def shaping_ssm(model: Any, *, fs: float | None = None, block: str = "NOISE_SHAPING", min_order: int = 1,
                max_order: int = 30, fittol: float = 1e-4, extrapolate: bool = False) -> Any:
    """A noise-shaping state-space block: white noise in, noise with the model's PSD out.

    The matrices are :func:`realise`'s.  Ports: input ``<block>_IN.white``
    (dimensionless), states ``<block>.s0 …``, output ``<block>_OUT.noise`` (in
    the series' units).  Discrete (``fs`` given): simulate with
    ``noise={"<block>_IN.white": 1.0}`` (unit variance per sample).
    Continuous: its ``psd(noise_psd={"<block>_IN.white": 1.0})`` is the
    model's PSD.

    Parameters
    ----------
    model : FrequencySeries or transfer-function model
        One-sided PSD, or a model whose |·|² is the PSD.
    fs : float, optional
        Sampling frequency (discrete block); None: continuous.
    block : str
        Base name of the blocks.
    min_order, max_order, fittol, extrapolate
        Fit controls of a discrete block.

    Returns
    -------
    SSM

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> m = lt.PZModel(gain=1e-3, poles=[0.1], ounits="m")
    >>> blk = lt.noise.shaping_ssm(m, fs=10.0)
    >>> s = blk.psd(noise={"NOISE_SHAPING_IN.white": 1.0}, f=[0.05])
    >>> bool(np.isclose(s["NOISE_SHAPING_OUT.noise"].y[0], abs(m.resp([0.05]).y[0]) ** 2, rtol=1e-3))
    True
    """
    from pyltpda.ssm import _core
    from pyltpda.ssm.blocks import Block
    from pyltpda.ssm.model import SSM

    if not isinstance(block, str) or not block:
        raise ParameterError(f"block={block!r} must be a non-empty name")
    r = realise(model, fs=fs, min_order=min_order, max_order=max_order, fittol=fittol, extrapolate=extrapolate)
    n = r["A"].shape[0]
    units = format_unit(r["units"])
    ins = (Block(f"{block}_IN", [("white", "", "white noise driving the shaping filter")]),)
    sts = (Block(block, [(f"s{i}", "", "shaping-filter state") for i in range(n)]),)
    outs = (Block(f"{block}_OUT", [("noise", units, "shaped noise")]),)
    core = _core.make_core(r["A"], r["B"], r["C"], r["D"], timestep=r["timestep"], inputs=ins, states=sts,
                           outputs=outs, params={})
    return SSM._from_core(core, name=block)


def is_coloured(value: Any) -> bool:
    """True for a noise_psd entry that is a spectrum (not a white level)."""
    return isinstance(value, FrequencySeries | TransferObject)


def coloured_inputs(models: dict[str, Any], units: dict[str, Any], fs: float, n: int,
                    seed: int) -> dict[str, np.ndarray]:
    """Series of length n with the given one-sided PSDs, one per key, in the given units.

    Each key gets its own stream, derived from ``seed`` and its position.
    """
    out = {}
    for i, (key, model) in enumerate(models.items()):
        if not isinstance(model, FrequencySeries | TransferModel):
            raise ParameterTypeError(f"noise_psd[{key!r}] is a {type(model).__name__}; give a level, a "
                                     "FrequencySeries PSD or a transfer-function model")
        spec = _models.spectrum(model, f"noise_psd[{key!r}]")
        _models.check_coverage(spec, fs, n / fs, False)
        d = _models.design([[spec]], fs, f_low=spec.f_low(fs))
        sub = int(np.random.SeedSequence(int(seed), spawn_key=(2, i)).generate_state(1, np.uint64)[0] >> 1)
        y, _ = d["system"].generate(sub, n)
        unit = _models.series_unit(spec.unit, psd=spec.f is not None)
        want = units[key]
        scale = 1.0
        if unit != DIMENSIONLESS and unit != want:
            try:
                scale = unit.to(want)
            except Exception:
                from pyltpda.errors import UnitsError

                raise UnitsError(f"noise_psd[{key!r}] gives a series in [{format_unit(unit)}] but the port needs "
                                 f"[{format_unit(want)}]") from None
        out[key] = y[:, 0] * scale
    return out
