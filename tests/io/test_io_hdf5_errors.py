"""HDF5 import and export errors: each a pyltpda error naming the problem, nothing half-written."""

from __future__ import annotations

import json
import os
import sys

import h5py
import numpy as np
import pytest

import pyltpda as lt
from pyltpda.errors import InvalidObjectError, ParameterError
from pyltpda.io import hdf5


@pytest.fixture
def exported(tmp_path):
    a = lt.TimeSeries(np.arange(6.0), fs=2.0, yunits="m", name="a")
    path = tmp_path / "good.h5"
    lt.export_hdf5(a * 2.0, path)
    return path


def _rewrite(src, dst, edit):
    """A copy of ``src`` with ``edit(file)`` applied."""
    dst.write_bytes(src.read_bytes())
    with h5py.File(dst, "r+") as f:
        edit(f)
    return dst


def _header(f):
    return json.loads(f["pyltpda_header"][()])


def _set_header(f, header):
    del f["pyltpda_header"]
    f.create_dataset("pyltpda_header", data=header if isinstance(header, str) else json.dumps(header))


def _first_sha(f):
    return sorted(f["arrays"])[0]


def _external(f):
    sha = _first_sha(f)
    data = f["arrays"][sha][()]
    del f["arrays"][sha]
    beside = os.path.join(os.path.dirname(f.filename), "elsewhere.bin")   # not in the working directory
    f["arrays"].create_dataset(sha, data=data, external=[(beside, 0, data.nbytes)])


def _array_group(f):
    sha = _first_sha(f)
    del f["arrays"][sha]
    f["arrays"].create_group(sha)


def _soft_array(f):
    sha = _first_sha(f)
    f.move(f"arrays/{sha}", "moved")
    f["arrays"][sha] = h5py.SoftLink("/moved")


def _string_array(f):
    sha = _first_sha(f)
    del f["arrays"][sha]
    f["arrays"].create_dataset(sha, data="text")


EDITS = [
    ("no format attribute", lambda f: f.attrs.__delitem__("format"), "is not a pyltpda HDF5 file"),
    ("header missing", lambda f: f.__delitem__("pyltpda_header"), "is not a pyltpda HDF5 file"),
    ("header a soft link", lambda f: (f.move("pyltpda_header", "h"), f.__setitem__(
        "pyltpda_header", h5py.SoftLink("/h"))), "HDF5 'pyltpda_header' is a SoftLink, not stored in the file"),
    ("header not a string", lambda f: (f.__delitem__("pyltpda_header"), f.__setitem__(
        "pyltpda_header", np.zeros(3))), "HDF5 header is not a scalar string"),
    ("header not JSON", lambda f: _set_header(f, "{not json"), "header is not JSON"),
    ("header of another format", lambda f: _set_header(f, {"format": "other"}),
     "header does not describe a pyltpda file"),
    ("array hash malformed", lambda f: _set_header(f, {**_header(f), "objects": [
        {**_header(f)["objects"][0], "arrays": {"y": "../../etc"}}]}),
     "HDF5 header refers to array '../../etc', which is not a SHA-256"),
    ("array group missing", lambda f: f.__delitem__("arrays"), "HDF5 file lacks 'arrays'"),
    ("array missing", lambda f: f["arrays"].__delitem__(_first_sha(f)), "HDF5 file lacks '[0-9a-f]{20}'"),
    ("array a soft link", lambda f: _soft_array(f), "is a SoftLink, not stored in the file"),
    ("array external", _external, "virtual or external datasets are not read"),
    ("array a group", _array_group, "is not a dataset"),
    ("array of text", _string_array, "dtype .* is not plain numeric"),
    ("array altered", lambda f: f["arrays"][_first_sha(f)].__setitem__(0, 99.0), "checksum mismatch"),
]


@pytest.mark.parametrize(("what", "edit", "says"), EDITS, ids=[e[0] for e in EDITS])
def test_import_refusals_name_the_problem(exported, tmp_path, what, edit, says):
    path = _rewrite(exported, tmp_path / "bad.h5", edit)
    with pytest.raises(InvalidObjectError, match=says):
        lt.import_hdf5(path)


def test_header_too_large(exported, monkeypatch):
    monkeypatch.setattr(hdf5, "_MAX_HEADER", 10)
    with pytest.raises(InvalidObjectError, match="HDF5 header is too large"):
        lt.import_hdf5(exported)


def test_files_that_are_not_hdf5(tmp_path):
    missing = tmp_path / "missing.h5"
    with pytest.raises(InvalidObjectError, match=f"cannot read HDF5 file '{missing}': No such file"):
        lt.import_hdf5(missing)
    with pytest.raises(InvalidObjectError, match="is not a regular file"):
        lt.import_hdf5(tmp_path)
    text = tmp_path / "text.h5"
    text.write_text("not an HDF5 file")
    with pytest.raises(InvalidObjectError, match=f"cannot read HDF5 file '{text}'"):
        lt.import_hdf5(text)
    with pytest.raises(ParameterError, match="is not a file path"):
        lt.import_hdf5("")


def test_without_h5py_both_directions_say_which_extra(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "h5py", None)          # what `import h5py` sees when absent
    a = lt.TimeSeries([1.0], fs=1.0)
    with pytest.raises(ImportError, match=r"HDF5 support needs h5py: pip install 'pyltpda\[hdf5\]'"):
        lt.export_hdf5(a, tmp_path / "a.h5")
    with pytest.raises(ImportError, match=r"pyltpda\[hdf5\]"):
        lt.import_hdf5(tmp_path / "a.h5")
    assert list(tmp_path.iterdir()) == []


def test_export_errors_leave_nothing_behind(tmp_path, monkeypatch):
    a = lt.TimeSeries(np.arange(4.0), fs=1.0, yunits="m")
    with pytest.raises(ParameterError, match=r"objs=\[\]: nothing to export"):
        lt.export_hdf5([], tmp_path / "e.h5")
    with pytest.raises(FileNotFoundError, match="cannot export: no such directory"):
        lt.export_hdf5(a, tmp_path / "nodir" / "e.h5")
    # a failure half-way through writing (after the arrays, before the objects): no file, no
    # temporary file, and an existing file of that name is left as it was
    target = tmp_path / "e.h5"
    lt.export_hdf5(a, target)
    before = target.read_bytes()

    def fail(self, name, *args, **kwargs):
        if name == "objects":
            raise OSError(28, "No space left on device")
        return real(self, name, *args, **kwargs)

    real = h5py.Group.create_group
    monkeypatch.setattr(h5py.Group, "create_group", fail)
    with pytest.raises(OSError, match="No space left"):
        lt.export_hdf5(a * 2.0, target)
    monkeypatch.undo()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["e.h5"]
    assert target.read_bytes() == before and lt.import_hdf5(target)[0].equals(a)
