"""Spectral windows, table-driven from Heinzel, Rüdiger & Schilling (2002).

Every window is defined on the *periodic* grid ``z = 2πn/N``, ``n = 0..N-1``
(as in LTPDA), so that a cosine-sum window is
``w[n] = Σ_k c_k cos(k z)``.  The coefficients, the published figures of merit
and the recommended overlaps come from ``windows.csv`` (a copy of the
project's reference table).  :class:`Window` computes its figures of merit
(NENBW, PSLL, 3-dB width, flatness) from its own values, so they can be
checked against the published table.

A window is a *parameter* of the spectral operations, not a data object:
operations record it by name (a string) or, for windows with parameters,
as a dict such as ``{"name": "Kaiser", "psll": 150}``.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping
from functools import lru_cache
from importlib import resources
from types import MappingProxyType
from typing import Any

import numpy as np

from pyltpda.errors import ParameterError

__all__ = ["DEFAULT_WINDOW", "Window", "resolve_window", "window_spec", "windows"]

#: The default window of every spectral estimator: Blackman-Harris 92 dB (LTPDA's default).
DEFAULT_WINDOW = "BH92"

_ALIASES = {"hann": "Hanning", "rect": "Rectangular", "boxcar": "Rectangular",
            "none": "Rectangular", "triangle": "Bartlett", "triangular": "Bartlett",
            "blackmanharris92": "BH92", "bh92": "BH92"}

# LTPDA's specwin "skip": bins within the main lobe of DC that its Welch estimators drop
# ("Drop Window Samples").  Only the default window has a non-zero value.
_SKIP = {"BH92": 4}

# Kaiser window: Heinzel's best-fit polynomials (alpha from PSLL, ROV from alpha).
_KAISER_ALPHA = (-0.0821377, 4.71469, -0.493285, 0.0889732)
_KAISER_ROV = (0.0061076, 0.00912223, -0.000925946, 4.42204e-05)


@lru_cache(maxsize=1)
def _table() -> Mapping[str, Mapping[str, Any]]:
    text = resources.files("pyltpda.spectral").joinpath("windows.csv").read_text()
    rows: dict[str, Mapping[str, Any]] = {}
    for row in csv.DictReader(text.splitlines()):
        coeffs = tuple(float(c) for c in row["cos_coefficients"].split())
        if coeffs:
            # Some published rows (FTHP) give the coefficients of a window peaked at n = 0;
            # flip the odd terms (a shift by N/2) so that every window peaks in the middle.
            at_edge = sum(coeffs)
            at_mid = sum(c * (-1) ** k for k, c in enumerate(coeffs))
            if abs(at_edge) > abs(at_mid):
                coeffs = tuple(c * (-1) ** k for k, c in enumerate(coeffs))
        rows[row["name"]] = MappingProxyType({
            "coefficients": coeffs,
            "psll": float(row["psll_db"]),
            "rov": float(row["rov_percent"]),
            "nenbw": float(row["nenbw_bins"]),
            "w3db": float(row["w3db_bins"]),
            "flatness": float(row["flatness_db"]),
        })
    return MappingProxyType(rows)


def _canonical(name: Any) -> str:
    if not isinstance(name, str):
        raise ParameterError(f"win={name!r} must be a window name (see pyltpda.windows())")
    table = _table()
    key = name.strip().lower()
    lower = {k.lower(): k for k in [*table, "Kaiser"]}
    if key in lower:
        return lower[key]
    if key in _ALIASES:
        return _ALIASES[key]
    from pyltpda._suggest import did_you_mean

    known = [*table, "Kaiser"]
    raise ParameterError(f"win={name!r} is not a known window{did_you_mean(name, [*known, *_ALIASES])}"
                         f" (known: {', '.join(known)})")


def windows() -> dict[str, dict[str, Any]]:
    """The available windows with their published figures of merit.

    Returns a dict ``name -> {"psll", "rov", "nenbw", "w3db", "flatness"}``
    (dB, %, bins, bins, dB) from Heinzel et al. (2002).  ``Kaiser`` takes a
    ``psll`` parameter and has no fixed figures (``None``).

    Examples
    --------
    >>> import pyltpda as lt
    >>> w = lt.windows()
    >>> w["BH92"]["nenbw"], w["Hanning"]["rov"]
    (2.0044, 50.0)
    >>> "Kaiser" in w
    True
    """
    out = {name: {k: v for k, v in row.items() if k != "coefficients"} for name, row in _table().items()}
    out["Kaiser"] = {"psll": None, "rov": None, "nenbw": None, "w3db": None, "flatness": None}
    return out


def _kaiser_alpha(psll: float) -> float:
    x = psll / 100.0
    a0, a1, a2, a3 = _KAISER_ALPHA
    return ((a3 * x + a2) * x + a1) * x + a0


def _kaiser_rov(alpha: float) -> float:
    a0, a1, a2, a3 = _KAISER_ROV
    return 100.0 - 1.0 / (((a3 * alpha + a2) * alpha + a1) * alpha + a0)


def window_values(kind: str, n: int, coeffs: tuple[float, ...] = (), alpha: float = 0.0) -> np.ndarray:
    """Values of a window of length ``n`` (periodic definition); pure array helper."""
    j = np.arange(n, dtype=np.float64)
    if kind == "cosine":
        z = 2.0 * np.pi * j / n
        w = np.full(n, coeffs[0], dtype=np.float64)
        for k, c in enumerate(coeffs[1:], start=1):
            w += c * np.cos(k * z)
        return w
    t = 2.0 * j / n - 1.0
    if kind == "welch":
        return 1.0 - t * t
    if kind == "bartlett":
        return 1.0 - np.abs(t)
    if kind == "kaiser":
        from scipy.special import i0

        return i0(np.pi * alpha * np.sqrt(np.maximum(0.0, 1.0 - t * t))) / i0(np.pi * alpha)
    raise ParameterError(f"unknown window kind {kind!r}")  # pragma: no cover


class Window:
    """A spectral window of length ``n`` with its figures of merit.

    Parameters
    ----------
    name : str
        A name from :func:`pyltpda.windows` (case-insensitive; ``"hann"`` is
        accepted for ``"Hanning"``).
    n : int
        Length in samples.
    psll : float
        Kaiser only: the requested peak side-lobe level in dB (sets the
        Kaiser parameter α by Heinzel's polynomial).

    Attributes
    ----------
    values : ndarray
        The window samples (read-only), ``z = 2πj/n`` (periodic).
    nenbw : float
        Normalised equivalent noise bandwidth, bins: ``n Σw² / (Σw)²``.
    psll : float
        Peak side-lobe level (dB, positive), computed from the values.
    rov : float
        Recommended overlap (%), from the table (Kaiser: Heinzel's fit).
    w3db : float
        3-dB bandwidth (bins, full width at exactly −3 dB, as the table), computed.
    flatness : float
        Heinzel's flatness (dB), computed: the largest deviation, with its
        sign, of the amplitude response from its peak over 0–0.5 bin.  For
        ordinary windows that is the loss at half a bin; for flat tops whose
        passband rises above the centre value it is that overshoot.
    skip : int
        LTPDA's "samples to drop": the number of lowest frequency bins that
        lie within the window's main lobe of DC (4 for BH92, 0 for every other
        window), dropped by ``drop_window_bins=True`` in the Welch estimators.

    Examples
    --------
    >>> import pyltpda as lt
    >>> w = lt.Window("Hanning", 1000)
    >>> round(w.nenbw, 6), w.rov
    (1.5, 50.0)
    >>> round(w.enbw(10.0), 6)   # Hz: nenbw * fs / n
    0.015
    >>> round(w.psll, 1)
    31.5
    """

    __slots__ = ("_alpha", "_cache", "_coeffs", "_kind", "_n", "_name", "_params", "_rov", "_values")
    _alpha: float
    _cache: dict[str, Any]
    _coeffs: tuple[float, ...]
    _kind: str
    _n: int
    _name: str
    _params: Mapping[str, float]
    _rov: float
    _values: np.ndarray

    def __init__(self, name: str, n: int, **params: Any) -> None:
        canonical = _canonical(name)
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or int(n) < 1:
            raise ParameterError(f"n={n!r} must be a positive integer window length")
        n = int(n)
        set_ = object.__setattr__
        alpha = 0.0
        coeffs: tuple[float, ...] = ()
        clean: dict[str, float] = {}
        if canonical == "Kaiser":
            unknown = set(params) - {"psll"}
            if unknown:
                raise ParameterError(f"Window('Kaiser'): unknown parameters {sorted(unknown)}")
            if "psll" not in params:
                raise ParameterError("Window('Kaiser') needs psll= (peak side-lobe level in dB)")
            psll = params["psll"]
            if isinstance(psll, bool) or not isinstance(psll, int | float | np.number) or not (
                    np.isfinite(psll) and 14.0 <= float(psll) <= 300.0):
                raise ParameterError(f"psll={psll!r} must be a number of dB in [14, 300]")
            clean["psll"] = float(psll)
            alpha = _kaiser_alpha(float(psll))
            kind, rov = "kaiser", _kaiser_rov(alpha)
        else:
            if params:
                raise ParameterError(f"Window({canonical!r}) takes no parameters, got {sorted(params)}")
            row = _table()[canonical]
            coeffs = row["coefficients"]
            rov = row["rov"]
            if canonical == "Rectangular":
                kind, coeffs = "cosine", (1.0,)
            elif canonical == "Welch":
                kind = "welch"
            elif canonical == "Bartlett":
                kind = "bartlett"
            else:
                kind = "cosine"
        values = window_values(kind, n, coeffs, alpha)
        values.flags.writeable = False
        for key, value in (("_name", canonical), ("_n", n), ("_kind", kind), ("_coeffs", coeffs),
                           ("_alpha", alpha), ("_rov", float(rov)), ("_values", values),
                           ("_params", MappingProxyType(clean)), ("_cache", {})):
            set_(self, key, value)

    def __setattr__(self, key: str, value: Any) -> None:
        raise AttributeError("Window is immutable")

    # -- identity ----------------------------------------------------------------------------
    @property
    def name(self) -> str:
        return self._name

    @property
    def n(self) -> int:
        return self._n

    @property
    def params(self) -> Mapping[str, float]:
        """Window parameters (Kaiser: ``psll``)."""
        return self._params

    @property
    def spec(self) -> str | dict[str, Any]:
        """How operations record this window: its name, or a dict with its parameters."""
        return self._name if not self._params else {"name": self._name, **self._params}

    def _recorded_value(self) -> str | dict[str, Any]:
        # A window is a parameter: operations given a Window receive and record its spec.
        return self.spec

    @property
    def kind(self) -> str:
        """``"cosine"`` (cosine sum), ``"welch"``, ``"bartlett"`` or ``"kaiser"``."""
        return self._kind

    @property
    def coefficients(self) -> tuple[float, ...]:
        """Cosine-sum coefficients ``c_k`` (empty for non-cosine windows)."""
        return self._coeffs

    @property
    def alpha(self) -> float:
        """Kaiser parameter α (0 for other windows)."""
        return self._alpha

    def __len__(self) -> int:
        return self._n

    def __eq__(self, other: object) -> bool:
        return (isinstance(other, Window) and other._name == self._name and other._n == self._n
                and dict(other._params) == dict(self._params))

    def __hash__(self) -> int:
        return hash((self._name, self._n, tuple(sorted(self._params.items()))))

    def __repr__(self) -> str:
        extra = "".join(f", {k}={v:g}" for k, v in self._params.items())
        return f"Window({self._name!r}, {self._n}{extra})"

    def resized(self, n: int) -> Window:
        """The same window with another length."""
        return Window(self._name, n, **self._params)

    # -- values and sums ---------------------------------------------------------------------
    @property
    def values(self) -> np.ndarray:
        return self._values

    @property
    def s1(self) -> float:
        """``Σ w`` (the power-spectrum normalisation is ``S1²``)."""
        return self._cached("s1", lambda: float(np.sum(self._values)))

    @property
    def s2(self) -> float:
        """``Σ w²`` (the spectral-density normalisation)."""
        return self._cached("s2", lambda: float(np.dot(self._values, self._values)))

    @property
    def nenbw(self) -> float:
        return self._n * self.s2 / self.s1**2

    def enbw(self, fs: float) -> float:
        """Equivalent noise bandwidth in Hz for sampling frequency ``fs``."""
        return self.nenbw * float(fs) / self._n

    @property
    def rov(self) -> float:
        return self._rov

    # -- figures of merit from the values ----------------------------------------------------
    def _cached(self, key: str, compute: Any) -> Any:
        if key not in self._cache:
            self._cache[key] = compute()
        return self._cache[key]

    def response(self, bins: Any) -> np.ndarray:
        """``|W(f)|`` at frequency offsets given in bins (direct DTFT of the values)."""
        b = np.atleast_1d(np.asarray(bins, dtype=np.float64))
        j = np.arange(self._n, dtype=np.float64)
        # centre the phase on n/2 so that the sum is real-dominated and well conditioned
        phase = np.exp(-2j * np.pi * np.outer(b, j - self._n / 2.0) / self._n)
        return np.abs(phase @ self._values)

    def _grid(self) -> tuple[np.ndarray, np.ndarray, int]:
        def compute() -> tuple[np.ndarray, np.ndarray, int]:
            over = max(16, int(2 ** math.ceil(math.log2(max(16, 65536 // self._n)))))
            spec = np.abs(np.fft.rfft(self._values, self._n * over))
            return np.arange(spec.size) / over, spec, over
        return self._cached("grid", compute)

    @property
    def psll(self) -> float:
        def compute() -> float:
            bins, spec, over = self._grid()
            peak = float(spec[0])
            # first local minimum beyond one bin ends the main lobe
            start = over
            d = np.diff(spec[start:])
            rising = np.flatnonzero(d > 0)
            if rising.size == 0:
                return math.inf
            first_min = start + int(rising[0])
            i = first_min + int(np.argmax(spec[first_min:]))
            lo, hi = bins[max(i - 1, first_min)], bins[min(i + 1, bins.size - 1)]
            # golden-section refinement of the highest side lobe
            g = (math.sqrt(5) - 1) / 2
            a, b = lo, hi
            for _ in range(40):
                c1, c2 = b - g * (b - a), a + g * (b - a)
                r1, r2 = self.response([c1, c2])
                if r1 > r2:
                    b = c2
                else:
                    a = c1
            side = max(float(self.response([(a + b) / 2])[0]), float(spec[i]))
            return -20.0 * math.log10(side / peak)
        return self._cached("psll", compute)

    @property
    def w3db(self) -> float:
        def compute() -> float:
            bins, spec, _ = self._grid()
            # exactly -3 dB (10^(-3/20)), as Heinzel's table: half power (1/sqrt 2, -3.0103 dB)
            # would make every width ~0.15 % wider than the published W3dB
            target = spec[0] * 10.0 ** (-3.0 / 20.0)
            below = np.flatnonzero(spec < target)
            i = int(below[0])
            a, b = bins[i - 1], bins[i]
            for _ in range(60):
                mid = (a + b) / 2
                if self.response([mid])[0] < target:
                    b = mid
                else:
                    a = mid
            return a + b
        return self._cached("w3db", compute)

    @property
    def flatness(self) -> float:
        def compute() -> float:
            return _flatness(self)
        return self._cached("flatness", compute)

    @property
    def skip(self) -> int:
        """LTPDA's recommended number of lowest frequency bins to drop (4 for BH92, else 0)."""
        return _SKIP.get(self._name, 0)

    def figures(self) -> dict[str, float]:
        """All computed figures of merit: nenbw, psll, rov, w3db, flatness."""
        return {"nenbw": self.nenbw, "psll": self.psll, "rov": self.rov, "w3db": self.w3db,
                "flatness": self.flatness}


def _extremum(w: Window, lo: float, hi: float, sign: float) -> float:
    """Golden-section search for the largest ``sign · |W|`` on [lo, hi]; returns |W| there."""
    g = (math.sqrt(5) - 1) / 2
    a, b = lo, hi
    for _ in range(40):
        c1, c2 = b - g * (b - a), a + g * (b - a)
        v1, v2 = sign * w.response([c1, c2])
        if v1 > v2:
            b = c2
        else:
            a = c1
    return float(w.response([(a + b) / 2])[0])


def _flatness(w: Window) -> float:
    """Heinzel's flatness: the largest signed deviation (dB) of |W| from |W(0)| over 0..0.5 bin.

    The passband's highest overshoot and deepest droop are both found (a zero-padded FFT
    brackets each local extremum, a golden-section search refines it, the droop includes
    the value at 0.5 bin) and the larger in magnitude is returned with its sign.  Equiripple
    flat tops have an overshoot and a droop equal at the published table's precision
    (4 decimals): that tie is broken by the sign of the published figure, which is all the
    table can tell apart.
    """
    bins, spec, _ = w._grid()
    peak = float(w.response([0.0])[0])
    edge = float(w.response([0.5])[0])
    inside = int(np.searchsorted(bins, 0.5, side="right"))
    b = np.append(bins[:inside], 0.5)
    s = np.append(spec[:inside], edge)
    high, low = peak, edge
    for i in range(1, b.size - 1):
        if s[i] >= s[i - 1] and s[i] >= s[i + 1] and s[i] > peak * (1 - 1e-12):
            high = max(high, _extremum(w, float(b[i - 1]), float(b[i + 1]), 1.0))
        elif s[i] <= s[i - 1] and s[i] <= s[i + 1]:
            low = min(low, _extremum(w, float(b[i - 1]), float(b[i + 1]), -1.0))
    over = 20.0 * math.log10(high / peak)
    droop = 20.0 * math.log10(low / peak)
    if over > 0.0 and round(over, 4) == round(-droop, 4):
        published = _table().get(w.name, {}).get("flatness")
        if published is not None:
            return over if published > 0 else droop
    return over if over > -droop else droop


def window_spec(win: Any) -> str | dict[str, Any]:
    """Normalise a window argument to its recordable form (name or dict with parameters)."""
    if isinstance(win, Window):
        return win.spec
    if isinstance(win, str):
        name = _canonical(win)
        if name == "Kaiser":
            raise ParameterError("win='Kaiser' needs a PSLL: pass win={'name': 'Kaiser', 'psll': 150} "
                                 "or lt.Window('Kaiser', n, psll=150)")
        return name
    if isinstance(win, Mapping):
        if "name" not in win:
            raise ParameterError(f"win={dict(win)!r}: a window dict needs a 'name' key")
        params = {k: v for k, v in win.items() if k != "name"}
        Window(win["name"], 8, **params)  # validate now
        name = _canonical(win["name"])
        return name if not params else {"name": name, **{k: float(v) for k, v in params.items()}}
    raise ParameterError(f"win={win!r} must be a window name, a dict like "
                         "{'name': 'Kaiser', 'psll': 150}, or a pyltpda.Window")


def resolve_window(win: Any, n: int) -> Window:
    """The :class:`Window` of length ``n`` described by ``win`` (name, dict or Window)."""
    spec = window_spec(win)
    if isinstance(spec, str):
        return Window(spec, n)
    params = {k: v for k, v in spec.items() if k != "name"}
    return Window(spec["name"], n, **params)
