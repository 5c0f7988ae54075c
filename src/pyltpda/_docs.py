"""Shared parameter documentation: one text for the parameters that many operations share.

A docstring line holding only ``%(key)s`` is replaced by the block ``key`` given to
:func:`fill_doc`, indented as the marker line; the rest of the docstring is left alone (``%``
and braces elsewhere need no escaping).  :func:`parameter_entries` takes entries from another
function's numpydoc ``Parameters`` section, so that an operation that shares parameters with
another (``asd`` with ``psd``) shows the same text without a second copy.

``fill_doc`` must run before :func:`~pyltpda.history.registry.operation` reads the docstring,
so it is the decorator *below* ``@operation``.
"""

from __future__ import annotations

import inspect
import re
import textwrap
from collections.abc import Callable, Iterable
from typing import Any, TypeVar

__all__ = ["MODEL_META_DOC", "fill_doc", "parameter_entries"]

F = TypeVar("F", bound=Callable[..., Any])

_MARKER = re.compile(r"^(?P<indent>[ \t]*)%\((?P<key>\w+)\)s[ \t]*$", re.MULTILINE)
_HEADER = re.compile(r"^(?P<names>\*{0,2}[A-Za-z_]\w*(\s*,\s*\*{0,2}[A-Za-z_]\w*)*)\s*(:.*)?$")


def _entries(doc: str) -> list[tuple[list[str], str]]:
    """The ``Parameters`` entries of ``doc``: (names, text) in order, text dedented."""
    lines = inspect.cleandoc(doc).splitlines()
    out: list[tuple[list[str], list[str]]] = []
    i = 0
    while i < len(lines) - 1:
        if lines[i].strip() == "Parameters" and set(lines[i + 1].strip()) == {"-"}:
            i += 2
            while i < len(lines):
                line = lines[i]
                if i + 1 < len(lines) and lines[i + 1].strip() and set(lines[i + 1].strip()) == {"-"} \
                        and not line.startswith(" "):
                    break
                if line and not line.startswith(" ") and (m := _HEADER.match(line.strip())):
                    out.append(([n.strip().lstrip("*") for n in m.group("names").split(",")], [line]))
                elif out:
                    out[-1][1].append(line)
                i += 1
            break
        i += 1
    return [(names, "\n".join(text).rstrip()) for names, text in out]


def parameter_entries(source: Callable[..., Any] | str, names: Iterable[str] | None = None) -> str:
    """The ``Parameters`` entries of ``source`` (a function or a docstring), as one block.

    With ``names``, only the entries naming one of them, in the source's order; a name that
    the source does not document raises ``KeyError`` (so a renamed parameter is noticed at
    import).
    """
    doc = source if isinstance(source, str) else (source.__doc__ or "")
    entries = _entries(doc)
    if names is None:
        return "\n".join(text for _, text in entries)
    wanted = list(names)
    known = {n for ns, _ in entries for n in ns}
    missing = [n for n in wanted if n not in known]
    if missing:
        raise KeyError(f"parameters not documented in the source docstring: {missing}")
    return "\n".join(text for ns, text in entries if any(n in wanted for n in ns))


def fill_doc(**blocks: str) -> Callable[[F], F]:
    """Decorator: replace each ``%(key)s`` line of the docstring by ``blocks[key]``.

    Blocks are written without indentation (numpydoc entries: names at column 0,
    descriptions indented by four spaces).  An unknown key raises ``KeyError``.
    """

    def decorate(func: F) -> F:
        doc = func.__doc__ or ""

        def repl(m: re.Match[str]) -> str:
            block = textwrap.dedent(blocks[m.group("key")]).strip("\n")
            return textwrap.indent(block, m.group("indent"), lambda line: bool(line.strip()))

        func.__doc__ = _MARKER.sub(repl, doc)
        return func

    return decorate


#: The metadata parameters of the model constructors (PZModel, Rational, ParFrac, ...).
MODEL_META_DOC = """iunits, ounits : str or astropy unit
    Units of the model's input and output (default ``""``); the response is in
    ``ounits / iunits``.
name, description : str
    Free text kept with the model (default ``""``)."""
