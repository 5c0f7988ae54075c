"""Noise models as arrays: checks, units, and the designs built from them (shared by the wrappers).

A one-channel model is a one-sided PSD (a :class:`FrequencySeries` in
units²/Hz) or a transfer-function model whose |·|² is the PSD.  A
multi-channel model is a matrix of such entries (cross terms: complex
FrequencySeries in pyltpda's cpsd convention, ⟨conj(X_i) X_j⟩).
"""

from __future__ import annotations

import functools
import hashlib
from collections.abc import Sequence
from typing import Any

import astropy.units as u
import numpy as np

from pyltpda._threads import one_blas_thread
from pyltpda.errors import ParameterError, ParameterTypeError
from pyltpda.models.base import TransferModel, TransferObject
from pyltpda.noise import _design, _factor
from pyltpda.noise._system import NoiseSystem
from pyltpda.objects.frequencyseries import FrequencySeries
from pyltpda.units import DIMENSIONLESS, format_unit
from pyltpda.validation import as_float, check_size

__all__ = ["Spectrum", "check_fs", "check_length", "design", "spectrum", "spectrum_matrix"]

#: Lowest PSD kept, relative to the largest (zeros of a PSD are floored there to take logarithms).
PSD_FLOOR = 1e-24


def _integer_powers(unit: u.UnitBase) -> bool:
    return all(float(p).is_integer() for p in getattr(unit, "powers", [1]))


def series_unit(unit: u.UnitBase, *, psd: bool) -> u.UnitBase:
    """Units of a series whose PSD (``psd=True``) or ASD-like model has ``unit``.

    A PSD in U²/Hz gives U.  A transfer function in U gives a series in U (its
    |·|² is read as U²/Hz), one in U Hz^-1/2 also gives U.
    """
    if unit == DIMENSIONLESS:
        return DIMENSIONLESS
    cand = (unit * u.Hz) ** 0.5 if psd else unit * u.Hz**0.5
    for c in (cand, cand.decompose()):
        if _integer_powers(c):
            return DIMENSIONLESS if c.physical_type == "dimensionless" and c.scale == 1 else c
    return unit if not psd else cand


class Spectrum:
    """One entry of a spectral model, evaluable at any frequency (Hz)."""

    def __init__(self, kind: str, where: str, *, f: np.ndarray | None = None, y: np.ndarray | None = None,
                 model: TransferObject | None = None, unit: u.UnitBase = DIMENSIONLESS) -> None:
        self.kind, self.where, self.f, self.y, self.model, self.unit = kind, where, f, y, model, unit

    @property
    def f_range(self) -> tuple[float, float]:
        """Lowest and highest frequency the model is given at (0, inf for a transfer function)."""
        if self.f is None:
            return 0.0, np.inf
        return float(self.f[0]), float(self.f[-1])

    def f_step_top(self) -> float:
        return float(self.f[-1] - self.f[-2]) if self.f is not None and self.f.size > 1 else 0.0

    def f_low(self, fs: float) -> float:
        """The finest frequency scale of the model (lowest positive frequency or root)."""
        if self.f is not None:
            assert self.y is not None
            pos = (self.f > 0) & (self.f <= fs / 2)
            fp, yp = self.f[pos], self.y[pos]
            if fp.size < 2:
                return fs / 1e3
            if self.kind != "auto":
                return float(fp[0])
            # the first frequency where the PSD's log-log slope exceeds 1/2: below, it is flat
            ly = np.log(np.maximum(yp, yp.max() * PSD_FLOOR))
            slope = np.abs(np.diff(ly) / np.diff(np.log(fp)))
            steep = np.flatnonzero(slope > 0.5)
            return float(fp[steep[0]]) if steep.size else fs / 1e3
        zpk = getattr(self.model, "zpk", None)
        roots = np.concatenate(zpk()[:2]) if zpk is not None else np.zeros(0)
        roots = np.abs(roots[np.abs(roots) > 0]) / (2 * np.pi)
        return float(min(roots.min(), fs / 1e3)) if roots.size else fs / 1e3

    def key(self) -> bytes:
        h = hashlib.sha256(self.kind.encode())
        if self.f is not None:
            assert self.y is not None
            h.update(np.ascontiguousarray(self.f).tobytes())
            h.update(np.ascontiguousarray(self.y).tobytes())
        else:
            z, p, k = self.model.zpk()  # type: ignore[union-attr]
            h.update(type(self.model).__name__.encode())
            h.update(np.ascontiguousarray(z).tobytes() + np.ascontiguousarray(p).tobytes())
            h.update(np.float64(k).tobytes())
        h.update(format_unit(self.unit).encode())
        return h.digest()

    def values(self, f: np.ndarray) -> np.ndarray:
        """The PSD (auto terms: real) or CSD (cross terms: complex) at frequencies f."""
        if self.f is None:
            h = self.model._response(f)  # type: ignore[union-attr]
            return np.abs(h) ** 2 if self.kind == "auto" else h
        fp, yp = self.f, self.y
        assert yp is not None
        if self.kind == "auto":
            pos = fp > 0
            lf = np.log(np.maximum(yp[pos], yp.max() * PSD_FLOOR if yp.max() > 0 else 1e-300))
            out = np.empty(f.shape)
            fpos = f > 0
            out[fpos] = np.exp(np.interp(np.log(f[fpos]), np.log(fp[pos]), lf))
            out[~fpos] = yp[0] if fp[0] == 0 else np.exp(lf[0])
            return out
        raise AssertionError("cross terms are interpolated as coherency")  # pragma: no cover


