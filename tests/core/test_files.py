import hashlib
import io
import json
import pickle
import struct
import zipfile

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import pyltpda as lt
from pyltpda.errors import HistoryError, InvalidObjectError
from pyltpda.history.node import canonical_json
from pyltpda.io.native import FORMAT_VERSION, MAGIC, preamble, read_bytes, write_bytes

PRE = struct.Struct("<8sIQQ")
ALIGN = 64


def split_file(data: bytes):
    """(header dict, blob bytes) of a native file: preamble, blobs from byte 64, header at the end."""
    _magic, _version, hoff, hlen = PRE.unpack(data[:PRE.size])
    return json.loads(data[hoff:hoff + hlen]), data[ALIGN:hoff]


def join_file(header: dict, blobs: bytes, version: int = FORMAT_VERSION) -> bytes:
    text = json.dumps(header).encode()
    pre = PRE.pack(MAGIC, version, ALIGN + len(blobs), len(text))
    pre += hashlib.sha256(pre + text).digest()  # the header checksum
    return pre + b"\0" * (ALIGN - len(pre)) + blobs + text


def sample_objects():
    ts = lt.TimeSeries.randn(fs=10, nsecs=10, seed=1, yunits="m", t0="2016-01-01T00:00:00") * 2.0
    return [ts,
            lt.TimeSeries([1.0, 2.0, 4.0], x=[0.0, 1.0, 3.0], yunits="V", dy=[0.1, 0.1, 0.2]),
            lt.FrequencySeries(np.array([1 + 1j, 2 - 1j]), f=[0.1, 0.2], yunits="m N^-1", enbw=0.01,
                               navs=np.array([3, 4])),
            lt.XYData([1.0, 2.0], x=[3.0, 4.0], xunits="K", yunits="m"),
            lt.CData(np.eye(3), yunits="kg", name="I"),
            lt.CData(2.5, yunits="m", dy=0.5)]


@pytest.mark.parametrize("index", range(6))
def test_round_trip_each_type(tmp_path, index):
    obj = sample_objects()[index]
    path = tmp_path / "o.lt"
    obj.save(path)
    back = lt.load(path)
    assert back.equals(obj), back.differences(obj)
    assert back.uuid == obj.uuid
    assert back.history.node.id == obj.history.node.id
    assert lt.rebuild(back).equals(obj)


def test_several_objects_one_file_share_history(tmp_path):
    a = lt.TimeSeries.sine(fs=10, nsecs=100, f=0.1)
    b, c = a * 2.0, a + 1.0
    path = tmp_path / "many.lt"
    lt.save([a, b, c], path)
    back = lt.load_all(path)
    assert [x.equals(y) for x, y in zip(back, [a, b, c], strict=True)] == [True] * 3
    header, _ = split_file(path.read_bytes())
    assert len(header["nodes"]) == 3  # the shared sine node is stored once
    assert isinstance(lt.load(path), list)


def test_procinfo_round_trip(tmp_path):
    a = lt.TimeSeries([1.0, 2.0], fs=1.0)
    b = a._copy(procinfo={"state": np.array([1.0, 2.0]), "n": 3, "label": "x"})
    path = tmp_path / "p.lt"
    b.save(path)
    back = lt.load(path)
    np.testing.assert_array_equal(back.procinfo["state"], [1.0, 2.0])
    assert back.procinfo["n"] == 3 and back.procinfo["label"] == "x"


def test_save_is_atomic_on_failure(tmp_path):
    path = tmp_path / "x.lt"
    lt.CData(1.0).save(path)
    before = path.read_bytes()

    class Boom(lt.CData):
        type_name = "BoomTest"

        def _state(self):
            raise RuntimeError("disk full")

    bad = Boom._make(y=np.zeros(1), dy=None, yunits=lt.parse_unit(""))
    object.__setattr__(bad, "_history", lt.CData(1.0).history)
    with pytest.raises(RuntimeError):
        lt.save(bad, path)
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["x.lt"]


# -- hostile and damaged files ----------------------------------------------------------------

def test_pickle_file_refused(tmp_path):
    path = tmp_path / "evil.lt"
    path.write_bytes(pickle.dumps({"y": [1, 2, 3]}))
    with pytest.raises(InvalidObjectError, match="magic"):
        lt.load(path)


