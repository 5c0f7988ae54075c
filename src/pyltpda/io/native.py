"""pyltpda's native file format: one file, many objects, full history, no code.

Layout (all integers little-endian)::

    b"PYLTPDA\\0"            8 bytes, magic
    uint32 format version    (FORMAT_VERSION)
    uint64 header offset O   (where the JSON header starts)
    uint64 header length H
    padding to byte 64
    array blobs              raw C-ordered bytes, each at a 64-byte aligned offset
    H bytes of UTF-8 JSON    the header, at O; the file ends at O + H

The header comes last (like a zip's central directory) so that saving can
hash each array while writing it and loading can hash while reading: one
pass over the data each way, the hashing on a second thread.

The header lists the objects (type, metadata, named arrays by SHA-256,
procinfo, root history node), every history node (content-addressed, each
once) and every array (dtype, shape, offset, nbytes, sha256).  Arrays are
deduplicated by hash: raw data that entered a history is the same blob as
the object's own ``y`` when they coincide.

Reading never executes, imports or unpickles anything: the header is plain
JSON (size- and depth-limited), dtypes must be plain numeric, each blob's
declared extent must lie inside the file and match its dtype and shape, and
every blob is re-hashed and compared with its SHA-256 before use.  Writing
goes to a temporary file that replaces the target only when complete.
"""

from __future__ import annotations

import contextlib
import errno
import hashlib
import itertools
import json
import os
import secrets
import stat
import struct
from collections.abc import Iterable, Mapping
from io import BufferedIOBase
from pathlib import Path
from typing import Any, BinaryIO, TypeGuard, cast

import numpy as np

from pyltpda.errors import HistoryError, InvalidObjectError, ParameterError
from pyltpda.history.encoding import Encoder, from_jsonable, to_jsonable
from pyltpda.history.history import History
from pyltpda.history.node import ArrayRef, Node, array_sha256, topological
from pyltpda.history.node import c_order as _c_order
from pyltpda.history.stored import check_stored_node, printable
from pyltpda.objects.base import LTPDAObject, object_types

__all__ = ["FORMAT_VERSION", "MAGIC", "load", "load_all", "read_bytes", "save", "write_bytes"]

MAGIC = b"PYLTPDA\0"
FORMAT_VERSION = 2
_READABLE_VERSIONS = (1, 2)  # version 1 files have no header checksum
_PREAMBLE = struct.Struct("<8sIQQ")
_DIGEST = 32  # the header checksum follows the preamble
_ALIGN = 64
_MAX_HEADER = 512 * 2**20
_MAX_NODES = 10_000_000
_ALLOWED_DTYPES = frozenset({"|b1", "|i1", "|u1", "<i2", "<u2", "<i4", "<u4", "<i8", "<u8",
                             "<f4", "<f8", "<c8", "<c16"})
_CHUNK = 16 * 2**20
_THREADED = 8 * 2**20  # hash on a second thread for arrays at least this large


# -- building the header ----------------------------------------------------------------------

def _iter_refs(value: Any) -> Iterable[ArrayRef]:
    if isinstance(value, ArrayRef):
        yield value
    elif isinstance(value, dict):
        for v in value.values():
            yield from _iter_refs(v)
    elif isinstance(value, list | tuple):
        for v in value:
            yield from _iter_refs(v)


def _node_json(node: Node, params_of: str | None = None) -> dict[str, Any]:
    """A node as JSON; ``params_of`` names an earlier sibling whose parameters it shares."""
    out = {"id": node.id, "op": node.op, "version": node.version,
           "parents": [p.id for p in node.parents], "output": node.output,
           "package_version": node.package_version, "time": node.time}
    if params_of is None:
        out["params"] = node.params_jsonable()
    else:
        out["params_of"] = params_of
    return out


