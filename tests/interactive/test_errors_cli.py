"""Errors that say what went wrong, in the user's terms; a command line that helps."""

import argparse
import subprocess
import sys

import astropy.units as u
import pytest

import pyltpda as lt
from pyltpda.cli.main import build_parser, main
from pyltpda.errors import ParameterError, UnitsError

M = lt.TimeSeries([1.0, 2.0], fs=1.0, yunits="m", name="x12")
S = lt.TimeSeries([1.0, 2.0], fs=1.0, yunits="s", name="t")


def test_adding_units_names_operands_in_order():
    with pytest.raises(UnitsError, match=r"^cannot add \[m\] and \[s\]: TimeSeries 'x12' \[m\] \+ "
                                         r"TimeSeries 't' \[s\]"):
        M + S
    with pytest.raises(UnitsError, match=r"^cannot subtract \[s\] and \[m\]: TimeSeries 't' \[s\] - "
                                         r"TimeSeries 'x12' \[m\]"):
        S - M
    with pytest.raises(UnitsError, match=r"cannot add \[m\] and \[s\]: TimeSeries 'x12' \[m\] \+ a Quantity"):
        M + 1 * u.s
    unnamed = lt.TimeSeries([1.0, 2.0], fs=1.0, yunits="V")
    with pytest.raises(UnitsError, match=r"an unnamed TimeSeries \[V\]"):
        unnamed + M


def test_unit_errors_of_conversions_and_functions_name_the_object():
    with pytest.raises(UnitsError, match=r"to_units: cannot convert TimeSeries 'x12' from \[m\] to \[s\]"):
        M.to_units("s")
    with pytest.raises(UnitsError, match=r"sin: needs an angle or a dimensionless input, got TimeSeries 'x12' in \[m\]"):
        M.sin()
    with pytest.raises(UnitsError, match=r"exp: needs a dimensionless input, got TimeSeries 'x12' in \[m\]"):
        M.exp()


def test_simulate_noise_psd_errors_name_noise_psd():
    m = lt.ssm_model("HARMONIC_OSC_1D").discretize(0.1, method="zoh")
    with pytest.raises(ParameterError, match=r"^noise_psd\['COMMAND.Force'\]=-1.0 must be non-negative"):
        m.simulate(noise_psd={"COMMAND.Force": -1.0}, nsamples=10)
    with pytest.raises(ParameterError, match=r"^unknown noise_psd input 'COMMAND.Forc'; closest: COMMAND.Force"):
        m.simulate(noise_psd={"COMMAND.Forc": 1.0}, nsamples=10)
    with pytest.raises(ParameterError, match=r"^noise\['COMMAND.Force'\]=-1.0 must be non-negative"):
        m.simulate(noise={"COMMAND.Force": -1.0}, nsamples=10)
    with pytest.raises(ParameterError, match=r"^noise_psd\['COMMAND.Force'\]=-1.0 must be non-negative"):
        m.psd(noise_psd={"COMMAND.Force": -1.0}, f=[1.0])


@pytest.mark.parametrize(("expr", "message"), [
    ("np.sin(t)", r"np.sin\(...\) is not allowed: call functions by their bare name, e.g. sin\(t\)"),
    ("sinn(t)", r"function 'sinn' is not allowed; did you mean 'sin'"),
    ("t.real", r"'t.real' is not allowed \(attribute access\)"),
    ("t[0]", r"'t\[0\]' is not allowed \(indexing\)"),
    ("(lambda: 1)()", r"calling 'lambda: 1' is not allowed"),
    ("tt + 1", r"unknown name 'tt'; did you mean 't'\?"),
    ("sin + t", r"'sin' is a function: call it, e.g. sin\(t\)"),
])
def test_expression_errors_quote_the_expression_not_the_syntax_tree(expr, message):
    with pytest.raises(ParameterError, match=message) as info:
        lt.TimeSeries.from_expression(expr, fs=10, nsecs=1)
    assert "Attribute(" not in str(info.value) and "ctx=" not in str(info.value)


def test_a_time_that_is_no_time_gets_a_short_message():
    with pytest.raises(ParameterError) as info:
        lt.TimeSeries.sine(fs=10, nsecs=1, f=1.0, t0="yesterday")
    text = str(info.value)
    assert text.startswith("t0='yesterday' is not a time: give an ISO UTC time such as '2016-03-01T12:00:00'")
    assert "\n" not in text and "datetime64" not in text
    with pytest.raises(ParameterError, match="t0=True is not a time"):
        lt.TimeSeries.sine(fs=10, nsecs=1, f=1.0, t0=True)


