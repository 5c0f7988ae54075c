"""Malformed files and inputs give pyltpda's errors, never raw ones; files are written like others."""

from __future__ import annotations

import os
import stat
import sys
import threading

import numpy as np
import pytest
from _craft import join, reseal, split

import pyltpda as lt
from pyltpda.cli.main import main
from pyltpda.errors import InvalidObjectError, ParameterError, UnitsError
from pyltpda.io.native import read_bytes, write_bytes


def _edit_meta(obj, **meta):
    header, blobs = split(write_bytes(obj))
    header["objects"][0]["meta"].update(meta)
    return join(header, blobs)


@pytest.mark.parametrize("tname", ["DataObject", "Series", "TransferObject", "TransferModel",
                                   "DigitalFilter", "LTPDAObject", "os.system", 7])
def test_abstract_or_unknown_stored_type(tname):
    header, blobs = split(write_bytes(lt.TimeSeries([1.0], fs=1.0)))
    header["objects"][0]["type"] = tname
    with pytest.raises(InvalidObjectError, match="abstract|unknown object type"):
        read_bytes(join(header, blobs))


def test_bad_units_and_times_in_metadata(tmp_path):
    ts = lt.TimeSeries([1.0, 2.0], fs=1.0, yunits="m")
    with pytest.raises(InvalidObjectError, match="divides by zero"):
        read_bytes(_edit_meta(ts, yunits="m^1/0"))
    with pytest.raises(InvalidObjectError, match="longer than"):
        read_bytes(_edit_meta(ts, yunits="m " * 2_500_000))  # a 5 MB unit string
    with pytest.raises(UnitsError, match="divides by zero"):
        lt.parse_unit("m^1/0")
    for t0 in ([1e300, 0.0], [-1e300, 0.0], [1e7, 0.0]):
        path = tmp_path / "t.lt"
        path.write_bytes(_edit_meta(ts, t0=t0))
        with pytest.raises(InvalidObjectError, match="t0"):
            lt.load(path)
        assert main(["info", str(path)]) == 2


def test_nan_constant_in_header_refused():
    header, blobs = split(write_bytes(lt.TimeSeries([1.0, 2.0], fs=1.0)))
    text = join(header, blobs)
    crafted = split(text)[0]
    raw = __import__("json").dumps(crafted).replace('"fs": 1.0', '"fs": NaN').encode()
    assert b"NaN" in raw
    with pytest.raises(InvalidObjectError, match="not JSON"):
        read_bytes(join(raw, blobs))


def test_parent_index_out_of_range(tmp_path):
    a = lt.TimeSeries([1.0, 2.0], fs=1.0)
    for index in (1, 5, -1):
        header, blobs = split(write_bytes(a + a))
        node = header["nodes"][-1]
        node["params"]["b"] = {"__parent__": index}
        path = tmp_path / "p.lt"
        path.write_bytes(join(reseal(header), blobs))
        with pytest.raises(InvalidObjectError, match=f"refers to parent {index}"):
            lt.load(path)
        assert main(["script", str(path)]) == 2


def test_expression_errors_are_parameter_errors():
    ts = lt.TimeSeries(np.arange(10.0), fs=1.0)
    with pytest.raises(ParameterError, match="negative integer powers"):
        ts.find("n**-1 > 0")
    assert len(ts.find("n > 2")) == 7


def test_expression_work_is_bounded():
    def balanced(n):
        return "t" if n == 1 else f"({balanced(n // 2)}+{balanced(n - n // 2)})"

    expr = balanced(2048)  # 8189 characters, 2047 additions
    assert len(expr) == 8189
    with pytest.raises(ParameterError, match="element operations"):
        lt.TimeSeries.from_expression(expr, fs=1e4, nsecs=1e3)  # 10⁷ samples
    small = lt.TimeSeries.from_expression(expr, fs=1, nsecs=4)
    np.testing.assert_array_equal(small.y, 2048 * np.arange(4.0))


def test_named_pipe_and_devices_refused(tmp_path):
    fifo = tmp_path / "pipe.lt"
    os.mkfifo(fifo)
    result: list = []

    def attempt():
        try:
            lt.load(fifo)
        except InvalidObjectError as exc:
            result.append(exc)

    t = threading.Thread(target=attempt, daemon=True)
    t.start()
    t.join(60)  # generous: only a hang (the old behaviour: forever) fails here
    if t.is_alive():  # unblock the reader so the test process can end
        with open(fifo, "wb"):
            pass
    assert result and "not a regular file" in str(result[0])
    for other in ("/dev/null", "/dev/zero", str(tmp_path)):
        with pytest.raises(InvalidObjectError, match="not a regular file"):
            lt.load(other)


def test_long_paths_are_parameter_errors(tmp_path):
    long = str(tmp_path / ("x" * 5000))
    with pytest.raises(ParameterError, match="5"):
        lt.load(long)
    with pytest.raises(ParameterError, match="longer than"):
        lt.TimeSeries([1.0], fs=1.0).save(long)
    name_too_long = str(tmp_path / ("y" * 300 + ".lt"))
    with pytest.raises(ParameterError, match="too long"):
        lt.load(name_too_long)
    with pytest.raises(ParameterError, match="not a file path"):
        lt.load(12345)


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX permissions")
def test_saved_file_mode_follows_umask(tmp_path):
    old = os.umask(0o022)
    try:
        ts = lt.TimeSeries([1.0], fs=1.0)
        ts.save(tmp_path / "a.lt")
        assert stat.S_IMODE(os.stat(tmp_path / "a.lt").st_mode) == 0o644
        os.umask(0o077)
        ts.save(tmp_path / "b.lt")
        assert stat.S_IMODE(os.stat(tmp_path / "b.lt").st_mode) == 0o600
    finally:
        os.umask(old)
    assert not [p for p in os.listdir(tmp_path) if p.endswith(".tmp")]


def test_save_into_missing_directory_names_the_path(tmp_path):
    target = tmp_path / "no" / "such" / "dir" / "a.lt"
    with pytest.raises(FileNotFoundError) as info:
        lt.TimeSeries([1.0], fs=1.0).save(target)
    assert info.value.filename == str(target) and ".tmp" not in str(info.value)
