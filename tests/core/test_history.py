import hashlib
import json
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pyltpda as lt
from pyltpda.errors import HistoryError, ParameterError
from pyltpda.history.node import Node, topological
from pyltpda.history.node import array_sha256 as _array_sha


def test_node_ids_are_content_hashes_shared_subhistories():
    a = lt.TimeSeries.sine(fs=10, nsecs=1, f=1.0)
    b = lt.TimeSeries.sine(fs=10, nsecs=1, f=1.0)
    assert a.history.node.id == b.history.node.id  # same content, same id
    c = lt.TimeSeries.sine(fs=10, nsecs=1, f=2.0)
    assert c.history.node.id != a.history.node.id
    r = a + a
    assert len(r.history.node.parents) == 1  # the same object appears once as a parent
    assert len(r.history) == 2


def test_node_records_provenance():
    a = lt.TimeSeries.randn(fs=1, nsecs=4, seed=5)
    node = a.history.node
    assert node.op == "randn" and node.version == 1
    assert node.params["seed"] == 5
    assert node.package_version == lt.__version__
    assert node.time.endswith("+00:00")


def _sha256_of(array: np.ndarray) -> str:
    """The documented canonical encoding, written out independently: SHA-256 of
    ``"<dtype.str>|<shape>|"`` followed by the C-ordered bytes."""
    arr = np.ascontiguousarray(array)
    return hashlib.sha256(f"{arr.dtype.str}|{arr.shape}|".encode() + arr.tobytes(order="C")).hexdigest()


def test_constructor_arrays_kept_by_hash():
    y = np.arange(10.0)
    a = lt.TimeSeries(y, fs=1.0)
    refs = list(a.history.node.arrays())
    assert len(refs) == 1
    np.testing.assert_array_equal(refs[0].array, y)
    assert refs[0].sha == _sha256_of(y)
    # the node id is the SHA-256 of the canonical JSON of (op, output, params, parents, version)
    node = a.history.node
    content = {"op": node.op, "output": node.output, "params": json.loads(node.params_json()),
               "parents": [], "version": node.version}
    text = json.dumps(content, sort_keys=True, separators=(",", ":"), allow_nan=False)
    assert node.id == hashlib.sha256(text.encode()).hexdigest()
    # a 1-ulp change of one sample changes the array hash and the node id
    y2 = y.copy()
    y2[7] = np.nextafter(y2[7], np.inf)
    b = lt.TimeSeries(y2, fs=1.0)
    assert b.history.node.arrays()[0].sha == _sha256_of(y2) != refs[0].sha
    assert b.history.node.id != node.id and not b.equals(a)
    # dtype, shape and memory order enter the hash: same bytes, other dtype or shape hash differently
    assert _array_sha(y.view(np.int64)) != _array_sha(y)
    assert _array_sha(y.reshape(2, 5)) != _array_sha(y)
    m = np.arange(6.0).reshape(2, 3)
    assert _array_sha(np.asfortranarray(m)) == _array_sha(m) == _sha256_of(m)


def test_steps_dot_and_str():
    a = lt.TimeSeries.sine(fs=10, nsecs=1, f=1.0, name="s")
    b = (a * 2.0).sqrt()
    steps = b.history.steps()
    assert [s.op for s in steps] == ["sine", "mul", "sqrt"]
    assert steps[1].parents == (0,)
    assert steps[1].params["b"] == 2.0
    dot = b.history.to_dot()
    assert dot.startswith("digraph") and "n0 -> n1" in dot and "n1 -> n2" in dot
    assert "#2 sqrt" in str(b.history)


def test_history_plot_headless():
    a = (lt.TimeSeries.sine(fs=10, nsecs=1, f=1.0) + lt.TimeSeries.ones(fs=10, nsecs=1)).abs()
    fig = a.history.plot()
    assert sum(t.get_text().startswith('#') for t in fig.axes[0].texts) == 4


