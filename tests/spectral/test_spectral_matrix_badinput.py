"""Bad input for every parameter of every spectral estimator: error class and a message naming it.

Also save/load, rebuild and to_script round trips of the Welch family over its parameters.
"""

import re

import numpy as np
import pytest

import pyltpda as lt
from _lpsd_reference import check_against, ref_plan
from pyltpda.errors import ParameterError, XAxisError

FS = 4.0


@pytest.fixture(scope="module")
def xy():
    return (lt.TimeSeries.randn(fs=FS, nsecs=100, seed=1, yunits="m", name="x"),
            lt.TimeSeries.randn(fs=FS, nsecs=100, seed=2, yunits="V", name="y"))


WELCH = {
    "psd": lambda x, y, **kw: x.psd(**kw),
    "asd": lambda x, y, **kw: x.asd(**kw),
    "cpsd": lambda x, y, **kw: x.cpsd(y, **kw),
    "tfe": lambda x, y, **kw: x.tfe(y, **kw),
    "cohere": lambda x, y, **kw: x.cohere(y, **kw),
}
LPSD = {
    "lpsd": lambda x, y, **kw: x.lpsd(**kw),
    "lcpsd": lambda x, y, **kw: x.lcpsd(y, **kw),
    "ltfe": lambda x, y, **kw: x.ltfe(y, **kw),
    "lcohere": lambda x, y, **kw: x.lcohere(y, **kw),
}
ALL = {**WELCH, **LPSD}

# (parameter, bad value): the message must contain "parameter=repr(value)"
COMMON_BAD = [("win", "nope"), ("win", 3), ("win", 2.5), ("win", None), ("win", {"psll": 100}),
              ("olap", 100), ("olap", 100.0), ("olap", -1), ("olap", -0.5), ("olap", 250),
              ("olap", "50"), ("olap", True), ("olap", float("nan")), ("olap", float("inf")),
              ("order", -2), ("order", 11), ("order", "1"), ("order", True), ("order", None)]
WELCH_BAD = [("nfft", 1), ("nfft", 0), ("nfft", -8), ("nfft", "64"), ("nfft", True),
             ("nfft", 10**5), ("navs", 0), ("navs", -3), ("navs", 2.5), ("navs", "4"), ("navs", False),
             ("navs", 10**5)]
LPSD_BAD = [("kdes", 0), ("kdes", -1), ("kdes", 2.5), ("kdes", "10"), ("kdes", True),
            ("jdes", 0), ("jdes", -10), ("jdes", "100"), ("jdes", None),
            ("kmin", 0), ("kmin", 1.5), ("kmin", "2"), ("kmin", True),
            ("lmin", -1), ("lmin", "0"), ("lmin", 401), ("lmin", 10**6),
            ("plan", "welch"), ("plan", 3), ("plan", None),
            ("fmin", 0), ("fmin", -0.1), ("fmin", 2.5), ("fmin", "0.1"), ("fmin", True),
            ("fmax", 0.0), ("fmax", -1.0), ("fmax", 100.0), ("fmax", "1"), ("fmax", float("nan"))]


def message_of(param, value):
    return re.escape(f"{param}={value!r}")


@pytest.mark.parametrize("est", list(ALL))
@pytest.mark.parametrize("param,value", COMMON_BAD)
def test_common_parameters(xy, est, param, value):
    extra = {"nfft": 64} if est in WELCH else {"jdes": 10}
    with pytest.raises(ParameterError, match=message_of(param, value)):
        ALL[est](*xy, **extra, **{param: value})


@pytest.mark.parametrize("est", list(WELCH))
@pytest.mark.parametrize("param,value", WELCH_BAD)
def test_welch_parameters(xy, est, param, value):
    with pytest.raises(ParameterError, match=message_of(param, value)):
        WELCH[est](*xy, **{param: value})


@pytest.mark.parametrize("est", list(LPSD))
@pytest.mark.parametrize("param,value", LPSD_BAD)
def test_lpsd_parameters(xy, est, param, value):
    kw = {"jdes": 10, param: value}
    with pytest.raises(ParameterError, match=message_of(param, value)):
        LPSD[est](*xy, **kw)


@pytest.mark.parametrize("est", ["psd", "lpsd"])
@pytest.mark.parametrize("value", ["dB", "psd2", 3, None, "PSDX"])
def test_scale(xy, est, value):
    extra = {"nfft": 64} if est == "psd" else {"jdes": 10}
    with pytest.raises(ParameterError, match=message_of("scale", value)):
        ALL[est](*xy, scale=value, **extra)


