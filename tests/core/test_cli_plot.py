import subprocess
import sys

import numpy as np

import pyltpda as lt
from pyltpda.cli.main import main


def _obj():
    a = lt.TimeSeries.sine(fs=10, nsecs=10, f=1.0, yunits="m", name="sig")
    return (a + lt.TimeSeries.randn(fs=10, nsecs=10, seed=4, yunits="m")).set_name("data")


def test_info_script_rebuild(tmp_path, capsys):
    p = tmp_path / "d.lt"
    _obj().save(p)
    assert main(["info", str(p)]) == 0
    out = capsys.readouterr().out
    assert "TimeSeries 'data'" in out and "#2 add" in out and "history (4 steps)" in out
    assert main(["script", str(p)]) == 0
    script = capsys.readouterr().out
    assert "import pyltpda as lt" in script and "result = v3" in script
    assert main(["rebuild", str(p)]) == 0
    assert "bit-identical" in capsys.readouterr().out


def test_rebuild_reports_difference(tmp_path, capsys):
    obj = _obj()
    fake = obj._replace(y=obj.y + 1.0)
    object.__setattr__(fake, "_history", obj.history)
    p = tmp_path / "d.lt"
    fake.save(p)
    assert main(["rebuild", str(p)]) == 1
    assert "DIFFERS" in capsys.readouterr().out


def test_bad_file_is_error_exit(tmp_path, capsys):
    p = tmp_path / "x.lt"
    p.write_bytes(b"nonsense")
    assert main(["info", str(p)]) == 2
    assert "not a valid pyltpda file" in capsys.readouterr().err


def test_console_script_runs():
    out = subprocess.run([sys.executable, "-m", "pyltpda.cli.main", "catalogue"], capture_output=True,
                         text=True, check=True)
    assert "# Method catalogue" in out.stdout


def test_plots_time_series_spectrum_complex(tmp_path):
    fig = lt.iplot(_obj(), filename=tmp_path / "t.png")
    ax = fig.axes[0]
    assert ax.get_ylabel() == "Amplitude [$\\mathrm{m}$]" and "Time from 1970-01-01" in ax.get_xlabel()
    assert (tmp_path / "t.png").stat().st_size > 1000
    s = lt.FrequencySeries([1.0, 0.5, 0.25], f=[0.1, 1.0, 10.0], yunits="m^2 Hz^-1", dy=[0.1] * 3,
                           name="psd")
    fig = s.plot()
    ax = fig.axes[0]
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
    assert ax.get_ylabel() == "Value [$\\mathrm{m^{2}\\,Hz^{-1}}$]" and ax.get_legend().get_texts()[0].get_text() == "psd"
    assert len(ax.collections) == 1  # the error band
    h = lt.FrequencySeries(np.array([1 + 1j, 1j]), f=[1.0, 2.0], yunits="m N^-1")
    fig = lt.iplot(h)
    assert len(fig.axes) == 2 and fig.axes[1].get_ylabel() == "Phase [deg]"
    np.testing.assert_allclose(fig.axes[1].lines[0].get_ydata(), [45.0, 90.0])


def test_iplot_refuses_mixed_kinds():
    import pytest

    from pyltpda.errors import ParameterError

    with pytest.raises(ParameterError, match="cannot draw CData and TimeSeries on one x axis"):
        lt.iplot(lt.CData(1.0), _obj())