def test_deep_chain_is_linear_and_iterative():
    a = lt.TimeSeries.zeros(fs=1, nsecs=4)
    for _ in range(3000):
        a = a + 1.0
    assert len(a.history) == 3001  # no recursion error
    assert lt.rebuild(a, progress=False).equals(a)
    assert a.history.to_script().count("+ 1.0") == 3000


def test_rebuild_bit_for_bit_with_random_draws():
    n = lt.TimeSeries.randn(fs=10, nsecs=100)  # seed drawn and recorded
    r = (n * 3.0 + lt.TimeSeries.sine(fs=10, nsecs=100, f=0.3)).abs().log()
    again = lt.rebuild(r)
    assert again.equals(r)
    assert again.y.tobytes() == r.y.tobytes()
    assert again.uuid != r.uuid


def test_rebuild_with_changes():
    a = lt.TimeSeries.sine(fs=10, nsecs=10, f=1.0)
    b = a * 2.0
    c = lt.rebuild(b, changes={"sine": {"f": 2.0}})
    np.testing.assert_allclose(c.y, 2 * lt.TimeSeries.sine(fs=10, nsecs=10, f=2.0).y, rtol=1e-15)
    d = lt.rebuild(b, changes={1: {"b": 5.0}})
    np.testing.assert_allclose(d.y, 5 * a.y, rtol=1e-15)
    e = lt.rebuild(b, changes={b.history.node.id[:16]: {"b": -1.0}})
    np.testing.assert_allclose(e.y, -a.y, rtol=1e-15)
    with pytest.raises(HistoryError, match="no step 'psd'"):
        lt.rebuild(b, changes={"psd": {"nfft": 3}})
    with pytest.raises(HistoryError, match="no parameter 'window'"):
        lt.rebuild(b, changes={"sine": {"window": 3}})
    with pytest.raises(HistoryError, match="outside"):
        lt.rebuild(b, changes={7: {"b": 1.0}})


def test_rebuild_with_replaced_inputs(monkeypatch):
    """The same analysis on another input: every step after the replaced one runs on the new
    object, the steps that made the old one do not, and the result's history is the one a direct
    run on the new input records (same node id)."""
    quick = lt.TimeSeries.randn(fs=10, nsecs=20, seed=1).set_name("quick")
    full = lt.TimeSeries.randn(fs=10, nsecs=20, seed=2).set_name("full")
    other = lt.TimeSeries.sine(fs=10, nsecs=20, f=0.5)

    def analysis(x):
        return ((x * 2.0 + other).abs() + 1.0).log()

    first = analysis(quick)
    again = lt.rebuild(first, inputs={quick: full})
    direct = analysis(full)
    assert again.y.tobytes() == direct.y.tobytes()
    assert again.history.node.id == direct.history.node.id
    assert full.history.node.id in {n.id for n in again.history.nodes()}
    assert quick.history.node.id not in {n.id for n in again.history.nodes()}
    # by node id (prefix), with a change of parameter in the same rebuild
    mul = next(n for n in first.history.nodes() if n.op == "mul" and n.parents[0].id == quick.history.node.id)
    by_id = lt.rebuild(first, inputs={quick.history.node.id[:14]: full}, changes={mul.id[:16]: {"b": 3.0}})
    np.testing.assert_array_equal(by_id.y, ((full * 3.0 + other).abs() + 1.0).log().y)
    # an intermediate result can be replaced too: the steps before it are not needed
    mid = quick * 2.0 + other
    swapped = lt.rebuild(first, inputs={mid: full})
    np.testing.assert_array_equal(swapped.y, (full.abs() + 1.0).log().y)
    # the rebuilt object rebuilds itself from its own (new) history
    assert lt.verify(again).identical
    # several results in one pass: the shared steps run once
    calls = []
    rb = sys.modules["pyltpda.history.rebuild"]
    real = rb._call
    monkeypatch.setattr(rb, "_call", lambda op, kw: calls.append(op.name) or real(op, kw))
    both = lt.rebuild([first, first.sqrt()], inputs={quick: full})
    monkeypatch.undo()
    assert both[0].equals(direct) and both[1].equals(direct.sqrt())
    assert calls.count("mul") == 1 and calls.count("log") == 1 and "randn" not in calls
    checks = lt.verify([again, direct.sqrt()])
    assert [c.identical for c in checks] == [True, True]


