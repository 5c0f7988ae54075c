"""Drawing a history DAG with matplotlib."""

from __future__ import annotations

from typing import Any

__all__ = ["plot_history"]


def plot_history(history: Any, ax: Any = None) -> Any:
    """Draw the steps of ``history`` as boxes layered by depth, arrows from parents."""
    steps = history.steps()
    depth: dict[int, int] = {}
    for s in steps:
        depth[s.index] = 1 + max((depth[p] for p in s.parents), default=-1)
    layers: dict[int, list[int]] = {}
    for i, d in depth.items():
        layers.setdefault(d, []).append(i)
    pos = {}
    for d, members in layers.items():
        for k, i in enumerate(members):
            pos[i] = (k - (len(members) - 1) / 2, -d)
    if ax is None:
        from matplotlib.figure import Figure

        fig = Figure(figsize=(max(4, 2 * max(len(m) for m in layers.values())), 1 + 0.8 * len(layers)),
                     layout="constrained")
        ax = fig.add_subplot(1, 1, 1)
    for s in steps:
        x, y = pos[s.index]
        for p in s.parents:
            px, py = pos[p]
            ax.annotate("", xy=(x, y + 0.15), xytext=(px, py - 0.15),
                        arrowprops={"arrowstyle": "->", "color": "0.4"})
        ax.text(x, y, f"#{s.index} {s.op}", ha="center", va="center", fontsize=8,
                bbox={"boxstyle": "round", "facecolor": "#e8f0ff", "edgecolor": "0.3"})
    xs = [p[0] for p in pos.values()]
    ax.set_xlim(min(xs) - 1, max(xs) + 1)
    ax.set_ylim(-len(layers), 1)
    ax.set_axis_off()
    return ax