def _psd_series(obj: FrequencySeries, where: str, kind: str) -> Spectrum:
    f = np.asarray(obj.f, dtype=float)
    y = np.asarray(obj.y)
    if f.size < 2:
        raise ParameterError(f"{where} has {f.size} frequencies; a PSD model needs at least 2")
    bad = ~np.isfinite(y)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ParameterError(f"{where} is not finite at f={f[i]:.6g} Hz (value {y[i]!r})")
    if kind == "auto":
        if np.iscomplexobj(y):
            if np.any(y.imag != 0):
                raise ParameterError(f"{where} is complex; a PSD must be real and non-negative")
            y = y.real
        if np.any(y < 0):
            i = int(np.flatnonzero(y < 0)[0])
            raise ParameterError(f"{where} is negative at f={f[i]:.6g} Hz (value {y[i]:.6g}); a PSD must "
                                 "be non-negative")
        if not np.any(y > 0):
            raise ParameterError(f"{where} is zero everywhere")
        y = y.astype(float)
    else:
        y = y.astype(complex)
    return Spectrum(kind, where, f=f, y=y, unit=obj.yunits)


def spectrum(model: Any, where: str = "model", kind: str = "auto") -> Spectrum:
    """Check and wrap one PSD model (FrequencySeries or transfer function)."""
    if isinstance(model, FrequencySeries):
        return _psd_series(model, where, kind)
    if isinstance(model, TransferModel):
        return Spectrum(kind, where, model=model, unit=model.units)
    raise ParameterTypeError(f"{where} is a {type(model).__name__}; give a one-sided PSD as a "
                             "FrequencySeries or a transfer-function model (PZModel, Rational, ParFrac) "
                             "whose |·|² is the PSD")


def spectrum_matrix(entries: Sequence[Sequence[Any]], where: str = "csd",
                    labels: dict[tuple[int, int], str] | None = None) -> list[list[Spectrum | None]]:
    """Check an N×N matrix of models: autos on the diagonal, cross terms above (below: None or conj).

    ``labels`` names entries in messages (default ``where[i][j]``)."""
    try:
        n = len(entries)
        rows = [list(r) for r in entries]
    except TypeError:
        raise ParameterTypeError(f"{where} must be an N×N nested list of spectra") from None
    if n < 1 or any(len(r) != n for r in rows):
        raise ParameterError(f"{where} must be a square N×N nested list, got rows of lengths "
                             f"{[len(r) for r in rows]}")
    out: list[list[Spectrum | None]] = [[None] * n for _ in range(n)]
    for i in range(n):
        for j in range(n):
            e = rows[i][j]
            w = (labels or {}).get((i, j), f"{where}[{i}][{j}]")
            if i == j:
                out[i][j] = spectrum(e, w, "auto")
            elif i < j:
                if e is None:
                    out[i][j] = None
                elif isinstance(e, FrequencySeries):
                    out[i][j] = _psd_series(e, w, "cross")
                else:
                    raise ParameterTypeError(f"{w} is a {type(e).__name__}; a cross-spectrum must be a "
                                             "FrequencySeries (complex, units²/Hz)")
    return out


