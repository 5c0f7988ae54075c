"""Files: the native format, text/CSV, HDF5, and LTPDA's XML (read)."""

from __future__ import annotations

import os
from typing import Any

from pyltpda.io import native as _native
from pyltpda.io.hdf5 import export_hdf5, import_hdf5
from pyltpda.io.ltpda_xml import import_ltpda, is_ltpda_xml, read_ltpda_xml
from pyltpda.io.native import read_bytes, save, write_bytes
from pyltpda.io.text import export_text, import_text
from pyltpda.objects.base import LTPDAObject

__all__ = ["export_hdf5", "export_text", "import_hdf5", "import_ltpda", "import_text", "load",
           "load_all", "read_bytes", "read_ltpda_xml", "save", "write_bytes"]


def load_all(path: str | os.PathLike[str]) -> list[LTPDAObject]:
    """Every object stored in ``path``: a native file, or an LTPDA XML file (``.xml``).

    Raises
    ------
    InvalidObjectError
        When the file is truncated, corrupted, of an unknown version, or hostile.
    """
    if is_ltpda_xml(_native._check_path(path)):
        return read_ltpda_xml(path)
    return _native.load_all(path)


def load(path: str | os.PathLike[str], *, index: int | None = None) -> Any:
    """Load the object stored in ``path``; :func:`load_all` gives the list of all of them.

    Native pyltpda files and LTPDA's XML files (see :func:`read_ltpda_xml`) are
    both read.  The rule: ``lt.load`` returns one object, ``lt.load_all`` a list,
    whatever the file holds.  A file of several objects given to ``lt.load`` still
    returns the list, with a ``FutureWarning``: that will become an error; use
    ``lt.load_all(path)`` or ``lt.load(path, index=i)``.

    Parameters
    ----------
    path : path
        A native ``.lt`` file or an LTPDA XML file.
    index : int, optional
        Which object of a file of several to return (0-based).

    Returns
    -------
    LTPDAObject

    Examples
    --------
    >>> import pyltpda as lt, tempfile, os
    >>> a = lt.TimeSeries([1.0, 2.0], fs=1.0, yunits="V")
    >>> p = os.path.join(tempfile.mkdtemp(), "a.lt")
    >>> a.save(p)
    >>> lt.load(p).yunits
    Unit("V")
    """
    return _native.pick_one(load_all(path), path, index)
