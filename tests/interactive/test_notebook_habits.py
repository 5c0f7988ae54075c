"""Notebook and terminal habits: what repr, summaries and listings show; names; units; describe;
accessors; progress bars; lt.load."""

import sys
import warnings

import astropy.units as u
import numpy as np
import pytest

import pyltpda as lt
from pyltpda.cli.main import main
from pyltpda.testing import assert_rebuilds


def _segments():
    x = lt.TimeSeries.randn(fs=1, nsecs=4000, seed=1, yunits="m", name="x12", t0="2016-03-01T00:00:00")
    first, rest = x.split(times=[(0.0, 2000.0), (2000.0, 4000.0)])
    return x, first, rest


def test_repr_and_html_show_the_segment_start():
    _, first, rest = _segments()
    assert "start=2016-03-01T00:33:20.000" in repr(rest)
    assert "t0=2016-03-01T00:00:00.000 + 2000 s" in repr(rest)
    assert "start=2016-03-01T00:00:00.000," in repr(first) and "+ 0 s" not in repr(first)
    html = rest._repr_html_()
    assert "<th style='text-align:left'>start</th><td>2016-03-01T00:33:20.000</td>" in html
    assert rest._summary()["toffset"] == "2000 s"


def test_info_lists_the_segment_start(tmp_path, capsys):
    _, _, rest = _segments()
    rest.save(tmp_path / "rest.lt")
    assert main(["info", str(tmp_path / "rest.lt")]) == 0
    out = capsys.readouterr().out
    assert "start=2016-03-01T00:33:20.000" in out and "  start: 2016-03-01T00:33:20.000" in out


def test_repository_listing_shows_the_segment_start(tmp_path, capsys):
    _, _, rest = _segments()
    from pyltpda.repository.engine import init_repository

    url = f"sqlite:///{tmp_path / 'r.db'}"
    init_repository(url)
    with lt.Repository(url) as repo:
        repo.submit(rest, experiment_title="segments", experiment_description="a split series",
                    analysis_description="listing test")
        (rec,) = repo.query(name="x12")
    assert rec.start == "2016-03-01T00:33:20.000"
    assert "start=2016-03-01T00:33:20.000" in str(rec)
    assert main(["repo", "query", "--repo", url, "--name", "x12"]) == 0
    assert "start=2016-03-01T00:33:20.000" in capsys.readouterr().out


def test_units_print_the_way_yunits_prints():
    x = lt.TimeSeries.randn(fs=10, nsecs=100, seed=1, yunits="m", name="x")
    s = x.psd(navs=4)
    assert f"yunits=[{s.yunits}]" in repr(s) and str(s.yunits) == "m2 / Hz"
    assert s._summary()["yunits"] == str(s.yunits)
    m = lt.PZModel(poles=[1.0], iunits="V", ounits="m s^-2")
    assert f"[{m.iunits}] -> [{m.ounits}]" in repr(m)
    previous = lt.set_unit_style("ltpda")
    try:
        assert "yunits=[m^2 Hz^-1]" in repr(s) and "[V] -> [m s^-2]" in repr(m)
        assert lt.display_unit(s.yunits) == "m^2 Hz^-1"
    finally:
        lt.set_unit_style(previous)
    assert lt.display_unit(s.yunits, style="ltpda") == lt.format_unit(s.yunits) == "m^2 Hz^-1"
    with pytest.raises(lt.errors.UnitsError, match="style='matlab' must be 'astropy' or 'ltpda'"):
        lt.set_unit_style("matlab")


def test_messages_print_units_as_repr_does():
    # Errors and warnings wrote units in LTPDA's spelling (m^2 Hz^-1) while repr and .yunits
    # print astropy's (m2 / Hz): one style everywhere, the chosen one.
    s = lt.TimeSeries.randn(fs=10, nsecs=20, seed=1, yunits="m^2 Hz^-1", name="s")
    lp = lt.MIIR.lowpass(order=2, fc=1.0, fs=10.0, iunits="V")
    with pytest.warns(lt.errors.UnitsWarning, match=r"is in \[m2 / Hz\]; the result is in \[m2 / \(Hz V\)\]"):
        s.filter(lp)
    with pytest.raises(lt.errors.UnitsError, match=r"cannot add \[m2 / Hz\] and \[s\]"):
        s + lt.TimeSeries.randn(fs=10, nsecs=20, seed=2, yunits="s")
    with pytest.raises(lt.errors.UnitsError, match=r"cannot be converted to \[Hz\]"):
        lt.TimeSeries.sine(fs=10 * u.m, nsecs=1, f=1.0)
    previous = lt.set_unit_style("ltpda")
    try:
        with pytest.warns(lt.errors.UnitsWarning, match=r"is in \[m\^2 Hz\^-1\]"):
            s.filter(lp)
    finally:
        lt.set_unit_style(previous)


