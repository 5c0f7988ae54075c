"""Progress bars that stay silent when output is not a terminal."""

from __future__ import annotations

import sys
from typing import Any

__all__ = ["progress"]


class _Silent:
    def update(self, n: int = 1) -> None:
        pass

    def close(self) -> None:
        pass

    def __enter__(self) -> _Silent:
        return self

    def __exit__(self, *exc: Any) -> None:
        pass


def progress(*, total: int, desc: str, enabled: bool | None = None) -> Any:
    """A tqdm bar; ``enabled=None`` shows it only when stderr is a terminal."""
    if enabled is None:
        enabled = sys.stderr.isatty()
    elif not isinstance(enabled, bool):
        from pyltpda.validation import as_bool

        as_bool(enabled, "progress", opname=desc)
    if not enabled:
        return _Silent()
    from tqdm.auto import tqdm

    return tqdm(total=total, desc=desc, leave=False)
