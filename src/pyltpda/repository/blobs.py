"""Arrays stored once, by SHA-256, in chunks.

An array is written straight from its memory (memoryview slices, no copy of
the whole array) and read back into one pre-allocated buffer chunk by chunk,
so retrieving an array of N bytes needs about N bytes plus one chunk.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable, Iterator, Mapping
from typing import Any

import numpy as np
from sqlalchemy import Connection, bindparam, func, select

from pyltpda.errors import IntegrityError
from pyltpda.history.node import c_order
from pyltpda.repository.schema import blob_chunks, blobs

__all__ = ["CHUNK_BYTES", "insert_blobs", "read_blobs", "verify_blob"]

#: Bytes per stored chunk.
CHUNK_BYTES = 16 * 2**20
_ALLOWED = frozenset({"|b1", "|i1", "|u1", "<i2", "<u2", "<i4", "<u4", "<i8", "<u8",
                      "<f4", "<f8", "<c8", "<c16"})


def _le_contiguous(arr: np.ndarray) -> np.ndarray:
    # c_order, not np.ascontiguousarray: that makes a 0-d array 1-d, so the stored shape [1] no
    # longer matched the array's hash (computed on shape ()) and retrieve failed its checksum
    a = c_order(arr)
    if a.dtype.byteorder == ">":
        a = a.astype(a.dtype.newbyteorder("<"))
    return a


def _flat(arr: np.ndarray) -> memoryview:
    return arr.reshape(-1).data.cast("B") if arr.size else memoryview(b"")


# Statements built once (their compiled forms are cached by SQLAlchemy).
_SEL_PRESENT = select(blobs.c.sha256).where(blobs.c.sha256.in_(bindparam("shas", expanding=True)))
_INS_CHUNK = blob_chunks.insert()
_SEL_BLOBS = select(blobs).where(blobs.c.sha256.in_(bindparam("shas", expanding=True)))
_SEL_FIRST_CHUNKS = select(blob_chunks.c.sha256, blob_chunks.c.data).where(
    blob_chunks.c.sha256.in_(bindparam("shas", expanding=True)), blob_chunks.c.seq == 0)
_SEL_CHUNK = select(blob_chunks.c.data).where(blob_chunks.c.sha256 == bindparam("sha"),
                                              blob_chunks.c.seq == bindparam("seq"))


def insert_blobs(conn: Connection, arrays: Mapping[str, np.ndarray], insert_ignore: Any,
                 verified: set[str] | frozenset[str] = frozenset(), checked: set[str] | None = None) -> int:
    """Insert the arrays not yet stored; return how many were new.

    ``insert_ignore(table)`` is the dialect's ``INSERT ... ON CONFLICT DO NOTHING``.
    An array found already stored (before, or by a concurrent transaction) is
    compared with the one being submitted before the submit can succeed: a
    row stored under this hash with other content (damaged, or planted by
    another writer) raises :class:`IntegrityError` instead of an
    acknowledgement whose data could never be retrieved.  ``verified`` holds
    the hashes compared in earlier, committed transactions of this session;
    ``checked`` receives this transaction's (the caller adds them once it commits).
    """
    if not arrays:
        return 0
    present: set[str] = set()
    shas = list(arrays)
    for i in range(0, len(shas), 500):
        present.update(conn.execute(_SEL_PRESENT, {"shas": shas[i:i + 500]}).scalars())
    new = 0
    existing = [s for s in present if s not in verified]
    for sha in sorted(arrays):  # a fixed order: concurrent writers of shared arrays cannot deadlock
        if sha in present:
            continue
        a = _le_contiguous(arrays[sha])
        if a.dtype.str not in _ALLOWED:
            from pyltpda.errors import InvalidObjectError

            raise InvalidObjectError(f"array {sha[:12]}: dtype {a.dtype} is not a plain numeric dtype")
        flat = _flat(a)
        nchunks = max(1, -(-len(flat) // CHUNK_BYTES))
        res = conn.execute(insert_ignore(blobs), {
            "sha256": sha, "dtype": a.dtype.str, "shape": json.dumps(list(a.shape)),
            "nbytes": int(a.nbytes), "nchunks": nchunks})
        if res.rowcount == 0:  # a concurrent transaction stored it meanwhile
            existing.append(sha)
            continue
        new += 1
        for seq in range(nchunks):
            conn.execute(_INS_CHUNK, {"sha256": sha, "seq": seq,
                                      "data": flat[seq * CHUNK_BYTES:(seq + 1) * CHUNK_BYTES]})
    verify_existing(conn, {s: arrays[s] for s in existing})
    if checked is not None:
        checked.update(arrays)
    return new


_SEL_CHUNK_HASHES = select(blob_chunks.c.sha256, blob_chunks.c.seq,
                           func.encode(func.sha256(blob_chunks.c.data), "hex"),
                           func.length(blob_chunks.c.data)).where(
    blob_chunks.c.sha256.in_(bindparam("shas", expanding=True)))


def verify_existing(conn: Connection, arrays: Mapping[str, np.ndarray]) -> None:
    """Raise IntegrityError unless each stored array equals the given one (same hash, same bytes).

    On PostgreSQL the server hashes each stored chunk (nothing is sent back);
    on SQLite the chunks are read and compared.
    """
    if not arrays:
        return
    wanted = sorted(arrays)
    rows = {}
    for i in range(0, len(wanted), 500):
        for r in conn.execute(_SEL_BLOBS, {"shas": wanted[i:i + 500]}):
            rows[r.sha256] = r
    postgres = conn.dialect.name == "postgresql"
    for i in range(0, len(wanted), 200 if postgres else 1):
        part = wanted[i:i + (200 if postgres else 1)]
        stored: dict[str, dict[int, Any]] = {s: {} for s in part}
        if postgres:
            for sha, seq, digest, n in conn.execute(_SEL_CHUNK_HASHES, {"shas": part}):
                stored[sha][seq] = (digest, n)
        for sha in part:
            a = _le_contiguous(arrays[sha])
            flat = _flat(a)
            nchunks = max(1, -(-len(flat) // CHUNK_BYTES))
            row = rows.get(sha)
            expected = (a.dtype.str, list(a.shape), int(a.nbytes), nchunks)
            if row is None or (row.dtype, _shape_or_none(row.shape), row.nbytes, row.nchunks) != expected:
                raise _poisoned(sha, "its description (dtype, shape, size) differs")
            if postgres:
                for seq in range(nchunks):
                    piece = flat[seq * CHUNK_BYTES:(seq + 1) * CHUNK_BYTES]
                    if stored[sha].get(seq) != (hashlib.sha256(piece).hexdigest(), len(piece)):
                        raise _poisoned(sha, f"chunk {seq} differs")
                if len(stored[sha]) != nchunks:
                    raise _poisoned(sha, "it has extra chunks")
            else:
                seqs = 0
                for seq, data in conn.execute(select(blob_chunks.c.seq, blob_chunks.c.data).where(
                        blob_chunks.c.sha256 == sha)):
                    seqs += 1
                    if not 0 <= seq < nchunks or flat[seq * CHUNK_BYTES:(seq + 1) * CHUNK_BYTES] != data:
                        raise _poisoned(sha, f"chunk {seq} differs")
                if seqs != nchunks:
                    raise _poisoned(sha, f"{seqs} of {nchunks} chunks are stored")


def _shape_or_none(text: str) -> Any:
    try:
        return json.loads(text)
    except ValueError:
        return None


def _poisoned(sha: str, why: str) -> IntegrityError:
    return IntegrityError(f"array {sha[:12]} is already stored under its hash with other content "
                          f"({why}): the row is damaged or was planted by another writer, so this "
                          "submit is refused rather than acknowledged; an administrator can find it "
                          "with `pyltpda repo fsck` and remove it")


def _spec(row: Any) -> tuple[np.dtype, tuple[int, ...]]:
    if row.dtype not in _ALLOWED:
        raise IntegrityError(f"blob {row.sha256[:12]}: stored dtype {row.dtype!r} is not allowed")
    try:
        shape = json.loads(row.shape)
    except ValueError:
        shape = None
    if not isinstance(shape, list) or not all(isinstance(d, int) and d >= 0 for d in shape):
        raise IntegrityError(f"blob {row.sha256[:12]}: stored shape {row.shape!r} is malformed")
    dtype = np.dtype(row.dtype)
    if int(np.prod(shape, dtype=object)) * dtype.itemsize != row.nbytes:
        raise IntegrityError(f"blob {row.sha256[:12]}: nbytes {row.nbytes} does not match "
                             f"shape {shape} x {dtype}")
    return dtype, tuple(shape)


def read_blobs(conn: Connection, shas: Iterable[str]) -> dict[str, np.ndarray]:
    """The stored arrays (read-only) for ``shas``; missing or malformed ones raise IntegrityError.

    The hashes are not checked here: :func:`pyltpda.io.native.decode_objects` re-hashes them.
    """
    wanted = sorted(set(shas))
    rows = {}
    for i in range(0, len(wanted), 500):
        for row in conn.execute(_SEL_BLOBS, {"shas": wanted[i:i + 500]}):
            rows[row.sha256] = row
    missing = [s for s in wanted if s not in rows]
    if missing:
        raise IntegrityError(f"array {missing[0][:12]} is missing from the repository")
    out: dict[str, np.ndarray] = {}
    single = [s for s in wanted if rows[s].nchunks == 1]
    for i in range(0, len(single), 200):
        part = single[i:i + 200]
        got = {row[0]: row[1] for row in conn.execute(_SEL_FIRST_CHUNKS, {"shas": part})}
        for sha in part:
            dtype, shape = _spec(rows[sha])
            data = got.get(sha)
            if data is None:
                raise IntegrityError(f"array {sha[:12]}: chunk 0 is missing")
            if len(data) != rows[sha].nbytes:
                raise IntegrityError(f"array {sha[:12]}: stored {len(data)} bytes, expected "
                                     f"{rows[sha].nbytes}")
            arr = np.frombuffer(data, dtype=dtype).reshape(shape) if rows[sha].nbytes else \
                np.empty(shape, dtype=dtype)
            arr.flags.writeable = False
            out[sha] = arr
    for sha in wanted:
        if sha in out:
            continue
        dtype, shape = _spec(rows[sha])
        arr = np.empty(shape, dtype=dtype)
        view = _flat(arr)
        pos = 0
        for data in _chunks(conn, sha, rows[sha].nchunks):
            n = len(data)
            if pos + n > len(view):
                raise IntegrityError(f"array {sha[:12]}: stored chunks exceed {len(view)} bytes")
            view[pos:pos + n] = data
            pos += n
            del data
        if pos != len(view):
            raise IntegrityError(f"array {sha[:12]}: stored chunks hold {pos} of {len(view)} bytes")
        arr.flags.writeable = False
        out[sha] = arr
    return out


def _chunks(conn: Connection, sha: str, nchunks: int) -> Iterator[bytes]:
    for seq in range(nchunks):
        data = conn.execute(_SEL_CHUNK, {"sha": sha, "seq": seq}).scalar()
        if data is None:
            raise IntegrityError(f"array {sha[:12]}: chunk {seq} of {nchunks} is missing")
        yield data


def verify_blob(conn: Connection, row: Any) -> str | None:
    """Re-hash one stored blob chunk by chunk; the problem found, or None."""
    try:
        dtype, shape = _spec(row)
    except IntegrityError as exc:
        return str(exc)
    count = conn.execute(select(func.count()).select_from(blob_chunks).where(
        blob_chunks.c.sha256 == row.sha256)).scalar_one()
    if count != row.nchunks:
        return f"blob {row.sha256[:12]}: {count} chunks stored, {row.nchunks} expected"
    h = hashlib.sha256()
    h.update(f"{dtype.str}|{shape}|".encode())
    total = 0
    try:
        for data in _chunks(conn, row.sha256, row.nchunks):
            h.update(data)
            total += len(data)
    except IntegrityError as exc:
        return str(exc)
    if total != row.nbytes:
        return f"blob {row.sha256[:12]}: {total} bytes stored, {row.nbytes} expected"
    if h.hexdigest() != row.sha256:
        return f"blob {row.sha256[:12]}: checksum mismatch (stored content corrupted)"
    return None