def _file_nodes(nodes: list[Node]) -> list[dict[str, Any]]:
    # Outputs of one call (a split into 10⁴ pieces) store their shared parameters once.
    first_of_call: dict[int, str] = {}
    out = []
    for node in nodes:
        key = id(node.params)
        earlier = first_of_call.get(key)
        out.append(_node_json(node, earlier if node.output is not None else None))
        if node.output is not None and earlier is None:
            first_of_call[key] = node.id
    return out


def _entries(states: list[tuple[LTPDAObject, dict, dict, Any]]) -> list[dict[str, Any]]:
    return [{"type": obj.type_name, "uuid": obj.uuid, "meta": meta,
             "arrays": {k: ref.sha for k, ref in named.items()}, "procinfo": to_jsonable(procinfo),
             "history": obj.history.node.id} for obj, meta, named, procinfo in states]


def _header(objs: list[LTPDAObject]) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Header (objects, nodes) and the arrays by SHA-256, hashing every array in memory."""
    states, nodes, refs_by_array = _collect(objs)
    store: dict[str, np.ndarray] = {}
    for refs in refs_by_array.values():
        store.setdefault(refs[0].sha, refs[0].array)
        for r in refs[1:]:
            r._sha = refs[0].sha
    header = {"format": "pyltpda", "format_version": FORMAT_VERSION, "objects": _entries(states),
              "nodes": nodes, "arrays": {}}
    return header, store


# -- writing ----------------------------------------------------------------------------------

def _pad(n: int) -> int:
    return (-n) % _ALIGN


def _byte_view(arr: np.ndarray) -> memoryview:
    return arr.reshape(-1).data.cast("B") if arr.size else memoryview(b"")


class _Hasher:
    """SHA-256 of a stream of chunks, on a second thread for large arrays.

    hashlib and file I/O release the GIL, so reading or writing chunk k+1
    overlaps hashing chunk k.
    """

    def __init__(self, arr: np.ndarray, pool: Any) -> None:
        self._h = hashlib.sha256()
        self._h.update(f"{arr.dtype.str}|{arr.shape}|".encode())
        self._pool = pool if arr.nbytes >= _THREADED else None
        self._pending: Any = None

    def update(self, chunk: memoryview) -> None:
        if self._pool is None:
            self._h.update(chunk)
            return
        if self._pending is not None:
            self._pending.result()
        self._pending = self._pool.submit(self._h.update, chunk)

    def hexdigest(self) -> str:
        if self._pending is not None:
            self._pending.result()
        return self._h.hexdigest()


def _collect(objs: list[LTPDAObject]) -> tuple[list[tuple[LTPDAObject, dict, dict, Any]], list[Node],
                                              dict[int, list[ArrayRef]]]:
    """Objects' states, history nodes and every array to store (by identity, with its refs)."""
    states = []
    refs_by_array: dict[int, list[ArrayRef]] = {}

    def add(ref: ArrayRef) -> None:
        refs_by_array.setdefault(id(ref.array), []).append(ref)

    roots = []
    for obj in objs:
        if not isinstance(obj, LTPDAObject):
            raise ParameterError(f"objs: {type(obj).__name__} is not a pyltpda object")
        meta, arrays = obj._state()
        named = {key: ArrayRef(arr) for key, arr in arrays.items()}
        enc = Encoder()
        procinfo = {k: enc.encode(v, f"procinfo[{k!r}]") for k, v in obj.procinfo.items()}
        if enc.parents:
            raise ParameterError("procinfo values cannot be pyltpda objects")
        for ref in [*named.values(), *_iter_refs(procinfo)]:
            add(ref)
        states.append((obj, meta, named, procinfo))
        roots.append(obj.history.node)
    nodes = _walk(roots, add)
    return states, nodes, refs_by_array