def check_fs(fs: Any, opname: str, where: str = "fs") -> float:
    """A positive finite sampling frequency in Hz (a Quantity is converted)."""
    return as_float(fs, where, minimum=0, low="exclusive", unit=u.Hz, opname=opname)


def check_length(fs: float, nsecs: Any, opname: str, nchannels: int = 1) -> int:
    """The number of samples of ``nsecs`` at ``fs`` (whole, positive, within the size limit)."""
    t = as_float(nsecs, "nsecs", minimum=0, low="exclusive", unit=u.s, opname=opname)
    n = fs * t
    if abs(n - round(n)) > 1e-9 * max(n, 1.0):
        raise ParameterError(f"{opname}: nsecs={nsecs!r} × fs={fs!r} Hz = {n!r} is not a whole number of samples")
    what = f"nsecs={nsecs!r} × fs={fs!r} Hz" + (f" × {nchannels} channels" if nchannels > 1 else "")
    check_size(round(n) * nchannels, what, opname=opname)
    return round(n)


def check_coverage(spec: Spectrum, fs: float, nsecs: float | None, extrapolate: bool) -> None:
    """The model must reach fs/2 (and 1/nsecs when given) unless ``extrapolate``."""
    if extrapolate or spec.f is None:
        return
    lo, hi = spec.f_range
    if hi + spec.f_step_top() < fs / 2 * (1 - 1e-9):
        raise ParameterError(f"{spec.where} covers {lo:.6g}…{hi:.6g} Hz but fs/2={fs / 2:.6g} Hz: give the "
                             "PSD up to fs/2, or extrapolate=True to hold its last value")
    if nsecs is not None and lo > 1.0 / nsecs * (1 + 1e-9):
        raise ParameterError(f"{spec.where} starts at {lo:.6g} Hz, above the series' lowest frequency "
                             f"1/nsecs={1 / nsecs:.6g} Hz: give the PSD down to 1/nsecs (or 0), or "
                             "extrapolate=True to hold its first value")


def _matrix_on(specs: list[list[Spectrum | None]], f: np.ndarray) -> np.ndarray:
    """The spectral matrix (nf, N, N) in the convention M_ij = ⟨X_i conj(X_j)⟩ (one-sided PSD units)."""
    n = len(specs)
    M = np.zeros((f.size, n, n), dtype=complex)
    autos = []
    for i in range(n):
        a = specs[i][i].values(f)  # type: ignore[union-attr]
        autos.append(a)
        M[:, i, i] = a
    for i in range(n):
        for j in range(i + 1, n):
            s = specs[i][j]
            if s is None:
                continue
            # interpolate the coherency (linear in log f), then scale by the autos on the grid
            fp, sy = s.f, s.y
            assert fp is not None and sy is not None
            si = specs[i][i].values(fp)  # type: ignore[union-attr]
            sj = specs[j][j].values(fp)  # type: ignore[union-attr]
            gam = sy / np.sqrt(np.maximum(si * sj, 1e-300))
            lfp = np.log(np.maximum(fp, fp[fp > 0].min() if np.any(fp > 0) else 1e-300))
            lf = np.log(np.maximum(f, 1e-300))
            g = np.interp(lf, lfp, gam.real) + 1j * np.interp(lf, lfp, gam.imag)
            cs = g * np.sqrt(autos[i] * autos[j])  # pyltpda's cpsd(i, j) = <conj(X_i) X_j>
            M[:, i, j] = np.conj(cs)
            M[:, j, i] = cs
    return M


def check_psd_matrix(specs: list[list[Spectrum | None]], where: str) -> None:
    """Every model frequency must give a positive semi-definite matrix (names the first that does not)."""
    n = len(specs)
    grids = [s.f for row in specs for s in row if s is not None and s.f is not None]
    if n == 1 or not grids:
        return
    f = np.unique(np.concatenate(grids))
    M = _matrix_on(specs, f)
    w = np.linalg.eigvalsh(M)
    scale = np.max(np.abs(w), axis=1)
    bad = w[:, 0] < -1e-10 * scale
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ParameterError(f"{where} is not positive semi-definite at f={f[i]:.6g} Hz (smallest eigenvalue "
                             f"{w[i, 0]:.6g}; coherence above 1)")


