"""The exception hierarchy of pyltpda.

Every exception derives from :class:`PyltpdaError` and also from the built-in
exception a caller would naturally catch (``ValueError``, ``TypeError``,
``KeyError`` ...), so ``except ValueError`` keeps working for users who do not
know about pyltpda's classes.  Messages quote the offending parameter and its
value, e.g. ``nfft=4096 must be <= len(data)=1000``.
"""

from __future__ import annotations

from astropy.units import UnitsError as _AstropyUnitsError

__all__ = [
    "ConvergenceError",
    "HistoryError",
    "IntegrityError",
    "InvalidObjectError",
    "ParameterError",
    "ParameterTypeError",
    "PyltpdaError",
    "RepositoryError",
    "SchemaVersionError",
    "UnitsError",
    "XAxisError",
]


class PyltpdaError(Exception):
    """Base class of every error raised by pyltpda."""


class ParameterError(PyltpdaError, ValueError):
    """A parameter has a value the operation cannot accept."""


class ParameterTypeError(PyltpdaError, TypeError):
    """A parameter has a type the operation cannot accept."""


class InvalidObjectError(PyltpdaError, ValueError):
    """An object, file or payload is malformed, truncated, corrupted or hostile."""


class HistoryError(PyltpdaError, ValueError):
    """A history cannot be replayed: unknown operation, undeclared parameter, bad reference."""


class UnitsError(PyltpdaError, _AstropyUnitsError, ValueError):
    """Units are incompatible for the requested operation, or a unit string cannot be parsed."""


class XAxisError(PyltpdaError, ValueError):
    """Two objects do not share the x axis an operation needs (fs, t0, length, frequencies)."""


class RepositoryError(PyltpdaError, RuntimeError):
    """A repository operation failed."""


class IntegrityError(RepositoryError, InvalidObjectError):
    """Stored content does not match its recorded checksum."""


class SchemaVersionError(RepositoryError):
    """A repository's schema version does not match the one this pyltpda understands."""


class ConvergenceError(PyltpdaError, RuntimeError):
    """An iterative algorithm did not converge."""
