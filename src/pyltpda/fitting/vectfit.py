"""``sdomain_fit`` and ``zdomain_fit``: vector fitting of measured frequency responses."""

from __future__ import annotations

from typing import Any

import numpy as np

from pyltpda._docs import fill_doc, parameter_entries
from pyltpda.errors import ParameterError
from pyltpda.filters.bank import FilterBank
from pyltpda.filters.miir import MIIR
from pyltpda.fitting import _vf
from pyltpda.history.registry import operation
from pyltpda.models.rational import ParFrac
from pyltpda.objects.frequencyseries import FrequencySeries
from pyltpda.validation import as_bool, as_float, as_int

__all__ = ["sdomain_fit", "zdomain_fit"]

WEIGHTS = ("auto", "ones", "1/abs", "1/sqrt(abs)")


#: The most vector-fitting iterations per order a fit may ask for.
MAX_ITERATIONS = 1000


def _prepare(fseries: Any, weights: Any, min_order: Any, max_order: Any, n_iter: Any, fittol: Any,
             msevartol: Any, opname: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray | None]:
    if not isinstance(fseries, FrequencySeries):
        raise ParameterError(f"{opname}: fseries must be a FrequencySeries, got {type(fseries).__name__}")
    min_order = as_int(min_order, "min_order", minimum=1, opname=opname)
    max_order = as_int(max_order, "max_order", minimum=1, opname=opname)
    # each iteration costs a least-squares solve: bound the work (fittol=0 never stops early)
    n_iter = as_int(n_iter, "n_iter", minimum=1, maximum=MAX_ITERATIONS, opname=opname)
    if max_order < min_order:
        raise ParameterError(f"{opname}: max_order={max_order!r} must be >= min_order={min_order!r}")
    if max_order > 200:
        raise ParameterError(f"{opname}: max_order={max_order!r} is too high (max 200)")
    for name, v in (("fittol", fittol), ("msevartol", msevartol)):
        as_float(v, name, minimum=0, opname=opname)
    f = np.asarray(fseries.f, dtype=float)
    h = np.asarray(fseries.y).astype(complex)
    if not np.all(np.isfinite(h)):
        raise ParameterError(f"{opname}: the response contains non-finite values")
    if h.size < 2 * max_order + 2:
        raise ParameterError(f"{opname}: {h.size} frequencies are too few for max_order={max_order} "
                             f"(need at least {2 * max_order + 2})")
    dy = None if fseries.dy is None else np.asarray(fseries.dy, dtype=float)
    if dy is not None and np.any(dy <= 0):
        dy = None
    if isinstance(weights, str):
        if weights not in WEIGHTS:
            raise ParameterError(f"{opname}: weights={weights!r} must be one of {WEIGHTS} or an array")
        mag = np.abs(h)
        if weights in ("1/abs", "1/sqrt(abs)") and np.any(mag == 0):
            raise ParameterError(f"{opname}: weights={weights!r} needs a response without zeros")
        if weights == "auto":
            w = 1.0 / dy if dy is not None else np.ones(h.size)
        elif weights == "ones":
            w = np.ones(h.size)
        elif weights == "1/abs":
            w = 1.0 / mag
        else:
            w = 1.0 / np.sqrt(mag)
    else:
        w = np.asarray(weights, dtype=float).reshape(-1)
        if w.shape != h.shape or not np.all(np.isfinite(w)) or np.any(w < 0):
            raise ParameterError(f"{opname}: weights must be {h.size} finite non-negative numbers")
        if not np.any(w > 0):
            # all-zero weights make every fit "exact" (relative error 0/0 taken as 0)
            raise ParameterError(f"{opname}: weights are all zero")
    return f, h, w, dy


def _chi2tol(value: Any) -> float | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int | float) or not np.isfinite(value) or value <= 0:
        raise ParameterError(f"chi2tol={value!r} must be a positive number")
    return float(value)


def _procinfo(out: dict[str, Any]) -> dict[str, Any]:
    info = {"order": int(out["order"]), "mse": out["mse"], "relerr": out["relerr"], "dof": out["dof"],
            "iterations": int(out["iterations"]), "orders_tried": list(out["orders"]),
            "mse_per_order": list(out["mses"])}
    if "chi2" in out:
        info["chi2"] = out["chi2"]
        info["chi2_dof"] = out["chi2"] / out["dof"] if out["dof"] > 0 else float("nan")
    return info