@functools.lru_cache(maxsize=16)
@one_blas_thread  # small dense least-squares problems: faster (no contention) and reproducible
def _design_cached(key: bytes, specs_ref: Any, fs: float, f_low: float, min_order: int, max_order: int,
                   fittol: float, n_iter: int, max_nfft: int) -> dict[str, Any]:
    return _design_impl(specs_ref.specs, fs, f_low, min_order, max_order, fittol, n_iter, max_nfft)


class _Ref:
    """Carries the specs into the cache without making them part of its key."""

    def __init__(self, specs: Any, key: bytes) -> None:
        self.specs, self._key = specs, key

    def __hash__(self) -> int:
        return hash(self._key)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, _Ref) and other._key == self._key


def design(specs: list[list[Spectrum | None]], fs: float, *, f_low: float, min_order: int = 1,
           max_order: int = 30, fittol: float = 1e-4, n_iter: int = 30) -> dict[str, Any]:
    """The noise-shaping design of a spectral model at fs (cached on the model's content)."""
    h = hashlib.sha256()
    for row in specs:
        for s in row:
            h.update(s.key() if s is not None else b"-")
    key = h.digest()
    max_nfft = _factor.MAX_NFFT if len(specs) == 1 else _factor.MAX_NFFT // 16
    return _design_cached(key, _Ref(specs, key), float(fs), float(f_low), int(min_order), int(max_order),
                          float(fittol), int(n_iter), max_nfft)


def _design_impl(specs: list[list[Spectrum | None]], fs: float, f_low: float, min_order: int, max_order: int,
                 fittol: float, n_iter: int, max_nfft: int) -> dict[str, Any]:
    n = len(specs)
    nfft = _factor.grid_size(fs, f_low, oversample=4.0, max_nfft=max_nfft)
    f = np.arange(nfft // 2 + 1) * (fs / nfft)
    M = _matrix_on(specs, f) * (fs / 2)
    # a real process has a real spectral matrix at DC and at Nyquist
    M[0] = M[0].real
    M[-1] = M[-1].real
    for i in range(n):
        d = M[:, i, i].real
        if not np.all(np.isfinite(d)):
            k = int(np.flatnonzero(~np.isfinite(d))[0])
            raise ParameterError(f"{specs[i][i].where} is infinite at f={f[k]:.6g} Hz (a pole at the origin?): "  # type: ignore[union-attr]
                                 "the process would not be stationary")
        M[:, i, i] = np.maximum(d, d.max() * PSD_FLOOR)
    idx = _design.fit_indices(f.size)
    if n == 1:
        psi = _factor.minphase(np.sqrt(M[:, 0, 0].real))[:, None, None]
        iterations, ferr = 0, 0.0
    else:
        psi, iterations, ferr = _factor.wilson(M)
    fi = f[idx]
    rows = np.sqrt(M[idx][:, range(n), range(n)].real)  # (nf, n)
    cols = []
    for j in range(n):
        H = psi[idx, :, j]
        W = 1.0 / rows
        cols.append(_design.fit_columns(fi, H, W, fs, min_order=min_order, max_order=max_order, fittol=fittol,
                                        msevartol=1e-3, n_iter=n_iter))
    reflected = 0
    if n == 1:
        c = cols[0]
        res, d0, reflected = _design.min_phase_zeros(c["poles"], c["residues"][0], float(c["direct"][0]), fi,
                                                     psi[idx, 0, 0], fs)
        if d0 < 0:
            res, d0 = -res, -d0
        c["residues"], c["direct"] = res[None, :], np.array([d0])
    system = _design.modal_system(cols)
    Hf = system.response(fi, fs)
    Mf = Hf @ np.conj(np.swapaxes(Hf, 1, 2))
    Mt = M[idx]
    norm = rows[:, :, None] * rows[:, None, :]
    rel = np.abs(Mf - Mt) / norm
    return {"system": system, "columns": cols, "nfft": nfft, "f_fit": fi, "factor_iterations": iterations,
            "factor_error": ferr, "max_error": float(rel.max()), "rms_error": float(np.sqrt(np.mean(rel**2))),
            "reflected_zeros": reflected, "orders": [int(c["order"]) for c in cols],
            "relerr": [float(c["relerr"]) for c in cols]}


def as_system(d: dict[str, Any]) -> NoiseSystem:
    return d["system"]
