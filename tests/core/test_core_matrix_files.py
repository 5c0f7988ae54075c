"""Matrix: every object kind × every way out and back in.

Ways: the native file (path and bytes), HDF5, text/CSV, ``rebuild``, ``rebuild`` after a file
round trip, and the script of ``history.to_script()`` (run in-process and, for a few, as a
separate ``python`` process).  Object kinds include edge cases: empty, one sample, complex,
uncertainties, per-bin spectra metadata, N-d constants, special float values, odd names,
and objects made by chains of operations with several parents and multiple outputs.
"""

from __future__ import annotations

import copy
import json
import pickle
import struct
import subprocess
import sys

import astropy.units as u
import numpy as np
import pytest

import pyltpda as lt
from pyltpda.io.native import read_bytes, write_bytes

SPECIAL = np.array([np.nan, np.inf, -np.inf, -0.0, 5e-324, 1.7976931348623157e308, 1e-300, -1.5])


def _chain():
    a = lt.TimeSeries.randn(fs=8.0, nsecs=16.0, seed=11, yunits="V", t0="2016-03-01T00:00:00")
    b = lt.TimeSeries.sine(fs=8.0, nsecs=16.0, f=0.5, amplitude=0.1, yunits="V", t0="2016-03-01T00:00:00")
    c = (a + b).detrend(order=2).scale(2.0, yunits="m")
    parts = c.split(chunks=4)
    return lt.join([parts[0], parts[1]]) * parts[0].mean()


OBJECTS = {
    "ts_even": lambda: lt.TimeSeries(np.linspace(-1, 1, 9), fs=3.0, t0="2010-01-01T00:00:00", yunits="m",
                                     name="even", description="an even series"),
    "ts_even_dy": lambda: lt.TimeSeries(np.arange(5.0), fs=0.1, dy=np.full(5, 0.25), yunits="m s^-2"),
    "ts_toffset": lambda: lt.TimeSeries(np.arange(4.0), fs=2.0, toffset=12.25, t0=1e9, yunits="V"),
    "ts_complex": lambda: lt.TimeSeries(np.exp(1j * np.arange(6.0)), fs=1.0, yunits="m"),
    "ts_uneven": lambda: lt.TimeSeries([1.0, 2.0, 4.0, 8.0], x=[0.0, 0.1, 0.35, 2.0], dy=[0.1, 0.2, 0.3, 0.4],
                                       yunits="K"),
    "ts_empty": lambda: lt.TimeSeries([], fs=1.0),
    "ts_one": lambda: lt.TimeSeries([3.5], fs=10.0, yunits="A"),
    "ts_special": lambda: lt.TimeSeries(SPECIAL, fs=1.0),
    "ts_randn": lambda: lt.TimeSeries.randn(fs=100.0, nsecs=10.0, seed=5, yunits="m Hz^-1/2"),
    "fs_scalar_meta": lambda: lt.FrequencySeries([1.0, 2.0, 3.0], f=[0.0, 0.5, 1.0], yunits="m^2 Hz^-1",
                                                 fs=2.0, enbw=0.25, navs=7, dy=[0.1, 0.1, 0.2]),
    "fs_per_bin": lambda: lt.FrequencySeries([1.0, 2.0, 3.0], f=[0.1, 0.2, 0.4], enbw=np.array([0.1, 0.2, 0.3]),
                                             navs=np.array([9, 5, 2])),
    "fs_complex": lambda: lt.FrequencySeries(np.array([1 + 2j, -3j, 0.5]), f=[1.0, 2.0, 3.0], yunits="m N^-1"),
    "xy": lambda: lt.XYData([3.0, 1.0, 2.0], x=[2.0, -1.0, 0.5], xunits="V", yunits="m", dy=[0.5, 0.5, 0.5]),
    "xy_complex": lambda: lt.XYData(np.array([1j, 2.0]), x=[0.0, 1.0], xunits="K"),
    "cdata_scalar": lambda: lt.CData(9.81, yunits="m s^-2", dy=0.01, name="g"),
    "cdata_3d": lambda: lt.CData(np.arange(24.0).reshape(2, 3, 4), yunits="kg"),
    "cdata_complex": lambda: lt.CData(np.array([[1 + 1j, 2], [3, 4j]])),
    "cdata_empty": lambda: lt.CData(np.empty((0, 3))),
    "cdata_special": lambda: lt.CData(SPECIAL, dy=np.abs(np.nan_to_num(SPECIAL, posinf=1, neginf=1))),
    "odd_name": lambda: lt.CData(1.0, name='quote " \' newline \n tab \t ünïcode ✓ \x00', description="∂/∂t"),
    "chain": _chain,
    "split_output": lambda: lt.TimeSeries.from_expression("t", fs=2, nsecs=8).split(times=[1, 3, 5, 6])[1],
    "reduction": lambda: lt.TimeSeries.sine(fs=10, nsecs=10, f=1.0, yunits="m").rms(),
    "integral": lambda: lt.TimeSeries.ones(fs=4, nsecs=3, yunits="m s^-1").integrate(),
}
KINDS = sorted(OBJECTS)