def test_pickled_array_blob_and_object_dtype_refused():
    data = write_bytes(lt.TimeSeries([1.0, 2.0], fs=1.0))
    header, blobs = split_file(data)
    sha = next(iter(header["arrays"]))
    header["arrays"][sha]["dtype"] = "|O"
    with pytest.raises(InvalidObjectError, match="not a plain numeric dtype"):
        read_bytes(join_file(header, blobs))
    header["arrays"][sha]["dtype"] = "<f8"
    evil = pickle.dumps(np.array([object()], dtype=object))
    with pytest.raises(InvalidObjectError):
        read_bytes(join_file(header, evil + blobs[len(evil):]))


def test_zip_bomb_and_oversized_declaration_refused(tmp_path):
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("arrays/y.npy", b"\0" * 50_000_000)
    path = tmp_path / "bomb.lt"
    path.write_bytes(buf.getvalue())
    with pytest.raises(InvalidObjectError, match="magic"):
        lt.load(path)
    header, blobs = split_file(write_bytes(lt.TimeSeries([1.0, 2.0], fs=1.0)))
    sha = next(iter(header["arrays"]))
    header["arrays"][sha].update(shape=[10**12], nbytes=8 * 10**12)
    with pytest.raises(InvalidObjectError, match="beyond the data section"):
        read_bytes(join_file(header, blobs))
    data = join_file(header, blobs)
    with pytest.raises(InvalidObjectError, match="does not match the declared header"):
        read_bytes(data[:PRE.size - 16] + struct.pack("<QQ", 10**13, 10) + data[PRE.size:])
    header["arrays"][sha].update(shape=[10**6], nbytes=8)
    with pytest.raises(InvalidObjectError, match="does not match shape"):
        read_bytes(join_file(header, blobs))


def test_huge_header_length_refused():
    data = PRE.pack(MAGIC, FORMAT_VERSION, 64, 2**60) + b"{}"
    with pytest.raises(InvalidObjectError, match="header length"):
        read_bytes(data)


def test_deeply_nested_json_refused():
    text = ("[" * 100_000 + "]" * 100_000).encode()
    pre = preamble(ALIGN, text)
    with pytest.raises(InvalidObjectError, match="nested too deeply"):
        read_bytes(pre + b"\0" * (ALIGN - len(pre)) + text)
    data = write_bytes(lt.TimeSeries([1.0], fs=1.0, name="NAME"))
    header, blobs = split_file(data)
    text = json.dumps(header).replace('"NAME"', '{"a":' * 5000 + "1" + "}" * 5000, 1).encode()
    pre = preamble(ALIGN + len(blobs), text)
    with pytest.raises(InvalidObjectError):
        read_bytes(pre + b"\0" * (ALIGN - len(pre)) + blobs + text)


def test_wrong_checksum_detected():
    data = bytearray(write_bytes(lt.TimeSeries(np.arange(100.0), fs=1.0)))
    data[70] ^= 0xFF
    with pytest.raises(InvalidObjectError, match="checksum mismatch"):
        read_bytes(bytes(data))


def test_unknown_format_version():
    header, blobs = split_file(write_bytes(lt.CData(1.0)))
    with pytest.raises(InvalidObjectError, match="unknown format version 3"):
        read_bytes(join_file(header, blobs, version=3))
    header["format_version"] = 7
    with pytest.raises(InvalidObjectError, match="format version 7"):
        read_bytes(join_file(header, blobs))


@pytest.mark.parametrize("cut", [0, 5, 19, 100, -1, -9])
def test_truncated_file(cut):
    data = write_bytes(lt.TimeSeries(np.arange(50.0), fs=1.0))
    with pytest.raises(InvalidObjectError):
        read_bytes(data[:cut])


def test_unknown_object_type_never_imported():
    header, blobs = split_file(write_bytes(lt.CData(1.0)))
    header["objects"][0]["type"] = "os.system"
    with pytest.raises(InvalidObjectError, match="unknown object type 'os.system'"):
        read_bytes(join_file(header, blobs))


def test_tampered_history_detected():
    header, blobs = split_file(write_bytes(lt.TimeSeries.sine(fs=1, nsecs=4, f=0.1)))
    header["nodes"][0]["params"]["f"] = 0.2
    with pytest.raises(InvalidObjectError, match="altered"):
        read_bytes(join_file(header, blobs))