def _walk(roots: list[Node], add: Any) -> list[Node]:
    """Every node once, parents first, registering their arrays; computes no hash.

    Node ids need the arrays' hashes, which saving computes while writing, so this walk
    dedupes by identity; :func:`topological` then collapses equal-content nodes.
    """
    order: list[Node] = []
    seen: set[int] = set()
    stack = [(r, False) for r in reversed(roots)]
    while stack:
        node, expanded = stack.pop()
        if expanded:
            order.append(node)
            for ref in node.arrays():
                add(ref)
            continue
        if id(node) in seen:
            continue
        seen.add(id(node))
        stack.append((node, True))
        stack.extend((p, False) for p in reversed(node.parents) if id(p) not in seen)
    return order


def _write(fh: BinaryIO, objs: list[LTPDAObject]) -> None:
    from concurrent.futures import ThreadPoolExecutor

    states, walk, refs_by_array = _collect(objs)
    fh.write(b"\0" * _ALIGN)  # the preamble, filled in at the end
    layout: dict[str, dict[str, Any]] = {}
    offset = 0
    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="pyltpda-hash") as pool:
        for refs in refs_by_array.values():
            known = next((r._sha for r in refs if r._sha is not None), None)
            if known is not None and known in layout:
                sha = known
            else:
                arr = _c_order(refs[0].array)
                if arr.dtype.byteorder == ">":
                    arr = arr.astype(arr.dtype.newbyteorder("<"))
                hasher = None if known is not None else _Hasher(arr, pool)
                flat = _byte_view(arr)
                for start in range(0, len(flat), _CHUNK):
                    chunk = flat[start:start + _CHUNK]
                    fh.write(chunk)
                    if hasher is not None:
                        hasher.update(chunk)
                sha = hasher.hexdigest() if hasher is not None else cast(str, known)  # no hasher: known
                if sha in layout:  # equal content in another array: drop the copy just written
                    fh.seek(_ALIGN + offset)
                    fh.truncate()
                else:
                    layout[sha] = {"dtype": arr.dtype.str, "shape": list(arr.shape), "offset": offset,
                                   "nbytes": int(arr.nbytes)}
                    fh.write(b"\0" * _pad(arr.nbytes))
                    offset += arr.nbytes + _pad(arr.nbytes)
            for r in refs:
                r._sha = sha
    header = {"format": "pyltpda", "format_version": FORMAT_VERSION, "objects": _entries(states),
              "nodes": _file_nodes(topological(walk)), "arrays": layout}
    text = json.dumps(header, separators=(",", ":"), allow_nan=False).encode()
    header_offset = _ALIGN + offset
    fh.write(text)
    fh.seek(0)
    fh.write(preamble(header_offset, text))


def preamble(header_offset: int, header: bytes) -> bytes:
    """The first bytes of a file whose JSON ``header`` starts at ``header_offset``.

    Magic, format version, the header's offset and length, then the SHA-256 of
    those 28 bytes followed by the header: every byte of the header and of the
    preamble is covered by a checksum, as every array is by its own.
    """
    pre = _PREAMBLE.pack(MAGIC, FORMAT_VERSION, header_offset, len(header))
    return pre + hashlib.sha256(pre + header).digest()


def save(objs: LTPDAObject | Iterable[LTPDAObject], path: str | os.PathLike[str]) -> None:
    """Save one or several objects, with their histories, to ``path``.

    The file is written to a temporary name and moved into place only when
    complete, so a crash never leaves a half-written file.

    Examples
    --------
    >>> import pyltpda as lt, tempfile, os
    >>> a = lt.TimeSeries.sine(fs=10, nsecs=1, f=1.0)
    >>> p = os.path.join(tempfile.mkdtemp(), "two.lt")
    >>> lt.save([a, a * 2.0], p)
    >>> len(lt.load_all(p))
    2
    """
    items = [objs] if isinstance(objs, LTPDAObject) else list(objs)
    if not items:
        raise ParameterError("objs=[] : nothing to save")
    target = Path(_check_path(path))
    tmp = target.parent / f".{target.name}.{secrets.token_hex(8)}.tmp"
    try:
        # os.open with mode 0o666 lets the umask decide the permissions (0644 under umask 022),
        # as for any file the user writes; mkstemp would make it 0600.
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0), 0o666)
    except FileNotFoundError:
        raise FileNotFoundError(errno.ENOENT, "cannot save: no such directory",
                                os.fspath(path)) from None
    except OSError as exc:
        raise type(exc)(exc.errno, f"cannot save: {exc.strerror}", os.fspath(path)) from None
    try:
        with os.fdopen(fd, "wb") as fh:
            _write(fh, items)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