def _same(a, b):
    assert b.equals(a), b.differences(a)


@pytest.fixture(params=KINDS)
def obj(request):
    return OBJECTS[request.param]()


def test_native_file(obj, tmp_path):
    path = tmp_path / "o.lt"
    obj.save(path)
    back = lt.load(path)
    _same(obj, back)
    assert back.uuid == obj.uuid
    assert back.history.node.id == obj.history.node.id
    assert [s.op for s in back.history.steps()] == [s.op for s in obj.history.steps()]
    for arr in (back.y, back.dy):
        assert arr is None or not arr.flags.writeable


def test_native_bytes(obj):
    data = write_bytes(obj)
    (back,) = read_bytes(data)
    _same(obj, back)
    assert write_bytes(back) == data  # canonical: the same object writes the same bytes


def test_hdf5(obj, tmp_path):
    h5py = pytest.importorskip("h5py")
    path = tmp_path / "o.h5"
    lt.export_hdf5(obj, path)
    back = lt.import_hdf5(path)
    assert len(back) == 1
    _same(obj, back[0])
    assert back[0].history.node.id == obj.history.node.id
    with h5py.File(path, "r") as f:  # readable without pyltpda
        g = f["objects/0"]
        assert g.attrs["type"] == obj.type_name
        np.testing.assert_array_equal(g["y"][()], obj.y)
        assert g.attrs["yunits"] == lt.format_unit(obj.yunits)
        if obj.dy is not None:
            np.testing.assert_array_equal(g["dy"][()], obj.dy)
        if isinstance(obj, lt.FrequencySeries):
            np.testing.assert_array_equal(g["f"][()], obj.f)


def test_rebuild(obj):
    _same(obj, lt.rebuild(obj))


def test_rebuild_after_a_file_round_trip(obj):
    _same(obj, lt.rebuild(read_bytes(write_bytes(obj))[0]))


def test_script_runs_in_process(obj):
    ns: dict = {"__name__": "not_main"}
    exec(compile(obj.history.to_script(), "<script>", "exec"), ns)
    _same(obj, ns["result"])


@pytest.mark.parametrize("kind", ["ts_special", "chain", "odd_name", "fs_per_bin"])
def test_script_runs_as_a_program(kind, tmp_path):
    obj = OBJECTS[kind]()
    script = tmp_path / "rebuild.py"
    script.write_text(obj.history.to_script())
    out = tmp_path / "out.lt"
    subprocess.run([sys.executable, str(script), str(out)], check=True, timeout=120)
    _same(obj, lt.load(out))


def test_objects_are_not_pickled_and_copies_are_themselves(obj):
    with pytest.raises(TypeError, match="not picklable"):
        pickle.dumps(obj)
    assert copy.copy(obj) is obj and copy.deepcopy(obj) is obj


def test_many_objects_in_one_file(tmp_path):
    objs = [OBJECTS[k]() for k in KINDS]
    path = tmp_path / "all.lt"
    lt.save(objs, path)
    back = lt.load_all(path)
    assert len(back) == len(objs)
    for a, b in zip(objs, back, strict=True):
        _same(a, b)
    h5 = tmp_path / "all.h5"
    lt.export_hdf5(objs, h5)
    for a, b in zip(objs, lt.import_hdf5(h5), strict=True):
        _same(a, b)


# -- text -----------------------------------------------------------------------------------------

TEXT_KINDS = [k for k in KINDS if k.startswith(("ts", "fs", "xy")) or k in ("cdata_scalar", "cdata_special",
                                                                            "reduction", "integral")]


@pytest.mark.parametrize("delimiter", [",", " ", "\t", ";"])
@pytest.mark.parametrize("kind", TEXT_KINDS)
def test_text_export_columns_are_exact(kind, delimiter, tmp_path):
    obj = OBJECTS[kind]()
    path = tmp_path / "o.txt"
    lt.export_text(obj, path, delimiter=delimiter)
    lines = path.read_text().splitlines()
    assert lines[0] == f"# pyltpda {type(obj).__name__} name={obj.name!r}"
    unit = lt.format_unit(obj.yunits)
    assert f"[{unit}]" in lines[1]
    table = np.loadtxt(path, delimiter=delimiter, ndmin=2)
    cols = []
    if isinstance(obj, lt.TimeSeries | lt.FrequencySeries | lt.XYData):
        cols.append(obj.x)
    y = obj.y.reshape(-1)
    cols += [y.real, y.imag] if obj.is_complex else [y]
    if obj.dy is not None:
        cols.append(obj.dy.reshape(-1))
    if y.size == 0:
        assert table.size == 0
        return
    assert table.shape == (y.size, len(cols))
    for i, c in enumerate(cols):
        np.testing.assert_array_equal(table[:, i], c)  # 17 significant digits: exact


