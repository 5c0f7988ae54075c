"""Simulation and frequency-domain analysis of state-space models (recorded operations).

* :func:`simulate` — time-domain simulation of a discrete model with input
  series, constants and seeded Gaussian noise (compiled kernel in
  :mod:`pyltpda.ssm._simkernel`).
* :func:`bode` — complex frequency responses of input → output paths.
* :func:`psd` — the output PSD/CPSD matrix for given input noise levels.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, cast

import astropy.units as u
import numpy as np

from pyltpda.errors import ParameterError, ParameterTypeError, UnitsError, XAxisError
from pyltpda.history.registry import operation
from pyltpda.models.base import TransferObject
from pyltpda.objects.frequencyseries import FrequencySeries
from pyltpda.objects.timeseries import TimeSeries, as_time
from pyltpda.ssm import _freqresp, _linalg, _simkernel
from pyltpda.ssm.blocks import Block, port_list, resolve
from pyltpda.ssm.model import SSM, as_ssm
from pyltpda.units import DIMENSIONLESS, display_unit
from pyltpda.validation import as_bool, as_float, as_float_array, as_int, check_size

__all__ = ["bode", "psd", "simulate"]

_FS_TOLERANCE = 1e-9
_MAX_SAMPLES = 2**34


def _single_port(name: str, blocks: Sequence[Block], kind: str, param: str | None = None) -> int:
    idx = resolve(name, blocks, kind, param)
    if len(idx) != 1:
        raise ParameterError(f"{kind} {name!r} is a block of {len(idx)} ports; name one port "
                             f"'BLOCK.port' for each series")
    return idx[0]


def _as_float(value: Any, unit: u.UnitBase, where: str) -> float:
    if isinstance(value, u.Quantity):
        try:
            return float(value.to_value(unit))
        except u.UnitConversionError:
            raise UnitsError(f"{where}={value!r} cannot be converted to [{display_unit(unit)}]") from None
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{where}={value!r} must be a real number") from None
    if not np.isfinite(out):
        raise ParameterError(f"{where}={value!r} must be finite")
    return out


def noise_spec(model: SSM, noise: Any, noise_cov: Any, noise_psd: Any
               ) -> tuple[list[int], np.ndarray, str]:
    """Resolve the noise arguments into (input indices, matrix, "cov" | "psd"); no noise: ([], 0×0).

    ``noise`` is ``{port_or_block: variance}``; or, with a matrix in
    ``noise_cov`` / ``noise_psd``, the list of ports naming its rows.
    ``noise_psd`` may also be ``{port_or_block: one-sided PSD level}``.
    """
    ports = port_list(model.inputs)
    given = [x is not None for x in (noise_cov, noise_psd)]
    if all(given):
        raise ParameterError("give noise_cov or noise_psd, not both")
    label = "noise"  # the argument the user gave, for the messages
    if isinstance(noise_psd, Mapping):
        if noise is not None:
            raise ParameterError("noise_psd given as a dict: leave noise=None")
        noise, kind, matrix_arg, label = noise_psd, "psd", None, "noise_psd"
    elif noise_psd is not None or noise_cov is not None:
        kind = "psd" if noise_psd is not None else "cov"
        matrix_arg = noise_psd if noise_psd is not None else noise_cov
        if noise is None or isinstance(noise, Mapping):
            raise ParameterError(f"noise_{kind} is a matrix: give noise=[...] naming its rows' ports")
    else:
        kind, matrix_arg = "cov", None
    if noise is None:
        return [], np.zeros((0, 0)), kind
    if isinstance(noise, Mapping):
        idx: list[int] = []
        levels: list[float] = []
        for key, value in noise.items():
            for i in resolve(key, model.inputs, f"{label} input"):
                if i in idx:
                    raise ParameterError(f"{label} input {key!r} is given twice")
                unit = ports[i].units ** 2 / (u.Hz if kind == "psd" else 1)
                level = _as_float(value, unit, f"{label}[{key!r}]")
                if level < 0:
                    raise ParameterError(f"{label}[{key!r}]={value!r} must be non-negative")
                idx.append(i)
                levels.append(level)
        return idx, np.diag(levels), kind
    if matrix_arg is None:
        raise ParameterTypeError(f"noise={noise!r} must be a dict {{'BLOCK.port': variance}}, or the list "
                                 "of ports naming the rows of noise_cov / noise_psd")
    idx = resolve(noise, model.inputs, "noise input", "noise")
    M = np.asarray(matrix_arg, dtype=np.float64)
    if M.ndim == 1 and M.size == len(idx):
        M = np.diag(M)
    if M.shape != (len(idx), len(idx)):
        raise ParameterError(f"noise_{kind} has shape {M.shape} but noise names {len(idx)} ports")
    if not np.all(np.isfinite(M)):
        raise ParameterError(f"noise_{kind} contains non-finite values")
    if not np.allclose(M, M.T, rtol=1e-12, atol=0):
        raise ParameterError(f"noise_{kind} must be symmetric")
    w = np.linalg.eigvalsh(M) if M.size else np.zeros(0)
    if w.size and w.min() < -1e-12 * max(w.max(), 0.0):
        raise ParameterError(f"noise_{kind} must be positive semi-definite (eigenvalue {w.min():.3g})")
    return idx, (M + M.T) / 2, kind


def _factor(cov: np.ndarray) -> np.ndarray:
    """L with L Lᵀ = cov (Cholesky, or eigen-decomposition when singular)."""
    if np.count_nonzero(cov - np.diag(np.diag(cov))) == 0:
        return np.diag(np.sqrt(np.diag(cov)))
    try:
        return np.linalg.cholesky(cov)
    except np.linalg.LinAlgError:
        w, V = np.linalg.eigh(cov)
        return V * np.sqrt(np.clip(w, 0, None))


@operation("ssm_simulate", category="ssm", methods=(SSM,), method_name="simulate", random=True)
def simulate(model: SSM, inputs: Any = None, *, noise: Any = None, noise_cov: Any = None,
             noise_psd: Any = None, constants: Any = None, outputs: Any = None, states: Any = None,
             nsamples: int | None = None, nsecs: float | None = None, x0: Any = None,
             t0: Any = None, seed: int | None = None, progress: bool | None = None) -> dict[str, TimeSeries]:
    """Simulate a discrete model; returns ``{"BLOCK.port": TimeSeries}`` for outputs and states.

    Parameters
    ----------
    model : SSM
        A discrete model (timestep > 0): discretise a continuous one first.
    inputs : dict, optional
        ``{"BLOCK.port": TimeSeries}``, sampled at ``1/timestep`` and all of
        the same length; a series is converted to the port's units (a
        dimensionless series is taken in the port's units).
    noise : dict or list, optional
        ``{"BLOCK.port" or "BLOCK": variance}`` — seeded Gaussian white
        noise, independent between ports, variance per sample in the port's
        units squared; or, with ``noise_cov`` / ``noise_psd``, the list of
        ports naming the matrix rows.
    noise_cov : array, optional
        Covariance matrix of the noise inputs (per sample).
    noise_psd : array or dict, optional
        One-sided PSD (units²/Hz) of the noise inputs: a matrix, or
        ``{port: level}``; variance = PSD · fs / 2.  A dict value may also be
        a coloured spectrum — a FrequencySeries PSD or a transfer-function
        model whose |·|² is the PSD — generated by
        :func:`pyltpda.noisegen1d`'s method (stationary from the first
        sample, its own stream derived from ``seed``): the output PSD is then
        :func:`psd` with the same ``noise_psd``.
    constants : dict, optional
        ``{"BLOCK.port": value}`` constant inputs (numbers or Quantities).
    outputs : list of str, optional
        Output ports/blocks to return (default: all).
    states : list of str, optional
        State ports/blocks to return (default: none).
    nsamples, nsecs : optional
        Length, when no input series fixes it.
    x0 : array or dict, optional
        Initial state (default zeros); ``procinfo["final_state"]`` of a
        previous run continues it.
    t0 : time, optional
        Start time when no input series is given.
    seed : int, optional
        Seed of the noise generator (drawn and recorded when None).
    progress : bool, optional
        Show a progress bar (default: for long simulations, in a terminal or a
        notebook).  A display option: it never changes the result.

    Every returned series carries ``procinfo["final_state"]`` (the state
    after the last sample, in the order of ``procinfo["state_names"]``).
    Ports not given any input are zero.

    Examples
    --------
    >>> import pyltpda as lt
    >>> m = lt.ssm_model("HARMONIC_OSC_1D").discretize(0.1, method="zoh")
    >>> out = m.simulate(constants={"COMMAND.Force": 1.0}, nsamples=2000)
    >>> y = out["HARMONIC_OSC_1D.position"]
    >>> y.yunits, round(float(y.y[-1]), 6)
    (Unit("m"), 1.0)
    """
    as_ssm(model, "simulate")
    if not model.is_discrete:
        raise ParameterError("simulate: the model is continuous (timestep 0); discretise it "
                             "first, e.g. model.discretize(dt)")
    fs = 1.0 / model.timestep
    ports = port_list(model.inputs)
    used: dict[int, str] = {}
    columns: list[tuple[int, Any]] = []

    # Input series.
    series: list[tuple[int, TimeSeries]] = []
    if inputs is not None:
        if not isinstance(inputs, Mapping):
            raise ParameterTypeError("inputs must be a dict {'BLOCK.port': TimeSeries}")
        for key, ts in inputs.items():
            if not isinstance(ts, TimeSeries):
                raise ParameterTypeError(f"inputs[{key!r}] is a {type(ts).__name__}, not a TimeSeries")
            i = _single_port(key, model.inputs, "input", "inputs")
            if i in used:
                raise ParameterError(f"input {key!r} is given twice (also as {used[i]!r})")
            used[i] = key
            if ts.fs is None or abs(ts.fs - fs) > _FS_TOLERANCE * fs:
                raise XAxisError(f"inputs[{key!r}] has fs={ts.fs!r} Hz but the model's timestep "
                                 f"{model.timestep!r} s needs fs={fs!r} Hz")
            if ts.is_complex:
                raise ParameterError(f"inputs[{key!r}] is complex; inputs must be real")
            series.append((i, ts))
    lengths = {len(ts) for _, ts in series}
    if series:
        first_ts = series[0][1]
        for i, ts in series[1:]:
            gap = abs((ts.t0 - first_ts.t0).to_value(u.s) + ts.toffset - first_ts.toffset)
            if gap > 1e-9 + 1e-6 / fs:
                raise XAxisError(f"inputs[{used[i]!r}] starts at {ts.start.isot} but "
                                 f"inputs[{used[series[0][0]]!r}] at {first_ts.start.isot}; "
                                 "input series must be simultaneous")
    if len(lengths) > 1:
        raise XAxisError(f"input series have different lengths: {sorted(lengths)}")
    if nsecs is not None:
        if nsamples is not None:
            raise ParameterError("give nsamples or nsecs, not both")
        n_f = as_float(nsecs, "nsecs", minimum=0, low="exclusive", unit="s", opname="simulate") * fs
        if not np.isfinite(n_f) or n_f <= 0 or abs(n_f - round(n_f)) > 1e-9 * max(n_f, 1.0):
            raise ParameterError(f"nsecs={nsecs!r} × fs={fs!r} Hz must be a whole positive number "
                                 "of samples")
        nsamples = round(n_f)
    if nsamples is not None:
        nsamples = as_int(nsamples, "nsamples", minimum=1, opname="simulate")
        check_size(nsamples * max(1, len(model.outputs) if hasattr(model, "outputs") else 1),
                   f"nsamples={nsamples!r}", opname="simulate")
        if lengths and nsamples > next(iter(lengths)):
            raise ParameterError(f"nsamples={nsamples!r} is longer than the input series "
                                 f"({next(iter(lengths))} samples)")
    N = int(nsamples) if nsamples is not None else (next(iter(lengths)) if lengths else 0)
    if N <= 0:
        raise ParameterError("simulate: give input series, nsamples or nsecs")
    for i, ts in series:
        y = ts.y[:N]
        if not np.all(np.isfinite(y)):
            raise ParameterError(f"inputs[{used[i]!r}] contains non-finite values")
        unit = ports[i].units
        if ts.yunits != DIMENSIONLESS and ts.yunits != unit:
            try:
                scale = ts.yunits.to(unit)
            except u.UnitConversionError:
                raise UnitsError(f"inputs[{used[i]!r}] has units [{display_unit(ts.yunits)}] but port "
                                 f"{model.input_names[i]} needs [{display_unit(unit)}]") from None
            y = y * scale
        columns.append((i, y))

    # Constants.
    if constants is not None:
        if not isinstance(constants, Mapping):
            raise ParameterTypeError("constants must be a dict {'BLOCK.port': value}")
        for key, value in constants.items():
            for i in resolve(key, model.inputs, "input", "constants"):
                if i in used:
                    raise ParameterError(f"input {key!r} is given twice (also as {used[i]!r})")
                used[i] = key
                columns.append((i, _as_float(value, ports[i].units, f"constants[{key!r}]")))

    # Coloured noise (noise_psd entries that are spectra: pyltpda.noise generates them).
    if isinstance(noise_psd, Mapping):
        from pyltpda.noise.shaping import coloured_inputs, is_coloured

        coloured = {k: v for k, v in noise_psd.items() if is_coloured(v)}
        if coloured:
            noise_psd = {k: v for k, v in noise_psd.items() if k not in coloured} or None
            cidx = {k: _single_port(k, model.inputs, "noise_psd input") for k in coloured}
            for key, i in cidx.items():
                if i in used:
                    raise ParameterError(f"noise input {key!r} is given twice (also as {used[i]!r})")
                used[i] = key
            # a random operation's recorder draws the seed before the call: an int here
            series_c = coloured_inputs(coloured, {k: ports[i].units for k, i in cidx.items()}, fs, N,
                                       cast(int, seed))
            columns.extend((cidx[k], y) for k, y in series_c.items())

    # Noise.
    nidx, matrix, kind = noise_spec(model, noise, noise_cov, noise_psd)
    for i in nidx:
        if i in used:
            raise ParameterError(f"noise input {model.input_names[i]!r} is also given as {used[i]!r}")
        used[i] = "noise"

    order = sorted(used)
    col_of = {i: k for k, i in enumerate(order)}
    inputs_of = _input_chunks(columns, col_of, nidx, matrix, kind, fs, seed)

    out_idx = resolve(outputs, model.outputs, "output", "outputs")
    state_idx = resolve(states, model.states, "state", "states") if states is not None else []
    n = model.nstates
    if x0 is None:
        x = np.zeros(n)
    elif isinstance(x0, Mapping):
        x = np.zeros(n)
        for key, value in x0.items():
            for i in resolve(key, model.states, "state", "x0"):
                x[i] = _as_float(value, port_list(model.states)[i].units, f"x0[{key!r}]")
    else:
        x = as_float_array(x0, "x0", ndim=None, finite=False, opname="simulate").reshape(-1)
        if x.size != n:
            raise ParameterError(f"x0 has {x.size} values but the model has {n} states")
        if not np.all(np.isfinite(x)):
            raise ParameterError("x0 must be finite")

    from pyltpda._progress import progress as progress_bar

    long_run = N * max(n, 1) > 20_000_000
    enabled = progress if progress is not None else (None if long_run else False)
    with progress_bar(total=N, desc="simulate", enabled=enabled) as bar:
        Yt, Xt, xf = _simkernel.simulate_stream(model.A, model.B[:, order], model.C[out_idx, :],
                                                model.D[np.ix_(out_idx, order)], inputs_of, N, x,
                                                np.asarray(state_idx, dtype=np.int64), bar=bar)
    if series:
        first = series[0][1]
        start, toffset = first.t0, first.toffset
    else:
        start, toffset = as_time(t0), 0.0
    xf.flags.writeable = False
    procinfo = {"final_state": xf, "state_names": list(model.state_names), "nsamples": N,
                "seed": seed}
    result: dict[str, TimeSeries] = {}
    oports = port_list(model.outputs)
    Yt.flags.writeable = Xt.flags.writeable = False  # rows are the series, no copies
    for k, i in enumerate(out_idx):
        key = model.output_names[i]
        result[key] = TimeSeries._build(Yt[k], fs=fs, t0=start,
                                        toffset=toffset, yunits=oports[i].units, name=key,
                                        description=oports[i].description, procinfo=procinfo)
    sports = port_list(model.states)
    for k, i in enumerate(state_idx):
        key = model.state_names[i]
        if key in result:
            raise ParameterError(f"state {key!r} has the same name as an output; request it alone")
        result[key] = TimeSeries._build(Xt[k], fs=fs, t0=start,
                                        toffset=toffset, yunits=sports[i].units, name=key,
                                        description=sports[i].description, procinfo=procinfo)
    return result


def _input_chunks(columns: list[tuple[int, Any]], col_of: dict[int, int], nidx: list[int],
                  matrix: np.ndarray | None, kind: str, fs: float, seed: int | None
                  ) -> Any:
    """``inputs(start, stop)``: the input matrix of samples start…stop−1, made when asked for.

    Series and constants fill their columns; the white noise is drawn chunk after chunk from
    one generator, ``standard_normal`` filling rows in order, so the samples are those of one
    (N, len(nidx)) draw: the same for every chunk size.
    """
    m = len(col_of)
    factor: np.ndarray | None = None
    rng = np.random.default_rng(seed) if nidx else None
    cols: list[int] = []
    whole = False
    if nidx:
        assert matrix is not None
        cov = matrix if kind == "cov" else matrix * fs / 2.0
        L = _factor(cov)
        cols = [col_of[i] for i in nidx]
        diagonal = np.count_nonzero(L - np.diag(np.diag(L))) == 0
        factor = np.diag(L) if diagonal else np.ascontiguousarray(L.T)
        whole = cols == list(range(m)) and not columns  # noise on every column, in order

    def inputs(start: int, stop: int) -> np.ndarray:
        n = stop - start
        if factor is not None and rng is not None and whole:
            U = np.empty((n, m))
            rng.standard_normal(out=U)
            if factor.ndim == 1:
                U *= factor
            else:
                U = U @ factor
            return U
        U = np.zeros((n, m))
        for i, value in columns:
            U[:, col_of[i]] = value[start:stop] if isinstance(value, np.ndarray) else value
        if factor is not None and rng is not None:
            w = rng.standard_normal((n, len(nidx)))
            U[:, cols] = w * factor if factor.ndim == 1 else w @ factor
        return U

    return inputs


# -- frequency domain ---------------------------------------------------------------------------------

def _freqs(model: SSM, f: Any) -> np.ndarray:
    fs = model.fs if model.is_discrete else None
    if f is None:
        p = np.abs(model.poles())
        if model.is_discrete:
            p = np.abs(np.log(p[p > 0]) / model.timestep) if p.size else p
        p = p[(p > 0) & np.isfinite(p)]
        lo = (p.min() / (2 * np.pi) / 100) if p.size else 1e-4
        hi = (p.max() / (2 * np.pi) * 100) if p.size else 10.0
        if fs is not None:
            hi = fs / 2
            lo = min(lo, hi / 1e4)
        return np.logspace(np.log10(lo), np.log10(hi), 1000)
    if isinstance(f, FrequencySeries):
        f = f.f
    arr = as_float_array(f, "f", unit=u.Hz, ndim=None, finite=False).reshape(-1)
    if arr.size == 0:
        raise ParameterError("f is empty")
    if not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise ParameterError("f must be finite, non-negative frequencies in Hz")
    if np.any(np.diff(arr) <= 0):
        raise ParameterError("f must be strictly increasing")
    if fs is not None and arr[-1] > fs / 2 * (1 + 1e-12):
        raise ParameterError(f"f={arr[-1]!r} Hz is above the Nyquist frequency {fs / 2!r} Hz "
                             "of the discrete model")
    return arr


def _response(model: SSM, in_idx: list[int], out_idx: list[int], f: np.ndarray) -> np.ndarray:
    # the compiled Hessenberg kernel: equal to _linalg.freqresp to rounding, several times faster
    return _freqresp.freqresp(model.A, model.B[:, in_idx], model.C[out_idx, :],
                            model.D[np.ix_(out_idx, in_idx)], f, model.timestep)


@operation("ssm_bode", category="ssm", methods=(SSM,), method_name="bode")
def bode(model: SSM, inputs: Any = None, outputs: Any = None, f: Any = None) -> dict[str, FrequencySeries]:
    """Complex frequency responses ``{"IN.port->OUT.port": FrequencySeries}``.

    H(f) = C (sI − A)⁻¹ B + D with s = 2πif (continuous) or z = e^{2πif·dt}
    (discrete, f up to Nyquist).  ``inputs``/``outputs`` name ports or
    blocks (default: all); ``f`` in Hz, or a FrequencySeries whose grid to
    use (default: 1000 log-spaced points around the poles).  Units: output
    units / input units.

    Parameters
    ----------
    model : SSM
        A continuous or discrete model.
    inputs : str or list of str, optional
        Input ports (``"BLOCK.port"``) or whole blocks (``"BLOCK"``), case-insensitive;
        default None: all.
    outputs : str or list of str, optional
        Output ports or blocks, case-insensitive; default None: all.
    f : array_like or FrequencySeries, optional
        Frequencies in Hz, finite and ≥ 0 (up to Nyquist for a discrete model), or a
        series whose frequency grid to use; default: 1000 log-spaced points around the
        poles.

    Examples
    --------
    >>> import numpy as np, pyltpda as lt
    >>> m = lt.ssm_model("HARMONIC_OSC_1D")
    >>> h = m.bode("COMMAND.Force", "HARMONIC_OSC_1D.position", f=[0.0, 1 / (2 * np.pi)])
    >>> r = h["COMMAND.Force->HARMONIC_OSC_1D.position"]
    >>> np.abs(r.y).round(12), r.yunits
    (array([1., 1.]), Unit("m / N"))
    """
    as_ssm(model, "bode")
    in_idx = resolve(inputs, model.inputs, "input", "inputs")
    out_idx = resolve(outputs, model.outputs, "output", "outputs")
    freqs = _freqs(model, f)
    H = _response(model, in_idx, out_idx, freqs)
    iports, oports = port_list(model.inputs), port_list(model.outputs)
    result: dict[str, FrequencySeries] = {}
    for a, i in enumerate(in_idx):
        for b, o in enumerate(out_idx):
            key = f"{model.input_names[i]}->{model.output_names[o]}"
            result[key] = FrequencySeries._build(H[:, b, a], f=freqs, fs=model.fs,
                                                 yunits=oports[o].units / iports[i].units, name=key)
    return result


@operation("ssm_psd", category="ssm", methods=(SSM,), method_name="psd")
def psd(model: SSM, noise: Any = None, *, noise_cov: Any = None, noise_psd: Any = None,
        outputs: Any = None, f: Any = None, cross: bool = False) -> dict[str, FrequencySeries]:
    """One-sided output PSDs (and CPSDs) predicted for the given input noise.

    S_y(f) = H(f) S_u Hᴴ(f).  The noise is given as in :func:`simulate`:
    ``noise={port: variance}`` (discrete models: per-sample white noise,
    S_u = 2 σ² dt) or ``noise_cov`` with a port list, or ``noise_psd``
    (one-sided PSD levels, units²/Hz: a dict or a matrix; required for
    continuous models).  A ``noise_psd`` dict value may be a
    FrequencySeries — a coloured noise spectrum on the grid ``f`` (default:
    its grid).  Returns ``{"OUT.port": PSD}`` (real, units²/Hz)
    and, with ``cross=True``, ``{"OUT1.port,OUT2.port": CPSD}`` (complex)
    for each pair.

    Parameters
    ----------
    model : SSM
        A continuous or discrete model.
    noise : dict or list, optional
        ``{"BLOCK.port" or "BLOCK": variance}`` (discrete models: per-sample variance,
        in the port's units squared), or the list of ports naming the rows of
        ``noise_cov`` / ``noise_psd``.
    noise_cov : array, optional
        Covariance matrix (per sample) of the noise inputs of a discrete model.
    noise_psd : array or dict, optional
        One-sided PSD levels (units²/Hz) of the noise inputs: a matrix (rows named by
        ``noise``) or ``{port: level or FrequencySeries}``.
    outputs : str or list of str, optional
        Output ports or blocks, case-insensitive; default None: all.
    f : array_like or FrequencySeries, optional
        Frequencies in Hz (≥ 0, finite), or a series whose grid to use (default: the
        grid of a FrequencySeries in ``noise_psd``, else as :func:`bode`).
    cross : bool
        Also return the CPSD of every pair of outputs (default False).

    Examples
    --------
    >>> import pyltpda as lt
    >>> m = lt.ssm_model("HARMONIC_OSC_1D")
    >>> s = m.psd(noise_psd={"NOISE.readout": 4.0}, f=[0.1, 1.0])
    >>> s["HARMONIC_OSC_1D.position"].y, s["HARMONIC_OSC_1D.position"].yunits
    (array([4., 4.]), Unit("m2 / Hz"))
    """
    as_ssm(model, "psd")
    cross = as_bool(cross, "cross", opname="psd")
    colored: dict[str, Any] = {}
    spectral = (FrequencySeries, TransferObject)
    if isinstance(noise_psd, Mapping) and any(isinstance(v, spectral) for v in noise_psd.values()):
        colored = {k: v for k, v in noise_psd.items() if isinstance(v, spectral)}
        noise_psd = {k: (1.0 if isinstance(v, spectral) else v) for k, v in noise_psd.items()}
        grids = [v.f for v in colored.values() if isinstance(v, FrequencySeries)]
        if f is None and grids:
            f = grids[0]
    nidx, matrix, kind = noise_spec(model, noise, noise_cov, noise_psd)
    if not nidx:
        raise ParameterError("psd: give the input noise (noise=..., noise_cov=... or noise_psd=...)")
    if kind == "cov":
        if model.is_continuous:
            raise ParameterError("psd: a continuous model needs noise_psd (one-sided PSD levels); "
                                 "variances only make sense for a discrete model")
        S = 2.0 * matrix * model.timestep
    else:
        S = matrix
    out_idx = resolve(outputs, model.outputs, "output", "outputs")
    freqs = _freqs(model, f)
    H = _response(model, nidx, out_idx, freqs)
    if colored:
        Sf = np.broadcast_to(S, (freqs.size, *S.shape)).copy()
        ports = port_list(model.inputs)
        for key, series in colored.items():
            if isinstance(series, TransferObject):  # a model whose |.|^2 is the PSD (pyltpda.noise)
                from pyltpda.noise._models import series_unit

                series = FrequencySeries._build(np.abs(series._response(freqs)) ** 2, f=freqs,
                                                yunits=series_unit(series.units, psd=False) ** 2 / u.Hz)
            if series.f.shape != freqs.shape or not np.allclose(series.f, freqs, rtol=1e-12, atol=0):
                raise XAxisError(f"noise_psd[{key!r}] is given on another frequency grid than f")
            for i in resolve(key, model.inputs, "noise_psd input"):
                unit = ports[i].units ** 2 / u.Hz
                try:
                    scale = series.yunits.to(unit) if series.yunits != DIMENSIONLESS else 1.0
                except u.UnitConversionError:
                    raise UnitsError(f"noise_psd[{key!r}] has units [{display_unit(series.yunits)}] "
                                     f"but needs [{display_unit(unit)}]") from None
                if series.is_complex or np.any(series.y < 0):
                    raise ParameterError(f"noise_psd[{key!r}] must be real and non-negative")
                j = nidx.index(i)
                Sf[:, j, j] = series.y * scale
        Sy = np.einsum("kij,kjl,kml->kim", H, Sf, H.conj(), optimize=True)
    else:
        Sy = _linalg.output_psd(H, S)
    oports = port_list(model.outputs)
    result: dict[str, FrequencySeries] = {}
    for a, o in enumerate(out_idx):
        key = model.output_names[o]
        result[key] = FrequencySeries._build(np.ascontiguousarray(Sy[:, a, a].real), f=freqs,
                                             fs=model.fs, yunits=oports[o].units ** 2 / u.Hz, name=key)
    if cross:
        for a, o in enumerate(out_idx):
            for b in range(a + 1, len(out_idx)):
                o2 = out_idx[b]
                key = f"{model.output_names[o]},{model.output_names[o2]}"
                result[key] = FrequencySeries._build(
                    np.ascontiguousarray(Sy[:, a, b]), f=freqs, fs=model.fs,
                    yunits=oports[o].units * oports[o2].units / u.Hz, name=key)
    return result
