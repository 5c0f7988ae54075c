"""Progress bars for long work: in a terminal and in Jupyter, silent otherwise (logs, pipes, CI).

``tqdm.auto`` draws a widget in Jupyter and text in a terminal.  ``progress`` is a
display option of the operations that take it: it never changes a result.
"""

from __future__ import annotations

import sys
from typing import Any

__all__ = ["in_notebook", "interactive_output", "progress"]


class _Silent:
    def update(self, n: int = 1) -> None:
        pass

    def close(self) -> None:
        pass

    def __enter__(self) -> _Silent:
        return self

    def __exit__(self, *exc: Any) -> None:
        pass


def in_notebook() -> bool:
    """True inside a Jupyter kernel (where stderr is not a terminal but bars display)."""
    ipython = sys.modules.get("IPython")
    if ipython is None:
        return False
    try:
        shell = ipython.get_ipython()
    except Exception:
        return False
    return shell is not None and getattr(shell, "kernel", None) is not None


def interactive_output() -> bool:
    """True when someone is watching: stderr is a terminal, or we run in Jupyter."""
    try:
        tty = bool(sys.stderr.isatty())
    except (AttributeError, ValueError):
        tty = False
    return tty or in_notebook()


def progress(*, total: int, desc: str, enabled: bool | None = None) -> Any:
    """A tqdm bar; ``enabled=None`` shows it only in a terminal or a notebook."""
    if enabled is None:
        enabled = interactive_output()
    elif not isinstance(enabled, bool):
        from pyltpda.validation import as_bool

        as_bool(enabled, "progress", opname=desc)
    if not enabled:
        return _Silent()
    from tqdm.auto import tqdm

    return tqdm(total=total, desc=desc, leave=False)
