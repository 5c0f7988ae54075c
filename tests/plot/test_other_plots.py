"""Spectrograms, history graphs, fit residuals, corner and trace plots: what was drawn."""

import numpy as np
import pytest
from matplotlib.collections import QuadMesh
from matplotlib.colors import LogNorm

import pyltpda as lt
from pyltpda.errors import ParameterError


def test_spectrogram_is_a_colour_map_with_a_colour_bar(render):
    x = lt.TimeSeries.sine(fs=10, nsecs=100, f=2.0, yunits="m", name="x", t0="2016-03-01T12:00:00")
    s = x.spectrogram(nfft=100)
    fig = render(lt.iplot(s))  # iplot hands a spectrogram to plot.spectrogram
    ax, cax = fig.axes
    (mesh,) = [c for c in ax.collections if isinstance(c, QuadMesh)]
    assert mesh.get_array().shape == s.y.shape  # frequency × segment
    assert isinstance(mesh.norm, LogNorm)
    assert ax.get_xlabel() == "Time from 2016-03-01T12:00:00.000 UTC [s]" and ax.get_ylabel() == "Frequency [Hz]"
    assert cax.get_ylabel() == "PSD [$\\mathrm{m^{2}\\,Hz^{-1}}$]"
    f, t = s.procinfo["f"], s.procinfo["t"]
    # The cells cover the segment centres and frequencies.
    x0, x1 = ax.get_xlim()
    assert x0 < t[0] < t[-1] < x1 and ax.get_ylim()[0] < f[0] and ax.get_ylim()[1] > f[-1]
    # The brightest row is the sine's frequency.
    row = int(np.argmax(np.asarray(mesh.get_array()).mean(axis=1)))
    assert f[row] == pytest.approx(2.0)
    fig = render(lt.plot.spectrogram(s, yscale="log", cscale="linear", cmap="magma", clim=(0, 1)))
    ax = fig.axes[0]
    assert ax.get_yscale() == "log" and ax.collections[0].get_array().shape[0] == s.y.shape[0] - 1
    assert ax.collections[0].norm.vmin == 0 and ax.collections[0].cmap.name == "magma"
    fig = lt.plot.spectrogram(s, colorbar=False)
    assert len(fig.axes) == 1
    with pytest.raises(ParameterError, match="must be the CData made by ts.spectrogram"):
        lt.plot.spectrogram(x)
    with pytest.raises(ParameterError, match="more than one dimension"):
        lt.iplot(lt.CData(np.ones((2, 2))))


def test_history_graph(render):
    a = lt.TimeSeries.sine(fs=10, nsecs=10, f=1.0, name="a")
    b = lt.TimeSeries.randn(fs=10, nsecs=10, seed=1, name="b")
    c = (a + b).detrend(order=1)
    fig = render(c.history.plot())
    ax = fig.axes[0]
    boxes = [t.get_text() for t in ax.texts if t.get_text()]
    assert sorted(b.splitlines()[0] for b in boxes) == ["#0 sine", "#1 randn", "#2 add", "#3 detrend"]
    assert any("order=1" in b for b in boxes)
    arrows = [t for t in ax.texts if not t.get_text()]
    assert len(arrows) == 3  # sine→add, randn→add, add→detrend
    pos = {t.get_text().splitlines()[0]: t.get_position() for t in ax.texts if t.get_text()}
    assert pos["#0 sine"][1] == pos["#1 randn"][1] > pos["#2 add"][1] > pos["#3 detrend"][1]
    fig = c.history.plot(params=0)
    assert all("\n" not in t.get_text() for t in fig.axes[0].texts)


def test_fit_residuals_normalised_and_raw(render):
    x = np.linspace(0.0, 1.0, 21)
    y = 2.0 * x + np.where(np.arange(21) % 2, 0.05, -0.05)
    data = lt.XYData(y, x=x, yunits="m", dy=0.05, name="d")
    fig = render(lt.plot.fit_residuals(data, 2.0 * x))
    top, bottom = fig.axes
    np.testing.assert_allclose(bottom.lines[0].get_ydata(), np.where(np.arange(21) % 2, 1.0, -1.0))
    assert bottom.get_ylabel() == "Normalised residual [σ]" and top.get_ylabel() == "Value [$\\mathrm{m}$]"
    assert [t.get_text() for t in top.get_legend().get_texts()] == ["model", "data"]
    raw = lt.XYData(y, x=x, yunits="m")
    fig = render(lt.plot.fit_residuals(raw, lambda xx: 2.0 * xx, labels=("meas", "fit")))
    np.testing.assert_allclose(fig.axes[1].lines[0].get_ydata(), y - 2.0 * x)
    assert fig.axes[1].get_ylabel() == "Residual [$\\mathrm{m}$]"
    # A transfer-function fit: the model is evaluated at the data's frequencies.
    m = lt.PZModel(poles=[(1.0, 3.0)], name="m")
    meas = m.resp(np.geomspace(0.1, 10, 30))
    fig = render(lt.plot.fit_residuals(meas, m))
    assert fig.axes[0].get_xscale() == "log" and fig.axes[0].get_yscale() == "log"
    np.testing.assert_allclose(fig.axes[1].lines[0].get_ydata(), 0.0, atol=1e-12)
    with pytest.raises(ParameterError, match="the model has 3 values for 21 data points"):
        lt.plot.fit_residuals(data, [1.0, 2.0, 3.0])
    with pytest.raises(ParameterError, match="normalized=True needs data with dy"):
        lt.plot.fit_residuals(raw, 2.0 * x, normalized=True)