@operation("sdomain_fit", category="fitting", script="function:lt.sdomain_fit")
def sdomain_fit(fseries: Any, *, min_order: int = 2, max_order: int = 12, weights: Any = "auto",
                fittol: float = 1e-3, msevartol: float = 1e-3, chi2tol: float | None = None,
                n_iter: int = 50, direct: bool = True, stable: bool = True, iunits: Any = "",
                ounits: Any = None,
                name: str = "") -> ParFrac:
    """Fit a continuous-time partial-fraction model to a measured response (vector fitting).

    Orders ``min_order, min_order+1, …`` are fitted (poles relocated iteratively
    from Gustavsen's log-spaced starting poles, unstable poles reflected into the
    left half plane) until the weighted relative rms error
    ``sqrt(Σ w²|H − fit|² / Σ w²|H|²)`` is ≤ ``fittol``, or, when the series has
    ``dy``, χ²/dof ≤ ``chi2tol`` (default 1 + 3·sqrt(2/dof): the fit is as good as
    the noise allows), or the MSE changes by less than ``msevartol`` (relative) over
    two consecutive orders (n − 2 to n: an odd order only adds a real pole).  If no
    tolerance was met, the lowest order whose MSE is within ``msevartol`` of the
    smallest is returned.

    Parameters
    ----------
    fseries : FrequencySeries
        Complex response samples; ``dy`` (if present) is the standard uncertainty
        of each complex value (E|noise|² = dy²).
    min_order, max_order : int
        Range of the number of poles, integers with 1 <= min_order <= max_order
        (defaults 2 and 12).
    weights : {"auto", "ones", "1/abs", "1/sqrt(abs)"} or array
        "auto": 1/dy when the series has dy, else ones.
    fittol, msevartol : float
        Stopping criteria (see above), ≥ 0 (defaults 1e-3).
    chi2tol : float, optional
        χ²/dof accepted as a fit to noisy data (with dy; see above).
    n_iter : int
        Maximum pole-relocation iterations per order, an integer ≥ 1 (default 50).
    direct : bool
        Fit a constant direct term d (default True).
    stable : bool
        Reflect unstable poles into the stable region after every relocation
        (default; False lets the fit keep unstable poles, e.g. for an unstable plant).
    iunits, ounits : str or astropy unit
        Units of the model's input and output (default ``iunits=""``, ``ounits``: the
        series' yunits, so that the model's response has the series' units).
    name : str
        Name of the model (default ``"sdomain_fit(<series name>)"``).

    Returns
    -------
    ParFrac
        With ``procinfo``: order, mse, relerr, dof, iterations, orders_tried,
        mse_per_order, and with dy: chi2 = Σ 2|H − fit|²/dy² and chi2_dof
        (dof = 2·N − (2·order + 1)).

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> m = lt.PZModel(gain=2.0, poles=[(1.0, 5.0), 0.1], zeros=[0.5])
    >>> meas = m.resp(f1=0.01, f2=10.0, nf=200)
    >>> fit = lt.sdomain_fit(meas, min_order=3, max_order=3)
    >>> bool(np.max(np.abs(fit.resp(meas).y / meas.y - 1)) < 1e-8)
    True
    """
    direct = as_bool(direct, "direct", opname="sdomain_fit")
    stable = as_bool(stable, "stable", opname="sdomain_fit")
    f, h, w, dy = _prepare(fseries, weights, min_order, max_order, n_iter, fittol, msevartol, "sdomain_fit")
    x = 2j * np.pi * f
    out = _vf.fit_order(x, h, w, f, domain="s", fs=None, min_order=int(min_order), max_order=int(max_order),
                        n_iter=int(n_iter), direct=bool(direct), stable=bool(stable), fittol=float(fittol),
                        msevartol=float(msevartol), dy=dy, chi2tol=_chi2tol(chi2tol))
    model = ParFrac._build(residues=out["residues"], poles=out["poles"],
                           direct=[out["direct"]] if direct and out["direct"] != 0 else [], delay=0.0,
                           iunits=iunits, ounits=fseries.yunits if ounits is None else ounits,
                           name=name or f"sdomain_fit({fseries.name})")
    return model._replace(procinfo=_procinfo(out))


