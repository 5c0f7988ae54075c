"""The validation matrix: every registered operation × each parameter × wrong values.

Built from the registry: each operation has one valid call (``CALLS``); each of its parameters is
replaced in turn by wrong-typed and out-of-range values (``bad_values``: per operation and
parameter, per parameter name, else by annotation).  Every such call must raise a pyltpda error
whose message names the parameter.  Parameters that legitimately accept anything are listed in
``PERMISSIVE`` with the reason; a "bad" value that is in fact valid is listed in ``ACCEPTED`` with
the reason, and must succeed.  There is no list of known gaps: every other case must pass.  A new
operation without an entry in ``CALLS`` fails ``test_every_operation_has_a_valid_call``.
"""

from __future__ import annotations

import inspect
import math
import re
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

import pyltpda as lt
from pyltpda.errors import PyltpdaError
from pyltpda.history.registry import registry

T0 = "2016-03-01T12:00:00"
HUGE = 10**12

# -- fixtures built once (small: the whole matrix runs in a few seconds) --------------------------

_cache: dict[str, Any] = {}


def obj(kind: str) -> Any:
    if kind not in _cache:
        _cache[kind] = _make(kind)
    return _cache[kind]


def _make(kind: str) -> Any:
    if kind == "ts":
        return lt.TimeSeries.randn(fs=10, nsecs=100, seed=1, t0=T0, yunits="m", name="a")
    if kind == "tsd":
        return lt.TimeSeries.randn(fs=10, nsecs=10, seed=3, t0=T0, name="d").scale(0.1)
    if kind == "ts2":
        return lt.TimeSeries.randn(fs=10, nsecs=100, seed=2, t0=T0, yunits="m", name="b")
    if kind == "spec":
        return obj("ts").psd()
    if kind == "xy":
        return lt.XYData([1.0, 3.0, 2.0, 5.0], x=[1.0, 2.0, 3.0, 4.0], name="xy")
    if kind == "cd":
        return lt.CData([1.0, 2.0, 3.0], name="c")
    if kind == "pz":
        return lt.PZModel(gain=2.0, poles=[(1.0, 5.0)], zeros=[0.1], name="pz")
    if kind == "rat":
        return lt.Rational([1.0], [1.0, 1.0], name="rat")
    if kind == "miir":
        return lt.MIIR.lowpass(order=2, fc=1.0, fs=10.0, iunits="m", ounits="m")
    if kind == "mfir":
        return lt.MFIR.lowpass(ntaps=11, fc=1.0, fs=10.0, iunits="m", ounits="m")
    if kind == "ssm":
        return lt.ssm_model("SMD")
    if kind == "dssm":
        return lt.ssm_model("SMD").discretize(0.1)
    if kind == "fit_d":  # a decaying series with uncertainties, and a regressor, for curve fits
        t = np.arange(0, 10, 0.1)
        noise = np.random.default_rng(9).normal(0, 0.01, t.size)
        return lt.TimeSeries(2 * np.exp(-t / 3) + noise, fs=10, yunits="V", dy=np.full(t.size, 0.01), name="d")
    if kind == "fit_T":
        return lt.TimeSeries(np.random.default_rng(8).normal(size=100), fs=10, yunits="K", name="T")
    if kind == "fit_S":
        return lt.TimeSeries.randn(fs=1.0, nsecs=256, seed=4).psd(nfft=64, olap=0)
    if kind == "fit_sys":  # (model, experiment, noise) of a small system identification
        m = lt.ssm_model("HARMONIC_OSC_1D", K=0.1, VBETA=0.1).discretize(0.1)
        inj = lt.TimeSeries.sine(fs=10, nsecs=100, f=0.2, yunits="N")
        out = m.simulate({"COMMAND.Force": inj}, noise={"NOISE.readout": 1e-4}, seed=1)
        return m, {"inputs": {"COMMAND.Force": inj}, "outputs": dict(out)}, {"HARMONIC_OSC_1D.position": 2e-5}
    if kind == "fit_pest":
        return lt.polyfit(obj("fit_d"), 1)
    if kind == "tf":  # a measured transfer function for the fits
        return obj("pz").resp(f1=0.01, f2=4.0, nf=30)
    raise KeyError(kind)


