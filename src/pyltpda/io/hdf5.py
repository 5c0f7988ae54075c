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

import json
import os
from collections.abc import Iterable
from typing import Any

from pyltpda.errors import InvalidObjectError, ParameterError
from pyltpda.history.node import c_order as _c_order
from pyltpda.io.native import decode_objects, encode_objects
from pyltpda.objects.base import LTPDAObject

__all__ = ["export_hdf5", "import_hdf5"]

_MAX_HEADER = 512 * 2**20


def _h5py() -> Any:
    try:
        import h5py
    except ImportError as exc:  # pragma: no cover - the hdf5 extra is installed in tests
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


def import_hdf5(path: str | os.PathLike[str]) -> list[LTPDAObject]:
    """Read the objects of a file written by :func:`export_hdf5` (checksums verified)."""
    h5py = _h5py()
    try:
        with h5py.File(path, "r") as f:
            if f.attrs.get("format") != "pyltpda" or "pyltpda_header" not in f:
                raise InvalidObjectError(f"{os.fspath(path)!r} is not a pyltpda HDF5 file")
            raw = f["pyltpda_header"][()]
            if len(raw) > _MAX_HEADER:
                raise InvalidObjectError("HDF5 header is too large")
            header = json.loads(raw)
            arrays = {}
            for sha, ds in f["arrays"].items():
                if ds.dtype.kind not in "biufc":
                    raise InvalidObjectError(f"array {sha[:12]}: dtype {ds.dtype} is not plain numeric")
                arrays[sha] = ds[()]
    except InvalidObjectError:
        raise
    except RecursionError:
        raise InvalidObjectError("HDF5 header is nested too deeply") from None
    except (OSError, KeyError, ValueError, TypeError) as exc:
        raise InvalidObjectError(f"cannot read HDF5 file {os.fspath(path)!r}: {exc}") from None
    return decode_objects(header, arrays)
