"""Drawing a history graph: one box per step, layered by depth, arrows from parents."""

from __future__ import annotations

import json
from typing import Any

from pyltpda.plot._figure import figure_of, finish, new_figure, target_axes

__all__ = ["plot_history"]


def _short(value: Any, limit: int = 18) -> str:
    text = value if isinstance(value, str) else json.dumps(value, default=str)
    return text if len(text) <= limit else text[: limit - 1] + "…"


def _layout(steps: list[Any]) -> dict[int, tuple[float, float]]:
    depth: dict[int, int] = {}
    for s in steps:
        depth[s.index] = 1 + max((depth[p] for p in s.parents if p in depth), default=-1)
    layers: dict[int, list[int]] = {}
    for i, d in depth.items():
        layers.setdefault(d, []).append(i)
    pos: dict[int, tuple[float, float]] = {}
    parents = {s.index: s.parents for s in steps}
    for d in sorted(layers):
        members = layers[d]
        # Order each layer by where its parents are (fewer crossings), then by index.
        def key(i: int) -> tuple[float, int]:
            shown = [pos[p][0] for p in parents[i] if p in pos]
            return (sum(shown) / len(shown) if shown else 0.0, i)

        members.sort(key=key)
        for k, i in enumerate(members):
            pos[i] = (k - (len(members) - 1) / 2, -float(d))
    return pos


def plot_history(history: Any, axes: Any = None, *, params: int = 2, limit: int | None = 60,
                 title: str | None = None, filename: Any = None, ax: Any = None) -> Any:
    """Draw the steps of ``history`` as boxes layered by depth, with arrows from their parents.

    Parameters
    ----------
    history : History
        ``obj.history``.
    axes : matplotlib Axes, optional
        Draw into this Axes instead of a new figure.
    params : int
        How many parameters of each step to show in its box (default 2).
    limit : int, optional
        Draw at most the last ``limit`` steps (default 60; the figure says how many
        earlier steps it leaves out); None draws them all.
    title : str, optional
    filename : path, optional
        Also save the figure there.
    ax : matplotlib Axes, optional
        Older spelling of ``axes``.

    Returns
    -------
    pyltpda.plot.Figure

    Examples
    --------
    >>> import pyltpda as lt
    >>> ts = lt.TimeSeries.sine(fs=10, nsecs=10, f=1.0, name="s") * 2.0
    >>> fig = ts.history.plot()
    >>> sorted(t.get_text().splitlines()[0] for t in fig.axes[0].texts if t.get_text())
    ['#0 sine', '#1 mul']
    """
    if axes is None and ax is not None:
        axes = ax
    if limit is not None and (isinstance(limit, bool) or not isinstance(limit, int) or limit < 1):
        from pyltpda.errors import ParameterError

        raise ParameterError(f"history.plot: limit={limit!r} must be a positive integer or None")
    steps = history.steps()
    hidden = 0
    if limit is not None and len(steps) > limit:
        hidden = len(steps) - limit
        steps = steps[hidden:]
    pos = _layout(steps)
    width = max(1, max(sum(1 for p in pos.values() if p[1] == y) for y in {p[1] for p in pos.values()}))
    nlayers = 1 + int(-min(p[1] for p in pos.values()))
    if axes is None:
        fig, grid = new_figure(1, 1, figsize=(min(max(4.0, 2.4 * width), 16.0),
                                              min(1.2 + 1.0 * nlayers, 20.0)))
        target = grid[0, 0]
    else:
        target = target_axes(axes, 1, "history.plot")[0]
        fig = figure_of(target)
    for s in steps:
        x, y = pos[s.index]
        for p in s.parents:
            if p not in pos:
                continue
            px, py = pos[p]
            target.annotate("", xy=(x, y + 0.18), xytext=(px, py - 0.18),
                            arrowprops={"arrowstyle": "->", "color": "0.4"})
        label = f"#{s.index} {s.op}" + (f"[{s.output}]" if s.output is not None else "")
        shown = [f"{k}={_short(v)}" for k, v in s.params.items()
                 if v is not None and not (isinstance(v, dict) and "__parent__" in v)][:max(0, params)]
        target.text(x, y, "\n".join([label, *shown]), ha="center", va="center", fontsize=8,
                    bbox={"boxstyle": "round", "facecolor": "#e8f0ff", "edgecolor": "0.3"})
    xs = [p[0] for p in pos.values()]
    target.set_xlim(min(xs) - 0.8, max(xs) + 0.8)
    target.set_ylim(-nlayers + 0.4, 0.6)
    target.set_axis_off()
    if hidden:
        target.set_title(f"the last {len(steps)} of {len(steps) + hidden} steps "
                         "(history.plot(limit=None) draws them all)", fontsize=8)
    return finish(fig, title=title, filename=filename)