@pytest.mark.parametrize("est", ["cpsd", "lcpsd"])
@pytest.mark.parametrize("value", ["ASD", "AS", "dB", 1])
def test_cross_spectra_take_only_power_scales(xy, est, value):
    extra = {"nfft": 64} if est == "cpsd" else {"jdes": 10}
    with pytest.raises(ParameterError, match=message_of("scale", value)):
        ALL[est](*xy, scale=value, **extra)


@pytest.mark.parametrize("est,value", [(e, v) for e in ("psd", "cpsd", "lpsd", "lcpsd")
                                       for v in ("psd", "Ps", "asd", "aS")
                                       if e in ("psd", "lpsd") or v.upper() in ("PSD", "PS")])
def test_scale_is_case_insensitive(xy, est, value):
    extra = {"nfft": 64} if est in WELCH else {"jdes": 10}
    assert ALL[est](*xy, scale=value, **extra).procinfo["scale"] == value.upper()


@pytest.mark.parametrize("est", ["cohere", "lcohere"])
@pytest.mark.parametrize("value", ["X", "", "MSC", 1, None])
def test_coherence_type(xy, est, value):
    extra = {"nfft": 64} if est == "cohere" else {"jdes": 10}
    with pytest.raises(ParameterError, match=message_of("type", value)):
        ALL[est](*xy, type=value, **extra)


@pytest.mark.parametrize("est", list(ALL))
@pytest.mark.parametrize("psll", [5, 400, "high"])
def test_kaiser_psll(xy, est, psll):
    extra = {"nfft": 64} if est in WELCH else {"jdes": 10}
    with pytest.raises(ParameterError, match=message_of("psll", psll)):
        ALL[est](*xy, win={"name": "Kaiser", "psll": psll}, **extra)


@pytest.mark.parametrize("est", list(ALL))
def test_kaiser_without_psll(xy, est):
    extra = {"nfft": 64} if est in WELCH else {"jdes": 10}
    with pytest.raises(ParameterError, match="win='Kaiser' needs a PSLL"):
        ALL[est](*xy, win="Kaiser", **extra)


@pytest.mark.parametrize("est", list(WELCH))
def test_nfft_and_navs_together(xy, est):
    with pytest.raises(ParameterError, match=r"nfft=64 or navs=3, not both"):
        WELCH[est](*xy, nfft=64, navs=3)


@pytest.mark.parametrize("est", list(WELCH))
@pytest.mark.parametrize("order", [2, 5])
def test_order_needs_longer_segments(xy, est, order):
    with pytest.raises(ParameterError, match=f"order={order} needs nfft > {order}"):
        WELCH[est](*xy, nfft=order, order=order)


@pytest.mark.parametrize("est", list(LPSD))
def test_lpsd_order_needs_longer_segments(xy, est):
    with pytest.raises(ParameterError, match="order=3 needs segments longer than 3"):
        LPSD[est](*xy, jdes=10, order=3)  # the shortest bins near fs/2 have L = 2


@pytest.mark.parametrize("est", list(LPSD))
def test_band_order_and_ltpda_band(xy, est):
    with pytest.raises(ParameterError, match=r"fmin=1.0 must be < fmax=0.5"):
        LPSD[est](*xy, jdes=10, fmin=1.0, fmax=0.5)
    with pytest.raises(ParameterError, match="plan='ltpda' fixes the band"):
        LPSD[est](*xy, jdes=10, plan="ltpda", fmin=0.1)


@pytest.mark.parametrize("est", list(LPSD))
@pytest.mark.parametrize("kw,match", [
    ({"kmin": 10**6}, "kmin=1000000 puts the default fmin=3390.01 Hz"),
    ({"kmin": 10**6, "jdes": 1}, "kmin=1000000 puts the default fmin"),
    ({"kmin": 1000, "olap": 50.0}, "kmin=1000 puts the default fmin=5.005 Hz"),
    ({"fmax": 1e-3}, "fmax=0.001 must be above the default fmin=0.01339 Hz"),
    ({"fmax": 0.01, "olap": 0.0}, "fmax=0.01 must be above the default fmin=0.02 Hz"),
    ({"fmin": 2.0}, "fmin=2.0 must be < fmax=fs/2=2 Hz"),
])
def test_empty_band(xy, est, kw, match):
    # an empty band names the parameter that emptied it (it was blamed on jdes)
    kw = {"jdes": 10, **kw}
    with pytest.raises(ParameterError, match=re.escape(match)):
        LPSD[est](*xy, **kw)


@pytest.mark.parametrize("kw", [{"fmin": 2.0, "jdes": 1}, {"kmin": 200, "jdes": 5}, {"fmax": 0.02, "jdes": 3}])
def test_narrow_but_valid_bands(xy, kw):
    # bins, segment lengths and values against the suite's LPSD reference (tests/_lpsd_reference.py)
    x = xy[0]
    s = x.lpsd(**kw)
    assert len(s) == kw["jdes"] and np.all(s.f <= FS / 2)
    plan = {"kdes": 100, "kmin": 2, "lmin": 0, "olap": lt.Window("BH92", 8).rov, **kw}
    bins = ref_plan(len(x), FS, **plan)
    check_against(s, None, bins, x, x, "BH92", 0)


