"""Noise generation and whitening.

Generators (recorded, seeded, stationary from the first sample):
:func:`from_pzmodel` (Franklin's method for a pole-zero model),
:func:`noisegen1d` (a PSD model through a fitted minimum-phase filter),
:func:`noisegen2d` and :func:`noisegen` (cross-correlated channels).
Whiteners: :func:`build_whitener1d`, :func:`whiten1d`, :func:`whiten2d`,
:func:`firwhiten`.  Noise-shaping realisations for state-space models:
:func:`shaping_ssm`, :func:`realise`.

Convention: white noise of variance σ² at fs has the one-sided PSD 2σ²/fs.
"""

from pyltpda.noise.generate import (
    from_pzmodel,
    noisegen,
    noisegen1d,
    noisegen1d_filter,
    noisegen1d_white,
    noisegen2d,
)
from pyltpda.noise.shaping import realise, shaping_ssm
from pyltpda.noise.whiten import build_whitener1d, firwhiten, whiten1d, whiten2d

__all__ = ["realise", "shaping_ssm", "build_whitener1d", "firwhiten", "whiten1d", "whiten2d", "from_pzmodel", "noisegen", "noisegen1d", "noisegen1d_filter", "noisegen1d_white", "noisegen2d"]
