"""Every malformed-file branch of the native reader: a pyltpda InvalidObjectError naming the problem.

The files are crafted as a hostile or careless author would make them (tests/security/_craft.py):
the header is edited and its checksum kept valid, so each case reaches the check it is about and
not the checksum that would otherwise catch it first.
"""

from __future__ import annotations

import copy
import json
import struct

import numpy as np
import pytest

import pyltpda as lt
from pyltpda.errors import InvalidObjectError
from pyltpda.io import native
from pyltpda.io.native import decode_objects, encode_objects, read_bytes, write_bytes
from security._craft import ALIGN, PRE, join, reseal, split


@pytest.fixture(scope="module")
def stock():
    """A file of two objects (one derived from the other, so the history has a parent link)."""
    a = lt.TimeSeries(np.arange(8.0), fs=2.0, yunits="m", name="a")
    b = (a * 3.0).set_name("b")
    return split(write_bytes([a, b]))


def _refused(data, match):
    with pytest.raises(InvalidObjectError, match=match) as err:
        read_bytes(data)
    assert str(err.value).startswith(("not a valid pyltpda file", "array ", "history node ", "bad ")), err.value
    return err.value


# -- the preamble and the header ----------------------------------------------------------------------

def test_preamble_errors(stock):
    header, blobs = stock
    good = join(header, blobs)
    _refused(good[:10], r"truncated \(no preamble\)")
    _refused(b"NOTLTPDA" + good[8:], "wrong magic bytes b'NOTLTPDA'")
    magic, _v, hoff, hlen = PRE.unpack(good[:PRE.size])
    _refused(PRE.pack(magic, 9, hoff, hlen) + good[PRE.size:], r"unknown format version 9 .*versions 1, 2")
    _refused(PRE.pack(magic, 2, hoff, native._MAX_HEADER + 1) + good[PRE.size:],
             f"declared header length {native._MAX_HEADER + 1} exceeds the limit")
    _refused(good + b"appended", r"does not match the declared header .*truncated or appended to")
    _refused(PRE.pack(magic, 2, 8, len(good) - 8) + good[PRE.size:], "does not match the declared header at 8")
    flipped = bytearray(good)
    flipped[hoff + 5] ^= 0x01
    _refused(bytes(flipped), "the header does not match its checksum")


def test_header_not_json(stock):
    _header, blobs = stock
    _refused(join(b"{not json", blobs), "header is not JSON")
    _refused(join(b'{"format": "pyltpda", "x": "\xff\xfe"}', blobs), "header is not JSON")
    _refused(join(b"[1, 2, 3]", blobs), "header does not describe a pyltpda file")
    _refused(join(b'{"format": "hdf5"}', blobs), "header does not describe a pyltpda file")
    _refused(join(b"[" * 100_000 + b"]" * 100_000, blobs), "nested too deeply|would take about")
    _refused(join(b"{}" + b",{}" * 400_000, blobs), r"would take about \d+ MiB to parse")


def test_header_version_must_match_the_preamble(stock):
    header, blobs = copy.deepcopy(stock)
    header["format_version"] = 1
    _refused(join(header, blobs), "header format version 1 does not match the file's version 2")


# -- the array table ------------------------------------------------------------------------------------

def _first_sha(header):
    return next(iter(header["arrays"]))


def _array_edit(stock, edit):
    header, blobs = copy.deepcopy(stock)
    edit(header, _first_sha(header))
    return join(header, blobs)


