"""Validation and frequency-domain preparation of system-identification inputs.

Turns the public arguments of :func:`sysid`, :func:`crb` and :func:`mcmc`
(a state-space model, experiments of time series, a noise specification,
parameter names and start values) into a :class:`~pyltpda.fitting._fdomain.Problem`.
Every bad input is reported with the argument and value that is wrong.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import astropy.units as u
import numpy as np

from pyltpda.errors import ParameterError, ParameterTypeError, UnitsError, XAxisError
from pyltpda.fitting import _fdomain
from pyltpda.fitting._models import suggest
from pyltpda.objects.frequencyseries import FrequencySeries
from pyltpda.objects.timeseries import TimeSeries
from pyltpda.ssm import _freqresp
from pyltpda.ssm.blocks import port_list, resolve
from pyltpda.units import format_unit

__all__ = ["LIKELIHOODS", "build_problem", "check_params", "start_values"]

LIKELIHOODS = ("whittle", "marginal")
_DIMLESS = u.dimensionless_unscaled


def check_params(model: Any, params: Any) -> list[str]:
    """The names to fit: settable parameters of ``model`` (unknown ones: closest names suggested)."""
    from pyltpda.ssm.model import SSM

    if not isinstance(model, SSM):
        raise ParameterTypeError(f"model is a {type(model).__name__}; system identification needs an SSM "
                                 "(e.g. lt.ssm_model(...), assembled and discretised)")
    if isinstance(params, str):
        params = [params]
    if not isinstance(params, Sequence) or not params:
        raise ParameterError(f"params={params!r} must be a non-empty list of parameter names")
    known = model.settable_parameters
    out: list[str] = []
    for p in params:
        if not isinstance(p, str):
            raise ParameterTypeError(f"parameter name {p!r} must be a string")
        if p not in known:
            raise ParameterError(f"the model {model.name!r} has no parameter {p!r}{suggest(p, known)} "
                                 f"(settable: {', '.join(known) or 'none'})")
        if p in out:
            raise ParameterError(f"parameter {p!r} is given twice in params")
        out.append(p)
    return out


def start_values(x0: Any, names: Sequence[str]) -> np.ndarray:
    """x0 as a vector in the order of ``names`` (a list, a dict or a Pest)."""
    from pyltpda.fitting.pest import Pest

    if isinstance(x0, Pest):
        missing = [n for n in names if n not in x0.names]
        if missing:
            raise ParameterError(f"x0 (a Pest) has no value for {', '.join(missing)}")
        x0 = {n: x0[n][0] for n in names}
    if isinstance(x0, Mapping):
        unknown = [k for k in x0 if k not in names]
        if unknown:
            k = unknown[0]
            raise ParameterError(f"x0[{k!r}]: {k!r} is not in params{suggest(str(k), names)} "
                                 f"(params: {', '.join(names)})")
        missing = [n for n in names if n not in x0]
        if missing:
            raise ParameterError(f"x0 has no value for {', '.join(missing)}")
        vals = [x0[n] for n in names]
    elif x0 is None:
        raise ParameterError("give start values x0 (one per parameter)")
    else:
        vals = list(np.asarray(x0, dtype=object).reshape(-1))
        if len(vals) != len(names):
            raise ParameterError(f"x0 has {len(vals)} values for {len(names)} parameters "
                                 f"({', '.join(names)})")
    try:
        out = np.array([float(v) for v in vals], dtype=np.float64)
    except (TypeError, ValueError):
        raise ParameterError(f"x0={x0!r} must be real numbers") from None
    for n, v in zip(names, out, strict=True):
        if not np.isfinite(v):
            raise ParameterError(f"x0[{n!r}]={v!r} must be finite")
    return out


def _scale_to(series: Any, unit: u.UnitBase, what: str) -> float:
    if series.yunits == _DIMLESS or series.yunits == unit:
        return 1.0
    try:
        return float(series.yunits.to(unit))
    except u.UnitConversionError:
        raise UnitsError(f"{what} has units [{format_unit(series.yunits)}] but the port needs "
                         f"[{format_unit(unit)}]") from None


def _check_series(ts: Any, what: str, opname: str = "sysid") -> TimeSeries:
    from pyltpda.validation import evenly_sampled, finite_data

    if not isinstance(ts, TimeSeries):
        raise ParameterTypeError(f"{what} is a {type(ts).__name__}, not a TimeSeries")
    evenly_sampled(ts, opname, what)
    finite_data(ts, opname, what)
    if ts.is_complex:
        raise ParameterError(f"{what} is complex; measured series must be real")
    return ts


def _aligned(items: list[tuple[str, TimeSeries]], what: str) -> tuple[float, int]:
    """(fs, N) of series that must be simultaneous; else an XAxisError naming the odd one."""
    from pyltpda.validation import aligned

    name0, ts0 = items[0]
    for name, ts in items[1:]:
        aligned(ts0, ts, what, names=(name0, name))
    assert ts0.fs is not None
    return float(ts0.fs), len(ts0)


def _experiments(model: Any, experiments: Any) -> list[dict[str, Any]]:
    if isinstance(experiments, Mapping):
        experiments = [experiments]
    if not isinstance(experiments, Sequence) or isinstance(experiments, str) or not experiments:
        raise ParameterTypeError("experiments must be a dict {'inputs': {port: TimeSeries}, "
                                 "'outputs': {port: TimeSeries}} or a list of them")
    out = []
    for k, exp in enumerate(experiments):
        where = f"experiments[{k}]"
        if not isinstance(exp, Mapping):
            raise ParameterTypeError(f"{where} must be a dict with 'inputs' and 'outputs'")
        extra = [key for key in exp if key not in ("inputs", "outputs")]
        if extra:
            raise ParameterError(f"{where} has unknown key {extra[0]!r} (expected 'inputs', 'outputs')")
        ins = exp.get("inputs") or {}
        outs = exp.get("outputs") or {}
        if not isinstance(ins, Mapping) or not isinstance(outs, Mapping):
            raise ParameterTypeError(f"{where}: 'inputs' and 'outputs' must be dicts {{port: TimeSeries}}")
        if not outs:
            raise ParameterError(f"{where} has no outputs")
        items: list[tuple[str, TimeSeries]] = []
        inputs, outputs = [], []
        iports, oports = port_list(model.inputs), port_list(model.outputs)
        for port, ts in ins.items():
            (i,) = _one(port, model.inputs, "input", f"{where}['inputs']")
            ts = _check_series(ts, f"{where}['inputs'][{port!r}]")
            scale = _scale_to(ts, iports[i].units, f"{where}['inputs'][{port!r}]")
            inputs.append((model.input_names[i], i, ts, scale))
            items.append((f"inputs[{port!r}]", ts))
        for port, ts in outs.items():
            (o,) = _one(port, model.outputs, "output", f"{where}['outputs']")
            ts = _check_series(ts, f"{where}['outputs'][{port!r}]")
            scale = _scale_to(ts, oports[o].units, f"{where}['outputs'][{port!r}]")
            outputs.append((model.output_names[o], o, ts, scale))
            items.append((f"outputs[{port!r}]", ts))
        for group, what in ((inputs, "input"), (outputs, "output")):
            names = [g[0] for g in group]
            if len(set(names)) != len(names):
                raise ParameterError(f"{where}: an {what} port is given twice ({names})")
        fs, N = _aligned(items, where)
        if model.is_discrete and abs(fs - model.fs) > 1e-9 * model.fs:
            raise XAxisError(f"{where}: the series have fs={fs!r} Hz but the model's timestep "
                             f"{model.timestep!r} s needs {model.fs!r} Hz")
        out.append({"inputs": inputs, "outputs": outputs, "fs": fs, "N": N})
    return out


def _one(port: Any, blocks: Any, kind: str, where: str) -> list[int]:
    if not isinstance(port, str):
        raise ParameterTypeError(f"{where}: port {port!r} must be a string 'BLOCK.port'")
    try:
        idx = resolve(port, blocks, kind)
    except ParameterError as exc:
        raise ParameterError(f"{where}: {exc}") from None
    if len(idx) != 1:
        raise ParameterError(f"{where}: {port!r} names a block of {len(idx)} ports; name one port")
    return idx


def _band(f: Any, fs: float, N: int, L: int | None = None) -> np.ndarray:
    """Indices of the DFT bins (of length L, default N) inside f = (f1, f2); DC excluded."""
    L = L or N
    freqs = np.arange(L // 2 + 1) * fs / L
    if f is None:
        f1, f2 = 0.0, fs / 2
    else:
        from pyltpda.validation import in_units

        given = f
        f = in_units(f, "f", "Hz")  # a Quantity (or a pair of them) in any frequency unit
        try:
            f1, f2 = (float(v) for v in f)
        except (TypeError, ValueError):
            raise ParameterError(f"f={given!r} must be a pair (f1, f2) in Hz") from None
        if not 0 <= f1 < f2:
            raise ParameterError(f"f={f!r}: need 0 ≤ f1 < f2")
        if f1 > fs / 2:
            raise ParameterError(f"f1={f1!r} Hz is above the Nyquist frequency {fs / 2!r} Hz")
    k = np.flatnonzero((freqs >= f1) & (freqs <= f2) & (freqs > 0))
    if k.size == 0:
        raise ParameterError(f"f={f!r}: no frequency bins (resolution {fs / L!r} Hz) in the band")
    return k


def _window(win: Any, N: int) -> np.ndarray:
    if win is None or (isinstance(win, str) and win.lower() in ("rectangular", "none")):
        return np.ones(N)
    from pyltpda.spectral.windows import Window

    if isinstance(win, Mapping):
        spec = dict(win)
        name = spec.pop("name")
        return np.asarray(Window(name, N, **spec).values)
    return np.asarray(Window(str(win), N).values)


def _noise_psd_from_series(noise: Mapping[str, Any], out_names: list[str], model: Any, settings: dict,
                           f_grid: np.ndarray) -> np.ndarray:
    """S_n[k, a, b] = cpsd(a, b) estimated from noise-only series and interpolated onto f_grid."""
    from pyltpda.spectral.welch import cpsd, psd

    series = {}
    for name in out_names:
        ts = _lookup(noise, name, model)
        if ts is None:
            raise ParameterError(f"noise has no series for output {name!r} (given: {', '.join(noise)})")
        series[name] = _check_series(ts, f"noise[{name!r}]")
    _aligned([(f"noise[{k!r}]", v) for k, v in series.items()], "noise")
    oports = {n: port_list(model.outputs)[model.output_names.index(n)] for n in out_names}
    scales = {n: _scale_to(series[n], oports[n].units, f"noise[{n!r}]") for n in out_names}
    kw = {"navs": settings["navs"], "win": settings["win"], "olap": settings["olap"],
          "order": settings["order"]}
    n = len(out_names)
    S = np.zeros((f_grid.size, n, n), dtype=np.complex128)
    for a, na in enumerate(out_names):
        for b in range(a, n):
            nb = out_names[b]
            est = psd(series[na], **kw) if a == b else cpsd(series[na], series[nb], **kw)
            fw = np.asarray(est.f)
            yw = np.asarray(est.y) * scales[na] * scales[nb]
            keep = fw > 0
            vals = np.interp(f_grid, fw[keep], yw[keep].real) + (
                1j * np.interp(f_grid, fw[keep], yw[keep].imag) if a != b else 0.0)
            S[:, a, b] = vals
            if a != b:
                S[:, b, a] = np.conj(vals)
    return S


def _lookup(noise: Mapping[str, Any], name: str, model: Any) -> Any:
    for key, value in noise.items():
        if isinstance(key, str) and "," not in key:
            try:
                idx = resolve(key, model.outputs, "output")
            except ParameterError:
                raise ParameterError(f"noise[{key!r}]: not an output of the model"
                                     f"{suggest(key, list(model.output_names))}") from None
            if len(idx) == 1 and model.output_names[idx[0]] == name:
                return value
    return None


def _noise_psd_from_model(noise: Mapping[str, Any], out_names: list[str], model: Any,
                          f_grid: np.ndarray) -> np.ndarray:
    """S_n from given one-sided PSD levels / FrequencySeries, cross terms under 'A,B' keys."""
    n = len(out_names)
    S = np.zeros((f_grid.size, n, n), dtype=np.complex128)
    oports = {nm: port_list(model.outputs)[model.output_names.index(nm)] for nm in out_names}

    def values(value: Any, key: str, unit: u.UnitBase, real: bool) -> np.ndarray:
        if isinstance(value, FrequencySeries):
            scale = 1.0 if value.yunits == _DIMLESS else _scale_to(value, unit, f"noise[{key!r}]")
            fv = np.asarray(value.f)
            if f_grid.min() < fv.min() * (1 - 1e-9) or f_grid.max() > fv.max() * (1 + 1e-9):
                raise ParameterError(f"noise[{key!r}] covers {fv.min()!r}…{fv.max()!r} Hz but the fit "
                                     f"needs {f_grid.min()!r}…{f_grid.max()!r} Hz")
            y = np.asarray(value.y) * scale
            out = np.interp(f_grid, fv, y.real) + (0.0 if real else 1j * np.interp(f_grid, fv, y.imag))
            return np.asarray(out)
        if isinstance(value, u.Quantity):
            try:
                value = value.to_value(unit)
            except u.UnitConversionError:
                raise UnitsError(f"noise[{key!r}] in [{format_unit(value.unit)}] needs "
                                 f"[{format_unit(unit)}]") from None
        try:
            v = complex(value)
        except (TypeError, ValueError):
            raise ParameterTypeError(f"noise[{key!r}]={value!r} must be a PSD level, a FrequencySeries "
                                     "or a TimeSeries (noise-only data)") from None
        return np.full(f_grid.size, v.real if real else v)

    seen = set()
    for key, value in noise.items():
        if not isinstance(key, str):
            raise ParameterTypeError(f"noise key {key!r} must be a string")
        if "," in key:
            a_name, b_name = (s.strip() for s in key.split(",", 1))
            a = _out_index(a_name, out_names, model, key)
            b = _out_index(b_name, out_names, model, key)
            vals = values(value, key, oports[out_names[a]].units * oports[out_names[b]].units / u.Hz, False)
            S[:, a, b] = vals
            S[:, b, a] = np.conj(vals)
        else:
            a = _out_index(key, out_names, model, key)
            vals = values(value, key, oports[out_names[a]].units ** 2 / u.Hz, True)
            if np.any(vals.real <= 0):
                raise ParameterError(f"noise[{key!r}]: the PSD must be positive")
            S[:, a, a] = vals.real
            seen.add(a)
    missing = [out_names[i] for i in range(n) if i not in seen]
    if missing:
        raise ParameterError(f"noise gives no PSD for output(s) {', '.join(missing)}")
    return S


def _out_index(name: str, out_names: list[str], model: Any, key: str) -> int:
    try:
        idx = resolve(name, model.outputs, "output")
    except ParameterError:
        raise ParameterError(f"noise[{key!r}]: {name!r} is not an output of the model"
                             f"{suggest(name, list(model.output_names))}") from None
    full = model.output_names[idx[0]] if len(idx) == 1 else None
    if full not in out_names:
        raise ParameterError(f"noise[{key!r}]: {name!r} is not a measured output of the experiments "
                             f"({', '.join(out_names)})")
    return out_names.index(full)


def build_problem(model: Any, experiments: Any, noise: Any, names: Sequence[str], x0: np.ndarray,
                  *, f: Any = None, likelihood: str = "whittle", win: Any = None, navs: int = 4,
                  noise_settings: dict | None = None, kernel: str = "auto"
                  ) -> tuple[_fdomain.Problem, dict[str, Any]]:
    """The frequency-domain problem and a JSON summary of how it was prepared."""
    if likelihood not in LIKELIHOODS:
        raise ParameterError(f"likelihood={likelihood!r} must be one of {', '.join(LIKELIHOODS)}")
    exps = _experiments(model, experiments)
    in_global: list[int] = []
    out_global: list[int] = []
    for e in exps:
        for _, i, _, _ in e["inputs"]:
            if i not in in_global:
                in_global.append(i)
        for _, o, _, _ in e["outputs"]:
            if o not in out_global:
                out_global.append(o)
    if not in_global:
        raise ParameterError("the experiments inject nothing (no inputs): there is nothing to identify")
    settings = dict(noise_settings or {})
    if likelihood == "marginal" and noise is not None:
        raise ParameterError("likelihood='marginal' marginalises the noise: give noise=None")
    if likelihood == "whittle" and noise is None:
        raise ParameterError("give noise: noise-only series {output: TimeSeries} or PSDs {output: level}")
    noise_list = None
    if likelihood == "whittle":
        if isinstance(noise, Mapping):
            noise_list = [noise] * len(exps)
        elif isinstance(noise, Sequence) and not isinstance(noise, str) and len(noise) == len(exps) and \
                all(isinstance(n, Mapping) for n in noise):
            noise_list = list(noise)
        else:
            raise ParameterTypeError("noise must be a dict (for all experiments) or a list of dicts, one "
                                     "per experiment: {output: TimeSeries | PSD level | FrequencySeries}")
    from pyltpda.validation import one_of

    kernel = one_of(kernel, "kernel", ("auto", *_freqresp.METHODS), opname="sysid")
    evaluator = _fdomain.SSMEvaluator(model._recipe, model._fixed, model.timestep, names, in_global,
                                      out_global, {}, kernel="lu" if kernel == "auto" else kernel)
    grids: list[np.ndarray] = []
    grid_keys: list[tuple] = []
    fexps: list[_fdomain.Experiment] = []
    summary: dict[str, Any] = {"likelihood": likelihood, "experiments": [], "window": str(win or "rectangular")}
    nres = 0
    for k, e in enumerate(exps):
        fs, N = e["fs"], e["N"]
        L = N if likelihood == "whittle" else N // int(navs)
        if likelihood == "marginal" and L < 4:
            raise ParameterError(f"navs={navs!r} leaves segments of {L} samples")
        bins = _band(f, fs, N, L)
        freqs = bins * fs / L
        key = (fs, L, tuple(bins.tolist()))
        if key in grid_keys:
            g = grid_keys.index(key)
        else:
            grid_keys.append(key)
            grids.append(_freqresp.points(freqs, model.timestep))
            g = len(grids) - 1
        w = _window(win, L)
        in_cols = np.array([in_global.index(i) for _, i, _, _ in e["inputs"]], dtype=np.int64)
        out_cols = np.array([out_global.index(o) for _, o, _, _ in e["outputs"]], dtype=np.int64)
        out_names = [nm for nm, _, _, _ in e["outputs"]]

        def dft(ts: TimeSeries, scale: float, L: int = L, w: np.ndarray = w, bins: np.ndarray = bins
                ) -> np.ndarray:
            y = np.asarray(ts.y, dtype=np.float64) * scale
            if likelihood == "whittle":
                return np.fft.rfft(w * y)[bins]
            nseg = len(y) // L
            segs = y[:nseg * L].reshape(nseg, L) * w
            return np.fft.rfft(segs, axis=1)[:, bins]

        if likelihood == "whittle":
            S_in = np.column_stack([dft(ts, sc) for _, _, ts, sc in e["inputs"]]) if e["inputs"] \
                else np.zeros((bins.size, 0), complex)
            Y_out = np.column_stack([dft(ts, sc) for _, _, ts, sc in e["outputs"]])
            assert noise_list is not None
            nz = noise_list[k]
            if nz and all(isinstance(v, TimeSeries) for v in nz.values()):
                Sn = _noise_psd_from_series(nz, out_names, model, settings, freqs)
                how = "estimated"
            else:
                if any(isinstance(v, TimeSeries) for v in nz.values()):
                    raise ParameterTypeError("noise: give either noise-only TimeSeries or PSD models, "
                                             "not a mixture")
                Sn = _noise_psd_from_model(nz, out_names, model, freqs)
                how = "model"
            sw2 = float(np.sum(w * w))
            Sigma = (fs * sw2 / 4.0) * np.swapaxes(Sn, 1, 2)
            Linv = _fdomain.whitening(Sigma, freqs, out_names)
            fexps.append(_fdomain.Experiment(g, in_cols, out_cols, S_in, Y_out, Linv))
            nres += Y_out.size
        else:
            S_in = np.stack([dft(ts, sc) for _, _, ts, sc in e["inputs"]], axis=-1)
            Y_out = np.stack([dft(ts, sc) for _, _, ts, sc in e["outputs"]], axis=-1)
            if Y_out.shape[0] < len(out_names):
                raise ParameterError(f"likelihood='marginal' needs navs ≥ the number of outputs "
                                     f"({len(out_names)}); navs={navs!r}")
            how = "marginalised"
            fexps.append(_fdomain.Experiment(g, in_cols, out_cols, S_in, Y_out, None))
            nres += Y_out.shape[1] * Y_out.shape[2]
        summary["experiments"].append({
            "inputs": [nm for nm, _, _, _ in e["inputs"]], "outputs": out_names, "fs": fs,
            "nsamples": N, "nfreq": int(bins.size), "f1": float(freqs[0]), "f2": float(freqs[-1]),
            "noise": how})
    problem = _fdomain.Problem(evaluator, grids, fexps, likelihood=likelihood, navs=int(navs),
                               nres=nres)
    if kernel == "auto":
        evaluator.kernel, err = _fdomain.choose_kernel(evaluator, x0, grids)
        summary["kernel_check"] = err if np.isfinite(err) else None
    summary["kernel"] = evaluator.kernel
    if likelihood == "whittle":
        summary["noise_settings"] = dict(settings.items())
    else:
        summary["navs"] = int(navs)
    # the model must be stable at the start point
    core = evaluator.core(x0)
    if not _freqresp.is_stable(core.A, model.timestep):
        lam = np.linalg.eigvals(core.A)
        worst = lam[np.argmax(lam.real if model.timestep == 0 else np.abs(lam))]
        where = "with a pole at s=" if model.timestep == 0 else "with a pole at |z|="
        val = worst if model.timestep == 0 else abs(worst)
        raise ParameterError(f"the model is unstable at x0={dict(zip(names, x0.tolist(), strict=True))!r} "
                             f"({where}{val:.6g})")
    return problem, summary