def test_rebuild_refuses_inputs_not_in_the_history():
    a = lt.TimeSeries.sine(fs=10, nsecs=10, f=1.0)
    b = a * 2.0
    stranger = lt.TimeSeries.zeros(fs=10, nsecs=10)
    with pytest.raises(HistoryError, match="not in this history"):
        lt.rebuild(b, inputs={stranger: a})
    with pytest.raises(HistoryError, match="not in this history"):
        lt.rebuild(b, inputs={"0" * 20: a})
    with pytest.raises(HistoryError, match="12"):
        lt.rebuild(b, inputs={"abc": a})
    with pytest.raises(HistoryError, match="not a pyltpda object"):
        lt.rebuild(b, inputs={a: np.zeros(100)})
    with pytest.raises(HistoryError, match="must be a dict"):
        lt.rebuild(b, inputs=[(a, stranger)])
    # a change aimed at a step before the replaced input has nothing to change
    with pytest.raises(HistoryError, match="no step 'sine'"):
        lt.rebuild(b, inputs={a: stranger}, changes={"sine": {"f": 2.0}})


def _tamper(obj, op=None, params=None):
    node = obj.history.node
    fake = Node(op or node.op, node.version, params if params is not None else node.params,
                node.parents, node.output)
    return obj._with_history(fake)


def test_rebuild_refuses_unknown_operation_before_running(tmp_path):
    marker = tmp_path / "ran"
    a = lt.TimeSeries.zeros(fs=1, nsecs=2)
    bad = _tamper(a, op="os.system", params={"command": f"touch {marker}"})
    with pytest.raises(HistoryError, match="os.system"):
        lt.rebuild(bad)
    assert not marker.exists()


def test_rebuild_refuses_undeclared_parameter():
    a = lt.TimeSeries.zeros(fs=1, nsecs=2)
    params = dict(a.history.node.params)
    params["evil"] = "x"
    with pytest.raises(HistoryError, match="no parameter 'evil'"):
        lt.rebuild(_tamper(a, params=params))


def test_rebuild_refuses_newer_version():
    a = lt.TimeSeries.zeros(fs=1, nsecs=2)
    node = a.history.node
    fake = Node(node.op, 99, node.params, node.parents)
    with pytest.raises(HistoryError, match="version 99"):
        lt.rebuild(a._with_history(fake))


def test_to_script_runs_in_fresh_interpreter(tmp_path):
    a = lt.TimeSeries(np.linspace(0, 1, 50), fs=5.0, yunits="m", t0="2020-02-02T00:00:00", dy=0.1)
    b = ((a * lt.CData(2.0, yunits="s")) ** 2).sqrt() - 1.0 * lt.parse_unit("m s")
    script = tmp_path / "s.py"
    script.write_text(b.history.to_script())
    out = tmp_path / "out.lt"
    subprocess.run([sys.executable, str(script), str(out)], check=True, capture_output=True)
    assert lt.load(out).equals(b)


def test_to_script_embed_limit():
    a = lt.TimeSeries(np.zeros(1000), fs=1.0)
    with pytest.raises(HistoryError, match="embed_limit"):
        a.history.to_script(embed_limit=100)


def test_describe_and_operations(capsys):
    text = lt.describe("sine")
    assert "amplitude = 1.0" in text and "constructors" in text
    assert capsys.readouterr().out == ""  # returned, not printed (the REPL would show it twice)
    ops = lt.operations()
    assert {"arithmetic", "constructors", "maths", "reductions"} <= set(ops)
    with pytest.raises(HistoryError, match="unknown operation 'nope'"):
        lt.describe("nope")


def test_bad_call_is_parameter_error():
    with pytest.raises(ParameterError):
        lt.TimeSeries.sine(fs=1, nsecs=1)  # f missing