ARRAY_TABLE = [
    ("no table", lambda h, s: h.pop("arrays"), "header has no array table"),
    ("table not a mapping", lambda h, s: h.__setitem__("arrays", [1, 2]), "header has no array table"),
    ("key not a hash", lambda h, s: h["arrays"].__setitem__("x" * 64, h["arrays"].pop(s)),
     "array key 'xxxxxxxxxxxx.*' is not a SHA-256"),
    ("short key", lambda h, s: h["arrays"].__setitem__("abc", h["arrays"].pop(s)),
     "array key 'abc' is not a SHA-256"),
    ("description not a mapping", lambda h, s: h["arrays"].__setitem__(s, [1]), "bad description"),
    ("object dtype", lambda h, s: h["arrays"][s].__setitem__("dtype", "|O"), "dtype '|O' is not a plain"),
    ("shape not a list", lambda h, s: h["arrays"][s].__setitem__("shape", 8), "bad shape 8"),
    ("negative dimension", lambda h, s: h["arrays"][s].__setitem__("shape", [-8]), r"bad shape \[-8\]"),
    ("boolean dimension", lambda h, s: h["arrays"][s].__setitem__("shape", [True]), r"bad shape \[True\]"),
    ("33 dimensions", lambda h, s: h["arrays"][s].__setitem__("shape", [1] * 33), "bad shape"),
    ("negative offset", lambda h, s: h["arrays"][s].__setitem__("offset", -1), "bad offset/nbytes"),
    ("float nbytes", lambda h, s: h["arrays"][s].__setitem__("nbytes", 64.0), "bad offset/nbytes"),
    ("nbytes vs shape", lambda h, s: h["arrays"][s].__setitem__("shape", [7]),
     r"nbytes 64 does not match shape \[7\] × float64"),
    ("beyond the data", lambda h, s: h["arrays"][s].__setitem__("offset", 10**9),
     r"extends beyond the data section \(truncated\?\)"),
]


@pytest.mark.parametrize(("what", "edit", "says"), ARRAY_TABLE, ids=[c[0] for c in ARRAY_TABLE])
def test_bad_array_table(stock, what, edit, says):
    _refused(_array_edit(stock, edit), says)


def test_overlapping_extents(stock):
    a = lt.TimeSeries(np.arange(8.0), fs=2.0)
    b = lt.TimeSeries(np.arange(8.0) + 1, fs=2.0)
    header, blobs = split(write_bytes([a, b]))
    (_s1, d1), (_s2, d2) = sorted(header["arrays"].items(), key=lambda kv: kv[1]["offset"])[:2]
    d2["offset"] = d1["offset"] + 8                     # the second array starts inside the first
    _refused(join(header, blobs), "array extents overlap")


def test_array_truncated_or_corrupted(stock):
    header, blobs = copy.deepcopy(stock)
    sha = _first_sha(header)
    off = header["arrays"][sha]["offset"]
    damaged = bytearray(blobs)
    damaged[off] ^= 0x01
    _refused(join(header, bytes(damaged)), f"array {sha[:12]}: checksum mismatch")
    # a stream that ends inside the declared extent (the size checks passed on a longer file)
    import io

    header, blobs = split(write_bytes(lt.TimeSeries(np.arange(8.0), fs=2.0)))
    (sha,) = header["arrays"]
    assert header["arrays"][sha]["offset"] == 0
    with pytest.raises(InvalidObjectError, match=f"array {sha[:12]}: truncated"):
        native._read_arrays(io.BytesIO(join(header, blobs)[:ALIGN + 20]), header, ALIGN, ALIGN + 64)


# -- the node table --------------------------------------------------------------------------------------

def _node_edit(stock, edit, seal=True):
    header, blobs = copy.deepcopy(stock)
    edit(header, header["nodes"])
    return join(reseal(header) if seal else header, blobs)


NODE_TABLE = [
    ("no table", lambda h, n: h.pop("nodes"), "bad node table", False),
    ("table not a list", lambda h, n: h.__setitem__("nodes", {"a": 1}), "bad node table", False),
    ("entry not a mapping", lambda h, n: n.insert(0, 7), "bad node entry", False),
    ("id missing", lambda h, n: n[0].pop("id"), "bad node entry", False),
    ("parents not a list", lambda h, n: n[-1].__setitem__("parents", "p"), "bad node entry", False),
    ("parent after the child", lambda h, n: n.reverse(), "refers to a parent that is not before it", False),
    ("unknown parent", lambda h, n: n[-1].__setitem__("parents", ["0" * 64]),
     "refers to a parent that is not before it", False),
    ("op not a string", lambda h, n: n[-1].__setitem__("op", 5), "bad node", True),
    ("version a boolean", lambda h, n: n[-1].__setitem__("version", True), "bad node", False),
    ("params not a mapping", lambda h, n: n[-1].__setitem__("params", [1]), "bad node", False),
    ("params_of unknown", lambda h, n: n[-1].__setitem__("params_of", "f" * 64),
     "shares parameters with an unknown call", False),
    ("undeclared parameter", lambda h, n: n[-1]["params"].__setitem__("evil", 1), "history node", True),
    ("altered content", lambda h, n: next(x for x in n if x["op"] == "mul")["params"].__setitem__("b", 4.0),
     "does not match its content \\(the history was altered\\)", False),
]