def test_typos_suggest_the_closest_name():
    x = lt.TimeSeries.randn(fs=10, nsecs=20, seed=1)
    with pytest.raises(ParameterError, match=r"win='hanningg' is not a known window; did you mean 'Hanning'"):
        x.psd(win="hanningg")
    with pytest.raises(ParameterError, match=r"win='BH-92' is not a known window; did you mean 'BH92'\?"):
        x.psd(win="BH-92")
    with pytest.raises(UnitsError, match=r"unknown unit 'Hzz'; did you mean 'Hz'"):
        lt.parse_unit("Hzz")
    with pytest.raises(ParameterError, match=r"demo part 'spectra' does not exist; did you mean 'spectral'\?"):
        from pathlib import Path

        from pyltpda.demos import run_demo

        run_demo(Path("/nonexistent-demo-output"), ["spectra"])
    # the same class elsewhere: a mistyped keyword argument, filter type
    with pytest.raises(ParameterError, match=r"psd: got an unexpected keyword argument 'nav'; did you mean 'navs'\?"):
        x.psd(nav=4)
    with pytest.raises(ParameterError, match=r"type='buterworth' .*; did you mean 'butterworth'\?"):
        lt.MIIR.lowpass(order=2, fc=1.0, fs=10.0, type="buterworth")


def test_a_unit_that_does_not_parse_gets_a_short_message():
    # astropy's own message adds three sentences on custom units and a link to its docs
    with pytest.raises(UnitsError) as info:
        lt.TimeSeries([1.0], fs=1.0, yunits="meter^2x")
    text = str(info.value)
    assert "meter^2x" in text and "x is not a valid unit" in text
    assert "def_unit" not in text and "https://" not in text and "did not parse" not in text


def test_version_and_parts_and_help(capsys):
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0 and capsys.readouterr().out.strip() == f"pyltpda {lt.__version__}"
    with pytest.raises(SystemExit) as info:
        main(["demo", "--parts", "nosuch"])
    err = capsys.readouterr().err
    assert info.value.code == 2 and "Traceback" not in err
    assert "invalid choice: 'nosuch' (choose from 'exercise', 'core', 'preprocessing', 'spectral'" in err
    top = build_parser().format_help()
    assert "``" not in top and ":func:" not in top and ":class:" not in top
    assert "--version" in top


def _options(parser, path):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _options(sub, [*path, name])
        elif not isinstance(action, argparse._HelpAction | argparse._VersionAction):
            yield " ".join(path), action


def test_every_option_of_the_core_commands_has_help():
    missing = [f"{path} {action.option_strings or action.dest}" for path, action in
               _options(build_parser(), ["pyltpda"]) if not action.help and " repo" not in path]
    assert missing == []


def test_console_version():
    out = subprocess.run([sys.executable, "-m", "pyltpda.cli.main", "--version"], capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout.startswith("pyltpda ")


def test_writing_into_a_missing_directory_names_the_path_given(tmp_path):
    # save named its hidden temporary file; export_hdf5 named 'x.h5.tmp' inside h5py's message
    ts = lt.TimeSeries([1.0, 2.0], fs=1.0, name="x")
    for write, name in ((lt.save, "x.lt"), (lt.export_hdf5, "x.h5"), (lt.export_text, "x.csv")):
        target = tmp_path / "nosuch" / name
        with pytest.raises(FileNotFoundError) as info:
            write(ts, target)
        assert info.value.filename == str(target), (write.__name__, str(info.value))
        assert ".tmp" not in str(info.value), (write.__name__, str(info.value))


@pytest.mark.parametrize(("typed", "choices", "expected"), [
    ("foo", ["floor", "cos"], []),          # 2 edits in 3 letters: not a typo
    ("x", ["exp", "sinh", "t"], []),
    ("nav", ["navs", "nfft"], ["navs"]),
    ("hanningg", ["Hanning", "Hamming"], ["Hanning"]),
    ("TimeSerie", ["TimeSeries", "FrequencySeries"], ["TimeSeries"]),
    ("Buterworth", ["butter", "butterworth", "cheby1"], ["butterworth"]),
])
def test_suggestions_are_plausible_typos_only(typed, choices, expected):
    from pyltpda._suggest import closest, edit_distance
    assert closest(typed, choices) == expected
    for hit in expected:  # the rule stated in the module: max(1, len // 3) edits
        assert edit_distance(typed.lower(), hit.lower()) <= max(1, len(typed) // 3)


def test_an_unknown_expression_name_far_from_everything_gets_no_hint():
    with pytest.raises(ParameterError) as info:
        lt.TimeSeries.from_expression("foo * t", fs=10, nsecs=1)
    assert "did you mean" not in str(info.value)
    assert "unknown name 'foo'" in str(info.value)
