"""Figures that behave as people expect, in Jupyter, in scripts and headless.

Every plot function of pyltpda returns a :class:`Figure` (a subclass of
``matplotlib.figure.Figure``):

* in Jupyter (the inline backend) it displays inline when it is the value of a
  cell, once (it has ``_repr_png_``; it is not handed to pyplot, which would show
  it a second time);
* with an interactive backend (Qt, Tk, macOS, ipympl...) and ``matplotlib.pyplot``
  imported, the figure is handed to pyplot when it is made, so ``plt.show()``
  shows it and closing its window releases it;
* ``fig.show()`` works everywhere: it hands the figure to pyplot if needed and
  shows it (blocking in a script, as ``plt.show()`` does; inline in Jupyter; a
  warning with a non-interactive backend such as Agg);
* otherwise (Agg, batch jobs, tests, pyplot never imported) the figure belongs to
  nobody but the caller: nothing accumulates in pyplot.
"""

from __future__ import annotations

import sys
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure as _MplFigure

from pyltpda.errors import ParameterError

__all__ = ["Figure", "display_mode", "figure_of", "finish", "new_figure", "target_axes"]

_NON_INTERACTIVE = {"agg", "cairo", "pdf", "pgf", "ps", "svg", "template"}
_INLINE = {"inline", "module://matplotlib_inline.backend_inline",
           "module://ipykernel.pylab.backend_inline"}


def display_mode() -> str:
    """How figures are shown: ``"inline"`` (Jupyter), ``"pyplot"`` (an interactive backend
    with pyplot imported) or ``"none"`` (headless, or pyplot not in use)."""
    import matplotlib

    backend = str(matplotlib.get_backend()).lower()
    if backend in _INLINE or backend.endswith("backend_inline"):
        return "inline"
    if backend in _NON_INTERACTIVE or "matplotlib.pyplot" not in sys.modules:
        return "none"
    return "pyplot"


def _adopt(fig: _MplFigure) -> Any:
    """Hand ``fig`` to pyplot (as ``plt.figure()`` does for its own figures); its manager."""
    import matplotlib.pyplot as plt
    from matplotlib import _pylab_helpers

    manager = fig.canvas.manager
    if manager is not None:
        return manager
    num = max(plt.get_fignums(), default=0) + 1
    manager = plt._get_backend_mod().new_figure_manager_given_figure(num, fig)
    _pylab_helpers.Gcf._set_new_active_manager(manager)
    return manager


class Figure(_MplFigure):
    """A matplotlib Figure that displays inline in Jupyter and whose ``show()`` always works.

    Examples
    --------
    >>> import pyltpda as lt
    >>> fig = lt.iplot(lt.TimeSeries.sine(fs=10, nsecs=10, f=0.5, yunits="m"))
    >>> isinstance(fig, lt.plot.Figure), fig._repr_png_()[:4]
    (True, b'\\x89PNG')
    """

    def show(self, warn: bool = True, block: bool | None = None) -> None:
        """Show the figure: inline in Jupyter, in a window with an interactive backend.

        Parameters
        ----------
        warn : bool
            Warn when the backend cannot show figures (Agg and other file backends).
        block : bool, optional
            Wait until the window is closed.  Default: block in a script (as
            ``plt.show()`` does) and not in an interactive session.
        """
        mode = display_mode()
        if mode == "inline":
            from IPython.display import display

            display(self)
            return
        import matplotlib

        backend = str(matplotlib.get_backend()).lower()
        if backend in _NON_INTERACTIVE:
            if warn:
                warnings.warn(f"the matplotlib backend {backend!r} cannot show figures: save it "
                              "with fig.savefig(path), or choose an interactive backend",
                              UserWarning, stacklevel=2)
            return
        import matplotlib.pyplot as plt

        _adopt(self)
        if block is None:
            block = not (matplotlib.is_interactive() or hasattr(sys, "ps1"))
        self.canvas.manager.show()  # type: ignore[union-attr]
        if block:
            plt.show(block=True)

    def _repr_png_(self) -> bytes:
        import io

        buf = io.BytesIO()
        self.savefig(buf, format="png", bbox_inches="tight")
        return buf.getvalue()


def new_figure(nrows: int = 1, ncols: int = 1, *, figsize: tuple[float, float] | None = None,
               sharex: Any = False, squeeze: bool = False) -> tuple[Figure, Any]:
    """A new :class:`Figure` with a grid of axes (a 2-D array unless ``squeeze``)."""
    if figsize is None:
        figsize = (8.0, 3.0 + 2.2 * (nrows - 1))
    fig = Figure(figsize=figsize, layout="constrained")
    axes = fig.subplots(nrows, ncols, sharex=sharex, squeeze=squeeze)
    if display_mode() == "pyplot":
        _adopt(fig)
    return fig, axes


def target_axes(axes: Any, needed: int, where: str) -> list[Any]:
    """The user's ``axes=`` as a flat list of ``needed`` Axes (ParameterError otherwise)."""
    from matplotlib.axes import Axes

    if isinstance(axes, Axes):
        flat = [axes]
    elif isinstance(axes, Sequence) or hasattr(axes, "flat"):
        flat = list(getattr(axes, "flat", axes))
    else:
        raise ParameterError(f"{where}: axes={axes!r} must be a matplotlib Axes or a list of Axes")
    if not all(isinstance(a, Axes) for a in flat):
        raise ParameterError(f"{where}: axes must hold matplotlib Axes only")
    if len(flat) != needed:
        raise ParameterError(f"{where}: this plot draws into {needed} axes but axes= gives {len(flat)}")
    return flat


def figure_of(ax: Any) -> Any:
    """The (root) figure that holds ``ax``."""
    try:
        return ax.get_figure(root=True)
    except TypeError:  # matplotlib < 3.10: ax.figure is the root figure
        return ax.figure


def finish(fig: Any, *, title: str | None = None, filename: Any = None) -> Any:
    """Common last steps: the title and, when asked, the file."""
    if title:
        fig.suptitle(title)
    if filename is not None:
        path = Path(filename)
        fig.savefig(path)
    return fig
