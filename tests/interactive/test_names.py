"""Names follow one rule (pyltpda.objects.naming): transformations keep the name, derived
quantities wrap it, parts of one result get a bracketed label, unnamed inputs give no "()"."""

import numpy as np
import pytest

import pyltpda as lt

X = lt.TimeSeries.randn(fs=10, nsecs=200, seed=1, yunits="m", name="x12")
Y = lt.TimeSeries.randn(fs=10, nsecs=200, seed=2, yunits="m", name="x1")
LP = lt.MIIR.lowpass(order=2, fc=1.0, fs=10.0, name="lp")

KEEP = {
    "add": lambda: X + Y,
    "sub": lambda: X - 1.0,
    "rsub": lambda: 1.0 - X,
    "mul": lambda: 2.0 * X,
    "div": lambda: X / Y,
    "pow": lambda: X**2,
    "neg": lambda: -X,
    "abs": lambda: X.abs(),
    "sqrt": lambda: X.abs().sqrt(),
    "detrend": lambda: X.detrend(order=1),
    "split": lambda: X.split(times=[(0.0, 100.0)])[0],
    "diff": lambda: X.diff(),
    "filter": lambda: X.filter(LP),
    "filtfilt": lambda: X.filtfilt(LP),
    "resample": lambda: X.resample(fs=5.0),
    "heterodyne": lambda: X.heterodyne(f0=1.0),
    "to_units": lambda: X.to_units("mm"),
}


@pytest.mark.parametrize("op", list(KEEP))
def test_transformations_keep_the_name(op):
    assert KEEP[op]().name == "x12", op


WRAP = {
    "psd(x12)": lambda: X.psd(navs=4),
    "asd(x12)": lambda: X.asd(navs=4),
    "lpsd(x12)": lambda: X.lpsd(jdes=50),
    "cpsd(x12,x1)": lambda: X.cpsd(Y, navs=4),
    "tfe(x12,x1)": lambda: X.tfe(Y, navs=4),
    "cohere(x12,x1)": lambda: X.cohere(Y, navs=4),
    "spectrogram(x12)": lambda: X.spectrogram(nfft=200),
    "mean(x12)": lambda: X.mean(),
    "std(x12)": lambda: X.std(),
    "resp(lp)": lambda: LP.resp(nf=5),
    "dof(psd(x12))": lambda: X.psd(navs=4).getdof(),
}


@pytest.mark.parametrize("expected", list(WRAP))
def test_derived_quantities_wrap_the_name(expected):
    assert WRAP[expected]().name == expected


def test_parts_of_one_result_are_labelled():
    s = X.psd(navs=4)
    lo, hi = s.psdconf(conf=95)
    assert (lo.name, hi.name) == ("psd(x12) [lower 95%]", "psd(x12) [upper 95%]")
    i, q = X.heterodyne(f0=1.0, output="iq")
    assert (i.name, q.name) == ("x12 [I]", "x12 [Q]")


def test_unnamed_inputs_give_the_bare_quantity():
    a = lt.TimeSeries(np.random.default_rng(0).normal(size=400), fs=10.0, yunits="m")
    assert a.name == ""
    assert a.psd(navs=2).name == "psd" and a.mean().name == "mean" and a.tfe(a, navs=2).name == "tfe"
    assert (a + a).name == "" and a.detrend().name == ""