def test_unrecordable_parameter():
    with pytest.raises(TypeError, match="cannot be recorded"):
        lt.TimeSeries.sine(fs=1, nsecs=1, f=1.0, name=object())


def test_multi_output_nodes_share_call(tmp_path):
    p = tmp_path / "d.txt"
    p.write_text("0 1 2\n1 3 4\n")
    a, b = lt.TimeSeries.from_text(p, columns=(0, 1, 2))
    assert a.history.node.output == 0 and b.history.node.output == 1
    assert a.history.node.call_id == b.history.node.call_id
    s = (a + b)
    assert lt.rebuild(s).equals(s)
    assert s.history.to_script().count("from_text_content") == 1


def test_topological_order_diamond():
    a = lt.TimeSeries.ones(fs=1, nsecs=2)
    b, c = a * 2.0, a * 3.0
    d = b + c
    order = [n.op for n in topological([d.history.node])]
    assert order[0] == "ones" and order[-1] == "add" and len(order) == 4


_UNARY = ["abs", "sqrt", "exp", "sin", "cos", "tanh", "conj", "real"]


@st.composite
def chains(draw):
    steps = draw(st.lists(st.one_of(
        st.tuples(st.just("scalar"), st.sampled_from(["+", "-", "*", "/"]),
                  st.floats(0.1, 10, allow_nan=False)),
        st.tuples(st.just("unary"), st.sampled_from(_UNARY), st.none()),
        st.tuples(st.just("self"), st.sampled_from(["+", "*"]), st.none()),
    ), min_size=1, max_size=12))
    return draw(st.integers(0, 2**32)), steps


@settings(max_examples=40, deadline=None)
@given(chains())
def test_property_rebuild_equals_for_random_chains(chain):
    seed, steps = chain
    x = lt.TimeSeries.randn(fs=4, nsecs=8, seed=seed, sigma=0.1)
    for kind, op, value in steps:
        if kind == "scalar":
            x = {"+": x.__add__, "-": x.__sub__, "*": x.__mul__, "/": x.__truediv__}[op](value)
        elif kind == "unary":
            x = getattr(x, op)()
        else:
            x = x + x if op == "+" else x * x
    assert lt.rebuild(x).equals(x)


def test_steps_are_json():
    """steps() parameters are plain JSON: arrays by their hash, parents by index, complex tagged."""
    y = np.arange(3.0)
    b = lt.TimeSeries(y, fs=1.0, t0="2021-01-01T00:00:00") * complex(1, 2)
    steps = json.loads(json.dumps([s.params for s in b.history.steps()], allow_nan=False))
    assert steps[0] == {"y": {"__array__": _sha256_of(y)}, "fs": 1.0, "x": None,
                        "t0": "2021-01-01T00:00:00", "toffset": 0.0, "yunits": "", "name": "",
                        "description": "", "dy": None}
    assert steps[1] == {"a": {"__parent__": 0}, "b": {"__complex__": [1.0, 2.0]}}


def test_many_outputs_share_their_parameters(tmp_path):
    """A call with N outputs costs O(N) to hash, save, load, script and rebuild, not O(N²)."""
    p = tmp_path / "wide.txt"
    ncols = 400
    p.write_text("\n".join(" ".join(str(r * ncols + c) for c in range(ncols)) for r in range(3)))
    cols = lt.TimeSeries.from_text(p, columns=tuple(range(ncols)), fs=1.0)
    total = cols[0]
    for c in cols[1:]:
        total = total + c
    assert lt.rebuild(total).equals(total)
    path = tmp_path / "t.lt"
    total.save(path)
    back = lt.load(path)
    assert back.equals(total) and lt.rebuild(back).equals(total)
    nodes = back.history.nodes()
    siblings = [n for n in nodes if n.op == "from_text"]
    assert len(siblings) == ncols and len({id(n.params) for n in siblings}) == 1
    assert path.stat().st_size < 400_000  # parameters stored once, not 400 times
