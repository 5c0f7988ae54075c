"""Welch averaged periodograms (pure arrays; no units, no history).

Segments of length ``nfft`` start every ``step`` samples; each is detrended
(polynomial of degree ``order``), multiplied by the window and transformed
with a real FFT.  Segments are processed in cache-sized chunks, and the mean
and the spread over segments are accumulated with Chan's pairwise update, so
memory stays at a few chunks whatever the data length.
"""

from __future__ import annotations

import os

import numpy as np
import scipy.fft

from pyltpda.spectral._detrend import detrend_rows

__all__ = ["WelchSums", "onesided_factor", "plan_segments", "welch_sums"]

_CHUNK_ELEMENTS = 1 << 18
_WORKERS = max(1, min(2, os.cpu_count() or 1))


def plan_segments(n: int, nfft: int, noverlap: int) -> tuple[int, int]:
    """(step, number of segments) for segments of ``nfft`` overlapping by ``noverlap`` samples."""
    step = nfft - noverlap
    return step, (n - nfft) // step + 1


def onesided_factor(nfft: int) -> np.ndarray:
    """2 for every bin of a one-sided spectrum except DC (and Nyquist for even nfft)."""
    fac = np.full(nfft // 2 + 1, 2.0)
    fac[0] = 1.0
    if nfft % 2 == 0:
        fac[-1] = 1.0
    return fac


class WelchSums:
    """Running mean and sum of squared deviations of per-segment periodograms."""

    __slots__ = ("count", "m2", "mean")

    def __init__(self) -> None:
        self.count = 0
        self.mean: np.ndarray | None = None
        self.m2: np.ndarray | None = None

    def add(self, block: np.ndarray) -> None:
        nb = block.shape[0]
        bmean = block.mean(axis=0)
        dev = block - bmean
        bm2 = np.sum((dev * dev.conj()).real, axis=0)
        if self.mean is None:
            self.count, self.mean, self.m2 = nb, bmean, bm2
            return
        total = self.count + nb
        delta = bmean - self.mean
        self.mean = self.mean + delta * (nb / total)
        self.m2 = self.m2 + bm2 + (delta * delta.conj()).real * (self.count * nb / total)
        self.count = total

    def std_of_mean(self) -> np.ndarray:
        """Standard deviation of the mean; for a single segment, |mean| (χ²₂: std = mean)."""
        assert self.mean is not None and self.m2 is not None
        if self.count < 2:
            return np.abs(self.mean)
        return np.sqrt(self.m2 / (self.count - 1) / self.count)


def _segments(x: np.ndarray, start: int, count: int, nfft: int, step: int,
              w: np.ndarray, order: int) -> np.ndarray:
    view = np.lib.stride_tricks.as_strided(x[start * step:], shape=(count, nfft),
                                           strides=(step * x.strides[0], x.strides[0]), writeable=False)
    if order == 0:
        seg = np.subtract(view, view.mean(axis=1, keepdims=True))
    else:
        seg = detrend_rows(np.array(view), order)
    seg *= w
    return scipy.fft.rfft(seg, axis=1, workers=_WORKERS)


def welch_sums(x: np.ndarray, y: np.ndarray | None, *, nfft: int, step: int, nseg: int,
               w: np.ndarray, order: int, want: tuple[str, ...] = ("xx",),
               progress_bar: object = None) -> dict[str, WelchSums]:
    """Accumulate per-segment raw periodograms.

    ``want`` picks the products: ``"xx"`` |X|², ``"yy"`` |Y|², ``"xy"`` conj(X)·Y.
    Returns a :class:`WelchSums` per product (unscaled, one-sided factor not applied).
    """
    out = {k: WelchSums() for k in want}
    chunk = max(1, _CHUNK_ELEMENTS // nfft)
    for start in range(0, nseg, chunk):
        count = min(chunk, nseg - start)
        fx = _segments(x, start, count, nfft, step, w, order)
        fy = _segments(y, start, count, nfft, step, w, order) if y is not None else None
        for key, acc in out.items():
            if key == "xx":
                acc.add(fx.real**2 + fx.imag**2)
            elif key == "yy":
                assert fy is not None
                acc.add(fy.real**2 + fy.imag**2)
            else:
                assert fy is not None
                acc.add(fx.conj() * fy)
        if progress_bar is not None:
            progress_bar.update(count)  # type: ignore[attr-defined]
    return out