def ts():
    return obj("ts")


C = tuple[tuple[Any, ...], dict[str, Any]]

#: One valid call per operation: (positional args, keyword args).
CALLS: dict[str, Callable[[], C]] = {
    "Pest": lambda: (([1.0, 2.0], ["a", "b"]), {}),
    "linfit": lambda: ((obj("fit_T"), obj("fit_d")), {}),
    "polyfit": lambda: ((obj("fit_d"),), {"order": 1}),
    "lscov": lambda: ((obj("fit_d"), [obj("fit_T")]), {"constant": True}),
    "xfit": lambda: ((obj("fit_d"), "A*exp(-t/tau)"), {"p0": {"A": 1.0, "tau": 1.0}}),
    "fit_psd": lambda: ((obj("fit_S"), "A**2"), {"p0": [1.0]}),
    "sysid": lambda: ((*obj("fit_sys"), ["K"], [0.1]), {"f": (0.05, 1.0)}),
    "crb": lambda: ((*obj("fit_sys"), ["K"], [0.1]), {"f": (0.05, 1.0)}),
    "mcmc": lambda: ((*obj("fit_sys"), ["K"], [0.1]), {"f": (0.05, 1.0), "nsamples": 40, "chains": 1,
                                                         "seed": 1, "workers": 1, "burnin": 10}),
    "pest_to_model": lambda: ((obj("fit_pest"),), {}),
    "CData": lambda: (([1.0, 2.0],), {}),
    "FilterBank": lambda: (([obj("miir"), obj("miir")],), {}),
    "FrequencySeries": lambda: (([1.0, 2.0],), {"f": [1.0, 2.0]}),
    "MFIR": lambda: (([0.5, 0.5],), {"fs": 10.0}),
    "MIIR": lambda: ((), {"b": [1.0, 0.5], "a": [1.0], "fs": 10.0}),
    "PZModel": lambda: ((), {"gain": 1.0, "poles": [1.0]}),
    "ParFrac": lambda: (([1.0], [-1.0]), {}),
    "Rational": lambda: (([1.0], [1.0, 1.0]), {}),
    "SSM": lambda: ((), {"A": [[-1.0]], "B": [[1.0]], "C": [[1.0]], "D": [[0.0]]}),
    "TimeSeries": lambda: (([1.0, 2.0],), {"fs": 1.0}),
    "Timespan": lambda: ((T0,), {"duration": 10.0}),
    "XYData": lambda: (([1.0, 2.0],), {"x": [1.0, 2.0]}),
    "add": lambda: ((ts(), ts()), {}),
    "sub": lambda: ((ts(), ts()), {}),
    "mul": lambda: ((ts(), ts()), {}),
    "div": lambda: ((ts(), 2.0), {}),
    "pow": lambda: ((ts(), 2.0), {}),
    "neg": lambda: ((ts(),), {}),
    "asd": lambda: ((ts(),), {}),
    "psd": lambda: ((ts(),), {}),
    "cpsd": lambda: ((ts(), obj("ts2")), {}),
    "tfe": lambda: ((ts(), obj("ts2")), {}),
    "cohere": lambda: ((ts(), obj("ts2")), {}),
    "spectrogram": lambda: ((ts(),), {"nfft": 100}),
    "lpsd": lambda: ((ts(),), {"jdes": 50}),
    "lcpsd": lambda: ((ts(), obj("ts2")), {"jdes": 50}),
    "ltfe": lambda: ((ts(), obj("ts2")), {"jdes": 50}),
    "lcohere": lambda: ((ts(), obj("ts2")), {"jdes": 50}),
    "getdof": lambda: ((obj("spec"),), {}),
    "psdconf": lambda: ((obj("spec"),), {}),
    "linedetect": lambda: ((obj("spec"),), {}),
    "bin_data": lambda: ((obj("spec"),), {"resolution": 10.0}),
    "chirp": lambda: ((), {"fs": 10.0, "nsecs": 10.0, "f0": 0.1, "f1": 1.0}),
    "sine": lambda: ((), {"fs": 10.0, "nsecs": 10.0, "f": 1.0}),
    "square": lambda: ((), {"fs": 10.0, "nsecs": 10.0, "f": 1.0}),
    "randn": lambda: ((), {"fs": 10.0, "nsecs": 10.0, "seed": 1}),
    "zeros": lambda: ((), {"fs": 10.0, "nsecs": 10.0}),
    "ones": lambda: ((), {"fs": 10.0, "nsecs": 10.0}),
    "from_expression": lambda: (("t",), {"fs": 10.0, "nsecs": 10.0}),
    "from_text": lambda: ((np.frombuffer(b"0 1\n1 2\n2 3\n", dtype=np.uint8),), {}),
    "common_interval": lambda: (([ts(), obj("ts2")],), {}),
    "consolidate": lambda: (([ts(), obj("ts2")],), {}),
    "join": lambda: (([ts().split(times=[0, 50])[0], ts().split(times=[50, 100])[0]],), {}),
    "delay": lambda: ((ts(), 0.25), {}),
    "detrend": lambda: ((ts(),), {}),
    "diff": lambda: ((ts(),), {}),
    "downsample": lambda: ((ts(), 2), {}),
    "upsample": lambda: ((ts(), 2), {}),
    "pre_dsmean": lambda: ((ts(), 2), {}),
    "resample": lambda: ((ts(), 5.0), {}),
    "fixfs": lambda: ((ts(), 5.0), {}),
    "interp": lambda: ((ts(),), {"fs": 5.0}),
    "interpmissing": lambda: ((ts(),), {}),
    "gapfilling": lambda: ((ts(),), {"gaps": [(10.0, 20.0)]}),
    "heterodyne": lambda: ((ts(), 1.0), {}),
    "integrate": lambda: ((ts(),), {}),
    "find": lambda: ((ts(), "y > 0"), {}),
    "offset": lambda: ((ts(), 1.0), {}),
    "scale": lambda: ((ts(), 2.0), {}),
    "pad": lambda: ((ts(),), {"before": 3, "after": 2}),
    "zeropad": lambda: ((ts(),), {}),
    "removeval": lambda: ((ts(),), {}),
    "select": lambda: ((ts(), [0, 1, 2]), {}),
    "smoother": lambda: ((ts(),), {}),
    "sort": lambda: ((obj("xy"),), {}),
    "spikecleaning": lambda: ((ts(),), {"seed": 1}),
    "split": lambda: ((ts(),), {"times": [10.0, 20.0]}),
    "timeaverage": lambda: ((ts(),), {"start": 0.0, "duration": 10.0, "repetitions": 3, "period": 20.0}),
    "timeshift": lambda: ((ts(),), {"offset": 1.0}),
    "pre_timespan_of": lambda: ((ts(),), {}),
    "set_name": lambda: ((ts(), "n"), {}),
    "set_description": lambda: ((ts(), "d"), {}),
    "set_yunits": lambda: ((ts(), "V"), {}),
    "to_units": lambda: ((ts(), "mm"), {}),
    "unwrap": lambda: ((obj("tsd"),), {}),
    "fftfilt": lambda: ((ts(), obj("mfir")), {}),
    "filter": lambda: ((ts(), obj("miir")), {}),
    "filtfilt": lambda: ((ts(), obj("miir")), {}),
    "mfir_from_model": lambda: ((obj("pz"),), {"fs": 10.0, "ntaps": 16}),
    "mfir_from_response": lambda: ((lt.FrequencySeries(np.ones(33), f=np.linspace(0, 5, 33)),),
                                   {"ntaps": 17, "fs": 10.0}),
    "miir_from_model": lambda: ((obj("pz"),), {"fs": 10.0}),
    "model_from_zpk": lambda: (([], [-1.0], 1.0), {}),
    "model_inverse": lambda: ((obj("rat"),), {}),
    "model_parallel": lambda: ((obj("pz"), obj("pz")), {}),
    "model_series": lambda: ((obj("pz"), obj("pz")), {}),
    "simplify": lambda: ((obj("pz"),), {}),
    "to_parfrac": lambda: ((obj("pz"),), {}),
    "to_pzmodel": lambda: ((obj("rat"),), {}),
    "to_rational": lambda: ((obj("pz"),), {}),
    "resp": lambda: ((obj("pz"),), {"nf": 10}),
    "sdomain_fit": lambda: ((obj("tf"),), {"max_order": 4, "n_iter": 5}),
    "zdomain_fit": lambda: ((obj("miir").resp(nf=30),), {"fs": 10.0, "max_order": 4, "n_iter": 5}),
    "ssm_model": lambda: (("SMD",), {}),
    "ssm_append": lambda: ((obj("ssm"), lt.ssm_model("SIMPLE_PENDULUM")), {}),
    "ssm_assemble": lambda: ((obj("ssm"),), {}),
    "ssm_bode": lambda: ((obj("ssm"),), {"f": [0.1, 1.0]}),
    "ssm_discretize": lambda: ((obj("ssm"), 0.1), {}),
    "ssm_from_model": lambda: ((obj("pz"),), {}),
    "ssm_minreal": lambda: ((obj("ssm"),), {}),
    "ssm_parallel": lambda: ((lt.SSM.from_model(obj("pz"), name="A", states="SA"),
                              lt.SSM.from_model(obj("pz"), name="C", states="SC")), {}),
    "ssm_series": lambda: ((lt.SSM.from_model(obj("pz"), name="A", states="SA"),
                            lt.SSM.from_model(obj("pz"), name="B", inputs="OUTPUT.out",
                                              outputs="OUT2.out", states="SB")), {}),
    "ssm_psd": lambda: ((obj("ssm"),), {"noise_psd": {"DIST_SMD.F": 1.0}, "f": [0.1, 1.0]}),
    "ssm_select": lambda: ((obj("ssm"),), {"outputs": ["SMD.OBS"]}),
    "ssm_set_parameters": lambda: ((obj("ssm"),), {"SMD_W": 0.3}),
    "ssm_simulate": lambda: ((obj("dssm"),), {"noise": {"DIST_SMD.F": 1.0}, "nsamples": 20,
                                               "seed": 1}),
    "ssm_to_miir": lambda: ((obj("dssm"),), {"inputs": ["CMD.F"]}),
    "ssm_to_pzmodel": lambda: ((obj("ssm"),), {"inputs": ["CMD.F"]}),
    "ssm_to_rational": lambda: ((obj("ssm"),), {"inputs": ["CMD.F"]}),
    "import_ltpda": lambda: ((), {"kind": "CData", "data": {"y": np.array([1.0, 2.0]), "yunits": "m"},
                                  "ltpda": {"class": "ao", "history": []}, "source": {"file": "-"}}),
    "as_type": lambda: ((ts(),), {"type_name": "TimeSeries"}),
    "lpf_dg_asd": lambda: ((lt.TimeSeries.randn(fs=10, nsecs=2000, seed=1, yunits="m s^-2"),), {}),
    "lpf_ifo2acc": lambda: ((lt.TimeSeries(np.zeros(200), fs=10, yunits="m"),
                             lt.TimeSeries(np.zeros(200), fs=10, yunits="m")), {}),
    "lpf_injection": lambda: (("x12",), {"gaps": 100.0}),
    "lpf_requirement": lambda: (("LPF", [3e-3]), {}),
    "lpf_tf_bode": lambda: (("GUIDANCE.ifo_x12", "DELAY_IFO.x12"), {"f": [1e-2, 1e-1]}),
    **{f"mfir_{k}": (lambda k=k: ((), {"ntaps": 11, "fs": 10.0,
                                       "fc": [1.0, 2.0] if k.startswith("band") else 1.0}))
       for k in ("lowpass", "highpass", "bandpass", "bandreject")},
    **{f"miir_{k}": (lambda k=k: ((), {"order": 2, "fs": 10.0,
                                       "fc": [1.0, 2.0] if k.startswith("band") else 1.0}))
       for k in ("lowpass", "highpass", "bandpass", "bandreject")},
    **{k: (lambda: ((ts(),), {})) for k in ("max", "mean", "median", "min", "rms", "std", "sum", "var")},
    **{k: (lambda: ((obj("tsd"),), {})) for k in ("abs", "angle", "atan", "conj", "cos", "cosh", "exp",
                                                   "imag", "real", "sin", "sinh", "tan", "tanh",
                                                   "acos", "asin")},
    **{k: (lambda: ((obj("tsd").abs(),), {})) for k in ("log", "log10", "sqrt")},
}

