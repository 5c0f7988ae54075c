"""Plain text / CSV export and import of data objects.

Export writes one header comment line with the type, name and units, then
columns: ``x y [dy]`` for series (complex values as ``re im`` pairs),
``y`` for constants.  Import goes through the recorded ``from_text``
operation, so the file's bytes become part of the history.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from pyltpda.errors import ParameterError
from pyltpda.objects.data import DataObject, Series
from pyltpda.objects.timeseries import TimeSeries
from pyltpda.units import format_unit

__all__ = ["export_text", "import_text"]


def export_text(obj: DataObject, path: str | os.PathLike[str], *, delimiter: str = ",",
                precision: int = 17) -> None:
    """Write ``obj`` as columns of text (CSV by default).

    Values are written with 17 significant digits, so a float64 survives the
    round trip exactly.

    Examples
    --------
    >>> import pyltpda as lt, tempfile, os
    >>> from pyltpda.io.text import export_text, import_text
    >>> p = os.path.join(tempfile.mkdtemp(), "a.csv")
    >>> a = lt.TimeSeries([1.0, 2.5], fs=2.0, yunits="m")
    >>> export_text(a, p)
    >>> import_text(p, yunits="m").y
    array([1. , 2.5])
    """
    if not isinstance(obj, DataObject):
        raise ParameterError(f"obj: cannot export a {type(obj).__name__} as text")
    y = np.asarray(obj.y)
    cols: list[np.ndarray] = []
    names: list[str] = []
    if isinstance(obj, Series):
        cols.append(np.asarray(obj.x, dtype=float))
        names.append(f"x [{format_unit(obj.xunits)}]")
    elif y.ndim > 1:
        raise ParameterError(f"obj: a CData of shape {y.shape} cannot be written as columns")
    unit = format_unit(obj.yunits)
    if np.iscomplexobj(y):
        cols += [y.real.reshape(-1), y.imag.reshape(-1)]
        names += [f"re(y) [{unit}]", f"im(y) [{unit}]"]
    else:
        cols.append(y.reshape(-1))
        names.append(f"y [{unit}]")
    if obj.dy is not None:
        cols.append(np.asarray(obj.dy).reshape(-1))
        names.append(f"dy [{unit}]")
    header = f"pyltpda {type(obj).__name__} name={obj.name!r}\n" + delimiter.join(names)
    np.savetxt(path, np.column_stack(cols), delimiter=delimiter, header=header,
               fmt=f"%.{precision - 1}e")


def import_text(path: str | os.PathLike[str], *, columns: Any = None, fs: float | None = None,
                delimiter: str | None = ",", **kwargs: Any) -> Any:
    """Read time series written by :func:`export_text` or any column file.

    ``columns`` defaults to ``(0, 1)`` (time, value).  Other keyword
    arguments go to :meth:`TimeSeries.from_text` (``yunits``, ``t0``, ``name``...).
    """
    cols = (0, 1) if columns is None else columns
    return TimeSeries.from_text(path, columns=cols, fs=fs, delimiter=delimiter, **kwargs)