@pytest.mark.parametrize(("what", "edit", "says", "seal"), NODE_TABLE, ids=[c[0] for c in NODE_TABLE])
def test_bad_node_table(stock, what, edit, says, seal):
    _refused(_node_edit(stock, edit, seal), says)


def test_too_many_nodes_refused_before_reading_them(stock, monkeypatch):
    monkeypatch.setattr(native, "_MAX_NODES", 1)
    _refused(join(*stock), "bad node table")


# -- the object entries and their references -------------------------------------------------------

def _object_edit(stock, edit):
    header, blobs = copy.deepcopy(stock)
    edit(header, header["objects"])
    return join(header, blobs)


OBJECTS = [
    ("no objects", lambda h, o: h.pop("objects"), "no objects"),
    ("empty list", lambda h, o: o.clear(), "no objects"),
    ("entry not a mapping", lambda h, o: o.insert(0, "x"), "bad object entry"),
    ("arrays not a mapping", lambda h, o: o[0].__setitem__("arrays", [1]), "bad object entry"),
    ("meta not a mapping", lambda h, o: o[0].__setitem__("meta", 3), "bad object entry"),
    ("missing array", lambda h, o: o[0]["arrays"].__setitem__("y", "e" * 64),
     "object refers to a missing array"),
    ("missing history node", lambda h, o: o[1].__setitem__("history", "d" * 64),
     "object refers to a missing history node"),
    ("procinfo refers to an object", lambda h, o: o[0].__setitem__("procinfo", {"p": {"__parent__": 0}}),
     "procinfo refers to object 0"),
]


@pytest.mark.parametrize(("what", "edit", "says"), OBJECTS, ids=[c[0] for c in OBJECTS])
def test_bad_object_entries(stock, what, edit, says):
    _refused(_object_edit(stock, edit), says)


def test_constructor_errors_become_invalid_object_errors(stock):
    """Malformed metadata that the object constructors reject with a raw error is wrapped."""
    header, blobs = copy.deepcopy(stock)
    header["objects"][0]["meta"] = {}
    err = _refused(join(header, blobs), "bad TimeSeries metadata: 't0'")
    assert err.__cause__ is None


# -- decode_objects: the repository's path into the same checks ---------------------------------------

def test_decode_objects_checks_every_array():
    a = lt.TimeSeries(np.arange(4.0), fs=1.0, yunits="m")
    header, arrays = encode_objects([a * 2.0])
    assert decode_objects(header, arrays)[0].equals(a * 2.0)
    sha = next(iter(arrays))
    with pytest.raises(InvalidObjectError, match=f"array {sha[:12]}: checksum mismatch"):
        decode_objects(header, {**arrays, sha: arrays[sha] + 1.0})
    with pytest.raises(InvalidObjectError, match=f"array {sha[:12]}: dtype object is not a plain"):
        decode_objects(header, {**arrays, sha: np.array([None], dtype=object)})
    broken = json.loads(json.dumps(header))
    broken["nodes"] = "x"
    with pytest.raises(InvalidObjectError, match="bad node table"):
        decode_objects(broken, arrays)
    broken = json.loads(json.dumps(header))
    broken["objects"][0]["meta"] = {}
    with pytest.raises(InvalidObjectError, match="bad TimeSeries metadata: 't0'"):
        decode_objects(broken, arrays)


def test_version_1_files_without_a_checksum_still_load(stock):
    """Version 1 had no header checksum: such a file loads (and its arrays are still checked)."""
    header, blobs = copy.deepcopy(stock)
    header["format_version"] = 1
    text = json.dumps(header).encode()
    pre = struct.pack("<8sIQQ", native.MAGIC, 1, ALIGN + len(blobs), len(text))
    data = pre + b"\0" * (ALIGN - len(pre)) + blobs + text
    objs = read_bytes(data)
    assert [o.name for o in objs] == ["a", "b"] and np.array_equal(objs[1].y, np.arange(8.0) * 3)
