"""Compilation settings shared by pyltpda's numba kernels.

Results must be bit-identical on one machine whatever the thread count, the scheduling and the
state of numba's on-disk cache (a cold process compiles the kernels, a warm one loads them).
Measured on numba 0.68: kernels compiled with the fast-math flags ``nsz`` ("no signed zeros")
together with ``reassoc`` give different bits when freshly compiled and when loaded from the
cache (numba's JIT and its cached object code are generated separately, and the two disagree);
``arcp`` and ``afn`` approximate results.  ``reassoc`` (which lets LLVM vectorise sums) and
``contract`` (fused multiply-add) alone are stable between cold and warm processes, so kernels use
exactly these two — and ``tests/test_reproducibility.py`` checks every kernel cold against warm,
with 1 and 2 threads, in separate processes.

Both flags change the order of rounding with the CPU's vector width and FMA support, so across
machines (or ``NUMBA_CPU_NAME``) results agree to a few ulps, not bit for bit: the tolerance is
stated in ``docs/design.md`` ("Reproducibility").
"""

from __future__ import annotations

__all__ = ["FASTMATH"]

#: The only fast-math flags a pyltpda kernel may use (see the module docstring).
FASTMATH = frozenset({"contract", "reassoc"})