def test_corner_plot(render):
    rng = np.random.default_rng(4)
    chains = rng.normal(size=(2, 1500, 3)) * [1.0, 2.0, 0.5] + [0.0, 10.0, -1.0]
    fig = render(lt.plot.corner(chains, ["a", "b", "c"], units=["m", None, "s"], truths=[0.0, None, -1.0],
                                burn=500))
    axs = np.array(fig.axes).reshape(3, 3)
    assert all(not axs[i, j].axison for i in range(3) for j in range(3) if j > i)
    # The diagonal histograms count every kept sample (2 chains × 1000 steps).
    kept = chains[:, 500:, :].reshape(-1, 3)
    expected, _ = np.histogram(kept[:, 0], bins=30, range=axs[0, 0].get_xlim())
    (step,) = axs[0, 0].patches  # histtype="step": one outline
    assert set(expected) <= set(step.get_xy()[:, 1]) and expected.sum() > 0.99 * 2000
    assert axs[2, 0].get_xlabel() == "a [$\\mathrm{m}$]" and axs[2, 2].get_xlabel() == "c [$\\mathrm{s}$]"
    assert axs[1, 0].get_ylabel() == "b" and axs[2, 0].get_ylabel() == "c [$\\mathrm{s}$]"
    assert axs[1, 1].get_title().startswith("b = 10")
    # 1σ and 2σ contours in every off-diagonal panel.
    for i, j in [(1, 0), (2, 0), (2, 1)]:
        contours = [c for c in axs[i, j].collections if c.__class__.__name__ in ("QuadContourSet", "PathCollection",
                                                                                 "LineCollection")]
        assert contours, (i, j)
    # Truth lines where given (a and c), none for b.
    assert any(np.allclose(ln.get_xdata(), 0.0) for ln in axs[0, 0].lines)
    med_b = np.median(chains[:, 500:, 1])
    q = np.quantile(chains[:, 500:, 1], [0.16, 0.5, 0.84])
    assert axs[1, 1].get_title() == f"b = {q[1]:.4g} +{q[2] - q[1]:.2g} −{q[1] - q[0]:.2g}"
    assert med_b == pytest.approx(q[1])
    with pytest.raises(ParameterError, match="2 names for 3 parameters"):
        lt.plot.corner(chains, ["a", "b"])
    with pytest.raises(ParameterError, match="burn=5000 must be an integer in"):
        lt.plot.corner(chains, burn=5000)


def test_trace_plot(render):
    rng = np.random.default_rng(5)
    chains = rng.normal(size=(3, 200, 2))
    fig = render(lt.plot.trace(chains, ["a", "b"], units=["m", None], burn=50, truths=[0.0, None]))
    a, b = fig.axes
    assert len(b.lines) == 3 and len(a.lines) == 4  # 3 chains (+ the truth line on a)
    np.testing.assert_array_equal(b.lines[1].get_ydata(), chains[1, :, 1])
    assert a.get_ylabel() == "a [$\\mathrm{m}$]" and b.get_xlabel() == "Step"
    assert len(a.patches) == 1  # the burn-in span


def test_long_history_draws_the_last_steps_and_says_so(render):
    a = lt.TimeSeries.zeros(fs=1, nsecs=4)
    for _ in range(99):
        a = a + 1.0
    fig = render(a.history.plot(limit=10))
    ax = fig.axes[0]
    assert len([t for t in ax.texts if t.get_text()]) == 10
    assert ax.get_title() == "the last 10 of 100 steps (history.plot(limit=None) draws them all)"
    with pytest.raises(ParameterError, match="limit=0 must be a positive integer"):
        a.history.plot(limit=0)
