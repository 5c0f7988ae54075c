"""Every preprocessing operation: recorded in the history, rebuilt bit for bit, right units."""

import astropy.units as u
import numpy as np
import pytest

import pyltpda as lt

T0 = "2016-03-01T12:00:00"


def _data():
    sig = lt.TimeSeries.sine(fs=10, nsecs=200, f=0.05, amplitude=2e-9, yunits="m", t0=T0, name="x")
    noise = lt.TimeSeries.randn(fs=10, nsecs=200, sigma=1e-10, seed=7, yunits="m", t0=T0)
    return (sig + noise).set_name("x1")


def _spectrum():
    f = np.linspace(0.01, 5, 500)
    return lt.FrequencySeries(1e-20 * (1 + (0.1 / f) ** 2), f=f, yunits="m^2 Hz^-1", fs=10.0)


def _xy():
    x = np.linspace(0, 10, 101)
    return lt.XYData(x**2, x=x, xunits="V", yunits="m")


M, S = u.m, u.s
CASES = {
    "split": (lambda d: d.split(times=[(10, 20), (50, 70)])[1], M),
    "split_chunks": (lambda d: d.split(chunks=7)[3], M),
    "split_timespan": (lambda d: d.split(timespans=lt.Timespan(T0, duration=30.0))[0], M),
    "split_spectrum": (lambda d: _spectrum().split(frequencies=[0.1, 1.0])[0], M**2 / u.Hz),
    "select": (lambda d: d.select([1, 5, 9, 100]), M),
    "interp": (lambda d: d.interp(fs=3.0, method="spline"), M),
    "interpmissing": (lambda d: d.removeval(values=[float(d.y[33])]).interpmissing(), M),
    "detrend": (lambda d: d.detrend(order=3), M),
    "resample": (lambda d: d.resample(4), M),
    "downsample": (lambda d: d.downsample(3, offset=1, antialias=True), M),
    "pre_dsmean": (lambda d: d.dsmean(7), M),
    "upsample": (lambda d: d.upsample(2, method="filter"), M),
    "fixfs": (lambda d: d.select(np.r_[0:50, 52:2000]).fixfs(10), M),
    "consolidate": (lambda d: lt.consolidate([d, d.resample(4)])[1], M),
    "heterodyne": (lambda d: d.heterodyne(0.05, bandwidth=0.01), M),
    "heterodyne_iq": (lambda d: d.heterodyne(0.05, bandwidth=0.01, output="iq")[1], M),
    "join": (lambda d: lt.join(d.split(times=[(0, 50), (60, 100)]), fill="linear"), M),
    "pad": (lambda d: d.pad(before=3, after=4, mode="reflect"), M),
    "zeropad": (lambda d: d.zeropad(position="both"), M),
    "delay": (lambda d: d.delay(0.35), M),
    "timeshift": (lambda d: d.timeshift(12.5), M),
    "diff": (lambda d: d.diff(method="5point"), M / S),
    "diff2": (lambda d: d.diff(order=2, method="fps"), M / S**2),
    "integrate": (lambda d: d.integrate(method="cumulative"), M * S),
    "integrate_total": (lambda d: d.integrate(), M * S),
    "smoother": (lambda d: d.smoother(width=11, method="mean"), M),
    "spikecleaning": (lambda d: d.spikecleaning(method="random"), M),
    "gapfilling": (lambda d: d.gapfilling(gaps=[(40, 41)], method="spline"), M),
    "timeaverage": (lambda d: d.timeaverage(start=0, duration=10, repetitions=5, period=20, skip=1), M),
    "bin_data": (lambda d: _spectrum().bin_data(resolution=5, method="median"), M**2 / u.Hz),
    "bin_data_xy": (lambda d: _xy().bin_data(resolution=1.0, scale="lin", spread="sem"), M),
    "removeval": (lambda d: d.removeval(values=[float(d.y[3])]), M),
    "find": (lambda d: d.find("(y > 0) & (t < 100)"), M),
    "sort": (lambda d: _xy().sort(by="y", descending=True), M),
    "offset": (lambda d: d.offset(3 * u.nm), M),
    "scale": (lambda d: d.scale(2 * u.s**-1), M / S),
    "Timespan": (lambda d: lt.Timespan(T0, "2016-03-01T13:00:00"), None),
    "pre_timespan_of": (lambda d: d.timespan(), None),
    "common_interval": (lambda d: lt.common_interval([d, d.split(times=[5, 50])[0]]), None),
}
_OPNAME = {"split_chunks": "split", "split_timespan": "split", "split_spectrum": "split",
           "heterodyne_iq": "heterodyne", "diff2": "diff", "integrate_total": "integrate",
           "bin_data_xy": "bin_data"}


@pytest.mark.parametrize("case", list(CASES))
def test_recorded_rebuilt_and_units(case):
    make, unit = CASES[case]
    out = make(_data())
    opname = _OPNAME.get(case, case)
    steps = [s.op for s in out.history.steps()]
    assert steps[-1] == opname, steps
    assert opname in lt.operations()["preprocessing"]
    again = lt.rebuild(out)
    assert again.equals(out), again.differences(out)
    if unit is not None:
        assert out.yunits == unit


@pytest.mark.parametrize("case", ["split", "join", "consolidate", "pre_timespan_of", "heterodyne_iq",
                                  "spikecleaning", "Timespan"])
def test_script_rebuilds(case):
    out = CASES[case][0](_data())
    namespace: dict = {"__name__": "script"}
    exec(compile(out.history.to_script(), "script", "exec"), namespace)  # our own generated script
    assert namespace["result"].equals(out)


def test_timespan_saves_and_loads(tmp_path):
    span = lt.Timespan("2016-03-01T12:00:00", duration=1800.5, name="run")
    path = tmp_path / "span.lt"
    span.save(path)
    back = lt.load(path)
    assert isinstance(back, lt.Timespan) and back.equals(span) and back.duration == 1800.5
    assert back.start == span.start and "Timespan" in repr(back)


def test_rebuild_with_changed_parameter():
    d = _data().detrend(order=0)
    changed = lt.rebuild(d, changes={"detrend": {"order": 2}})
    assert np.allclose(changed.y, _data().detrend(order=2).y, rtol=0, atol=1e-24)