_MAX_PATH = 4096


def _check_path(path: Any) -> str:
    """``path`` as a string; ParameterError for a non-path or one longer than any file system allows."""
    try:
        text = os.fspath(path)
    except TypeError:
        raise ParameterError(f"path={path!r} is not a file path") from None
    if isinstance(text, bytes):
        text = os.fsdecode(text)
    if not text or "\0" in text:
        raise ParameterError(f"path={text!r} is not a file path")
    if len(text) > _MAX_PATH:
        raise ParameterError(f"path of {len(text)} characters is longer than {_MAX_PATH}, "
                             "the limit of the file system")
    return text


def write_bytes(objs: LTPDAObject | Iterable[LTPDAObject]) -> bytes:
    """The native-format bytes of ``objs`` (as :func:`save` would write them)."""
    import io

    items = [objs] if isinstance(objs, LTPDAObject) else list(objs)
    buf = io.BytesIO()
    _write(buf, items)
    return buf.getvalue()


# -- reading ----------------------------------------------------------------------------------

def _bad(reason: str) -> InvalidObjectError:
    return InvalidObjectError(f"not a valid pyltpda file: {reason}")


def _read_header(fh: BufferedIOBase, size: int) -> tuple[dict[str, Any], int, int]:
    """The header, where the blobs start, and where they must end (the header's offset)."""
    pre = fh.read(_PREAMBLE.size)
    if len(pre) < _PREAMBLE.size:
        raise _bad("truncated (no preamble)")
    magic, version, hoff, hlen = _PREAMBLE.unpack(pre)
    if magic != MAGIC:
        raise _bad(f"wrong magic bytes {magic!r}")
    if version not in _READABLE_VERSIONS:
        raise _bad(f"unknown format version {version} (this pyltpda reads versions "
                   f"{', '.join(map(str, _READABLE_VERSIONS))})")
    digest = fh.read(_DIGEST) if version >= 2 else b""
    if hlen > _MAX_HEADER:
        raise _bad(f"declared header length {hlen} exceeds the limit {_MAX_HEADER}")
    if hoff < _ALIGN or hoff + hlen != size:
        raise _bad(f"file size {size} does not match the declared header at {hoff} of length {hlen} "
                   "(truncated or appended to)")
    fh.seek(hoff)
    text = fh.read(hlen)
    if len(text) != hlen:
        raise _bad("truncated header")
    if version >= 2 and hashlib.sha256(pre + text).digest() != digest:
        raise InvalidObjectError("not a valid pyltpda file: the header does not match its checksum "
                                 "(the file is corrupted)")
    header = parse_header(text)
    if header.get("format_version") != version:
        raise _bad(f"header format version {header.get('format_version')!r} does not match the "
                   f"file's version {version}")
    return header, _ALIGN, hoff


def _no_constant(name: str) -> Any:
    raise ValueError(f"{name} is not JSON")


#: Bytes of memory a parsed JSON container may cost (a dict with a key or two; a list), for the
#: estimate that refuses a header before parsing it when it would need far more memory than its size.
_COST_DICT, _COST_LIST, _COST_ITEM = 240, 72, 40
_HEADER_MEMORY_FACTOR = 12
_HEADER_MEMORY_FLOOR = 8 * 2**20