def test_history_naming_os_system_loads_but_never_runs(tmp_path):
    marker = tmp_path / "pwned"
    header, blobs = split_file(write_bytes(lt.CData(1.0)))
    node = header["nodes"][0]
    node["op"] = "os.system"
    node["params"] = {"command": f"touch {marker}"}
    content = {"op": node["op"], "version": node["version"], "params": node["params"],
               "parents": [], "output": None}
    node["id"] = hashlib.sha256(canonical_json(content).encode()).hexdigest()
    header["objects"][0]["history"] = node["id"]
    obj = read_bytes(join_file(header, blobs))[0]
    assert obj.history.node.op == "os.system"
    with pytest.raises(HistoryError, match="unknown operation 'os.system'"):
        lt.rebuild(obj)
    assert not marker.exists()


def test_garbage_files(tmp_path):
    for i, data in enumerate([b"", b"PYLTPDA\0", MAGIC + b"\x01\0\0\0" + b"\xff" * 8, b"\x89PNG\r\n"]):
        p = tmp_path / f"g{i}.lt"
        p.write_bytes(data)
        with pytest.raises(InvalidObjectError):
            lt.load(p)


# -- properties -------------------------------------------------------------------------------

values = st.floats(allow_nan=True, allow_infinity=True, width=64)


@settings(max_examples=40, deadline=None)
@given(arrays(np.float64, st.integers(1, 50), elements=values),
       st.sampled_from(["", "m", "m s^-2 Hz^-1/2", "V"]),
       st.floats(0.01, 1e4), st.text(max_size=20), st.booleans())
def test_property_save_load_round_trip(y, units, fs, name, complex_):
    data = y * (1 + 1j) if complex_ else y
    obj = lt.TimeSeries(data, fs=fs, yunits=units, name=name)
    back = read_bytes(write_bytes(obj))[0]
    assert back.equals(obj)
    assert back.y.tobytes() == obj.y.tobytes()


def test_text_export_import_exact(tmp_path):
    a = lt.TimeSeries.randn(fs=4, nsecs=10, seed=2, yunits="m")
    p = tmp_path / "a.csv"
    lt.export_text(a, p)
    back = lt.import_text(p, yunits="m")
    assert back.y.tobytes() == a.y.tobytes()
    assert back.fs == 4.0
    text = p.read_text()
    assert "pyltpda TimeSeries" in text and "y [m]" in text


def test_text_export_complex_spectrum_with_dy(tmp_path):
    s = lt.FrequencySeries(np.array([1 + 2j, 3 - 4j]), f=[0.1, 0.2], yunits="V", dy=[0.1, 0.2])
    p = tmp_path / "s.txt"
    lt.export_text(s, p, delimiter=" ")
    table = np.loadtxt(p)
    np.testing.assert_array_equal(table, [[0.1, 1, 2, 0.1], [0.2, 3, -4, 0.2]])


def test_hdf5_round_trip_with_history_and_plain_layout(tmp_path):
    import h5py

    objs = sample_objects()
    p = tmp_path / "o.h5"
    lt.export_hdf5(objs, p)
    back = lt.import_hdf5(p)
    assert all(b.equals(o) for b, o in zip(back, objs, strict=True))
    assert lt.rebuild(back[0]).equals(objs[0])
    with h5py.File(p, "r") as f:
        np.testing.assert_array_equal(f["objects/0/y"][()], objs[0].y)
        assert f["objects/0"].attrs["yunits"] == "m"


def test_hdf5_corrupted_array_detected(tmp_path):
    import h5py

    p = tmp_path / "o.h5"
    lt.export_hdf5(lt.TimeSeries(np.arange(10.0), fs=1.0), p)
    with h5py.File(p, "r+") as f:
        name = next(iter(f["arrays"]))
        f["arrays"][name][3] = 99.0
    with pytest.raises(InvalidObjectError, match="checksum"):
        lt.import_hdf5(p)
    bad = tmp_path / "plain.h5"
    with h5py.File(bad, "w") as f:
        f["x"] = np.zeros(3)
    with pytest.raises(InvalidObjectError, match="not a pyltpda"):
        lt.import_hdf5(bad)