# -- the bad values --------------------------------------------------------------------------------

WRONG_INT = [2.5, "3", True, math.inf]
WRONG_FLOAT = ["x", math.nan, True]
WRONG_CHOICE = ["nosuch", 3]
WRONG_BOOL = ["no", None]

#: Per parameter name (any operation), when the annotation does not say enough.
BY_NAME: dict[str, list[Any]] = {
    "name": [3], "description": [3],
    "yunits": ["nosuchunit", 3], "iunits": ["nosuchunit", 3], "ounits": ["nosuchunit", 3],
    "xunits": ["nosuchunit", 3], "units": ["nosuchunit", 3],
    "t0": ["yesterday", [1.0, 2.0]],
    "seed": [2.5, "x", -1],
    "progress": ["yes", 2],
    "win": ["nosuch", 3],
    "olap": [-1.0, 100.0, "x"],
    "fs": ["x", 0.0, -1.0, math.nan, math.inf],
    "nsecs": ["x", 0.0, -5.0],
    "nfft": [*WRONG_INT, 0, HUGE],
    "navs": [*WRONG_INT, 0],
    "jdes": [*WRONG_INT, 1, 10 ** 9],
    "kdes": [*WRONG_INT, 0],
    "kmin": [*WRONG_INT, 0],
    "lmin": [*WRONG_INT, -1],
    "fmin": ["x", -1.0], "fmax": ["x", -1.0],
    "nf": [*WRONG_INT, 0, 10 ** 8],
    "n_iter": [*WRONG_INT, 0, 10 ** 9],
    "min_order": [*WRONG_INT, -1], "max_order": [*WRONG_INT, 0, 10 ** 6],
    "fittol": ["x", -1.0], "msevartol": ["x", -1.0], "chi2tol": ["x", -1.0],
    "weights": ["nosuch", 3],
    "ntaps": [*WRONG_INT, 0, HUGE],
    "fc": ["x", [-1.0], 1e6],
    "gain": WRONG_FLOAT,
    "ripple": [*WRONG_FLOAT, -1.0], "attenuation": [*WRONG_FLOAT, -1.0], "atten": [*WRONG_FLOAT, -1.0],
    "passband": [*WRONG_FLOAT, 0.0, 1.0],
    "tol": ["x", -1.0, math.nan],
    "prewarp": ["x", -1.0],
    "padlen": [*WRONG_INT, -1],
    "state": ["x", 3],
    "dt": ["x", 0.0, -1.0],
    "pade_order": [*WRONG_INT, -1, 10 ** 6],
    "nsamples": [*WRONG_INT, 0, 10 ** 9],
    "x0": ["x"],
    "f": ["x", [-1.0], [math.nan]],
    "f1": ["x", -1.0], "f2": ["x", -1.0],
    "axis": [2.5, "x", 5],
    "conf": [*WRONG_FLOAT, 0.0, 100.0],
    "thresh": WRONG_FLOAT, "bw": [*WRONG_INT, 0], "n": [*WRONG_INT, 0],
    "fsearch": ["x", [1.0]],
    "delay": [*WRONG_FLOAT, math.inf],
    "resolution": ["x", 0.0, -1.0],
    "edges": ["x"],
    "xmin": ["x"], "xmax": ["x"],
    "kspike": [*WRONG_FLOAT, 0.0],
    "width": [*WRONG_INT, 0, HUGE],
    "d": ["x", -1.0],
    "npoints": [*WRONG_INT, 0],
    "gaps": ["x", 3],
    "indices": ["x", 2.5, [10**6]],
    "condition": [3, "nosuch > 0"],
    "discont": ["x", -1.0],
    "initial": ["nosuch", 3],
    "value": ["x"],
    "offset": ["x", math.nan],
    "bandwidth": ["x", -1.0],
    "duty": [*WRONG_FLOAT, 2.0],
    "amplitude": WRONG_FLOAT, "phase": WRONG_FLOAT, "sigma": [*WRONG_FLOAT, -1.0],
    "mean": WRONG_FLOAT,
    "f0": WRONG_FLOAT,
    "t1": ["x", -1.0],
    "tolerance": ["x", -1.0],
    "duration": ["x", -1.0, 0.0],
    "period": ["x", -1.0, 0.0],
    "repetitions": [*WRONG_INT, 0, HUGE],
    "skip": ["x", math.nan],
    "chunks": [*WRONG_INT, 0, HUGE],
    "samples": ["x", [2.5, 4]],
    "times": ["x", [5.0]],
    "x": ["x"],
    "frequencies": ["x"],
    "timespans": ["x", 3],
    "before": [*WRONG_INT, -1, HUGE], "after": [*WRONG_INT, -1, HUGE],
    "factor": [*WRONG_INT, 0, 10 ** 6],
    "phase_": [],
    "k": WRONG_FLOAT,
    "toffset": WRONG_FLOAT,
    "dy": ["x", -1.0],
    "connect": ["x", 3],
    "noise": ["x", 3],
    "noise_cov": ["x"],
    "noise_psd": ["x"],
    "constants": ["x", 3],
    "inputs": [3, "NOSUCH.port"], "outputs": [3, "NOSUCH.port"], "states": [3, "NOSUCH.port"],
    "columns": ["x", (5, 6)],
    "delimiter": [3], "comments": [3],
    "skiprows": [*WRONG_INT, -1],
}

