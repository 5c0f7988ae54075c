"""LISA Pathfinder models (issue-free summary in docs/lpf.md)."""

from pyltpda.lpf import blocks as _blocks  # noqa: F401 - registers the blocks and LTP/LPF
