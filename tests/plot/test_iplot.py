"""iplot: absolute time, units per axis, per-trace style, spectra, Bode, axes=."""

import astropy.units as u
import numpy as np
import pytest
from matplotlib.collections import PolyCollection
from matplotlib.figure import Figure as MplFigure

import pyltpda as lt
from pyltpda.errors import ParameterError

M = "$\\mathrm{m}$"
V = "$\\mathrm{V}$"


def _sine(name, t0, units="m", nsecs=100, f=0.05):
    return lt.TimeSeries.sine(fs=10, nsecs=nsecs, f=f, yunits=units, name=name, t0=t0)


def test_time_series_share_an_absolute_time_axis(render):
    # b starts 60 s after a: drawn 60 s to the right, labelled from the earliest start.
    a = _sine("a", "2016-03-01T12:00:00")
    b = _sine("b", "2016-03-01T12:01:00")
    fig = render(lt.iplot(b, a))
    ax = fig.axes[0]
    lines = {line.get_label(): line for line in ax.lines}
    np.testing.assert_allclose(lines["a"].get_xdata(), a.x, atol=1e-9)
    np.testing.assert_allclose(lines["b"].get_xdata(), b.x + 60.0, atol=1e-9)
    assert ax.get_xlabel() == "Time from 2016-03-01T12:00:00.000 UTC [s]"
    # A segment after split starts at its own offset from the same t0.
    rest = a.split(times=[(50.0, 100.0)])[0]
    fig = render(lt.iplot(a, rest.set_name("rest")))
    x = {line.get_label(): line.get_xdata() for line in fig.axes[0].lines}
    assert x["rest"][0] == pytest.approx(50.0, abs=1e-9)
    # An explicit reference time.
    fig = lt.iplot(b, t0="2016-03-01T11:59:00")
    assert fig.axes[0].lines[0].get_xdata()[0] == pytest.approx(120.0, abs=1e-6)


def test_two_units_get_a_second_y_axis_and_more_get_panels(render):
    a = _sine("pos", "2016-03-01T12:00:00")
    v = _sine("volt", "2016-03-01T12:00:00", units="V")
    fig = render(lt.iplot(a, v))
    left, right = fig.axes
    assert left.get_ylabel() == f"Amplitude [{M}]" and right.get_ylabel() == f"Amplitude [{V}]"
    assert [ln.get_label() for ln in left.lines] == ["pos"] and [ln.get_label() for ln in right.lines] == ["volt"]
    assert right.get_shared_x_axes().joined(left, right)  # twinx
    legend = [t.get_text() for t in left.get_legend().get_texts()]
    assert legend == ["pos", "volt"]  # one legend for both axes
    s = _sine("time", "2016-03-01T12:00:00", units="s")
    fig = render(lt.iplot(a, v, s))
    assert [ax.get_ylabel() for ax in fig.axes] == [f"Amplitude [{M}]", f"Amplitude [{V}]",
                                                     "Amplitude [$\\mathrm{s}$]"]
    assert fig.axes[0].get_xlabel() == "" and fig.axes[2].get_xlabel().startswith("Time from")
    fig = render(lt.iplot(a, v, arrangement="panels"))
    assert len(fig.axes) == 2 and fig.axes[0].get_ylabel() == f"Amplitude [{M}]"
    fig = render(lt.iplot(a, a * 2, arrangement="subplots"))
    assert len(fig.axes) == 2
    with pytest.raises(ParameterError, match=r"different units \(\[m\], \[V\]\)"):
        lt.iplot(a, v, arrangement="single")
    with pytest.raises(ParameterError, match="arrangement='bogus' must be one of"):
        lt.iplot(a, arrangement="bogus")