def parse_header(text: bytes) -> dict[str, Any]:
    """The JSON header of a file (or of an HDF5 export), refused early when hostile.

    Before parsing, the memory the parsed structure would take is estimated
    from the counts of ``{``, ``[`` and ``,`` (over-counting those inside
    strings, so the estimate errs high); a header that would need more than
    ``_HEADER_MEMORY_FACTOR`` times its own size is refused.  Real headers
    (nodes, arrays, parameters) stay well below; a header of millions of
    empty objects does not.  ``NaN``/``Infinity`` are not JSON and refused.
    """
    estimate = (_COST_DICT * text.count(b"{") + _COST_LIST * text.count(b"[")
                + _COST_ITEM * text.count(b","))
    if estimate > _HEADER_MEMORY_FACTOR * len(text) + _HEADER_MEMORY_FLOOR:
        raise _bad(f"header of {len(text)} bytes would take about {estimate // 2**20} MiB to parse "
                   "(far more structure than any real header)")
    try:
        header = json.loads(text.decode("utf-8"), parse_constant=_no_constant)
    except RecursionError:
        raise _bad("header JSON is nested too deeply") from None
    except (UnicodeDecodeError, ValueError) as exc:
        raise _bad(f"header is not JSON: {exc}") from None
    if not isinstance(header, dict) or header.get("format") != "pyltpda":
        raise _bad("header does not describe a pyltpda file")
    return header


def _read_arrays(fh: BufferedIOBase, header: Mapping[str, Any], data_start: int, data_end: int,
                 wanted: set[str] | None = None) -> dict[str, ArrayRef]:
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="pyltpda-hash") as pool:
        return _read_arrays_with(fh, header, data_start, data_end, wanted, pool)


def _read_arrays_with(fh: BufferedIOBase, header: Mapping[str, Any], data_start: int, data_end: int,
                      wanted: set[str] | None, pool: Any) -> dict[str, ArrayRef]:
    specs = _array_specs(header, data_start, data_end)
    out: dict[str, ArrayRef] = {}
    for sha, dtype, shape, offset, nbytes in specs:
        if wanted is not None and sha not in wanted:
            continue
        arr = np.empty(shape, dtype=dtype)
        fh.seek(data_start + offset)
        view = arr.reshape(-1).data.cast("B") if arr.size else memoryview(bytearray())
        h = _Hasher(arr, pool)
        pos = 0
        while pos < nbytes:
            n = fh.readinto(view[pos:pos + _CHUNK])
            if not n:
                raise _bad(f"array {sha[:12]}: truncated")
            h.update(view[pos:pos + n])
            pos += n
        if h.hexdigest() != sha:
            raise InvalidObjectError(f"array {sha[:12]}: checksum mismatch (the file is corrupted)")
        arr.flags.writeable = False
        out[sha] = ArrayRef(arr, sha)
    return out


def _is_count(v: Any) -> TypeGuard[int]:
    """An int (not a bool) in [0, 2**63): a size or offset in a file."""
    return isinstance(v, int) and not isinstance(v, bool) and 0 <= v < 2**63