def sections(residues: np.ndarray, poles: np.ndarray, d: float, fs: float, iunits: Any,
             ounits: Any) -> list[MIIR]:
    """MIIR sections of ``d + Σ r/(z − p)`` (first order per real pole, second order per pair)."""
    out: list[MIIR] = []
    i = 0
    n = len(poles)
    while i < n:
        p, r = poles[i], residues[i]
        if p.imag == 0:
            sos = [0.0, r.real, 0.0, 1.0, -p.real, 0.0]
            i += 1
        else:
            sos = [0.0, 2 * r.real, -2 * (r * np.conj(p)).real, 1.0, -2 * p.real, abs(p) ** 2]
            i += 2
        out.append(MIIR._build(sos=np.asarray(sos)[None, :], fs=fs, iunits=iunits, ounits=ounits,
                               name=f"section {len(out)}"))
    if d != 0 or not out:
        out.append(MIIR._build(sos=np.array([[d, 0, 0, 1, 0, 0]]), fs=fs, iunits=iunits, ounits=ounits,
                               name="direct"))
    return out


@operation("zdomain_fit", category="fitting", script="function:lt.zdomain_fit")
@fill_doc(common=parameter_entries(sdomain_fit, ["min_order", "weights", "fittol", "chi2tol", "n_iter",
                                                 "direct", "stable"]).replace(
    "Reflect unstable poles into the stable region", "Reflect poles outside the unit circle to 1/conj(p)"))
def zdomain_fit(fseries: Any, *, fs: float, min_order: int = 2, max_order: int = 12, weights: Any = "auto",
                fittol: float = 1e-3, msevartol: float = 1e-3, chi2tol: float | None = None,
                n_iter: int = 50, direct: bool = True, stable: bool = True, iunits: Any = "",
                ounits: Any = None,
                name: str = "") -> FilterBank:
    """Fit a digital filter (a parallel bank of IIR sections) to a response (vector fitting in z).

    As :func:`sdomain_fit`, with ``z = exp(2πi f/fs)`` and poles kept inside the
    unit circle (unstable ones reflected to 1/conj(p)).  Frequencies must lie
    within [0, fs/2].  The result is ``FilterBank(mode="parallel")`` of one
    first-order MIIR per real pole, one second-order MIIR per complex pair and
    a constant section for the direct term; fit quality is in its ``procinfo``.

    Parameters
    ----------
    fseries : FrequencySeries
        Complex response samples at frequencies in [0, fs/2]; ``dy`` (if present) is
        the standard uncertainty of each complex value.
    fs : float or Quantity
        Sampling frequency of the filter in Hz, > 0 and finite.
    %(common)s
    iunits, ounits : str or astropy unit
        Units of the filters' input and output (default ``iunits=""``, ``ounits``: the
        series' yunits).
    name : str
        Name of the bank (default ``"zdomain_fit(<series name>)"``).

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> target = lt.MIIR.lowpass(order=4, fc=1.0, fs=10.0)
    >>> meas = target.resp(np.linspace(0.0, 5.0, 300))
    >>> bank = lt.zdomain_fit(meas, fs=10.0, min_order=4, max_order=4)
    >>> bool(np.max(np.abs(bank.resp(meas).y - meas.y)) < 1e-8), bank.procinfo["order"]
    (True, 4)
    """
    from pyltpda.filters._design import check_fs

    fs_v = check_fs(fs)
    direct = as_bool(direct, "direct", opname="zdomain_fit")
    stable = as_bool(stable, "stable", opname="zdomain_fit")
    f, h, w, dy = _prepare(fseries, weights, min_order, max_order, n_iter, fittol, msevartol, "zdomain_fit")
    if f[-1] > fs_v / 2 * (1 + 1e-12):
        raise ParameterError(f"zdomain_fit: frequencies up to {f[-1]:g} Hz exceed fs/2={fs_v / 2:g} Hz")
    x = np.exp(2j * np.pi * f / fs_v)
    out = _vf.fit_order(x, h, w, f, domain="z", fs=fs_v, min_order=int(min_order), max_order=int(max_order),
                        n_iter=int(n_iter), direct=bool(direct), stable=bool(stable), fittol=float(fittol),
                        msevartol=float(msevartol), dy=dy, chi2tol=_chi2tol(chi2tol))
    ou = fseries.yunits if ounits is None else ounits
    secs = sections(out["residues"], out["poles"], out["direct"], fs_v, iunits, ou)
    bank = FilterBank._build(filters=secs, mode="parallel", name=name or f"zdomain_fit({fseries.name})")
    info = _procinfo(out)
    info["poles"] = np.asarray(out["poles"])
    info["residues"] = np.asarray(out["residues"])
    return bank._replace(procinfo=info)
