"""Stored text never becomes code: scripts, parameter names, what `pyltpda info` prints."""

from __future__ import annotations

import ast
import subprocess
import sys

import numpy as np
import pytest
from _craft import join, reseal, split
from hypothesis import given, settings
from hypothesis import strategies as st

import pyltpda as lt
from pyltpda.cli.main import main
from pyltpda.errors import HistoryError, InvalidObjectError
from pyltpda.history.node import Node
from pyltpda.history.stored import printable
from pyltpda.io.native import read_bytes, write_bytes

INJECT = 'name="")\n__import__("os").system("touch {marker}")\n_ = dict(a'


def _with_param(obj, name, value, *, op=None):
    """A file whose last history node gets an extra parameter, ids and checksums made valid."""
    header, blobs = split(write_bytes(obj))
    node = header["nodes"][-1]
    node["params"][name] = value
    if op is not None:
        node["op"] = op
    return join(reseal(header), blobs)


@pytest.mark.parametrize("make", [lambda: lt.ssm_model(),
                                  lambda: lt.ssm_model().set_parameters(M=2.0),
                                  lambda: lt.TimeSeries([1.0, 2.0], fs=1.0).abs()])
def test_injected_parameter_name_refused_at_load(tmp_path, make):
    marker = tmp_path / "pwned"
    data = _with_param(make(), INJECT.format(marker=marker), 1.0)
    path = tmp_path / "evil.lt"
    path.write_bytes(data)
    with pytest.raises(InvalidObjectError, match="not a Python identifier"):
        lt.load(path)
    for cmd in ("script", "info", "rebuild"):
        assert main([cmd, str(path)]) == 2
    assert not marker.exists()


def test_keyword_and_undeclared_names_refused_at_load():
    ts = lt.TimeSeries([1.0, 2.0], fs=1.0).abs()
    for name in ("class", "lambda", "a b", "", "1x", "x\u200b"):
        with pytest.raises(InvalidObjectError, match="identifier"):
            read_bytes(_with_param(ts, name, 1.0))
    with pytest.raises(InvalidObjectError, match="no parameter 'window'"):
        read_bytes(_with_param(ts, "window", 1.0))
    # an operation taking **kwargs accepts any identifier (a model parameter) ...
    m = read_bytes(_with_param(lt.ssm_model().set_parameters(M=2.0), "K", 3.0))[0]
    assert m.history.node.params["K"] == 3.0
    # ... and an unknown operation loads (it never rebuilds) as long as its names are identifiers
    odd = read_bytes(_with_param(ts, "anything", 1.0, op="not_an_op"))[0]
    with pytest.raises(HistoryError, match="unknown operation"):
        lt.rebuild(odd)


def _script_names(script: str) -> tuple[set[str], set[str]]:
    """(variable names, keyword-argument names) used in a script."""
    tree = ast.parse(script)
    return ({n.id for n in ast.walk(tree) if isinstance(n, ast.Name)},
            {n.arg for n in ast.walk(tree) if isinstance(n, ast.keyword) and n.arg is not None})


_FIXED = {"base64", "io", "sys", "np", "Time", "lt", "_array", "_ARRAYS", "key", "result", "complex",
          "float", "__name__", "len"}


def _assert_fixed_names(script: str, ops: set[str]) -> None:
    from pyltpda.history.registry import get_operation

    names, keywords = _script_names(script)
    assert {n for n in names if not (n[0] in "vc" and n[1:].isdigit())} <= _FIXED
    declared = {p for op in ops for p in get_operation(op).parameters}
    assert keywords <= declared | {"allow_pickle", "format", "scale"}


def test_script_writer_keeps_stored_text_in_literals():
    """Even a history built in memory (never loaded) with hostile names cannot inject code."""
    m = lt.ssm_model().set_parameters(M=2.0)
    node = m.history.node
    for bad in (INJECT.format(marker="/tmp/x"), "a b", "class"):
        evil = Node(node.op, node.version, {**node.params, bad: 1.0}, node.parents)
        with pytest.raises(HistoryError, match="identifier"):
            m._with_history(evil).history.to_script()
    # names a **kwargs parameter takes are written as a dict literal, never as bare names
    script = m.history.to_script()
    assert "set_parameters(**{'M': 2.0})" in script
    _assert_fixed_names(script, {"ssm_model", "ssm_set_parameters"})
    # a declared parameter missing from a stored node is an error, not a KeyError
    bare = Node("abs", 1, {}, ())
    with pytest.raises(HistoryError, match="lacks its parameter"):
        lt.TimeSeries([1.0], fs=1.0)._with_history(bare).history.to_script()


_text = st.text(st.characters(codec="utf-8"), max_size=30)


@settings(max_examples=40, deadline=None)
@given(name=_text, desc=_text, units_ok=st.booleans(), value=_text)
def test_script_of_hostile_text_has_only_fixed_names(name, desc, units_ok, value):
    """Whatever text an object holds, the script's names are the writer's own."""
    ts = lt.TimeSeries(np.arange(3.0), fs=1.0, name=name, description=desc,
                       yunits="m" if units_ok else "")
    obj = ts.set_name(value)
    script = obj.history.to_script()
    _assert_fixed_names(script, {s.op for s in obj.history.steps()})
    ns: dict = {}
    exec(compile(script, "<script>", "exec"), ns)
    assert ns["result"].equals(obj)


def test_info_escapes_terminal_sequences(tmp_path, capsys):
    name = "\x1b[2J\x1b[H#0 os.system('rm -rf /')\n#1 fake step\r\u202e"
    ts = lt.TimeSeries([1.0, 2.0], fs=1.0, name=name, description="\x1b]0;title\x07")
    path = tmp_path / "a.lt"
    ts.save(path)
    assert main(["info", str(path)]) == 0
    out = capsys.readouterr().out
    assert "\x1b" not in out and "\r" not in out and "\u202e" not in out and "\x07" not in out
    assert "\\x1b[2J" in out
    assert all(not line.startswith("#1 fake") for line in out.splitlines())
    assert printable("tab\there") == "tab\\x09here" and printable("ünï ok") == "ünï ok"


def test_script_subprocess_runs_nothing_extra(tmp_path):
    """The generated script of a kwargs operation, run in a fresh interpreter, rebuilds the model."""
    m = lt.ssm_model().set_parameters(M=2.0, K=0.5)
    script = tmp_path / "s.py"
    script.write_text(m.history.to_script())
    out = tmp_path / "out.lt"
    subprocess.run([sys.executable, str(script), str(out)], check=True, capture_output=True, timeout=300)
    assert lt.load(out).equals(m)