def test_describe_returns_the_text_without_printing_it(capsys):
    text = lt.describe("psd")
    assert capsys.readouterr().out == ""
    assert text.startswith("psd  (category: spectral") and "nfft" in text
    assert repr(text) == str(text)  # the REPL shows it once, readable
    lt.describe("psd", file=sys.stdout)  # printing stays available on request
    assert capsys.readouterr().out.startswith("psd  (category")


def test_pzmodel_accessors_give_back_what_was_typed():
    act = lt.PZModel(gain=2.0, poles=[(3, 5), 0.1], zeros=[7], name="act")
    assert act.poles == [(3, 5), 0.1] and act.zeros == [7]
    assert type(act.poles[0][0]) is int
    back = lt.rebuild(act)
    assert back.poles == [(3, 5), 0.1]
    # Roots are derived from the specification.
    np.testing.assert_allclose(sorted(act.poles_s.real), sorted([-2 * np.pi * 0.1] + [-2 * np.pi * 3 / 10] * 2))


def test_pzmodel_spec_survives_files(tmp_path):
    act = lt.PZModel(poles=[(3, 5)], zeros=[0.5], name="act")
    act.save(tmp_path / "a.lt")
    back = lt.load(tmp_path / "a.lt")
    assert back.poles == [(3, 5)] and back.zeros == [0.5] and back.equals(act)


def test_load_returns_one_object_and_load_all_a_list(tmp_path):
    a = lt.TimeSeries([1.0], fs=1.0, name="a")
    b = lt.TimeSeries([2.0], fs=1.0, name="b")
    lt.save(a, tmp_path / "one.lt")
    lt.save([a, b], tmp_path / "two.lt")
    assert lt.load(tmp_path / "one.lt").equals(a)
    assert [o.name for o in lt.load_all(tmp_path / "one.lt")] == ["a"]
    assert [o.name for o in lt.load_all(tmp_path / "two.lt")] == ["a", "b"]
    with pytest.warns(FutureWarning, match="holds 2 objects: lt.load will return only one object"):
        objs = lt.load(tmp_path / "two.lt")
    assert [o.name for o in objs] == ["a", "b"]  # the deprecated behaviour, for now
    assert lt.load(tmp_path / "two.lt", index=1).equals(b)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        lt.load(tmp_path / "one.lt")


def test_progress_bars_show_in_notebooks(monkeypatch):
    from pyltpda import _progress

    class FakeKernel:
        pass

    monkeypatch.setattr(sys.stderr, "isatty", lambda: False, raising=False)
    assert isinstance(_progress.progress(total=3, desc="x"), _progress._Silent)
    fake = type(sys)("IPython")
    fake.get_ipython = lambda: type("ZMQInteractiveShell", (), {"kernel": FakeKernel()})()
    monkeypatch.setitem(sys.modules, "IPython", fake)
    bar = _progress.progress(total=3, desc="x")
    try:
        assert not isinstance(bar, _progress._Silent)
        assert type(bar).__module__.startswith("tqdm")
    finally:
        bar.close()
    assert isinstance(_progress.progress(total=3, desc="x", enabled=False), _progress._Silent)


def test_simulate_shows_progress_that_is_not_recorded(capsys):
    m = lt.ssm_model("HARMONIC_OSC_1D").discretize(0.1, method="zoh")
    out = m.simulate(constants={"COMMAND.Force": 1.0}, nsamples=3000, progress=True)
    assert "simulate" in capsys.readouterr().err  # the bar (tqdm writes to stderr)
    y = out["HARMONIC_OSC_1D.position"]
    assert "progress" not in y.history.steps()[-1].params
    quiet = m.simulate(constants={"COMMAND.Force": 1.0}, nsamples=3000)
    assert quiet["HARMONIC_OSC_1D.position"].equals(y)
    assert_rebuilds(y)


def test_a_model_whose_roots_change_does_not_keep_the_old_specification():
    m = lt.PZModel(poles=[1, 5], zeros=[5])
    s = m.simplify()
    assert s.poles == [1.0] and s.zeros == []
    assert m.poles == [1, 5]  # the original is untouched