@pytest.mark.parametrize("kind", ["ts_even", "ts_even_dy", "ts_toffset", "ts_uneven", "ts_special", "ts_randn"])
def test_text_round_trip_of_time_series(kind, tmp_path):
    obj = OBJECTS[kind]()
    path = tmp_path / "o.csv"
    lt.export_text(obj, path)
    back = lt.import_text(path, yunits=obj.yunits, t0=obj.t0)
    np.testing.assert_array_equal(back.y, obj.y)
    np.testing.assert_allclose(back.x, obj.x, rtol=1e-14, atol=1e-14)
    assert back.yunits == obj.yunits and back.t0 == obj.t0
    assert (back.fs is None) == (obj.fs is None)
    if obj.fs is not None:
        assert back.fs == pytest.approx(obj.fs, rel=1e-12)
    if obj.dy is not None:
        dy = lt.import_text(path, columns=(0, 2))
        np.testing.assert_array_equal(dy.y, obj.dy)
    # the file's bytes are in the history: the import rebuilds without the file
    path.unlink()
    _same(back, lt.rebuild(back))


def test_text_import_of_evenly_sampled_columns(tmp_path):
    path = tmp_path / "cols.txt"
    path.write_text("# a comment\n1.5 10\n2.5 20\n3.5 30\n")
    a, b = lt.import_text(path, columns=(0, 1), fs=4.0, delimiter=None)
    assert a.fs == b.fs == 4.0
    np.testing.assert_array_equal(a.y, [1.5, 2.5, 3.5])
    np.testing.assert_array_equal(b.y, [10.0, 20.0, 30.0])


def test_text_export_refuses_what_has_no_columns(tmp_path):
    with pytest.raises(lt.errors.ParameterError):
        lt.export_text(lt.CData(np.eye(2)), tmp_path / "x.txt")
    with pytest.raises(lt.errors.ParameterError):
        lt.export_text(lt.PZModel(poles=[1.0]), tmp_path / "x.txt")


# -- rebuild with changes, for every kind of step ---------------------------------------------------

def test_rebuild_with_changes_by_name_index_and_node_id():
    src = lt.TimeSeries.from_expression("t", fs=1, nsecs=20, yunits="m")
    r = src.detrend(order=0).scale(3.0) + 1.0
    steps = r.history.steps()
    assert [s.op for s in steps] == ["from_expression", "detrend", "scale", "add"]
    by_name = lt.rebuild(r, changes={"scale": {"factor": 6.0}})
    by_index = lt.rebuild(r, changes={2: {"factor": 6.0}})
    by_id = lt.rebuild(r, changes={steps[2].node_id[:16]: {"factor": 6.0}})
    for other in (by_index, by_id):
        _same(by_name, other)
    np.testing.assert_allclose(by_name.y, (src.y - src.y.mean()) * 6.0 + 1.0, rtol=1e-14)
    changed_source = lt.rebuild(r, changes={"from_expression": {"expression": "2*t", "nsecs": 10}})
    assert len(changed_source) == 10
    np.testing.assert_allclose(changed_source.y, (2 * np.arange(10.0) - 9.0) * 3.0 + 1.0, rtol=1e-14)


@pytest.mark.parametrize(("changes", "match"), [
    ({"nope": {"a": 1}}, "no step 'nope'"),
    ({"scale": {"nope": 1}}, "no parameter 'nope'"),
    ({99: {"factor": 1}}, "outside"),
    ({True: {"factor": 1}}, "not a step"),
    ({1.5: {"factor": 1}}, "must be an operation name"),
    ({"scale": [("factor", 1)]}, "dict"),
    ({"scale": {"factor": lt.CData(2.0)}}, "cannot be substituted"),
])
def test_rebuild_refuses_bad_changes_before_running(changes, match):
    r = lt.TimeSeries.from_expression("t", fs=1, nsecs=4).scale(2.0)
    with pytest.raises(lt.errors.HistoryError, match=match):
        lt.rebuild(r, changes=changes)


def test_units_and_times_survive_as_parameters():
    ts = lt.TimeSeries.zeros(fs=1, nsecs=4, t0="2012-12-21T11:11:11.123456789", yunits=u.m / u.s)
    off = ts.offset(3 * u.mm / u.s).timeshift(None)
    for back in (lt.rebuild(off), read_bytes(write_bytes(off))[0]):
        _same(off, back)
    ns: dict = {}
    exec(compile(off.history.to_script(), "<script>", "exec"), ns)
    _same(off, ns["result"])
    assert ns["result"].t0 == ts.t0


@pytest.mark.parametrize("make", [lambda y: lt.TimeSeries(y, fs=1).abs(),
                                  lambda y: lt.TimeSeries(y, fs=1).to_units(""),
                                  lambda y: lt.FrequencySeries(y, f=np.arange(y.size), navs=y.copy())])
def test_equal_arrays_are_stored_once(make):
    """An object whose data equals its raw input in content (not identity) stores one blob."""
    y = np.arange(1.0, 1001.0)
    data = write_bytes(make(y))
    _, _, header_offset, _ = struct.unpack("<8sIQQ", data[:28])
    header = json.loads(data[header_offset:])
    listed = sum(-(-a["nbytes"] // 64) * 64 for a in header["arrays"].values())
    assert header_offset == 64 + listed  # no blob that the header does not list
    (back,) = read_bytes(data)
    assert write_bytes(back) == data