def _array_specs(header: Mapping[str, Any], data_start: int,
                 data_end: int) -> list[tuple[str, np.dtype, tuple[int, ...], int, int]]:
    """Every array's (sha, dtype, shape, offset, nbytes), all validated before any is read.

    Each extent lies inside the data section and no two overlap, so the arrays
    together never need more memory than the file's size.
    """
    layout = header.get("arrays")
    if not isinstance(layout, dict):
        raise _bad("header has no array table")
    specs: list[tuple[str, np.dtype, tuple[int, ...], int, int]] = []
    for sha, spec in layout.items():
        if not isinstance(sha, str) or len(sha) != 64 or any(c not in "0123456789abcdef" for c in sha):
            raise _bad(f"array key {printable(str(sha))[:70]!r} is not a SHA-256")
        if not isinstance(spec, dict):
            raise _bad(f"array {sha[:12]}: bad description")
        dtype_s, shape, offset, nbytes = (spec.get(k) for k in ("dtype", "shape", "offset", "nbytes"))
        if dtype_s not in _ALLOWED_DTYPES:
            raise _bad(f"array {sha[:12]}: dtype {printable(str(dtype_s))[:20]!r} is not a plain "
                       "numeric dtype")
        if not isinstance(shape, list) or len(shape) > 32 or not all(
                isinstance(d, int) and not isinstance(d, bool) and 0 <= d < 2**63 for d in shape):
            raise _bad(f"array {sha[:12]}: bad shape {str(shape)[:80]}")
        if not (_is_count(offset) and _is_count(nbytes)):
            raise _bad(f"array {sha[:12]}: bad offset/nbytes")
        dtype = np.dtype(dtype_s)
        expected = int(np.prod(shape, dtype=object)) * dtype.itemsize
        if expected != nbytes:
            raise _bad(f"array {sha[:12]}: nbytes {nbytes} does not match shape {shape} × {dtype}")
        if data_start + offset + nbytes > data_end:
            raise _bad(f"array {sha[:12]}: extends beyond the data section (truncated?)")
        specs.append((sha, dtype, tuple(shape), offset, nbytes))
    extents = sorted((offset, offset + nbytes) for _s, _d, _sh, offset, nbytes in specs if nbytes)
    for (_a0, a1), (b0, _b1) in itertools.pairwise(extents):
        if b0 < a1:
            raise _bad("array extents overlap")
    return specs


def _nodes(header: Mapping[str, Any], arrays: Mapping[str, ArrayRef]) -> dict[str, Node]:
    raw = header.get("nodes")
    if not isinstance(raw, list) or len(raw) > _MAX_NODES:
        raise _bad("bad node table")
    nodes: dict[str, Node] = {}
    for item in raw:
        if not isinstance(item, dict):
            raise _bad("bad node entry")
        nid, op, version, plist = item.get("id"), item.get("op"), item.get("version"), item.get("parents")
        if not isinstance(nid, str) or not isinstance(plist, list):
            raise _bad("bad node entry")
        try:
            parents = tuple(nodes[p] for p in plist)
        except (KeyError, TypeError):
            raise _bad(f"node {nid[:12]} refers to a parent that is not before it in the file") from None
        output = item.get("output")
        sibling = nodes.get(item["params_of"]) if "params_of" in item and isinstance(
            item["params_of"], str) else None
        if "params_of" in item and (sibling is None or sibling.parents != parents):
            raise _bad(f"node {nid[:12]} shares parameters with an unknown call")
        if not isinstance(op, str) or isinstance(version, bool) or not isinstance(version, int) or \
                (sibling is None and not isinstance(item.get("params"), dict)):
            raise _bad(f"bad node {nid[:12]}")
        if sibling is not None:
            params, cache = sibling.params, sibling._cache
        else:
            try:
                params, cache = from_jsonable(item["params"], arrays), {}
            except HistoryError as exc:
                raise _bad(str(exc)) from None
        try:
            check_stored_node(op, params, len(parents), output)
        except HistoryError as exc:
            raise _bad(f"history node {nid[:12]}: {exc}") from None
        node = Node(op, version, params, parents, output, str(item.get("package_version", ""))[:64],
                    str(item.get("time", ""))[:64], _cache=cache)
        if node.id != nid:
            raise InvalidObjectError(f"history node {nid[:12]} does not match its content "
                                     "(the history was altered)")
        nodes[nid] = node
    return nodes


def _decode_procinfo(value: Any, arrays: Mapping[str, ArrayRef]) -> Any:
    from pyltpda.history.encoding import decode

    def no_parent(index: int) -> Any:
        raise _bad(f"procinfo refers to object {index}; procinfo holds only values and arrays")

    return decode(from_jsonable(value, arrays), parent=no_parent, array=lambda ref: ref.array)