#: Per (operation, parameter): where one name means different things.
SPECIFIC: dict[tuple[str, str], list[Any]] = {
    ("zeropad", "factor"): ["x", 0.5, math.nan, 10**6],
    ("zeropad", "n"): [*WRONG_INT, HUGE],
    ("scale", "factor"): ["x"],
    ("upsample", "factor"): [*WRONG_INT, 0, 10 ** 6],
    ("upsample", "phase"): [*WRONG_INT, -1, 5],
    ("resample", "fs"): ["x", 0.0, -1.0, math.nan, 1e12],
    ("fixfs", "fs"): ["x", 0.0, -1.0, math.nan, 1e12],
    ("interp", "fs"): ["x", 0.0, -1.0, math.nan, 1e12],
    ("interp", "x"): ["x", [math.nan]],
    ("delay", "order"): [*WRONG_INT, 0, 10 ** 9],
    ("heterodyne", "order"): [*WRONG_INT, 0, 10 ** 6],
    ("heterodyne", "downsample"): [*WRONG_INT, 0, HUGE],
    ("heterodyne", "f0"): [*WRONG_FLOAT, -1.0, 100.0],
    ("spikecleaning", "order"): [*WRONG_INT, 0, 10 ** 6],
    ("spikecleaning", "fc"): ["x", -1.0, 100.0],
    ("diff", "order"): [*WRONG_INT, -1, 10 ** 6],
    ("diff", "m"): WRONG_FLOAT,
    ("detrend", "order"): [*WRONG_INT, -2, 10 ** 6],
    ("downsample", "offset"): [*WRONG_INT, -1, 5000],
    ("chirp", "fs"): ["x", 0.0, math.nan, 1e9],
    ("from_expression", "fs"): ["x", 0.0, math.nan, 1e6],
    ("from_expression", "nsecs"): ["x", 0.0, 2e9],
    ("from_expression", "expression"): [3, "nosuch(t)"],
    ("randn", "nsecs"): ["x", 0.0, 2.0**34],
    ("zeros", "nsecs"): ["x", 0.0, 2.0**34],
    ("ones", "nsecs"): ["x", 0.0, 2.0**34],
    ("ssm_simulate", "nsecs"): ["x", -1.0, 1e9],
    ("ssm_discretize", "method"): WRONG_CHOICE,
    ("sdomain_fit", "fittol"): ["x", -1.0],
    ("timeaverage", "repetitions"): [*WRONG_INT, 0, HUGE],
    ("timeaverage", "start"): ["x"],
    ("timeshift", "offset"): ["x", math.nan, math.inf],
    ("resp", "f"): ["x", [-1.0], [math.nan], np.zeros(10**6)],
    ("spectrogram", "nfft"): [*WRONG_INT, 0, HUGE],
    ("removeval", "values"): ["x"],
    ("removeval", "nan"): WRONG_BOOL, ("removeval", "inf"): WRONG_BOOL,
    ("bin_data", "method"): WRONG_CHOICE, ("bin_data", "spread"): WRONG_CHOICE,
    ("ssm_model", "name"): [3, "NOSUCH"],
    ("linedetect", "n"): [*WRONG_INT, 0],
    ("consolidate", "fs"): ["x", 0.0, -1.0, 1e12],
    ("ssm_set_parameters", "values"): [],
    ("MIIR", "fs"): ["x", 0.0, math.nan], ("MFIR", "fs"): ["x", 0.0, math.nan],
    ("mfir_from_response", "fs"): ["x", 0.0, math.nan],
    ("FrequencySeries", "fs"): ["x", 0.0, math.nan],
    ("TimeSeries", "fs"): ["x", 0.0, math.nan],
    ("zdomain_fit", "fs"): ["x", 0.0, math.nan],
    ("MIIR", "b"): [3, "x", [math.nan]], ("MIIR", "a"): [3, "x", [0.0, 1.0]],
    ("lpf_injection", "gaps"): ["x", 3, -1.0],
}