def test_per_trace_style_limits_and_scales(render):
    a = _sine("a", "2016-03-01T12:00:00")
    b = _sine("b", "2016-03-01T12:00:00")
    fig = render(lt.iplot(a, b, colors=["red", (0.0, 0.0, 1.0)], linestyles=["--", ":"], markers="o",
                          linewidths=[1.0, 3.0], labels=["first", "second"], xlim=(10, 20),
                          ylim=(-2, 2), yscale="linear"))
    ax = fig.axes[0]
    first, second = ax.lines
    assert first.get_color() == "red" and second.get_color() == (0.0, 0.0, 1.0)
    assert (first.get_linestyle(), second.get_linestyle()) == ("--", ":")
    assert first.get_marker() == "o" == second.get_marker()
    assert (first.get_linewidth(), second.get_linewidth()) == (1.0, 3.0)
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["first", "second"]
    assert ax.get_xlim() == (10.0, 20.0) and ax.get_ylim() == (-2.0, 2.0)
    with pytest.raises(ParameterError, match="colors gives 3 values for 2 traces"):
        lt.iplot(a, b, colors=["r", "g", "b"])
    with pytest.raises(ParameterError, match=r"xlim=\(2, 1\) must be finite with low < high"):
        lt.iplot(a, xlim=(2, 1))
    with pytest.raises(ParameterError, match="yscale='loog' must be 'linear' or 'log'"):
        lt.iplot(a, yscale="loog")
    # Default colours differ between traces, also across a twin axis.
    v = _sine("v", "2016-03-01T12:00:00", units="V")
    fig = lt.iplot(a, v)
    assert fig.axes[0].lines[0].get_color() != fig.axes[1].lines[0].get_color()


def test_legend_uses_names_and_dict_keys(render):
    a = _sine("x12", "2016-03-01T12:00:00")
    unnamed = lt.TimeSeries([1.0, 2.0, 3.0], fs=1.0, yunits="m", t0="2016-03-01T12:00:00")
    fig = render(lt.iplot({"IFO.x12": unnamed, "other": a}))
    assert [t.get_text() for t in fig.axes[0].get_legend().get_texts()] == ["IFO.x12", "x12"]
    fig = render(lt.iplot(a.split(times=[(0.0, 50.0), (50.0, 100.0)])))
    assert len(fig.axes[0].lines) == 2


def test_error_band_from_dy(render):
    ts = lt.TimeSeries([1.0, 2.0, 3.0, 2.0], fs=1.0, yunits="m", dy=[0.1, 0.2, 0.3, 0.4], name="d")
    fig = render(lt.iplot(ts))
    (band,) = [c for c in fig.axes[0].collections if isinstance(c, PolyCollection)]
    ys = band.get_paths()[0].vertices[:, 1]
    assert ys.max() == pytest.approx(3.3) and ys.min() == pytest.approx(0.9)
    fig = lt.iplot(ts, errorbands=False)
    assert not fig.axes[0].collections


def test_spectrum_masks_dc_labels_units_and_draws_confidence(render):
    x = lt.TimeSeries.randn(fs=10, nsecs=400, seed=1, yunits="m", name="x12")
    s = x.psd(navs=8)
    assert s.f[0] == 0.0
    fig = render(lt.iplot(s))
    ax = fig.axes[0]
    line = ax.lines[0]
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
    assert line.get_xdata().min() > 0 and len(line.get_xdata()) == len(s) - 1  # the DC bin left out
    np.testing.assert_array_equal(line.get_ydata(), s.y[1:])
    assert ax.get_ylabel() == "PSD [$\\mathrm{m^{2}\\,Hz^{-1}}$]" and ax.get_xlabel() == "Frequency [Hz]"
    assert ax.get_xlim()[0] > 0
    # The axis limits follow the data, not the floor of a band that reaches zero.
    lo, hi = ax.get_ylim()
    assert lo > s.y[1:].min() / 10 and hi < s.y.max() * 10
    a = x.asd(navs=8)
    fig = render(lt.iplot(a))
    assert fig.axes[0].get_ylabel() == "ASD [$\\mathrm{m\\,Hz^{-1/2}}$]"
    # The square root of a PSD keeps the PSD's processing info but is an ASD: the label follows
    # the units, so it never says "PSD" of m/Hz^1/2 (nor "PSD, ASD" beside a real ASD).
    fig = render(lt.iplot(s.sqrt(), a))
    assert fig.axes[0].get_ylabel() == "ASD [$\\mathrm{m\\,Hz^{-1/2}}$]"
    fig = render(lt.iplot(a * a))
    assert fig.axes[0].get_ylabel() == "PSD [$\\mathrm{m^{2}\\,Hz^{-1}}$]"
    # Data in Hz (frequency noise): the PSD is in Hz, an integer power, and stays a PSD.
    hz = lt.TimeSeries.randn(fs=10, nsecs=100, seed=2, yunits="Hz").psd(navs=8)
    assert render(lt.iplot(hz)).axes[0].get_ylabel().startswith("PSD [")
    # Confidence band from psdconf, replacing the dy band.
    fig = render(lt.iplot(s, conf=90))
    ax = fig.axes[0]
    (band,) = [c for c in ax.collections if isinstance(c, PolyCollection)]
    lower, upper = s.psdconf(conf=90)
    ys = band.get_paths()[0].vertices[:, 1]
    assert ys.max() == pytest.approx(upper.y[1:].max()) and ys.min() == pytest.approx(lower.y[1:].min())
    assert "90% confidence" in [t.get_text() for t in ax.get_legend().get_texts()]
    with pytest.raises(ParameterError, match="conf= draws the confidence band of a spectrum"):
        lt.iplot(x, conf=90)