@pytest.mark.parametrize("est", list(ALL))
@pytest.mark.parametrize("bad", [np.ones(50), 3.0, None, "x"])
def test_inputs_that_are_not_series(xy, est, bad):
    x, _ = xy
    two = est not in ("psd", "asd", "lpsd")
    with pytest.raises(ParameterError, match=f"needs a TimeSeries, got {type(bad).__name__}"):
        if two:
            ALL[est](x, bad)
        else:
            getattr(lt.spectral, est)(bad)


@pytest.mark.parametrize("est", list(ALL))
@pytest.mark.parametrize("where", [0, 7, 399])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_data_names_the_sample(xy, est, where, bad):
    x, y = xy
    v = x.y.copy()
    v[where] = bad
    z = lt.TimeSeries(v, fs=FS, name="z")
    with pytest.raises(ParameterError, match=re.escape(f"y[{where}]={float(bad)!r}")):
        ALL[est](z, y) if est not in ("psd", "asd", "lpsd") else ALL[est](z, None)
    if est not in ("psd", "asd", "lpsd"):  # the other series is checked too
        with pytest.raises(ParameterError, match=re.escape(f"y[{where}]={float(bad)!r}")):
            ALL[est](x, z)


@pytest.mark.parametrize("est", list(ALL))
def test_too_short_and_complex(est):
    one = lt.TimeSeries([1.0], fs=FS)
    c = lt.TimeSeries(np.ones(64) + 1j, fs=FS)
    two = est not in ("psd", "asd", "lpsd")
    with pytest.raises(ParameterError, match=r"len\(data\)=1"):
        ALL[est](one, one) if two else ALL[est](one, None)
    with pytest.raises(ParameterError, match="complex"):
        ALL[est](c, c) if two else ALL[est](c, None)


@pytest.mark.parametrize("est", [e for e in ALL if e not in ("psd", "asd", "lpsd")])
def test_mismatched_pairs(xy, est):
    x, _ = xy
    with pytest.raises(XAxisError, match=r"ts.fs=4.0 Hz, other.fs=2.0"):
        ALL[est](x, lt.TimeSeries.randn(fs=2.0, nsecs=200, seed=3))
    with pytest.raises(XAxisError, match=r"len\(ts\)=400 != len\(other\)=399"):
        ALL[est](x, lt.TimeSeries(np.ones(399), fs=FS))


@pytest.mark.parametrize("kw", [{"nfft": 1}, {"nfft": 10**5}, {"order": 12}, {"scale": "X"}, {"olap": 100},
                                {"win": "nope"}, {"nfft": 2.5}])
def test_spectrogram_parameters(xy, kw):
    (param, value), = kw.items()
    with pytest.raises(ParameterError, match=message_of(param, value)):
        xy[0].spectrogram(**kw)


@pytest.mark.parametrize("conf", [0, 100, -5, 150, "95", None, True, float("nan")])
def test_psdconf_conf(xy, conf):
    with pytest.raises(ParameterError, match=message_of("conf", conf)):
        xy[0].psd(nfft=64).psdconf(conf=conf)


@pytest.mark.parametrize("make", [
    lambda x, y: x.cpsd(y, nfft=64), lambda x, y: x.tfe(y, nfft=64), lambda x, y: x.cohere(y, nfft=64),
    lambda x, y: x.lcpsd(y, jdes=10), lambda x, y: x.ltfe(y, jdes=10),
    lambda x, y: lt.FrequencySeries(np.ones(5), f=np.arange(1.0, 6.0)),
])
@pytest.mark.parametrize("op", ["getdof", "psdconf"])
def test_getdof_psdconf_refuse_other_spectra(xy, make, op):
    s = make(*xy)
    with pytest.raises(ParameterError, match="not a psd"):
        getattr(s, op)()


@pytest.mark.parametrize("op", ["getdof", "psdconf", "linedetect"])
@pytest.mark.parametrize("bad", [np.ones(4), 1.0, "s"])
def test_analysis_of_non_spectra(op, bad):
    with pytest.raises(ParameterError):
        getattr(lt.spectral, op)(bad)


@pytest.mark.parametrize("kw", [{"thresh": 1}, {"thresh": 0.5}, {"thresh": "3"}, {"thresh": True},
                                {"bw": 2}, {"bw": 4}, {"bw": 20}, {"bw": 5.5}, {"n": 0}, {"n": -1}, {"n": 1.5},
                                {"fsearch": (2.0, 1.0)}, {"fsearch": (1.0,)}, {"fsearch": 1.0},
                                {"fsearch": (1.0, 1.0)}])