#: Parameters that accept any value of their kind, with the reason (no bad value to try).
PERMISSIVE: dict[tuple[str, str] | str, str] = {
    # the data objects an operation works on are checked by their own type tests below
    "phase_": "placeholder",
}

#: Parameters that hold the operation's input objects (checked with a non-object value).
OBJECT_PARAMS = {"ts", "obj", "other", "a", "b", "spectrum", "model", "models", "fseries", "series",
                 "objects", "filters", "response", "f_filter"}


def bad_values(opname: str, pname: str, param: inspect.Parameter) -> list[Any]:
    if (opname, pname) in SPECIFIC:
        return SPECIFIC[(opname, pname)]
    if pname in BY_NAME:
        return BY_NAME[pname]
    ann = str(param.annotation)
    if ann.startswith("int"):
        return WRONG_INT
    if ann.startswith("float"):
        return WRONG_FLOAT
    if ann.startswith("bool"):
        return WRONG_BOOL if "None" not in ann else ["no", 2]
    if ann.startswith("str"):
        return WRONG_CHOICE
    return []


#: Cases whose "bad" value is in fact valid, with the reason; each is run and must succeed
#: (``test_the_accepted_values_are_accepted``).
ACCEPTED: dict[str, str] = {
    "add-a-0": "a number operand is valid: 3 + ts",
    "add-b-0": "a number operand is valid: ts + 3",
    "sub-a-0": "a number operand is valid: 3 - ts",
    "sub-b-0": "a number operand is valid: ts - 3",
    "mul-a-0": "a number operand is valid: 3 * ts",
    "mul-b-0": "a number operand is valid: ts * 3",
    "div-b-0": "a number operand is valid: ts / 3",
    "pow-b-0": "a number exponent is valid: ts ** 3",
    "model_series-b-0": "a number is a gain: model * 3",
    "integrate-initial-1": "initial=3 is a valid number (the running integral's start value)",
    "lpsd-jdes-4": "jdes=1 is valid: a single frequency bin",
    "lcpsd-jdes-4": "jdes=1 is valid: a single frequency bin",
    "ltfe-jdes-4": "jdes=1 is valid: a single frequency bin",
    "lcohere-jdes-4": "jdes=1 is valid: a single frequency bin",
    "from_expression-fs-3": "fs=1e6 Hz over nsecs=10 s is 1e7 samples, within the size limit",
    "Timespan-duration-2": "duration=0 is valid: a Timespan of one instant",
    "MIIR-b-0": "b=3 is a valid numerator: a pure gain of 3",
    "MIIR-a-0": "a=3 is a valid denominator: the numerator divided by 3",
    "lpf_injection-gaps-1": "gaps=3 is a valid duration: 3 s between bursts (not gapfilling's intervals)",
    "chirp-f1-1": "f1=-1 Hz is valid for a linear sweep (the frequency passes through 0, as "
                  "scipy.signal.chirp); the logarithmic and hyperbolic sweeps refuse it",
    "ssm_from_model-inputs-1": "inputs='NOSUCH.port' names the new model's input port: any 'BLOCK.port'",
    "ssm_from_model-outputs-1": "outputs='NOSUCH.port' names the new model's output port: any 'BLOCK.port'",
}


