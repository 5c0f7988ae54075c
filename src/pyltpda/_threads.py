"""One BLAS thread for work made of many small matrix operations."""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any, TypeVar

__all__ = ["one_blas_thread"]

F = TypeVar("F", bound=Callable[..., Any])


def one_blas_thread(func: F) -> F:
    """Run ``func`` with one BLAS thread (processes forked inside inherit it).

    Fits and filter designs work on many small matrices (tens of states, one solve per
    frequency): a second OpenBLAS thread only adds synchronisation, and on a loaded machine it
    made a fit 3 to 100 times slower.  One thread also makes the numbers independent of the
    machine's thread settings (a summation order fixed by the code, not by the thread count).
    """
    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        from threadpoolctl import threadpool_limits

        with threadpool_limits(limits=1, user_api="blas"):
            return func(*args, **kwargs)

    return wrapper  # type: ignore[return-value]