def test_linedetect_parameters(xy, kw):
    (param, value), = kw.items()
    with pytest.raises(ParameterError, match=message_of(param, value)):
        xy[0].psd(nfft=64).linedetect(**kw)


def test_linedetect_refuses_complex(xy):
    with pytest.raises(ParameterError, match="real FrequencySeries"):
        xy[0].cpsd(xy[1], nfft=64).linedetect()


@pytest.mark.parametrize("est", list(WELCH))
@pytest.mark.parametrize("kw", [{"nfft": 100, "olap": 0.0, "order": -1}, {"navs": 5, "win": "HFT95", "order": 2},
                                {"nfft": 77, "win": {"name": "Kaiser", "psll": 170}, "olap": 33.3}])
def test_welch_round_trips(tmp_path, xy, est, kw):
    r = WELCH[est](*xy, **kw)
    assert lt.rebuild(r).equals(r)
    ns = {"__name__": "rebuilt"}
    exec(r.history.to_script(), ns)
    assert ns["result"].equals(r)
    r.save(tmp_path / "r.lt")
    back = lt.load(tmp_path / "r.lt")
    assert back.equals(r) and not back.differences(r)
    # a different parameter gives a different object, and equals() notices
    other = WELCH[est](*xy, **{**kw, "order": 1 if kw.get("order", 0) != 1 else 0})
    assert not other.equals(r) and other.differences(r)


@pytest.mark.parametrize("est", [*ALL, "spectrogram"])
def test_unevenly_sampled(xy, est):
    y = np.random.default_rng(1).standard_normal(20)
    uneven = lt.TimeSeries(y, x=np.cumsum(np.random.default_rng(2).random(20)), name="u")
    with pytest.raises(ParameterError, match=re.escape(f"{est}: ") + r"(ts|other)='u' is unevenly sampled \(fs=None\)"):
        if est in ("psd", "asd", "lpsd", "spectrogram"):
            getattr(uneven, est)()
        else:
            ALL[est](uneven, uneven)


@pytest.mark.parametrize("toffset", [0.0, 12.5, -3.0])
def test_spectrogram_times_follow_toffset(toffset):
    y = np.random.default_rng(1).standard_normal(400)
    sg = lt.TimeSeries(y, fs=FS, toffset=toffset).spectrogram(nfft=64, olap=0.0)
    np.testing.assert_allclose(sg.procinfo["t"], toffset + (np.arange(6) * 64 + 32) / FS, rtol=1e-14)


@pytest.mark.parametrize("call", [
    lambda x, y: x.psd(nfft=np.int64(64), olap=np.float64(30.0), order=np.int32(1)),
    lambda x, y: x.cpsd(y, navs=np.int16(4)),
    lambda x, y: x.lpsd(jdes=np.int32(10), kdes=np.int64(5), fmin=np.float32(0.1), lmin=np.uint8(4)),
    lambda x, y: x.ltfe(y, jdes=np.int64(10), olap=np.float32(25.0)),
    lambda x, y: x.psd(nfft=64).psdconf(conf=np.float64(90))[0],
    lambda x, y: x.psd(nfft=64).linedetect(thresh=np.float64(2), bw=np.int64(7), fsearch=[0.1, 1.0]),
])
def test_numpy_scalar_parameters_round_trip(tmp_path, xy, call):
    # numpy scalars are accepted and recorded as plain numbers: rebuild, script and save/load agree
    r = call(*xy)
    assert lt.rebuild(r).equals(r)
    ns = {"__name__": "rebuilt"}
    exec(r.history.to_script(), ns)
    assert ns["result"].equals(r)
    r.save(tmp_path / "r.lt")
    assert lt.load(tmp_path / "r.lt").equals(r)
    for v in r.history.node.params.values():
        assert not isinstance(v, np.generic)


@pytest.mark.parametrize("est", list(ALL))
def test_integral_floats_are_integers(xy, est):
    """``nfft=64.0`` (a MATLAB habit) means 64, as everywhere in pyltpda; 64.5 is refused above."""
    x, y = xy
    kw = {"jdes": 10.0, "lmin": 2.0, "order": 1.0} if est.startswith("l") else {"nfft": 64.0, "order": 1.0}
    a = ALL[est](x, y, **kw) if est not in ("psd", "asd", "lpsd") else ALL[est](x, None, **kw)
    ints = {k: int(v) for k, v in kw.items()}
    b = ALL[est](x, y, **ints) if est not in ("psd", "asd", "lpsd") else ALL[est](x, None, **ints)
    np.testing.assert_array_equal(a.y, b.y)
