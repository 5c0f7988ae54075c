"""Seeded streams of standard normal numbers, addressable by sample index (pure arrays).

A stream is fixed by ``(seed, width)``: sample ``i`` of the stream is a row of
``width`` independent N(0, 1) numbers.  Samples are drawn in blocks of
:data:`BLOCK` rows; block ``b`` comes from its own generator,
``PCG64(SeedSequence(seed, spawn_key=(0, b)))`` (numpy's documented way of
making independent child streams).  So the numbers of sample ``i`` do not
depend on how the samples were requested: drawing 0…N−1 in one call or in
several pieces gives the same bits, which is what lets a generator continue a
series exactly from a stored state.  Initial states come from a separate
generator, ``spawn_key=(1,)``.

Every draw runs in one thread, in a fixed order: the numbers are the same on
every run on every machine with the same numpy version.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

__all__ = ["BLOCK", "initial_normals", "normal_blocks", "normals"]

#: Rows per independent generator block.
BLOCK = 1 << 16


def _generator(seed: int, key: tuple[int, ...]) -> np.random.Generator:
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(int(seed), spawn_key=key)))


def normal_blocks(seed: int, start: int, count: int, width: int) -> Iterator[np.ndarray]:
    """Rows ``start … start+count−1`` of the stream, as consecutive (rows, width) arrays.

    Each array is at most :data:`BLOCK` rows long; a block the request starts
    inside of is drawn whole and its first rows dropped.
    """
    if count <= 0:
        return
    end = start + count
    b = start // BLOCK
    while b * BLOCK < end:
        lo, hi = max(start, b * BLOCK), min(end, (b + 1) * BLOCK)
        rows = _generator(seed, (0, b)).standard_normal((hi - b * BLOCK, width))
        yield rows[lo - b * BLOCK:]
        b += 1


def normals(seed: int, start: int, count: int, width: int = 1) -> np.ndarray:
    """Rows ``start … start+count−1`` of the stream as one (count, width) array."""
    out = np.empty((max(count, 0), width))
    i = 0
    for rows in normal_blocks(seed, start, count, width):
        out[i:i + rows.shape[0]] = rows
        i += rows.shape[0]
    return out


def initial_normals(seed: int, n: int) -> np.ndarray:
    """``n`` N(0, 1) numbers for an initial state, independent of the sample stream."""
    return _generator(seed, (1,)).standard_normal(n)
