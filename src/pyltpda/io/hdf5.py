"""HDF5 export and import (optional extra ``hdf5``: h5py).

An exported file is readable by any HDF5 tool: each object is a group
``/objects/<i>`` with its arrays as datasets (``y``, ``x``, ``f``, ``dy``)
and its metadata as attributes (``type``, ``name``, ``yunits``, ``fs``...).
For an exact round trip with the full history, the file also holds the
native header as JSON text (``/pyltpda_header``) and every array once,
by SHA-256, under ``/arrays``.  Import reads only that, re-hashes every array
and never evaluates anything.
"""

from __future__ import annotations

import errno
import json
import os
from collections.abc import Iterable
from typing import Any

import numpy as np

from pyltpda.errors import InvalidObjectError, ParameterError
from pyltpda.history.node import c_order as _c_order
from pyltpda.io.native import decode_objects, encode_objects
from pyltpda.objects.base import LTPDAObject

__all__ = ["export_hdf5", "import_hdf5"]

_MAX_HEADER = 512 * 2**20


def _h5py() -> Any:
    try:
        import h5py
    except ImportError as exc:
        raise ImportError("HDF5 support needs h5py: pip install 'pyltpda[hdf5]'") from exc
    return h5py


def export_hdf5(objs: LTPDAObject | Iterable[LTPDAObject], path: str | os.PathLike[str]) -> None:
    """Write objects (with history) to an HDF5 file.

    Examples
    --------
    >>> import pyltpda as lt, tempfile, os
    >>> from pyltpda.io.hdf5 import export_hdf5, import_hdf5
    >>> p = os.path.join(tempfile.mkdtemp(), "a.h5")
    >>> a = lt.TimeSeries.sine(fs=10, nsecs=1, f=1.0, yunits="m")
    >>> export_hdf5(a, p)
    >>> import_hdf5(p)[0].equals(a)
    True
    """
    h5py = _h5py()
    items = [objs] if isinstance(objs, LTPDAObject) else list(objs)
    if not items:
        raise ParameterError("objs=[]: nothing to export")
    header, store = encode_objects(items)
    parent = os.path.dirname(os.path.abspath(os.fspath(path)))
    if not os.path.isdir(parent):  # else h5py names the temporary file, not the path given
        raise FileNotFoundError(errno.ENOENT, "cannot export: no such directory", os.fspath(path))
    tmp = f"{os.fspath(path)}.tmp"
    try:
        with h5py.File(tmp, "w") as f:
            f.attrs["format"] = "pyltpda"
            f.create_dataset("pyltpda_header", data=json.dumps(header, allow_nan=False))
            arrays = f.create_group("arrays")
            for sha, arr in store.items():
                arrays.create_dataset(sha, data=_c_order(arr))
            objects = f.create_group("objects")
            for i, (obj, entry) in enumerate(zip(items, header["objects"], strict=True)):
                g = objects.create_group(str(i))
                g.attrs["type"] = obj.type_name
                g.attrs["uuid"] = obj.uuid
                for key, value in entry["meta"].items():
                    if isinstance(value, str):
                        # HDF5 strings cannot hold NUL; the header keeps the exact text
                        g.attrs[key] = value.replace("\0", "\\0")
                    elif isinstance(value, int | float) and not isinstance(value, bool):
                        g.attrs[key] = value
                for key, sha in entry["arrays"].items():
                    g[key] = h5py.SoftLink(f"/arrays/{sha}")
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


#: An HDF5 import reads at most this many times the file's size (plus 1 MiB) of array and header
#: bytes: :func:`export_hdf5` writes uncompressed datasets; a sparse or highly compressed one that
#: would expand beyond this is refused before it is read.
MAX_EXPANSION = 16