def _objects(header: Mapping[str, Any], arrays: Mapping[str, ArrayRef],
             nodes: Mapping[str, Node]) -> list[LTPDAObject]:
    entries = header.get("objects")
    if not isinstance(entries, list) or not entries:
        raise _bad("no objects")
    types = object_types()
    out = []
    for entry in entries:
        if not isinstance(entry, dict):
            raise _bad("bad object entry")
        tname = entry.get("type")
        cls = types.get(tname) if isinstance(tname, str) else None
        if cls is None:
            raise _bad(f"unknown object type {printable(str(tname))[:80]!r}")
        if getattr(cls._from_state, "__func__", None) is _ABSTRACT_FROM_STATE:
            raise _bad(f"object type {tname!r} is abstract: no object is of exactly this type")
        named = entry.get("arrays", {})
        meta = entry.get("meta", {})
        if not isinstance(named, dict) or not isinstance(meta, dict):
            raise _bad("bad object entry")
        try:
            data = {k: arrays[v].array for k, v in named.items()}
        except (KeyError, TypeError):
            raise _bad("object refers to a missing array") from None
        obj = cls._from_state(meta, data)
        _check_times(obj)
        history = entry.get("history")
        root = nodes.get(history) if isinstance(history, str) else None
        if root is None:
            raise _bad("object refers to a missing history node")
        procinfo = _decode_procinfo(entry.get("procinfo", {}), arrays)
        uid = entry.get("uuid")
        obj = obj._copy(history=History(root), procinfo=procinfo if isinstance(procinfo, dict) else {})
        if isinstance(uid, str) and len(uid) <= 64:
            object.__setattr__(obj, "_uuid", uid)
        out.append(obj)
    return out


# What malformed content can make the object constructors raise (none of them is a pyltpda error).
_LOAD_ERRORS = (KeyError, TypeError, ValueError, AttributeError, IndexError, ArithmeticError,
                NotImplementedError, struct.error)

_ABSTRACT_FROM_STATE = LTPDAObject.__dict__["_from_state"].__func__


def _check_times(obj: LTPDAObject) -> None:
    """Refuse times astropy cannot represent (they would load, then fail when shown)."""
    t0 = getattr(obj, "_t0", None)
    if t0 is None:
        return
    try:
        jd = float(t0.jd1) + float(t0.jd2)
        if not (_MIN_JD <= jd <= _MAX_JD):
            raise _bad(f"t0 (JD {jd:g}) lies outside the years -4712..9999")
        t0.isot  # noqa: B018  (formatting is what fails for unrepresentable times)
    except InvalidObjectError:
        raise
    except Exception as exc:
        raise _bad(f"t0 cannot be represented: {type(exc).__name__}: {exc}") from None


_MIN_JD, _MAX_JD = 0.0, 5_373_484.5  # 4713 BC January 1 .. AD 9999 December 31


def _load_stream(fh: BufferedIOBase, size: int) -> list[LTPDAObject]:
    try:
        header, data_start, data_end = _read_header(fh, size)
        arrays = _read_arrays(fh, header, data_start, data_end)
        nodes = _nodes(header, arrays)
        return _objects(header, arrays, nodes)
    except InvalidObjectError:
        raise
    except RecursionError:
        raise _bad("structure nested too deeply") from None
    except _LOAD_ERRORS as exc:
        raise _bad(f"{type(exc).__name__}: {exc}") from None


def load_all(path: str | os.PathLike[str]) -> list[LTPDAObject]:
    """Load every object stored in ``path``.

    Raises
    ------
    InvalidObjectError
        When the file is truncated, corrupted, of an unknown version, or hostile,
        or is no regular file (a named pipe, a device, a directory).
    """
    text = _check_path(path)
    try:
        # O_NONBLOCK: opening a named pipe must not wait for a writer (it is refused just below)
        fd = os.open(text, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0))
    except OSError as exc:
        if exc.errno == errno.ENAMETOOLONG:
            raise ParameterError(f"path of {len(text)} characters: {exc.strerror}") from None
        raise
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise _bad(f"{text!r} is not a regular file (a pipe, device or directory cannot be loaded)")
        fh = open(fd, "rb")  # noqa: SIM115  (closes fd)
    except BaseException:
        os.close(fd)
        raise
    with fh:
        return _load_stream(fh, st.st_size)