def test_spectrum_with_negative_values_is_linear():
    s = lt.FrequencySeries([0.0, -1.0, 2.0], f=[0.0, 1.0, 2.0], yunits="m")
    fig = lt.iplot(s)
    assert fig.axes[0].get_yscale() == "linear" and fig.axes[0].get_xscale() == "log"
    fig = lt.iplot(s, xscale="linear")
    assert len(fig.axes[0].lines[0].get_xdata()) == 3


def test_bode_of_data_and_model_together(render):
    m = lt.PZModel(gain=2.0, poles=[(1.0, 5.0)], iunits="V", ounits="m", name="act")
    f = np.geomspace(0.1, 4.0, 40)
    meas = m.resp(f).set_name("measured")
    fig = render(lt.plot.bode(meas, m))
    mag, phase = fig.axes
    assert mag.get_ylabel() == "Magnitude [$\\mathrm{m\\,V^{-1}}$]" and phase.get_ylabel() == "Phase [deg]"
    assert mag.get_xscale() == "log" and mag.get_yscale() == "log" and phase.get_xlabel() == "Frequency [Hz]"
    data_line, model_line = mag.lines
    assert data_line.get_linestyle() == "None" and data_line.get_marker() == "o"  # data as points
    assert model_line.get_linestyle() == "-"
    # The model is evaluated over the data's band.
    assert model_line.get_xdata()[0] == pytest.approx(0.1) and model_line.get_xdata()[-1] == pytest.approx(4.0)
    np.testing.assert_allclose(data_line.get_ydata(), np.abs(meas.y))
    np.testing.assert_allclose(phase.lines[0].get_ydata(), np.degrees(np.unwrap(np.angle(meas.y))))
    assert [t.get_text() for t in mag.get_legend().get_texts()] == ["measured", "act"]
    # A model alone: its own band; obj.plot() is the same picture.
    fig = render(m.plot())
    assert len(fig.axes) == 2 and fig.axes[0].lines[0].get_label() == "act"
    fig = lt.iplot(meas, complex_plot="realimag")
    assert fig.axes[1].get_ylabel() == "Imaginary part [$\\mathrm{m\\,V^{-1}}$]"
    np.testing.assert_allclose(fig.axes[1].lines[0].get_ydata(), meas.y.imag)


def test_transfer_function_estimate_and_filter(render):
    x = lt.TimeSeries.randn(fs=10, nsecs=200, seed=3, yunits="V", name="in")
    lp = lt.MIIR.lowpass(order=2, fc=1.0, fs=10.0, name="lp")
    y = x.filter(lp).set_name("out")
    t = x.tfe(y, navs=4)
    fig = render(lt.iplot(t, lp))
    assert len(fig.axes) == 2 and len(fig.axes[0].lines) == 2
    assert fig.axes[0].lines[0].get_xdata().min() > 0


