"""Every plot function returns a pyltpda Figure; figures show in scripts and Jupyter, and leak
nothing into pyplot when nobody is looking."""

import subprocess
import sys

import numpy as np
import pytest
from matplotlib.figure import Figure as MplFigure

import pyltpda as lt
from pyltpda.plot import _figure


def _all_plots():
    ts = lt.TimeSeries.sine(fs=10, nsecs=20, f=1.0, yunits="m", name="s")
    m = lt.PZModel(poles=[1.0], name="m")
    rng = np.random.default_rng(0)
    xy = lt.XYData([1.0, 2.0, 3.0], x=[1.0, 2.0, 3.0], dy=0.1)
    return {
        "iplot": lambda **kw: lt.iplot(ts, **kw),
        "obj.plot": lambda **kw: ts.plot(**kw),
        "model.plot": lambda **kw: m.plot(**kw),
        "bode": lambda **kw: lt.plot.bode(m, **kw),
        "spectrogram": lambda **kw: lt.plot.spectrogram(ts.spectrogram(nfft=20), **kw),
        "history.plot": lambda **kw: ts.history.plot(**kw),
        "fit_residuals": lambda **kw: lt.plot.fit_residuals(xy, [1.0, 2.0, 3.0], **kw),
        "corner": lambda **kw: lt.plot.corner(rng.normal(size=(300, 2)), **kw),
        "trace": lambda **kw: lt.plot.trace(rng.normal(size=(300, 2)), **kw),
    }


@pytest.mark.parametrize("name", list(_all_plots()))
def test_every_plot_returns_a_figure_and_saves(name, tmp_path, render):
    make = _all_plots()[name]
    fig = render(make(title="T", filename=tmp_path / "f.png"))
    assert isinstance(fig, lt.plot.Figure) and isinstance(fig, MplFigure)
    assert fig._suptitle.get_text() == "T"
    assert (tmp_path / "f.png").read_bytes()[:4] == b"\x89PNG"
    assert fig._repr_png_()[:4] == b"\x89PNG"  # inline display in Jupyter


def test_axes_argument_is_accepted_everywhere():
    needed = {"iplot": 1, "obj.plot": 1, "model.plot": 2, "bode": 2, "spectrogram": 1, "history.plot": 1,
              "fit_residuals": 2, "corner": 4, "trace": 2}
    for name, make in _all_plots().items():
        fig = MplFigure()
        axs = fig.subplots(needed[name], 1, squeeze=False).reshape(-1)
        out = make(axes=list(axs))
        assert out is fig, name
        assert any(ax.has_data() or ax.texts for ax in axs), name


def test_headless_figures_do_not_accumulate_in_pyplot():
    import matplotlib.pyplot as plt

    before = plt.get_fignums()
    for make in _all_plots().values():
        make()
    assert plt.get_fignums() == before


def test_show_with_a_non_interactive_backend_warns_instead_of_raising():
    fig = lt.iplot(lt.TimeSeries([1.0, 2.0], fs=1.0))
    with pytest.warns(UserWarning, match="cannot show figures: save it with fig.savefig"):
        fig.show()


def test_interactive_backend_hands_figures_to_pyplot(monkeypatch):
    # With an interactive backend and pyplot imported, plt.show() must see our figures.
    import matplotlib.pyplot as plt

    monkeypatch.setattr(_figure, "display_mode", lambda: "pyplot")
    fig = lt.iplot(lt.TimeSeries([1.0, 2.0], fs=1.0))
    try:
        assert fig.canvas.manager is not None and fig.number in plt.get_fignums()
        assert plt.gcf() is fig
    finally:
        plt.close(fig)
    assert fig.number not in plt.get_fignums()


def test_show_adopts_an_unmanaged_figure(monkeypatch):
    import matplotlib
    import matplotlib.pyplot as plt

    fig = lt.iplot(lt.TimeSeries([1.0, 2.0], fs=1.0))
    assert fig.canvas.manager is None
    shown = []
    monkeypatch.setattr(_figure, "_NON_INTERACTIVE", set())  # pretend Agg could show
    monkeypatch.setattr(matplotlib, "is_interactive", lambda: True)
    monkeypatch.setattr(type(plt.figure().canvas.manager), "show", lambda self: shown.append(self))
    plt.close("all")
    try:
        fig.show()
        assert fig.canvas.manager is not None and shown == [fig.canvas.manager]
        assert fig.number in plt.get_fignums()
    finally:
        plt.close("all")


def test_inline_mode_displays_through_ipython(monkeypatch):
    shown = []
    fake = type(sys)("IPython.display")
    fake.display = shown.append
    monkeypatch.setitem(sys.modules, "IPython.display", fake)
    monkeypatch.setattr(_figure, "display_mode", lambda: "inline")
    fig = lt.iplot(lt.TimeSeries([1.0, 2.0], fs=1.0))
    fig.show()
    assert shown == [fig]
    assert fig.canvas.manager is None  # not handed to pyplot: shown once, not twice


def test_display_mode_follows_the_backend(monkeypatch):
    import matplotlib
    import matplotlib.pyplot

    for backend, mode in [("module://matplotlib_inline.backend_inline", "inline"), ("QtAgg", "pyplot"),
                          ("TkAgg", "pyplot"), ("agg", "none"), ("pdf", "none")]:
        monkeypatch.setattr(matplotlib, "get_backend", lambda b=backend: b)
        assert _figure.display_mode() == mode, backend
    monkeypatch.setattr(matplotlib, "get_backend", lambda: "QtAgg")
    monkeypatch.delitem(sys.modules, "matplotlib.pyplot")
    assert _figure.display_mode() == "none"  # pyplot not in use: the figure is the caller's alone


def test_plotting_never_imports_pyplot():
    code = ("import sys, pyltpda as lt; lt.iplot(lt.TimeSeries([1.0, 2.0], fs=1.0)); "
            "print('matplotlib.pyplot' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