def load(path: str | os.PathLike[str], *, index: int | None = None) -> Any:
    """Load the object stored in ``path``; :func:`load_all` gives the list of all of them.

    The rule: ``lt.load`` returns one object, ``lt.load_all`` a list, whatever the
    file holds.  A file of several objects given to ``lt.load`` still returns the
    list, with a ``FutureWarning``: that will become an error; use
    ``lt.load_all(path)`` or ``lt.load(path, index=i)``.

    Parameters
    ----------
    path : path
    index : int, optional
        Which object of a file of several to return (0-based).

    Returns
    -------
    LTPDAObject

    Examples
    --------
    >>> import pyltpda as lt, tempfile, os
    >>> a = lt.TimeSeries([1.0, 2.0], fs=1.0, yunits="V")
    >>> p = os.path.join(tempfile.mkdtemp(), "a.lt")
    >>> a.save(p)
    >>> lt.load(p).yunits
    Unit("V")
    """
    return pick_one(load_all(path), path, index)


def pick_one(objs: list[LTPDAObject], path: str | os.PathLike[str], index: int | None) -> Any:
    """The rule of :func:`load` applied to the objects ``objs`` read from ``path``."""
    if index is not None:
        if isinstance(index, bool) or not isinstance(index, int) or not -len(objs) <= index < len(objs):
            from pyltpda.errors import ParameterError

            raise ParameterError(f"index={index!r} but {os.fspath(path)!r} holds {len(objs)} object(s)")
        return objs[index]
    if len(objs) == 1:
        return objs[0]
    import warnings

    warnings.warn(f"{os.fspath(path)!r} holds {len(objs)} objects: lt.load will return only one object "
                  "(and refuse files of several); use lt.load_all(path) for the list, or "
                  "lt.load(path, index=i)", FutureWarning, stacklevel=3)
    return objs


def read_bytes(data: bytes) -> list[LTPDAObject]:
    """Objects from native-format bytes (as :func:`write_bytes` makes them)."""
    import io

    return _load_stream(io.BytesIO(data), len(data))


def file_sha256(array: np.ndarray) -> str:
    """The hash under which ``array`` is stored."""
    return array_sha256(array)


# -- pieces for other stores (the repository) ---------------------------------------------------

def encode_objects(objs: Iterable[LTPDAObject]) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """The JSON header (without the array layout) and the arrays by SHA-256 for ``objs``.

    ``header["objects"]`` describes each object, ``header["nodes"]`` every
    history node once (parents before children).  Another store (the
    repository) keeps these pieces in its own tables and hands them back to
    :func:`decode_objects`.
    """
    header, store = _header(list(objs))
    header.pop("arrays", None)
    header["nodes"] = [_node_json(n) for n in header["nodes"]]
    return header, store


def decode_objects(header: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> list[LTPDAObject]:
    """Objects from :func:`encode_objects`'s pieces; every array is re-hashed and checked.

    Raises :class:`InvalidObjectError` on a checksum mismatch or malformed header.
    """
    refs = {}
    for sha, arr in arrays.items():
        a = np.asarray(arr)
        if a.dtype.str not in _ALLOWED_DTYPES:
            raise _bad(f"array {sha[:12]}: dtype {a.dtype} is not a plain numeric dtype")
        if array_sha256(a) != sha:
            raise InvalidObjectError(f"array {sha[:12]}: checksum mismatch (stored content corrupted)")
        if a.flags.writeable:
            a.flags.writeable = False
        refs[sha] = ArrayRef(a, sha)
    try:
        nodes = _nodes(header, refs)
        return _objects(header, refs, nodes)
    except InvalidObjectError:
        raise
    except RecursionError:
        raise _bad("structure nested too deeply") from None
    except _LOAD_ERRORS as exc:
        raise _bad(f"{type(exc).__name__}: {exc}") from None
