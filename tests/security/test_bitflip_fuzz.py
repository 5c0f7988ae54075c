"""Every single-bit flip of a small native file is refused or loads as exactly the same objects."""

from __future__ import annotations

import numpy as np

import pyltpda as lt
from pyltpda.errors import InvalidObjectError
from pyltpda.io.native import read_bytes, write_bytes


def _fingerprint(objs):
    """Everything a load gives back: data and metadata (equals), uuids, full history with provenance."""
    out = []
    for o in objs:
        steps = [(s.node_id, s.op, s.time, tuple(s.parents)) for s in o.history.steps()]
        nodes = [(n.id, n.package_version, n.time) for n in o.history.nodes()]
        out.append((type(o).__name__, o.uuid, o.name, o.description, repr(o.procinfo), steps, nodes))
    return out


def test_every_bit_flip_is_refused_or_harmless():
    a = lt.TimeSeries(np.array([1.0, -2.0]), fs=10.0, t0="2016-03-01T00:00:00", yunits="m", name="x",
                      description="d")
    obj = (a * 2.0).set_name("y")
    data = write_bytes(obj)
    original = read_bytes(data)
    expect = _fingerprint(original)
    refused = equal = 0
    different = []
    buf = bytearray(data)
    for pos in range(len(buf)):
        for bit in range(8):
            buf[pos] ^= 1 << bit
            try:
                got = read_bytes(bytes(buf))
            except InvalidObjectError:
                refused += 1
            else:
                if len(got) == len(original) and all(g.equals(o) for g, o in zip(got, original, strict=True)) \
                        and _fingerprint(got) == expect:
                    equal += 1
                else:
                    different.append((pos, bit))
            buf[pos] ^= 1 << bit
    assert not different, f"{len(different)} flips load as different objects, first at byte/bit {different[:5]}"
    assert refused + equal == 8 * len(data)
    # the only harmless flips are in padding: the preamble's last 4 bytes and the arrays' alignment
    assert equal <= 8 * (4 + 64 * 4), (equal, refused)
    assert refused > 0.8 * 8 * len(data)
