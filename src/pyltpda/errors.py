"""The exception hierarchy of pyltpda.

Every exception derives from :class:`PyltpdaError` and also from the built-in
exception a caller would naturally catch (``ValueError``, ``TypeError``,
``KeyError`` ...), so ``except ValueError`` keeps working for users who do not
know about pyltpda's classes.  Messages quote the offending parameter and its
value, e.g. ``nfft=4096 must be <= len(data)=1000``.

Warnings (input that is legal but probably not what was meant) are instances
of :class:`PyltpdaWarning`, a ``UserWarning``; filter them by class, e.g.
``warnings.simplefilter("error", pyltpda.errors.PyltpdaWarning)`` in a test
suite.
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
    "PyltpdaDeprecationWarning",
    "PyltpdaError",
    "PyltpdaWarning",
    "RepositoryError",
    "SchemaVersionError",
    "SizeLimitError",
    "SuspiciousParameterWarning",
    "UnitsError",
    "UnitsWarning",
    "XAxisError",
]


class PyltpdaError(Exception):
    """Base class of every error raised by pyltpda."""


class ParameterError(PyltpdaError, ValueError):
    """A parameter has a value the operation cannot accept."""


class ParameterTypeError(ParameterError, TypeError):
    """A parameter has a type the operation cannot accept.

    Also a :class:`ParameterError` (so a ``ValueError``) as well as a
    ``TypeError``, as numpy's ``AxisError`` is both: callers that catch either
    keep working when a check moves from value to type.
    """


class SizeLimitError(ParameterError, MemoryError):
    """A request would allocate more samples than the configured limit.

    Raised before anything is allocated; the limit is
    :func:`pyltpda.validation.max_samples` (see :func:`pyltpda.validation.limits`).
    """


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


# -- warnings ------------------------------------------------------------------------------------

class PyltpdaWarning(UserWarning):
    """Base class of every warning issued by pyltpda: legal input that is probably a mistake."""


class SuspiciousParameterWarning(PyltpdaWarning):
    """A parameter value is accepted but looks like a different convention (``olap=0.5`` meaning 50 %)."""


class UnitsWarning(PyltpdaWarning):
    """Units do not match what an operation expects, and the result carries the mismatch."""


class PyltpdaDeprecationWarning(PyltpdaWarning, FutureWarning):
    """A parameter or call form is deprecated (shown to users by default, as ``FutureWarning``)."""