def import_hdf5(path: str | os.PathLike[str]) -> list[LTPDAObject]:
    """Read the objects of a file written by :func:`export_hdf5` (checksums verified).

    Only the header and the arrays it refers to are read, each after its
    declared size was checked: together they may not exceed
    :data:`MAX_EXPANSION` times the file's size, so a sparse dataset or a
    compression bomb is refused before any of it is allocated.  External
    links, external storage and virtual datasets are refused.
    """
    import stat

    from pyltpda.io.native import _check_path, parse_header

    h5py = _h5py()
    text = _check_path(path)
    try:
        st = os.stat(text)
    except OSError as exc:
        raise InvalidObjectError(f"cannot read HDF5 file {text!r}: {exc.strerror}") from None
    if not stat.S_ISREG(st.st_mode):
        raise InvalidObjectError(f"{text!r} is not a regular file")
    budget = [MAX_EXPANSION * st.st_size + 2**20]

    def take(ds: Any, what: str) -> Any:
        if not isinstance(ds, h5py.Dataset):
            raise InvalidObjectError(f"{what} is not a dataset")
        if ds.is_virtual or ds.external:
            raise InvalidObjectError(f"{what}: virtual or external datasets are not read")
        nbytes = int(np.prod(ds.shape, dtype=object)) * ds.dtype.itemsize if ds.shape is not None else 0
        if nbytes > budget[0]:
            raise InvalidObjectError(
                f"{what} declares {nbytes} bytes, more than {MAX_EXPANSION} times the file's "
                f"{st.st_size} bytes allow (sparse or compressed beyond what pyltpda writes)")
        budget[0] -= nbytes
        return ds[()]

    try:
        with h5py.File(text, "r") as f:
            if f.attrs.get("format") != "pyltpda" or "pyltpda_header" not in f:
                raise InvalidObjectError(f"{text!r} is not a pyltpda HDF5 file")
            hds = _hard(f, "pyltpda_header", h5py)
            if hds.shape != () or hds.dtype.kind not in "SOU":
                raise InvalidObjectError("HDF5 header is not a scalar string")
            raw = take(hds, "the HDF5 header")
            raw = raw.encode() if isinstance(raw, str) else bytes(raw)
            if len(raw) > _MAX_HEADER:
                raise InvalidObjectError("HDF5 header is too large")
            header = parse_header(raw)
            group = _hard(f, "arrays", h5py)
            arrays = {}
            for sha in sorted(_referenced(header)):
                ds = _hard(group, sha, h5py)
                if not isinstance(ds, h5py.Dataset):
                    raise InvalidObjectError(f"array {sha[:12]} is not a dataset")
                if ds.dtype.kind not in "biufc":
                    raise InvalidObjectError(f"array {sha[:12]}: dtype {ds.dtype} is not plain numeric")
                arrays[sha] = take(ds, f"array {sha[:12]}")
    except InvalidObjectError:
        raise
    except RecursionError:
        raise InvalidObjectError("HDF5 header is nested too deeply") from None
    except (OSError, KeyError, ValueError, TypeError, RuntimeError) as exc:
        raise InvalidObjectError(f"cannot read HDF5 file {text!r}: {exc}") from None
    return decode_objects(header, arrays)


def _hard(group: Any, name: str, h5py: Any) -> Any:
    """``group[name]`` if it is a hard link (no soft or external link is followed)."""
    link = group.get(name, getlink=True)
    if link is None:
        raise InvalidObjectError(f"HDF5 file lacks {name[:20]!r}")
    if not isinstance(link, h5py.HardLink):
        raise InvalidObjectError(f"HDF5 {name[:20]!r} is a {type(link).__name__}, not stored in the file")
    return group[name]


def _referenced(header: Any) -> set[str]:
    """The array hashes a header refers to (objects' arrays, ``__array__`` tags anywhere)."""
    out: set[str] = set()
    stack = [header.get("objects"), header.get("nodes")]
    for entry in header.get("objects") or []:
        if isinstance(entry, dict) and isinstance(entry.get("arrays"), dict):
            out.update(v for v in entry["arrays"].values() if isinstance(v, str))
    while stack:
        v = stack.pop()
        if isinstance(v, dict):
            if len(v) == 1 and isinstance(v.get("__array__"), str):
                out.add(v["__array__"])
            else:
                stack.extend(v.values())
        elif isinstance(v, list):
            stack.extend(v)
    bad = [s for s in out if len(s) != 64 or any(c not in "0123456789abcdef" for c in s)]
    if bad:
        raise InvalidObjectError(f"HDF5 header refers to array {bad[0][:70]!r}, which is not a SHA-256")
    return out
