"""A corpus of hostile files, loaded in a child process with a memory cap and a time limit per case.

Each case is built here (valid checksums: what a file's author can write) and
loaded by ``_hostile_runner.py`` under ``RLIMIT_AS`` (what the process uses
after imports + 384 MiB) with a generous per-case time limit that only
catches hangs.  A refusal must come as pyltpda's error, before the memory it
would have taken: the peak of traced allocations stays within a small
multiple of the file's size.  Without the checks, these cases asked for
0.4–4 GiB or blocked forever.
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
import zlib
from pathlib import Path

import numpy as np
import pytest
from _craft import join, split

import pyltpda as lt
from pyltpda.io.native import write_bytes

HERE = Path(__file__).resolve().parent
HEADROOM = 384 * 2**20
MiB = 2**20


def _ts_file():
    return split(write_bytes(lt.TimeSeries(np.arange(4.0), fs=1.0, yunits="m", name="x")))


def _aliases(path: Path) -> None:
    """One 4 MiB region declared as 96 distinct arrays (96 × 4 MiB if all were read)."""
    header, _blobs = _ts_file()
    region = np.zeros(MiB // 2, dtype="<f8")  # 4 MiB
    spec = {"dtype": "<f8", "shape": [region.size], "offset": 0, "nbytes": region.nbytes}
    for k in range(96):
        header["arrays"][hashlib.sha256(str(k).encode()).hexdigest()] = dict(spec)
    path.write_bytes(join(header, region.tobytes()))


def _empty_objects(path: Path) -> None:
    """A 9 MB header of empty JSON objects (about 250 MB once parsed)."""
    text = b'{"format":"pyltpda","format_version":2,"arrays":{},"nodes":[],"objects":[' + \
        b",".join([b"{}"] * 3_000_000) + b"]}"
    path.write_bytes(join(text, b""))


def _huge_shape(path: Path) -> None:
    header, blobs = _ts_file()
    sha = next(iter(header["arrays"]))
    header["arrays"][sha].update(shape=[2**40], nbytes=8 * 2**40)
    path.write_bytes(join(header, blobs))


def _unit_string(path: Path) -> None:
    header, blobs = _ts_file()
    header["objects"][0]["meta"]["yunits"] = "m " * 2_500_000  # 5 MB
    path.write_bytes(join(header, blobs))


def _big_int(path: Path) -> None:
    header, blobs = _ts_file()
    text = json.dumps(header).replace('"fs": 1.0', '"fs": 1' + "0" * 100_000).encode()
    path.write_bytes(join(text, blobs))


def _deep(path: Path) -> None:
    header, blobs = _ts_file()
    text = json.dumps(header).replace('"x"', "[" * 200_000 + "]" * 200_000, 1).encode()
    path.write_bytes(join(text, blobs))


def _long_history(path: Path) -> None:
    x = lt.TimeSeries([1.0, -2.0], fs=1.0)
    for _ in range(3000):
        x = x.abs()
    x.save(path)


def _hdf5_sparse(path: Path) -> None:
    """A 12 KB HDF5 file whose array is a never-written 4 GiB chunked dataset."""
    import h5py

    ts = lt.TimeSeries(np.arange(4.0), fs=1.0, name="h")
    lt.export_hdf5(ts, path)
    with h5py.File(path, "r+") as f:
        header = json.loads(f["pyltpda_header"][()])
        sha = header["objects"][0]["arrays"]["y"]
        del f["arrays"][sha]
        f["arrays"].create_dataset(sha, shape=(2**29,), dtype="<f8", chunks=(2**16,))


def _hdf5_bomb(path: Path, *, header: bool) -> None:
    """Compressed zeros: 256 MiB of array (or header text) in a few hundred KB."""
    import h5py

    ts = lt.TimeSeries(np.arange(4.0), fs=1.0, name="h")
    lt.export_hdf5(ts, path)
    chunk = zlib.compress(b"\0" * MiB, 9)
    with h5py.File(path, "r+") as f:
        hdr = json.loads(f["pyltpda_header"][()])
        sha = hdr["objects"][0]["arrays"]["y"]
        if header:
            del f["pyltpda_header"]
            ds = f.create_dataset("pyltpda_header", shape=(), dtype="S268435456")
            return  # a fixed-length 256 MiB string, never written (fill value)
        del f["arrays"][sha]
        ds = f["arrays"].create_dataset(sha, shape=(256 * MiB // 8,), dtype="<f8",
                                        chunks=(MiB // 8,), compression="gzip")
        for k in range(256):
            ds.id.write_direct_chunk((k * MiB // 8,), chunk)


CASES = {
    "aliases": _aliases, "empty_objects": _empty_objects, "huge_shape": _huge_shape,
    "unit_string": _unit_string, "big_int": _big_int, "deep_nesting": _deep,
}


def test_hostile_corpus_under_memory_cap(tmp_path):
    manifest = []
    for name, make in CASES.items():
        path = tmp_path / f"{name}.lt"
        make(path)
        manifest.append({"name": name, "kind": "load", "path": str(path), "expect": "refused"})
    fifo = tmp_path / "fifo.lt"
    os.mkfifo(fifo)
    manifest += [{"name": "fifo", "kind": "load", "path": str(fifo), "expect": "refused"},
                 {"name": "dev_zero", "kind": "load", "path": "/dev/zero", "expect": "refused"},
                 {"name": "expression_bomb", "kind": "call", "expect": "refused"}]
    _long_history(tmp_path / "long.lt")
    manifest.append({"name": "long_history", "kind": "load", "path": str(tmp_path / "long.lt"),
                     "expect": "loaded", "seconds": 300})
    for name, make in (("hdf5_sparse", _hdf5_sparse),
                       ("hdf5_gzip_bomb", lambda p: _hdf5_bomb(p, header=False)),
                       ("hdf5_header_bomb", lambda p: _hdf5_bomb(p, header=True))):
        path = tmp_path / f"{name}.h5"
        make(path)
        manifest.append({"name": name, "kind": "hdf5", "path": str(path), "expect": "refused"})
    (tmp_path / "manifest.json").write_text(json.dumps(manifest))
    env = {**os.environ, "MALLOC_ARENA_MAX": "2", "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1",
           "MKL_NUM_THREADS": "1", "NUMBA_NUM_THREADS": "1"}
    out = subprocess.run([sys.executable, str(HERE / "_hostile_runner.py"), str(tmp_path / "manifest.json"),
                          str(HEADROOM)], capture_output=True, text=True, timeout=1800, env=env)
    results = {r["name"]: r for r in map(json.loads, out.stdout.splitlines())}
    assert set(results) == {c["name"] for c in manifest}, out.stderr[-2000:]
    failures = []
    for case in manifest:
        r = results[case["name"]]
        size = os.stat(case["path"]).st_size if case.get("path") and os.path.isfile(case["path"]) else 0
        if r["outcome"] != case["expect"]:
            failures.append(f"{case['name']}: {r['outcome']} {r['error']}")
        elif case["expect"] == "refused" and case["kind"] != "call" and r["peak"] > 3 * size + 32 * MiB:
            failures.append(f"{case['name']}: refused only after {r['peak'] / MiB:.0f} MiB "
                            f"(file {size / MiB:.1f} MiB)")
    print("\n".join(f"{r['name']:>18}: {r['outcome']:8} peak {r['peak'] / MiB:7.1f} MiB "
                    f"{r['seconds']:6.2f} s  {r['error'][:70]}" for r in results.values()))
    assert not failures, "\n".join(failures)


@pytest.mark.parametrize("case", ["hdf5_sparse", "hdf5_gzip_bomb"])
def test_hdf5_refusals_name_the_reason(tmp_path, case):
    path = tmp_path / "a.h5"
    (_hdf5_sparse if case == "hdf5_sparse" else lambda p: _hdf5_bomb(p, header=False))(path)
    with pytest.raises(lt.errors.InvalidObjectError, match="more than 16 times the file"):
        lt.import_hdf5(path)