#: Categories whose area has its own complete matrix (it asserts that every operation of the
#: category and every parameter is in it), so they are not repeated here.
OWN_MATRIX = {"noise": "tests/noise/test_noise_validation.py"}


def _matrix_ops() -> dict[str, Any]:
    return {n: op for n, op in registry().items() if op.category not in OWN_MATRIX}


def _cases(accepted: bool = False) -> list[Any]:
    cases = []
    for opname, op in sorted(_matrix_ops().items()):
        for pname, param in op.signature.parameters.items():
            if param.kind is inspect.Parameter.VAR_KEYWORD or (opname, pname) in PERMISSIVE \
                    or pname in PERMISSIVE:
                continue
            values = [3] if pname in OBJECT_PARAMS and (opname, pname) not in SPECIFIC \
                else bad_values(opname, pname, param)
            for i, value in enumerate(values):
                cid = f"{opname}-{pname}-{i}"
                if (cid in ACCEPTED) is not accepted:
                    continue
                cases.append(pytest.param(opname, pname, value, id=cid))
    return cases


def _call(opname: str, pname: str, value: Any) -> Any:
    op = registry()[opname]
    args, kwargs = CALLS[opname]()
    names = list(op.signature.parameters)
    args = list(args)
    i = names.index(pname)
    if i < len(args) and op.signature.parameters[pname].kind is not inspect.Parameter.KEYWORD_ONLY:
        args[i] = value
    else:
        kwargs = {**kwargs, pname: value}
    return op.call(*args, **kwargs)


def test_every_operation_has_a_valid_call():
    missing = sorted(set(_matrix_ops()) - set(CALLS))
    assert not missing, f"add a valid call to CALLS for: {missing}"


@pytest.mark.parametrize("opname", sorted(CALLS))
def test_the_valid_calls_work(opname):
    op = registry()[opname]
    args, kwargs = CALLS[opname]()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        op.call(*args, **kwargs)


@pytest.mark.parametrize(("opname", "pname", "value"), _cases())
def test_a_bad_value_raises_a_pyltpda_error_naming_the_parameter(opname, pname, value):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(PyltpdaError) as exc:
            _call(opname, pname, value)
    assert re.search(rf"\b{re.escape(pname)}\b", str(exc.value)), \
        f"{opname}({pname}={value!r}): message does not name {pname!r}: {exc.value}"


@pytest.mark.parametrize(("opname", "pname", "value"), _cases(accepted=True))
def test_the_accepted_values_are_accepted(opname, pname, value):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        _call(opname, pname, value)


def test_the_lists_name_real_cases():
    ids = {p.id for p in _cases()} | {p.id for p in _cases(accepted=True)}
    assert not set(ACCEPTED) - ids, f"ACCEPTED names no case: {sorted(set(ACCEPTED) - ids)}"