def test_axes_argument_draws_into_an_existing_layout(render):
    fig = MplFigure()
    axs = fig.subplots(3, 1)
    a = _sine("a", "2016-03-01T12:00:00")
    m = lt.PZModel(poles=[1.0], name="m")
    out = lt.iplot(a, axes=axs[0])
    assert out is fig and axs[0].lines[0].get_label() == "a"
    out = lt.iplot(m, axes=axs[1:])
    assert out is fig and axs[1].get_ylabel() == "Magnitude" and axs[2].get_ylabel() == "Phase [deg]"
    render(fig)
    with pytest.raises(ParameterError, match="draws into 2 axes but axes= gives 1"):
        lt.iplot(m, axes=axs[0])


def test_xy_and_cdata(render):
    xy = lt.XYData([1.0, 4.0, 9.0], x=[1.0, 2.0, 3.0], xunits="s", yunits="m", name="xy")
    fig = render(lt.iplot(xy))
    assert fig.axes[0].get_xlabel() == "x [$\\mathrm{s}$]" and fig.axes[0].get_ylabel() == f"Value [{M}]"
    c = lt.CData([1.0, 2.0], yunits="m")
    fig = render(lt.iplot(c))
    assert fig.axes[0].get_xlabel() == "Index"


def test_mixed_kinds_are_refused():
    with pytest.raises(ParameterError, match="cannot draw FrequencySeries and TimeSeries on one x axis"):
        lt.iplot(_sine("a", None), lt.FrequencySeries([1.0], f=[1.0]))
    with pytest.raises(ParameterError, match="cannot plot a str"):
        lt.iplot("a")
    with pytest.raises(ParameterError, match="at least one object"):
        lt.iplot()


def test_quantity_axis_units_are_never_merged():
    # m and mm are convertible but not the same: two axes, each labelled truthfully.
    a = lt.TimeSeries([1.0, 2.0], fs=1.0, yunits="m", name="a")
    b = lt.TimeSeries([1.0, 2.0], fs=1.0, yunits=u.mm, name="b")
    fig = lt.iplot(a, b)
    assert [ax.get_ylabel() for ax in fig.axes] == [f"Amplitude [{M}]", "Amplitude [$\\mathrm{mm}$]"]


def test_bode_of_transfer_functions_in_different_units_gets_a_panel_pair_per_unit(render):
    # Before, demos drew m/m and m/N responses on one magnitude axis labelled "|H|".
    f = np.geomspace(0.01, 1.0, 30)
    mm = lt.PZModel(poles=[0.1], iunits="m", ounits="m", name="ifo").resp(f)
    mn = lt.PZModel(poles=[(0.2, 3.0)], iunits="N", ounits="m", name="force").resp(f)
    fig = render(lt.plot.bode(mm, mn))
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert labels == ["Magnitude", "Phase [deg]", "Magnitude [$\\mathrm{m\\,N^{-1}}$]", "Phase [deg]"]
    assert [ln.get_label() for ln in fig.axes[0].lines] == ["resp(ifo)"]
    assert [ln.get_label() for ln in fig.axes[2].lines] == ["resp(force)"]
    np.testing.assert_allclose(fig.axes[2].lines[0].get_ydata(), np.abs(mn.y))


def test_a_spectrum_per_root_hertz_is_labelled_asd_without_a_scale_record():
    # A FrequencySeries made outside psd/asd (e.g. a requirement curve, an LPF Δg ASD) in
    # m s^-2 Hz^-1/2 was labelled "Value"; per root hertz is an ASD.
    req = lt.FrequencySeries([3e-14, 3e-14, 5e-14], f=[1e-4, 1e-3, 1e-2], yunits="m s^-2 Hz^-1/2",
                             name="requirement")
    label = lt.iplot(req).axes[0].get_ylabel()
    assert label.startswith("ASD [") and "Hz^{-1/2}" in label
    other = lt.FrequencySeries([1.0, 2.0], f=[1.0, 2.0], yunits="m", name="amplitude")
    assert lt.iplot(other).axes[0].get_ylabel() == f"Value [{M}]"
